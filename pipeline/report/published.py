"""The paper's published Table 1 (section 7), as data, for reference rows in the report.

These numbers were measured by the paper's authors, not by this pipeline: the
report always labels them as published figures. They are copied verbatim from
Table 1 (the underlines of the typeset table dropped); a test checks them
against the paper's text, so a typo fails.
"""

from __future__ import annotations

SOURCE = "Plan2Evolve paper, Table 1 (section 7)"

# Paper column name -> our family folder under domains/, in the paper's column order.
FAMILIES: dict[str, str] = {
    "BW Classic": "bw_classic",
    "BW Hard": "bw_hard",
    "BW Align": "bw_align",
    "Prepare Experiment": "prepare_experiment",
    "Reorganize Room": "reorganize_room",
    "Machine Parts Assembly": "machine_parts_assembly",
}
SPLITS: dict[str, str] = {
    "bw_classic": "seen",
    "bw_hard": "seen",
    "bw_align": "seen",
    "prepare_experiment": "unseen",
    "reorganize_room": "unseen",
    "machine_parts_assembly": "unseen",
}
# Our family name -> the paper's column name (for headers).
DISPLAY_NAMES: dict[str, str] = {ours: paper for paper, ours in FAMILIES.items()}

# (model as printed, success per family in FAMILIES order, overall success rate, overall progress score)
_TABLE1: list[tuple[str, tuple[float, ...], float, float]] = [
    ("P2E-8B (ours)", (0.71, 0.43, 0.76, 0.41, 0.22, 0.43), 0.44, 0.75),
    ("Qwen3-8B", (0.48, 0.28, 0.69, 0.33, 0.19, 0.40), 0.35, 0.68),
    ("P2E-4B (ours)", (0.58, 0.41, 0.67, 0.42, 0.17, 0.49), 0.43, 0.67),
    ("Qwen3-4B", (0.41, 0.24, 0.42, 0.24, 0.12, 0.34), 0.26, 0.59),
    ("Gemma3-12B", (0.09, 0.08, 0.14, 0.06, 0.04, 0.11), 0.08, 0.56),
    ("Gemma3-4B", (0.01, 0.01, 0.01, 0.01, 0.01, 0.01), 0.01, 0.44),
    ("GPT-4o", (0.31, 0.17, 0.54, 0.10, 0.05, 0.11), 0.19, 0.55),
]


def display_label(model: str) -> str:
    """The paper's "(ours)" means the paper's authors; in our report it would read as this run's."""
    return model.replace(" (ours)", "") + " [paper]"


def table1() -> dict[str, dict]:
    """Table 1 as {model: {"by_family": {family: success_rate}, "success_rate", "progress_score"}}."""
    return {
        model: {
            "by_family": dict(zip(FAMILIES.values(), per_family)),
            "success_rate": success,
            "progress_score": progress,
        }
        for model, per_family, success, progress in _TABLE1
    }


def as_results() -> dict:
    """The ``published`` block of results.json."""
    return {
        "source": SOURCE,
        "note": "published figures, not measured here",
        "families": dict(SPLITS),
        "models": table1(),
    }
