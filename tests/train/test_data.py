"""Rows too long for max_length are dropped and counted, never cut."""

from __future__ import annotations

import itertools
import json
import shutil

import pytest
from support.cot_data import FAST, dataset, ready_to_train, records, write_make_cot
from support.pipeline_run import run_stage

from pipeline.errors import ConfigError, InputFileError, StageFailed
from pipeline.models.tiny import build_tiny_model
from pipeline.train import data


@pytest.fixture(scope="module")
def tok(tmp_path_factory):
    from transformers import AutoTokenizer

    sft, _ = records(6)
    texts = [m["content"] for r in sft for m in r.messages]
    return AutoTokenizer.from_pretrained(build_tiny_model(tmp_path_factory.mktemp("tiny"), texts, layers=1))


def test_long_rows_are_dropped_and_counted_not_truncated(tok):
    sft, _ = records(8, long_every=4)  # rows 3 and 7 are long
    ds = data.to_prompt_completion(dataset(sft, "sft"))
    kept = data.fit_length(ds, data.sft_length(tok), 256, "train")
    assert (kept.kept, kept.dropped) == (6, 2)
    assert [(t.problem_id, t.family, t.split) for t in kept.too_long] == [
        ("p003", "blocksworld", "train"),
        ("p007", "blocksworld", "train"),
    ]
    assert all(t.tokens > 256 for t in kept.too_long)
    assert kept.longest > 256
    assert sorted(kept.dataset["problem_id"]) == ["p000", "p001", "p002", "p004", "p005", "p006"]
    # the kept rows are untouched: their answers still end with the plan
    assert all(r["completion"][0]["content"].endswith("</FINAL>") for r in kept.dataset)
    assert kept.tokens == sum(data.sft_length(tok)(r)[0] for r in kept.dataset)


def test_preference_rows_are_measured_on_their_longer_side(tok):
    _, pref = records(4)
    ds = dataset(pref, "preference")
    lengths = [data.preference_length(tok)(r) for r in ds]
    limit = max(max(pair) for pair in lengths) - 1  # just under the longest chosen/rejected sequence
    kept = data.fit_length(ds, data.preference_length(tok), limit, "train")
    assert kept.dropped == sum(1 for pair in lengths if max(pair) > limit) >= 1
    with_eos = data.preference_length(tok, adds_eos=True)(ds[0])
    assert [n - 1 for n in with_eos] == lengths[0]  # the template ends turns with "\n", so CPO adds eos


def test_every_row_too_long_fails_the_stage(tok):
    sft, _ = records(2)
    ds = data.to_prompt_completion(dataset(sft, "sft"))
    kept = data.fit_length(ds, data.sft_length(tok), 16, "train")
    with pytest.raises(StageFailed, match="every sft train row is longer than train.max_length=16"):
        data.require_rows(kept, 16, "sft")


def test_missing_dataset_folder_names_make_cot(tmp_path):
    stage = write_make_cot(tmp_path, "demo")
    shutil.rmtree(stage / "preference")
    with pytest.raises(InputFileError, match="preference: missing .* stage=make_cot run=demo force=true"):
        run_stage(tmp_path, "stage=base_model", "run=demo")


def test_an_old_runs_save_to_disk_folders_still_load(tmp_path):
    # a make_cot folder written before the Hub layout: save_to_disk folders, a card without a YAML header
    import datasets

    stage = tmp_path / "demo" / "make_cot"
    stage.mkdir(parents=True)
    sft, pref = records(5, n_train=4)
    for name, rows in (("sft", sft), ("preference", pref)):
        splits = {s: dataset([r for r in rows if r.split == s], name) for s in ("train", "eval")}
        datasets.DatasetDict(splits).save_to_disk(str(stage / name), num_shards={"train": 1, "eval": 1})
    (stage / "README.md").write_text("# make_cot datasets\n")
    ctx = _ctx(tmp_path, "dpo")
    dd = data.load(ctx, "preference_dataset")
    assert len(dd["train"]) == 4 and len(dd["eval"]) == 1 and "chosen" in dd["train"].column_names


def test_a_card_without_configs_names_the_card_and_the_stage_to_rerun(tmp_path):
    stage = write_make_cot(tmp_path, "demo")
    (stage / "README.md").write_text("# make_cot datasets\n")
    with pytest.raises(InputFileError, match=r"README.md: its YAML header declares no `configs:`.*stage=make_cot"):
        data.load(_ctx(tmp_path, "sft"), "sft_dataset")


def test_rows_and_drops_are_counted_per_length_bin_and_logged(tok, caplog):
    sft, _ = records(8, long_every=4)  # rows 3 and 7 are long
    for i, r in enumerate(sft):
        r.length_bin = {3: "30+", 7: "20-30"}.get(i, "0-5" if i < 3 else "10-20")
    ds = data.to_prompt_completion(dataset(sft, "sft"))
    with caplog.at_level("WARNING", logger="pipeline.train"):
        kept = data.fit_length(ds, data.sft_length(tok), 256, "train")
    # every bin is listed in plan-length order, with its zero drops too
    assert list(kept.rows_per_bin.items()) == [("0-5", 3), ("10-20", 3), ("20-30", 1), ("30+", 1)]
    assert kept.dropped_per_bin == {"0-5": 0, "10-20": 0, "20-30": 1, "30+": 1}
    [warning] = [r.getMessage() for r in caplog.records if r.levelname == "WARNING"]
    assert "dropped per plan-length bin: 20-30: 1 of 1, 30+: 1 of 1" in warning
    assert "train.max_length=256" in warning


