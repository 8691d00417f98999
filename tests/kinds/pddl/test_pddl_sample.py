"""The PDDL kind's sampler: which domain it writes problems for, and what a draw's key covers."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from support.paths import REPO
from support.pipeline_run import run_stage

from pipeline.families import load_family
from pipeline.kinds.pddl.sample import domain_source, draw_key
from pipeline.pddl import load_task
from pipeline.problems import problem_task
from pipeline.records import Problem
from pipeline.sampling.canonical import exact_key, renaming_key
from pipeline.sampling.draws import DraftSpec, DrawSpec
from pipeline.stages.gen_domains import GenDomains


class _Ctx:
    """What domain_source asks of the stage context."""

    def __init__(self, generated: Path | None):
        self.generated = generated

    def finished(self, stage) -> bool:
        return stage is GenDomains and self.generated is not None

    def path(self, out) -> Path:
        assert out is GenDomains.domain_files
        return self.generated


def test_the_generated_domain_when_gen_domains_made_one_else_the_reference(tmp_path):
    family = load_family("bw_classic")
    assert domain_source(_Ctx(None), family) == family.domain_file
    assert domain_source(_Ctx(tmp_path), family) == family.domain_file  # finished, but no domain for this family
    (tmp_path / "bw_classic").mkdir()
    (tmp_path / "bw_classic" / "domain.pddl").write_text(family.domain_file.read_text())
    assert domain_source(_Ctx(tmp_path), family) == tmp_path / "bw_classic" / "domain.pddl"


def test_a_draw_key_changes_with_the_spec_and_the_domain_text():
    domain = str(REPO / "domains" / "bw_classic" / "domain.pddl")
    spec = DrawSpec(DraftSpec("bw_classic", domain, 0, 0, 4, "stack", 400, 30), "bw-optimal", 5.0, "lama", 5.0, 4096)
    key = draw_key(spec, "h")
    assert key == draw_key(spec, "h")
    assert key != draw_key(spec, "other domain text")
    assert key != draw_key(DrawSpec(spec.draft, "optimal", 5.0, "lama", 5.0, 4096), "h")
    assert key != draw_key(
        DrawSpec(DraftSpec("bw_classic", domain, 0, 1, 4, "stack", 400, 30), "bw-optimal", 5.0, "lama", 5.0, 4096), "h"
    )


# 40 problems of 3 blocks (a few dozen renaming classes), named by their exact key (sample.dedupe=exact)
LENGTH = "length: {max: 8, bins: [0, 8], closed: true, train_ratio: [1], eval_ratio: [1], labels: [0, 10]}"
SMALL = (
    "families=[bw_classic]",
    "+sample.counts.bw_classic={train: 30, eval: 10}",
    f"+sample.families.bw_classic={{sizes: {{min: 3, max: 3}}, {LENGTH}}}",
    "sample.dedupe=exact",
)


@pytest.fixture(scope="module")
def holdouts(tmp_path_factory):
    """The same draws selected under sample.holdout=renaming and =exact: {rule: (problems with keys, summary)}."""
    out = {}
    for rule in ("renaming", "exact"):
        folder = tmp_path_factory.mktemp(f"holdout_{rule}")
        manifest = run_stage(folder, "stage=sample_problems", "run=t", *SMALL, f"sample.holdout={rule}")
        run = folder / "t" / "sample_problems"
        rows = [json.loads(x) for x in (run / "problems.jsonl").read_text().splitlines()]
        keyed = []
        for p in rows:  # fingerprints of the problems as written, recomputed from their records' atoms ...
            task = problem_task(Problem.from_json(p), run / "pddl").strips
            keyed.append((p, exact_key(task), renaming_key(task)))
        for p, exact, _ in keyed[::10]:  # ... which are their PDDL files' (parsing them all takes seconds)
            assert (
                exact_key(load_task(run / "pddl" / p["domain_file"], run / "pddl" / p["problem_file"]).strips) == exact
            )
        out[rule] = keyed, manifest["summary"]["families"]["bw_classic"]["holdout"]
    return out


def _split_keys(keyed, split: str, which: int) -> list[str]:
    return [k[which] for k in keyed if k[0]["split"] == split]


def test_with_holdout_renaming_no_eval_problem_is_a_renaming_of_a_train_problem(holdouts):
    keyed, summary = holdouts["renaming"]
    train, held_out = set(_split_keys(keyed, "train", 2)), _split_keys(keyed, "eval", 2)
    assert len(held_out) == 10 and len(_split_keys(keyed, "train", 2)) == 30
    assert not set(held_out) & train
    assert summary == {
        "rule": "renaming",
        "dedupe": "exact",
        "train": 30,
        "eval": 10,
        "eval_in_train": 0,
        "eval_classes": len(set(held_out)),
        "eval_classes_in_train": 0,
    }
    # dedupe=exact keeps several namings of one problem: some class holds more than one problem
    every = [k[2] for k in keyed]
    assert len(set(every)) < len(every)


def test_with_holdout_exact_the_renamings_shared_with_train_are_counted(holdouts):
    keyed, summary = holdouts["exact"]
    train_exact, eval_exact = set(_split_keys(keyed, "train", 1)), set(_split_keys(keyed, "eval", 1))
    train_classes, eval_classes = set(_split_keys(keyed, "train", 2)), set(_split_keys(keyed, "eval", 2))
    assert summary == {
        "rule": "exact",
        "dedupe": "exact",
        "train": 30,
        "eval": 10,
        "eval_in_train": len(eval_exact & train_exact),
        "eval_classes": len(eval_classes),
        "eval_classes_in_train": len(eval_classes & train_classes),
    }
    assert summary["eval_in_train"] == 0  # dedupe: no problem in both splits
    # 3 blocks have few classes: with the same draws, only the renaming rule keeps them apart
    assert summary["eval_classes_in_train"] > 0


def test_problem_ids_are_unique_and_named_by_the_exact_key_with_dedupe_exact(holdouts):
    for keyed, _ in holdouts.values():
        ids = [p["id"] for p, _, _ in keyed]
        assert len(set(ids)) == len(ids) == 40
        for p, exact, _ in keyed:
            assert p["id"] == f"bw_classic-{exact[:12]}"
            assert p["problem_file"] == f"problems/bw_classic/{p['id']}.pddl"
