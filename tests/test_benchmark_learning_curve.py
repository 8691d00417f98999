"""benchmarks/learning_curve.py's pure parts: a point from evaluate's records, the checks that every run shares
its upstream and held-out problems, the table and the plot from a summary (no pipeline run)."""

from __future__ import annotations

import json

import pytest
from support.paths import load_benchmark


@pytest.fixture(scope="module")
def lc():
    return load_benchmark("learning_curve")


def _record(pid: str, length_bin: str, success: bool, model: str = "sft", family: str = "bw_classic") -> dict:
    return {
        "problem_id": pid,
        "family": family,
        "family_split": "seen",
        "length_bin": length_bin,
        "task_type": "reorder",
        "model": model,
        "model_kind": "stage",
        "baseline": "plain",
        "success": success,
        "valid": success,
        "progress_score": 1.0 if success else 0.5,
        "goal_progress_score": 1.0 if success else 0.5,
        "goal_fraction": 1.0 if success else 0.5,
        "tokens": 10,
    }


def _point(rows: int, overall: float, by_bin: dict[str, tuple[int, float]], steps: int = 10) -> dict:
    return {
        "run": f"lc_{rows}",
        "overall": {
            "n": sum(n for n, _ in by_bin.values()),
            "success_rate": overall,
            "progress_score": 0.5,
            "mean_tokens": 12.0,
        },
        "by_bin": {b: {"n": n, "success_rate": r} for b, (n, r) in by_bin.items()},
        "train": {
            "rows_requested": rows,
            "rows": rows,
            "dropped_too_long": 0,
            "steps": steps,
            "epochs": 1.0,
            "seconds": 3.2,
            "train_loss_last": 0.25,
            "eval_loss": 0.3,
        },
    }


def _summary(**more) -> dict:
    bins = {"0-4": (2, 0.0), "4-8": (6, 0.5)}
    return {
        "family": "bw_classic",
        "quick": False,
        "max_steps": 0,
        "bins": ["0-4", "0-10", "4-8", "8-12"],
        "heldout": {"problems": 8, "by_bin": {"0-4": 2, "4-8": 6}, "same_for_every_run": True},
        "base": {
            "overall": {"n": 8, "success_rate": 0.0},
            "by_bin": {b: {"n": n, "success_rate": 0.0} for b, (n, _) in bins.items()},
        },
        "sizes": [
            _point(50, 0.125, {"0-4": (2, 0.5), "4-8": (6, 0.0)}),
            _point(100, 0.625, {"0-4": (2, 1.0), "4-8": (6, 0.5)}, steps=20),
        ],
        "styles": [],
        **more,
    }


def test_a_point_is_one_models_success_on_one_family_overall_and_per_bin(lc):
    records = [
        _record("a", "0-4", True),
        _record("b", "4-8", False),
        _record("c", "4-8", True),
        _record("a", "0-4", False, model="base"),
        _record("x", "0-10", True, family="other"),
    ]
    p = lc.point(records, "sft", "bw_classic", ["0-4", "0-10", "4-8"])
    assert p["overall"]["n"] == 3 and p["overall"]["success_rate"] == pytest.approx(2 / 3, abs=1e-4)
    assert {b: (g["n"], g["success_rate"]) for b, g in p["by_bin"].items()} == {"0-4": (1, 1.0), "4-8": (2, 0.5)}
    assert p["problems"] == ["a", "b", "c"]
    with pytest.raises(SystemExit, match="no evaluate results of model dpo"):
        lc.point(records, "dpo", "bw_classic", ["0-4"])


def test_runs_on_other_held_out_problems_are_refused(lc):
    same = [{"run": "lc_50", "problems": ["a", "b"]}, {"run": "lc_100", "problems": ["a", "b"]}]
    assert lc.same_problems(same) == ["a", "b"]
    with pytest.raises(SystemExit, match="run lc_100 was evaluated on other problems than lc_50"):
        lc.same_problems([same[0], {"run": "lc_100", "problems": ["a", "c"]}])


