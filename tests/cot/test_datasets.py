"""make_cot's dataset writer: Parquet files written a batch at a time, and the digest an unchanged rerun keeps."""

from __future__ import annotations

from pipeline.cot.card import header
from pipeline.cot.datasets import load_datasets, rows_digest, save_datasets, written_header
from pipeline.records import CotRecord


def _row(i: int, split: str) -> CotRecord:
    msg = [{"role": "system", "content": "s"}, {"role": "user", "content": f"u{i}"}]
    return CotRecord(
        problem_id=f"p{i}",
        family="f",
        split=split,
        length_bin="0-10",
        style="template",
        plan_kind="optimal",
        reference_length=1,
        plan=["(a)"],
        length=1,
        verified=True,
        messages=[*msg, {"role": "assistant", "content": f"a{i}"}],
    )


ROWS = [_row(i, "eval" if i % 3 == 0 else "train") for i in range(7)]


def test_rows_written_two_at_a_time_load_back_whole_and_in_order(tmp_path, monkeypatch):
    monkeypatch.setenv("HF_HUB_OFFLINE", "1")
    one, small = tmp_path / "one", tmp_path / "small"
    data = {}
    for folder, batch in ((one, 1000), (small, 2)):
        data[folder] = save_datasets(folder, ROWS, [], batch=batch)
        (folder / "README.md").write_text(header(data[folder], "t"), encoding="utf-8")
    loaded = load_datasets(small, "sft")
    for split in ("train", "eval"):
        assert loaded[split]["problem_id"] == [r.problem_id for r in ROWS if r.split == split]
        assert loaded[split]["messages"] == load_datasets(one, "sft")[split]["messages"]
    splits = {s["name"]: s["num_examples"] for s in data[small].dataset_info["splits"]}  # one config: a dict
    assert splits == {"train": 4, "eval": 3}


def test_the_card_records_its_rows_digest_and_a_rerun_finds_it_only_for_the_same_rows(tmp_path):
    digest = rows_digest("t", ROWS, [])
    head = header(save_datasets(tmp_path, ROWS, []), "t", digest)
    (tmp_path / "README.md").write_text(head + "\n# body\n", encoding="utf-8")
    splits = {"sft": {"train", "eval"}, "preference": set()}
    assert written_header(tmp_path, digest, splits) == head
    assert digest != rows_digest("t", ROWS[:-1], []) and digest != rows_digest("other", ROWS, [])
    assert written_header(tmp_path, rows_digest("t", ROWS[:-1], []), splits) is None
    (tmp_path / "sft" / "eval-00000-of-00001.parquet").unlink()  # a file the card declares is gone
    assert written_header(tmp_path, digest, splits) is None
