"""The report's pictures (matplotlib, Agg backend: no display needed).

Rates are plotted on a fixed 0..1 axis so an all-zero model still draws a
visible, honest chart; a group with no problems gets no bar (not a zero bar).
Legends and labels are sized for one model up to a dozen.
"""

from __future__ import annotations

import io
import math
import os
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # before pyplot: the pipeline runs on headless machines
import matplotlib.pyplot as plt

from pipeline.report import runs
from pipeline.report.inputs import ReportInputs
from pipeline.report.tables import family_label

FILES = {
    "by_bin": "success_by_bin.png",
    "vs_tokens": "success_vs_tokens.png",
    "by_family": "success_by_family.png",
    "cot_quality": "cot_quality.png",  # only with report.compare_runs
}


def _save(fig, path: Path, dpi: int) -> None:
    """Render to memory, then rename into place: a reader never sees half a PNG."""
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi, bbox_inches="tight")  # keeps a legend below the axes
    plt.close(fig)
    tmp = path.with_name(f".{path.name}.tmp")
    tmp.write_bytes(buf.getvalue())
    os.replace(tmp, path)


def _colors(n: int) -> list:
    cmap = plt.get_cmap("tab10" if n <= 10 else "tab20")
    return [cmap(i % cmap.N) for i in range(n)]


def _rate(group: dict | None) -> float | None:
    """The success rate of a breakdown group, None when it has no problems or no finite value."""
    if not group or not group.get("n"):
        return None
    value = group.get("success_rate")
    return float(value) if isinstance(value, (int, float)) and math.isfinite(value) else None


def _grouped_bars(
    path: Path,
    groups: list[str],
    labels: list[str],
    models: dict[str, dict],
    part: str,
    title: str,
    xlabel: str,
    dpi: int,
    value_labels_max: int,
) -> None:
    names = list(models)
    n = max(len(names), 1)
    width = 0.8 / n
    fig_w = min(max(6.0, 1.0 + len(groups) * (0.35 + 0.22 * n)), 18.0)
    fig, ax = plt.subplots(figsize=(fig_w, 4.5))
    for i, (name, color) in enumerate(zip(names, _colors(n), strict=False)):
        breakdown = models[name].get(part) or {}
        xs, ys = [], []
        for j, g in enumerate(groups):
            rate = _rate(breakdown.get(g))
            if rate is not None:
                xs.append(j - 0.4 + width * (i + 0.5))
                ys.append(rate)
        bars = ax.bar(xs, ys, width=width * 0.95, color=color, label=name, edgecolor="black", linewidth=0.4)
        if n <= value_labels_max:  # with few models, print each rate so zeros are readable too
            ax.bar_label(bars, labels=[f"{y:.2f}" for y in ys], fontsize=7, padding=2)
        zeros = [x for x, y in zip(xs, ys, strict=False) if y == 0]
        if zeros:  # a zero-height bar is invisible: mark it on the axis so "0" differs from "no problems"
            ax.scatter(
                zeros,
                [0.0] * len(zeros),
                marker="_",
                s=(width * 60) ** 2 / 4,
                color=color,
                linewidths=2.5,
                clip_on=False,
                zorder=3,
            )
    for j, g in enumerate(groups):  # say so where no model has problems, rather than leave a silent gap
        if all(_rate((models[name].get(part) or {}).get(g)) is None for name in names):
            ax.text(j, 0.03, "no problems", ha="center", va="bottom", fontsize=8, color="#666", rotation=90)
    ax.set_xticks(range(len(groups)))
    ax.set_xticklabels(labels, rotation=20 if len(groups) > 4 else 0, ha="right" if len(groups) > 4 else "center")
    ax.set_xlim(-0.6, len(groups) - 0.4)
    ax.set_ylim(0, 1.08)
    ax.set_ylabel("success rate")
    ax.set_xlabel(xlabel)
    ax.set_title(title)
    ax.grid(axis="y", alpha=0.3)
    ax.set_axisbelow(True)
    _legend(ax, n)
    _save(fig, path, dpi)


def _legend(ax, n: int) -> None:
    """Outside the axes, so it never hides a bar at 1.0: right of them for a few models, below for many."""
    if n <= 6:
        ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0), frameon=False)
    else:
        ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.18), ncol=min(n, 4), frameon=False)


def success_by_bin(inputs: ReportInputs, path: Path, dpi: int, value_labels_max: int) -> None:
    _grouped_bars(
        path,
        inputs.bins,
        inputs.bins,
        inputs.models,
        "by_bin",
        "Success rate per plan-length bin",
        "optimal plan length",
        dpi,
        value_labels_max,
    )


def success_by_family(inputs: ReportInputs, path: Path, dpi: int, value_labels_max: int) -> None:
    fams = list(inputs.families)
    labels = [f"{family_label(f)}\n({s})" for f, s in inputs.families.items()]
    _grouped_bars(
        path,
        fams,
        labels,
        inputs.models,
        "by_family",
        "Success rate per task family",
        "task family",
        dpi,
        value_labels_max,
    )