def test_copied_stages_must_come_back_unchanged(lc, tmp_path):
    for stage in ("sample_problems", "make_cot"):
        (tmp_path / "lc_data" / stage).mkdir(parents=True)
        (tmp_path / "lc_data" / stage / "manifest.json").write_text(json.dumps({"stage": stage}))
    lc.seed_run(tmp_path, "lc_data", "lc_50", ["sample_problems", "make_cot"])
    lc.check_reused(tmp_path, "lc_data", "lc_50", ["sample_problems", "make_cot"])  # skipped: the same bytes
    (tmp_path / "lc_50" / "sft").mkdir()
    lc.seed_run(tmp_path, "lc_data", "lc_50", ["sample_problems", "make_cot"])
    assert (tmp_path / "lc_50" / "sft").is_dir()  # still the data's copies: an earlier training is kept
    (tmp_path / "lc_50" / "make_cot" / "manifest.json").write_text(json.dumps({"stage": "make_cot", "again": 1}))
    with pytest.raises(SystemExit, match="make_cot ran again"):
        lc.check_reused(tmp_path, "lc_data", "lc_50", ["sample_problems", "make_cot"])
    lc.seed_run(tmp_path, "lc_data", "lc_50", ["sample_problems", "make_cot"])  # another upstream: replaced
    assert not (tmp_path / "lc_50" / "sft").exists()
    lc.check_reused(tmp_path, "lc_data", "lc_50", ["sample_problems", "make_cot"])


def test_table_has_a_row_per_size_and_a_column_per_bin_with_problems(lc):
    text = lc.table(_summary())
    lines = text.splitlines()
    assert "Held-out success on 8 bw_classic problems (the same for every size), the quickstart's epochs." in text
    header = next(x for x in lines if x.startswith("| train rows"))
    assert header == "| train rows | steps | train s | eval loss | success | 0-4 (n=2) | 4-8 (n=6) |"  # no empty bins
    assert "| 0 (base) | 0 | - | - | 0.00 | 0.00 | 0.00 |" in lines
    assert "| 50 | 10 | 3 | 0.300 | 0.12 | 0.50 | 0.00 |" in lines
    assert "| 100 | 20 | 3 | 0.300 | 0.62 | 1.00 | 0.50 |" in lines
    assert "cot.style" not in text
    fixed = lc.table(_summary(max_steps=500))
    assert "500 optimizer steps each" in fixed


def test_table_compares_styles_when_there_are_some(lc):
    s = _summary()
    s["styles"] = [
        {"style": "plan", **s["sizes"][1]},
        {"style": "symbolic", **_point(100, 0.75, {"0-4": (2, 1.0), "4-8": (6, 0.6667)})},
    ]
    lines = lc.table(s).splitlines()
    assert "cot.style at 100 training rows (rows over train.max_length are dropped):" in lines
    assert "| plan | 100 (0) | 20 | 3 | 0.62 | 0.50 | 12 | 1.00 | 0.50 |" in lines
    assert "| symbolic | 100 (0) | 10 | 3 | 0.75 | 0.50 | 12 | 1.00 | 0.67 |" in lines


def test_plot_and_files_are_written_and_render_redoes_them(lc, tmp_path, capsys):
    paths = lc.write(_summary(), tmp_path, "lc")
    assert [p.name for p in paths] == ["lc.json", "lc.md", "lc.png"]
    assert paths[2].read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and paths[2].stat().st_size > 5000
    paths[1].unlink()
    paths[2].unlink()
    assert lc.main(["--render", str(paths[0])]) == 0
    assert paths[1].read_text() == lc.table(_summary()) + "\n" and paths[2].is_file()
    assert "| 100 | 20 |" in capsys.readouterr().out


def test_sizes_are_whole_numbers_or_all(lc):
    assert lc.parse(["--sizes", "10", "all"]).sizes == ["10", "all"]
    assert lc.parse(["--quick"]).sizes == list(lc.QUICK_SIZES) and lc.parse(["--quick"]).name == "learning_curve_quick"
    assert lc.size_override("all") == "train.rows=null" and lc.size_override("250") == "train.rows=250"
    with pytest.raises(SystemExit):
        lc.parse(["--sizes", "0"])
