"""An LLM server that accepts connections but never answers (or answers garbage) stops the stage at once.

Before: gen_domains spent every repair round on the silent server (about 41 minutes per family with the
defaults) and ended with "no family got a valid domain"; make_cot's rejected records said "see the log".
"""

from __future__ import annotations

import json
import time

import pytest
from llm.llm_server import ScriptedServer
from support.pipeline_run import run_stage

from pipeline.errors import LLMError, StageFailed

FAST_FAIL = ["llm=openai", "llm.model=m", "llm.timeout=1", "llm.max_retries=0"]


def test_a_silent_server_costs_gen_domains_one_request_not_every_repair_round(tmp_path):
    with ScriptedServer(default=("sleep", 30)) as srv:
        t0 = time.monotonic()
        with pytest.raises(LLMError, match=r"127\.0\.0\.1.*timed out: no whole answer within llm.timeout=1s"):
            run_stage(
                tmp_path,
                "stage=gen_domains",
                "run=g",
                "families=[blocksworld]",
                "gen_domains.source=llm",
                f"llm.base_url={srv.url}",
                *FAST_FAIL,
                "gen_domains.max_repairs=3",
                "gen_domains.validation.sampled_problems=0",
            )
        assert len(srv.requests) == 1 and time.monotonic() - t0 < 15


@pytest.fixture(scope="module")
def solved(tmp_path_factory):
    out = tmp_path_factory.mktemp("llm_hostile")
    run_stage(out, "stage=sample_problems", "run=t", "families=[bw_classic]", "sample.n=4")
    run_stage(out, "stage=solve", "run=t", "families=[bw_classic]", "solve.variants=0")
    return out


def test_make_cot_stops_with_the_server_named_when_it_answers_no_json(solved):
    with (
        ScriptedServer(default=("raw", b"<html>gateway error</html>")) as srv,
        pytest.raises(LLMError, match=r"127\.0\.0\.1.*not JSON"),
    ):
        run_stage(
            solved,
            "stage=make_cot",
            "run=t",
            "families=[bw_classic]",
            "cot.style=llm",
            "cot.paraphrase=none",
            f"llm.base_url={srv.url}",
            *FAST_FAIL,
        )


def test_a_failed_request_among_answered_ones_is_rejected_with_its_cause(solved):
    # Answers that fail the checks, and one request the server refuses: the stage keeps nothing and says so,
    # and its rejected.jsonl (written on failure too) names the refused request's cause, not "see the log".
    with (
        ScriptedServer(script=[("status", 400)], default=("ok", "<REASON>no idea</REASON>")) as srv,
        pytest.raises(StageFailed, match="kept no record"),
    ):
        run_stage(
            solved,
            "stage=make_cot",
            "run=t",
            "families=[bw_classic]",
            "cot.style=llm",
            "cot.paraphrase=none",
            "cot.llm.chunk=64",
            f"llm.base_url={srv.url}",
            *FAST_FAIL,
            "force=true",
        )
    rejected = [json.loads(x) for x in (solved / "t" / "make_cot" / "rejected.jsonl").read_text().splitlines()]
    failed = [r for r in rejected if r["reason"] == "llm_failed"]
    assert len(failed) == 1 and "HTTP 400" in failed[0]["detail"] and "127.0.0.1" in failed[0]["detail"]
    assert len(rejected) > 1 and all(r["reason"] in ("llm_failed", "llm_check_failed") for r in rejected)
