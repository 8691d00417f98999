"""The disk cache: a rerun costs no generation, hits are counted, failures are not cached."""

from __future__ import annotations

import json

from llm_fakes import CountingBackend, ForeignLLM, chat

from pipeline.llm import CachedLLM, SamplingParams, make_llm


def test_second_identical_call_is_a_cache_hit(tmp_path):
    fake = CountingBackend()
    llm = CachedLLM(fake, tmp_path / "cache")
    batch = [chat("a"), chat("b")]
    first = llm.generate(batch, SamplingParams())
    assert llm.usage.to_dict()["cache_hits"] == 0 and len(fake.calls) == 2
    second = llm.generate(batch, SamplingParams())
    assert second == first and len(fake.calls) == 2
    u = llm.usage.to_dict()
    assert (u["requests"], u["cache_hits"], u["generated"]) == (4, 2, 2)
    # A fresh process (a new cache object on the same folder) hits as well.
    again = CachedLLM(CountingBackend(), tmp_path / "cache")
    assert again.generate(batch, SamplingParams()) == first and again.usage.cache_hits == 2
    files = list((tmp_path / "cache").rglob("*.json"))
    assert len(files) == 2 and not list((tmp_path / "cache").rglob("*.tmp"))
    assert json.loads(files[0].read_text())["backend"] == "fake"


def test_key_covers_model_params_and_seed_and_partial_hits_keep_row_seeds(tmp_path):
    fake = CountingBackend()
    llm = CachedLLM(fake, tmp_path)
    hot = SamplingParams(temperature=0.8, seed=1)
    llm.generate([chat("a")], hot)
    gens = llm.generate([chat("a"), chat("a"), chat("b")], hot)  # 1st copy cached; 2nd copy is seed 2
    assert [g.text for g in gens] == ["a #1", "a #2", "b #1"]
    assert fake.calls == [("a", 1), ("a", 2), ("b", 1)] and llm.usage.cache_hits == 1
    llm.generate([chat("a")], SamplingParams(temperature=0.8, seed=1, max_new_tokens=7))
    other_model = CachedLLM(CountingBackend(model="other"), tmp_path)
    other_model.generate([chat("a")], hot)
    assert len(fake.calls) == 4 and other_model.usage.cache_hits == 0


def test_failed_generations_are_not_cached(tmp_path):
    fake = CountingBackend(fail_on="boom")
    llm = CachedLLM(fake, tmp_path)
    llm.generate([chat("boom")], SamplingParams())
    [g] = llm.generate([chat("boom")], SamplingParams())
    assert g.finish_reason == "error" and len(fake.calls) == 2 and llm.usage.errors == 2


def test_corrupt_entry_is_a_miss(tmp_path):
    fake = CountingBackend()
    llm = CachedLLM(fake, tmp_path)
    llm.generate([chat("a")], SamplingParams())
    next(tmp_path.rglob("*.json")).write_text("{half")
    assert llm.generate([chat("a")], SamplingParams())[0].text == "a #0" and len(fake.calls) == 2


def test_foreign_llm_is_counted_by_the_cache(tmp_path):
    foreign = ForeignLLM()
    llm = CachedLLM(foreign, tmp_path)
    batch = [chat("x"), chat("x")]
    assert [g.text for g in llm.generate(batch, SamplingParams(seed=3))] == ["x #3", "x #4"]
    llm.generate(batch, SamplingParams(seed=3))
    u = llm.usage.to_dict()
    assert (u["requests"], u["generated"], u["cache_hits"]) == (4, 2, 2) and len(foreign.calls) == 2


def test_make_llm_wraps_in_cache_and_recorder(tmp_path):
    script = tmp_path / "s.jsonl"
    script.write_text(json.dumps({"match": "", "answer": "ok"}) + "\n")
    cfg = {
        "backend": "replay",
        "replay_file": str(script),
        "cache_dir": str(tmp_path / "c"),
        "record": str(tmp_path / "rec.jsonl"),
    }
    llm = make_llm(cfg)
    llm.generate([chat("q")], SamplingParams())
    llm2 = make_llm(cfg)
    llm2.generate([chat("q")], SamplingParams())
    assert llm2.usage.cache_hits == 1 and llm2.usage.generated == 0
    assert len((tmp_path / "rec.jsonl").read_text().splitlines()) == 1
