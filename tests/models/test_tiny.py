"""The tiny model's tokenizer (train.tiny.pieces): gpt2 pieces, or whole parts of PDDL atoms, any text encodable."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from pipeline.models.tiny import build_tiny_model

# Compact rows, as make_cot writes them with cot.format=compact: what the tokenizer is trained on.
TEXTS = [
    (
        "init: (arm-empty) (clear b1) (on-table b1) (clear b2) (on b2 b3) (on-table b3)\n"
        "goal: (on b1 b2) (on b3 b1) (on-table b2)\n"
        "<FINAL>\n(unstack b2 b3)\n(put-down b2)\n(pick-up b1)\n(stack b1 b2)\n</FINAL>"
    ),
    (
        "init: (arm-empty) (clear b3) (on b3 b2) (on b2 b1) (on-table b1)\n"
        "goal: (on-table b3) (on b1 b3) (on-table b2)\n"
        "<FINAL>\n(unstack b3 b2)\n(put-down b3)\n(unstack b2 b1)\n(put-down b2)\n(pick-up b1)\n(stack b1 b3)\n</FINAL>"
    ),
] * 10
# Any text, not only PDDL: unicode, tabs, carriage returns, runs of spaces and parentheses, punctuation.
ODD = ["ünïcödé 日本語 🙂 — «x»\t\r\n", "  two  spaces ,  . ( ) ((a)) )( ())", "a , b . c ' d n't ?!", "", " ", "\n\n"]
# One piece, of either split the atoms regex has had: "(on-table" " b1)" or "(on-table" " b1" ")"
ATOM_PART = re.compile(r"\s?\(?[^\s()]*\)*|\s?[()]+|\s")


@pytest.fixture(scope="module")
def tokenizers(tmp_path_factory):
    from transformers import AutoTokenizer

    out = {}
    for pieces in ("atoms", "gpt2"):
        folder = build_tiny_model(
            tmp_path_factory.mktemp(pieces),
            TEXTS,
            vocab_size=400,
            hidden_size=16,
            layers=1,
            heads=2,
            max_positions=64,
            pieces=pieces,
        )
        out[pieces] = AutoTokenizer.from_pretrained(folder)
    return out


def _tokens(tok, text: str) -> list[str]:
    return [tok.decode([i]) for i in tok(text, add_special_tokens=False)["input_ids"]]


def test_atoms_pieces_are_whole_atom_parts(tokenizers):
    tok = tokenizers["atoms"]
    # as atoms stand in a compact row: after a space (the init and goal lines) or a newline (the plan's lines)
    assert _tokens(tok, " (on-table b1)") in ([" (on-table", " b1)"], [" (on-table", " b1", ")"])
    assert _tokens(tok, " (on b2 b3)") in ([" (on", " b2", " b3)"], [" (on", " b2", " b3", ")"])
    assert _tokens(tok, "\n(unstack b3 b2)") in (["\n(unstack", " b3", " b2)"], ["\n(unstack", " b3", " b2", ")"])
    text = TEXTS[1]
    tokens = _tokens(tok, text)
    assert "".join(tokens) == text
    for t in tokens:  # no token runs across two parts (an atom's name and an object, two atoms, two lines)
        assert ATOM_PART.fullmatch(t), (t, tokens)
    # the same row in gpt2 pieces: letters, digits and punctuation apart
    gpt2 = _tokens(tokenizers["gpt2"], text)
    assert "(on-table" not in gpt2 and len(tokens) * 1.5 < len(gpt2)


@pytest.mark.parametrize("pieces", ["atoms", "gpt2"])
def test_any_text_decodes_back_to_itself(tokenizers, pieces):
    tok = tokenizers[pieces]
    for text in [*ODD, *TEXTS[:2], "init: (on-table b99) (zz-top qq)"]:  # objects and predicates never seen too
        ids = tok(text, add_special_tokens=False)["input_ids"]
        assert tok.decode(ids) == text, (pieces, text)
        assert tok.unk_token_id is None or tok.unk_token_id not in ids


def test_an_unknown_pieces_value_is_a_value_error(tmp_path: Path):
    with pytest.raises(ValueError, match=r"pieces: expected gpt2 or atoms, got 'bogus'"):
        build_tiny_model(tmp_path / "m", TEXTS[:1], pieces="bogus")
    assert not (tmp_path / "m" / "config.json").exists()


def test_the_schema_refuses_an_unknown_pieces_value(tmp_path: Path):
    from support.pipeline_run import config

    from pipeline.config import check_schema

    assert check_schema(config(tmp_path, "train=tiny", "train.tiny.pieces=atoms")) == []
    problems = check_schema(config(tmp_path, "train=tiny", "train.tiny.pieces=bogus"))
    assert problems == ["train.tiny.pieces='bogus': expected one of gpt2, atoms"]


@pytest.mark.parametrize("pieces", ["atoms", "gpt2"])
def test_the_generation_prompt_ends_where_the_trained_answer_starts(tokenizers, pieces):
    # The tokens of a conversation are those of its generation prompt followed by the answer's: what the model
    # is asked to continue at inference is exactly what it was trained to continue. With "<|assistant|>\n" the
    # atoms pieces trained on "\n<FINAL>" but were prompted with a lone "\n".
    tok = tokenizers[pieces]
    chat = [{"role": "system", "content": "Plan."}, {"role": "user", "content": TEXTS[0].split("\n<FINAL>")[0]}]
    answer = "<FINAL>\n(unstack b2 b3)\n</FINAL>"
    prompt = tok.apply_chat_template(chat, tokenize=True, add_generation_prompt=True)
    whole = tok.apply_chat_template([*chat, {"role": "assistant", "content": answer}], tokenize=True)
    prompt, whole = (list(x["input_ids"]) if hasattr(x, "keys") else list(x) for x in (prompt, whole))
    assert whole[: len(prompt)] == prompt
    assert tok.decode(whole[len(prompt) :], skip_special_tokens=True).strip() == answer


def test_a_qwen2_model_with_grouped_query_heads_and_a_larger_embedding(tmp_path):
    # benchmarks/gpu_check.py's model: Qwen2's layers, and a real model's embedding rows for its speed figures
    import json

    from transformers import AutoModelForCausalLM, AutoTokenizer

    from pipeline.models.tiny import build_tiny_model

    out = build_tiny_model(
        tmp_path / "q", ["(on a b) (clear a)"], vocab_size=300, architecture="qwen2", kv_heads=2, model_vocab_size=1000
    )
    config = json.loads((out / "config.json").read_text())
    assert config["architectures"] == ["Qwen2ForCausalLM"] and config["num_key_value_heads"] == 2
    assert config["vocab_size"] == 1000 > len(AutoTokenizer.from_pretrained(out))
    assert AutoModelForCausalLM.from_pretrained(out).get_input_embeddings().weight.shape[0] == 1000
    with pytest.raises(ValueError, match="architecture: expected one of llama, qwen2"):
        build_tiny_model(tmp_path / "x", ["a"], architecture="gpt2")
