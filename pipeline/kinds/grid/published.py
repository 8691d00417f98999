"""R2C's published ablation figures (Table 2 of ../shared/papers/000_8243e300ec9bac7b.txt), beside ours.

Success rate (SR) and goal-condition success (GC), in percent, on ALFRED's Val Seen and Val Unseen splits, for the
paper's rows; each is mapped to the experiment and row of ours that changes the same thing (docs/grid.md#ablations):
the paper evaluates one trained model with and without ground-truth segmentation and subgoals, so those three rows
are one training run's rows (the quickstart's eval.variants); the CoT ablations are trained on other records.
The paper's text has two figures whose decimal point was lost in extraction ("4745", "41 22"): read as 47.45 and
41.22. They are context: ALFRED's 3D houses and 7B models, not a like-for-like comparison with a tiny model
on MiniGrid.
"""

from __future__ import annotations

TABLE = "Table 2"
COLUMNS = ("seen SR", "seen GC", "unseen SR", "unseen GC")
# paper row -> (our experiment, its evaluate row, the paper's four figures)
ROWS = {
    "Base Model": ("r2c_quickstart", "sft+hlp+noisy", (22.31, 32.40, 22.35, 31.97)),
    "+ GT Seg.": ("r2c_quickstart", "sft+hlp", (37.92, 45.83, 35.24, 43.88)),
    "+ GT Seg., GT Goal": ("r2c_quickstart", "sft", (48.18, 55.13, 53.33, 58.18)),
    "+ GT Seg., GT Goal, - SA": ("r2c_no_selection", "sft", (45.97, 51.75, 47.45, 53.03)),
    "+ GT Seg., GT Goal, - CoT": ("r2c_no_cotd", "sft", (41.22, 49.35, 41.96, 47.88)),
}
