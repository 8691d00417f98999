from __future__ import annotations

import pytest

from pipeline.domaingen.extract import ExtractionError, extract_domain

DOMAIN = "(define (domain d) (:predicates (p)) (:action a :parameters () :precondition (p) :effect (not (p))))"


def test_fenced_pddl():
    assert extract_domain(f"Here you go:\n```pddl\n{DOMAIN}\n```\nDone.") == DOMAIN + "\n"


def test_last_fenced_domain_wins():
    other = DOMAIN.replace("(domain d)", "(domain e)")
    assert "(domain e)" in extract_domain(f"```lisp\n{DOMAIN}\n```\nfixed:\n```\n{other}\n```")


def test_bare_block_with_comments_and_parens_in_them():
    text = "Sure. (define (domain d) ; a comment with a ) paren\n (:predicates (p)))  trailing words"
    assert extract_domain(text).startswith("(define (domain d)") and extract_domain(text).rstrip().endswith("(p)))")


def test_truncated_domain():
    with pytest.raises(ExtractionError, match="truncated.*token limit"):
        extract_domain("```pddl\n(define (domain d) (:predicates (p)", finish_reason="length")


def test_no_pddl():
    with pytest.raises(ExtractionError, match="no PDDL domain"):
        extract_domain("I cannot help with that.")