def success_vs_tokens(inputs: ReportInputs, path: Path, dpi: int) -> None:
    """The paper's Figure 2: mean completion tokens against success rate, one labelled point per model."""
    fig, ax = plt.subplots(figsize=(6.5, 4.5))
    names = list(inputs.models)
    points = []
    for name, color in zip(names, _colors(max(len(names), 1)), strict=False):
        o = inputs.models[name]["overall"]
        x, y = o.get("mean_tokens"), o.get("success_rate")
        if all(isinstance(v, (int, float)) and math.isfinite(v) for v in (x, y)):
            points.append((name, color, float(x), float(y)))  # a model without tokens or rate has no point
    hi = max((x for _, _, x, _ in points), default=1.0)
    placed: list[tuple[float, float]] = []
    for name, color, x, y in points:
        ax.scatter([x], [y], s=60, color=color, edgecolor="black", linewidth=0.5, zorder=3)
        # Models often land on the same spot (all zero, say): stack their labels, towards the middle of the axis.
        near = sum(1 for px, py in placed if abs(px - x) <= 0.04 * max(hi, 1.0) and abs(py - y) <= 0.04)
        placed.append((x, y))
        ax.annotate(
            name,
            (x, y),
            xytext=(6, 5 + 11 * near * (1 if y < 0.5 else -1)),
            textcoords="offset points",
            fontsize=8,
            color="#222",
        )
    ax.set_xlim(-0.05 * max(hi, 1.0), max(hi, 1.0) * 1.25)  # room for the labels right of the points
    ax.set_ylim(-0.05, 1.08)
    ax.set_xlabel("mean completion tokens per answer")
    ax.set_ylabel("success rate")
    ax.set_title("Success against tokens")
    ax.grid(alpha=0.3)
    ax.set_axisbelow(True)
    _save(fig, path, dpi)


def _finite(value) -> float | None:
    return float(value) if isinstance(value, (int, float)) and math.isfinite(value) else None


def cot_quality(all_runs: list[runs.Run], path: Path, dpi: int) -> None:
    """The paper's Figure 3: overall success rate and progress score of the models trained on each run's CoTs,
    one pair of bars per trained model, labelled by who wrote the CoTs and how many passed the checks."""
    points = [(run, name, m) for run in all_runs for name, m in runs.trained_rows(run).items()]
    fig, ax = plt.subplots(figsize=(min(max(6.0, 1.6 * len(points) + 2.0), 18.0), 4.8))
    width = 0.38
    colors = _colors(2)
    labels = []
    for i, (run, name, m) in enumerate(points):
        o = m["overall"]
        for j, (key, label) in enumerate((("success_rate", "success rate"), ("progress_score", "progress score"))):
            value = _finite(o.get(key))
            if value is None:
                continue
            bars = ax.bar(
                [i - width / 2 + j * width],
                [value],
                width=width * 0.95,
                color=colors[j],
                edgecolor="black",
                linewidth=0.4,
                label=label if i == 0 else None,
            )
            ax.bar_label(bars, labels=[f"{value:.2f}"], fontsize=7, padding=2)
        share = runs.pass_share(run)
        checked = f"\nchecks passed {share:.0%}" if share is not None else ""
        labels.append(f"{runs.aligner(run)}\n{run.name}: {name}{checked}")
    ax.set_xticks(range(len(points)))
    ax.set_xticklabels(labels, fontsize=7)
    ax.set_xlim(-0.6, len(points) - 0.4)
    ax.set_ylim(0, 1.1)
    ax.set_ylabel("overall")
    ax.set_xlabel("who wrote the alignment CoTs (run: trained model)")
    ax.set_title("Overall planning performance by CoT source (cf. the paper's Figure 3)")
    ax.grid(axis="y", alpha=0.3)
    ax.set_axisbelow(True)
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0), frameon=False)
    _save(fig, path, dpi)


def write_all(
    inputs: ReportInputs, out_dir: Path, dpi: int, value_labels_max: int, compared: list[runs.Run] | None = None
) -> dict[str, str]:
    """Write every picture; returns {kind: file name} relative to out_dir. ``compared``: this run and the others
    of report.compare_runs (the CoT-quality figure is drawn only with some)."""
    success_by_bin(inputs, out_dir / FILES["by_bin"], dpi, value_labels_max)
    success_vs_tokens(inputs, out_dir / FILES["vs_tokens"], dpi)
    success_by_family(inputs, out_dir / FILES["by_family"], dpi, value_labels_max)
    files = {k: FILES[k] for k in ("by_bin", "vs_tokens", "by_family")}
    if compared:
        cot_quality(compared, out_dir / FILES["cot_quality"], dpi)
        files["cot_quality"] = FILES["cot_quality"]
    return files
