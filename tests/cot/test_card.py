"""The dataset card counts, per plan-length bin, the rows a training with train.max_length would drop."""

from __future__ import annotations

from pipeline.cot import card
from pipeline.models.tiny import build_tiny_model


def _row(pid: str, bin_: str, words: int) -> dict:
    answer = " ".join(["step"] * words) + " <FINAL>(a)</FINAL>"
    return {
        "problem_id": pid,
        "family": "bw_hard",
        "length_bin": bin_,
        "style": "template",
        "plan_kind": "optimal",
        "split": "train",
        "messages": [{"role": "user", "content": "plan"}, {"role": "assistant", "content": answer}],
    }


ROWS = [_row("p0", "0-5", 5), _row("p1", "30+", 400), _row("p2", "20-30", 300), _row("p3", "30+", 6)]


def test_rows_over_max_length_per_bin_with_the_real_tokenizer(tmp_path):
    texts = [m["content"] for r in ROWS for m in r["messages"]]
    tok = str(build_tiny_model(tmp_path / "tiny", texts, layers=1))
    st = card.stats(ROWS, [], tok, max_length=200)
    over = st["over_max_length"]
    assert over["rows"] == {"0-5": 1, "20-30": 1, "30+": 2}  # plan-length order
    assert over["over"] == {"0-5": 0, "20-30": 1, "30+": 1} and over["total_over"] == 2
    text = card.card_text("demo", st, ROWS, [], samples=0)
    assert "## Rows over train.max_length=200 tokens, per bin\n" in text
    assert "**2 rows would be dropped**" in text and "| 30+ | 2 | 1 |" in text


def test_without_max_length_the_card_has_no_such_section():
    st = card.stats(ROWS, [], None)
    assert "over_max_length" not in st
    assert "train.max_length" not in card.card_text("demo", st, ROWS, [], samples=0)


def test_fallback_counter_says_its_count_is_an_estimate():
    st = card.stats(ROWS, [], None, max_length=10_000)
    assert st["over_max_length"]["total_over"] == 0
    text = card.card_text("demo", st, ROWS, [], samples=0)
    assert "(an estimate: no tokenizer was given)" in text and "No row is longer than that." in text