def test_nothing_dropped_logs_no_warning_and_counts_zeros(tok, caplog):
    sft, _ = records(4)
    ds = data.to_prompt_completion(dataset(sft, "sft"))
    with caplog.at_level("WARNING", logger="pipeline.train"):
        kept = data.fit_length(ds, data.sft_length(tok), 4096, "eval")
    assert kept.rows_per_bin == {"0-5": 4} and kept.dropped_per_bin == {"0-5": 0}
    assert not [r for r in caplog.records if r.levelname == "WARNING"]


# ---- train.rows: a seeded, nested subset of the train split ------------------------------------------------


def _split(n: int):
    sft, _ = records(n)
    return dataset(sft, "sft")


def test_rows_takes_a_seeded_subset_the_same_every_time():
    ds = _split(40)
    a = data.select_rows(ds, 10, seed=0)
    assert len(a) == 10 and len(set(a["problem_id"])) == 10
    assert a["problem_id"] == data.select_rows(ds, 10, seed=0)["problem_id"]  # same seed, same rows
    assert set(a["problem_id"]) != set(data.select_rows(ds, 10, seed=1)["problem_id"])  # the seed chooses them
    assert a["problem_id"] != ds["problem_id"][:10]  # not simply the first rows of the split
    assert a["problem_id"] == sorted(a["problem_id"])  # the split's own order is kept (ids are in split order)


def test_rows_subsets_nest():
    ds = _split(40)
    chosen = [set(data.select_rows(ds, n, seed=3)["problem_id"]) for n in (5, 10, 20, 40)]
    assert all(small < large for small, large in itertools.pairwise(chosen))


def test_rows_null_or_the_whole_split_is_every_row_as_it_is():
    ds = _split(12)
    assert data.select_rows(ds, None, seed=0) is ds
    assert data.select_rows(ds, 12, seed=5)["problem_id"] == ds["problem_id"]


def test_more_rows_than_the_split_has_is_a_config_error():
    with pytest.raises(ConfigError, match=r"train.rows=13: the sft train split has only 12 rows"):
        data.select_rows(_split(12), 13, seed=0)
    with pytest.raises(ConfigError, match=r"train.rows=0: expected null \(every row\) or a whole number >= 1"):
        data.select_rows(_split(3), 0, seed=0)


def _ctx(tmp_path, stage: str, *overrides: str):
    from types import SimpleNamespace

    from support.pipeline_run import config

    from pipeline.config import typed_config
    from pipeline.stages import registry

    folder = tmp_path / "demo" / "make_cot"
    cfg = config(tmp_path, "run=demo", "train=tiny", *overrides)
    stage = registry()[stage]()
    return SimpleNamespace(cfg=typed_config(cfg), config=cfg, stage=stage, path=lambda out: folder / out.file)


def test_load_cuts_every_methods_train_split_the_same_way_and_leaves_eval_whole(tmp_path):
    write_make_cot(tmp_path, "demo", n_train=20, n_eval=3)  # the sft rows and the pairs are of the same problems
    splits = {}
    for stage in ("sft", "dpo", "cpo", "grpo"):
        ctx = _ctx(tmp_path, stage, "train.rows=6")
        method = ctx.stage.method
        splits[stage] = data.load(ctx, method.dataset)
        assert len(splits[stage]["train"]) == 6 and len(splits[stage]["eval"]) == 3
    ids = {stage: dd["train"]["problem_id"] for stage, dd in splits.items()}
    assert ids["sft"] == ids["dpo"] == ids["cpo"] == ids["grpo"]  # the same problems, whichever dataset


def test_base_model_reads_every_row_whatever_train_rows_says(tmp_path):
    # base_model's tokenizer learns from make_cot's rows and its hash leaves train.rows out: it must see them all
    write_make_cot(tmp_path, "demo", n_train=20, n_eval=3)
    ctx = _ctx(tmp_path, "base_model", "train.rows=6")
    assert len(data.load(ctx, "sft_dataset")["train"]) == 20
    assert len(data.load(ctx, "preference_dataset")["train"]) == 20


def test_the_sft_stage_trains_on_train_rows_and_says_so(tmp_path):
    ready_to_train(tmp_path, "demo", n_train=8, n_eval=2)
    manifest = run_stage(tmp_path, "stage=sft", "run=demo", *FAST, "train.max_steps=1", "train.rows=3")
    metrics = json.loads((tmp_path / "demo" / "sft" / "metrics.json").read_text())
    assert metrics["rows"]["train"] == 3 and metrics["rows"]["eval"] == 2
    assert metrics["rows_per_bin"]["train"] == {"0-5": 3}
    assert manifest["config"]["train"]["rows"] == 3  # hashed: another N is another training
    with pytest.raises(ConfigError, match="train.rows=9: the sft train split has only 8 rows"):
        run_stage(tmp_path, "stage=sft", "run=demo", *FAST, "train.max_steps=1", "train.rows=9")
