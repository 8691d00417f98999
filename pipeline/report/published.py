"""The paper's published Tables 1-4 (sections 7-8), as data, for reference rows in the report.

These numbers were measured by the paper's authors, not by this pipeline: the
report always labels them as published figures. They are copied verbatim from
the tables (model names as printed, the underlines of the typeset tables
dropped); a test checks them against the paper's text, so a typo fails. Every
table has the same columns: success per family in :data:`FAMILIES` order (Table
2 heads BW Align "Align"), then the overall success rate and progress score.

The paper is not consistent with itself in three places, kept as printed and
said under the report's tables (:data:`DISAGREEMENTS`): P2E-4B's overall
progress score reads 0.67 in Table 1 and 0.75 in Tables 2 and 4,
P2E-4B-SFT-CPO's 0.84 in Table 4 and 0.76 in Table 6 (B.4), and Gemma3-4B's
Prepare Experiment success 0.01 in Table 1 and 0.00 in Table 5 (B.4).
"""

from __future__ import annotations

import re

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


Row = tuple[str, tuple[float, ...], float, float]

_TABLE2: list[Row] = [
    ("P2E-4B (Ours)", (0.58, 0.41, 0.67, 0.42, 0.17, 0.49), 0.43, 0.75),
    ("Qwen3-4B (Majority Vote)", (0.46, 0.26, 0.49, 0.30, 0.15, 0.39), 0.32, 0.66),
    ("Qwen3-4B (Prompt-CoT)", (0.43, 0.22, 0.45, 0.24, 0.12, 0.33), 0.27, 0.64),
    ("Qwen3-4B (Self-Distill)", (0.45, 0.23, 0.44, 0.25, 0.13, 0.35), 0.28, 0.62),
]
_TABLE3: list[Row] = [
    ("P2ETS-8B(30B) (ours)", (0.88, 0.68, 0.75, 0.57, 0.44, 0.63), 0.63, 0.85),
    ("P2ETS-4B(30B) (ours)", (0.71, 0.52, 0.81, 0.52, 0.28, 0.58), 0.54, 0.77),
    ("Distill-8B(30B)", (0.68, 0.39, 0.70, 0.47, 0.19, 0.40), 0.42, 0.67),
    ("Distill-4B(30B)", (0.50, 0.31, 0.74, 0.23, 0.16, 0.49), 0.36, 0.54),
]
_TABLE4: list[Row] = [
    ("P2E-4B-SFT-CPO (ours)", (0.60, 0.45, 0.75, 0.45, 0.18, 0.50), 0.46, 0.84),
    ("P2E-4B (ours)", (0.58, 0.41, 0.67, 0.42, 0.17, 0.49), 0.43, 0.75),
    ("P2E-4B-CPO (ours)", (0.52, 0.33, 0.52, 0.29, 0.17, 0.35), 0.31, 0.69),
    ("P2E-4B-DPO (ours)", (0.47, 0.27, 0.49, 0.27, 0.16, 0.36), 0.29, 0.67),
    ("Qwen3-4B (Baseline)", (0.41, 0.24, 0.42, 0.24, 0.12, 0.34), 0.26, 0.59),
]

# Table -> where its printed figures disagree with another of the paper's tables (both kept as printed: picking
# one would be our choice, not the paper's).
DISAGREEMENTS: dict[str, tuple[str, ...]] = {
    "Table 1": (
        "P2E-4B's overall progress score reads 0.67 in Table 1 and 0.75 in Tables 2 and 4",
        "Gemma3-4B's Prepare Experiment success reads 0.01 in Table 1 and 0.00 in Table 5 (B.4)",
    ),
    "Table 2": ("P2E-4B's overall progress score reads 0.75 in Tables 2 and 4 and 0.67 in Table 1",),
    "Table 4": ("P2E-4B-SFT-CPO's overall progress score reads 0.84 in Table 4 and 0.76 in Table 6 (B.4)",),
}


def disagreements(*tables: str) -> str:
    """The sentence under a report table that shows these published tables: where the paper disagrees with itself."""
    said = list(dict.fromkeys(d for t in tables for d in DISAGREEMENTS.get(t, ())))
    return f" The paper disagrees with itself here (both kept as printed): {'; '.join(said)}." if said else ""


# Table -> (what it compares, as its caption says, its rows). The report shows each beside the measured rows.
TABLES: dict[str, tuple[str, list[Row]]] = {
    "Table 1": ("P2E and SOTA baselines of similar size", _TABLE1),
    "Table 2": ("baseline approaches (majority vote, prompted CoT, self-distillation) and Plan2Evolve", _TABLE2),
    "Table 3": ("Plan2Evolve teacher-student (P2ETS) and distillation", _TABLE3),
    "Table 4": ("SFT- and RL-based (DPO, CPO) variants of Plan2Evolve", _TABLE4),
}


def display_label(model: str) -> str:
    """The paper's "(ours)" means the paper's authors; in our report it would read as this run's."""
    return re.sub(r" \((?i:ours)\)", "", model) + " [paper]"


def _as_dict(rows: list[Row]) -> dict[str, dict]:
    return {
        model: {
            "by_family": dict(zip(FAMILIES.values(), per_family, strict=False)),
            "success_rate": success,
            "progress_score": progress,
        }
        for model, per_family, success, progress in rows
    }


def table(name: str) -> dict[str, dict]:
    """One published table as {model as printed: {"by_family", "success_rate", "progress_score"}}."""
    return _as_dict(TABLES[name][1])


def table1() -> dict[str, dict]:
    """Table 1 as {model: {"by_family": {family: success_rate}, "success_rate", "progress_score"}}."""
    return table("Table 1")


def as_results() -> dict:
    """The ``published`` block of results.json."""
    return {
        "source": SOURCE,
        "note": "published figures, not measured here",
        "families": dict(SPLITS),
        "models": table1(),  # Table 1, as before Tables 2-4 were added
        "tables": {name: {"compares": what, "models": table(name)} for name, (what, _) in TABLES.items()},
    }
