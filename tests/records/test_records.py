"""The typed records and their one JSON adapter."""

from __future__ import annotations

import json

import pytest

from pipeline.errors import InputFileError
from pipeline.outputs import Output, read_output, write_output
from pipeline.records import CotRecord, DomainAttempt, DomainResult, Problem, Reason, Rejection, Solution
from pipeline.work import Outcome

PROBLEM = Problem(
    id="bw-1",
    family="bw",
    family_split="seen",
    split="train",
    task_kind="pddl",
    task_type="stack",
    size=3,
    reference_length=2,
    optimal_length=2,
    optimal=True,
    length_bin="0-10",
    labeler="bw-optimal",
    reference_plan=["(pick-up a)", "(stack a b)"],
    key="k",
    domain_file="domains/bw/domain.pddl",
    problem_file="problems/bw/bw-1.pddl",
    objects={"a": "block"},
    init=["(clear a)"],
    goal=["(on a b)"],
)


def test_every_record_round_trips_through_json():
    records = [
        PROBLEM,
        Solution("bw-1", "bw", "train", "0-10", 2, "optimal", ["(a)"], 1, [["x"], ["y"]], "ff", 0.5),
        CotRecord(
            "bw-1",
            "bw",
            "train",
            "0-10",
            "template",
            "ff",
            2,
            ["(a)"],
            1,
            True,
            [{"role": "user", "content": "q"}, {"role": "assistant", "content": "a"}],
        ),
        DomainResult("bw", "llm", "failed", reason="no valid domain"),
        DomainAttempt("bw", 0, "generate", [], "text", "stop", 3, 4, error="extract: no PDDL"),
        Rejection(Reason.BIN_FULL, "bin 0-10 is full", family="bw", info={"draw": 3}),
    ]
    for r in records:
        again = type(r).from_json(json.loads(json.dumps(r.to_json())))
        assert again == r


def test_unknown_and_missing_fields_are_errors_that_say_where():
    data = PROBLEM.to_json() | {"optimal_lenght": 2}
    with pytest.raises(InputFileError, match=r"problems.jsonl:7: unknown field\(s\) optimal_lenght"):
        Problem.from_json(data, "problems.jsonl:7")
    data = PROBLEM.to_json()
    del data["labeler"]
    with pytest.raises(InputFileError, match=r"missing field\(s\) labeler"):
        Problem.from_json(data, "x")


def test_a_rejection_reason_is_one_of_the_enum():
    assert Rejection.from_json({"reason": "timeout"}).reason is Reason.TIMEOUT
    with pytest.raises(ValueError):
        Rejection.from_json({"reason": "ran out of luck"})


def test_replace_copies_and_leaves_the_record_alone():
    changed = PROBLEM.replace(split="eval")
    assert changed.split == "eval" and PROBLEM.split == "train"


def test_jsonl_outputs_hold_their_declared_record_type_only(tmp_path):
    out = Output("problems", "problems.jsonl", Problem)
    write_output(tmp_path, out, [PROBLEM])
    assert read_output(tmp_path / "problems.jsonl", out) == [PROBLEM]
    with pytest.raises(Exception, match="expected Problem records, got Rejection"):
        write_output(tmp_path, out, [Rejection(Reason.OTHER)])
    (tmp_path / "problems.jsonl").write_text(json.dumps(PROBLEM.to_json()) + "\n" + '{"id": 1}\n')
    with pytest.raises(InputFileError, match=r"problems.jsonl:2: unknown field|problems.jsonl:2: missing"):
        read_output(tmp_path / "problems.jsonl", out)


def test_an_outcome_keeps_record_types_through_its_json():
    o = Outcome(records=[PROBLEM], rejections=[Rejection(Reason.DUPLICATE, key="k2")])
    back = Outcome.from_json(json.loads(json.dumps(o.to_json())))
    assert back.records == [PROBLEM] and back.rejections == o.rejections and back.reused
