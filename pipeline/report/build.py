"""Assemble the report: the blocks in order, then report.md, the PNGs, report.html and results.json."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from pipeline.io import atomic_write_json, atomic_write_text
from pipeline.report import plots
from pipeline.report.document import Block, Heading, Image, Text, to_markdown
from pipeline.report.html import to_html
from pipeline.report.inputs import ReportInputs
from pipeline.report.results import build_results
from pipeline.report.tables import (
    bin_table,
    dataset_blocks,
    overall_table,
    per_family_table,
    quality_blocks,
    split_table,
    table1,
    training_blocks,
)

IMAGE_ALT = {
    "by_bin": "Success rate per plan-length bin, per model",
    "vs_tokens": "Success rate against mean completion tokens, per model (the paper's Figure 2)",
    "by_family": "Success rate per task family, per model",
}


@dataclass
class Settings:
    title: str
    digits: int
    published: bool
    plots: bool
    html: bool
    dpi: int
    value_labels_max: int


def blocks(inputs: ReportInputs, s: Settings, images: dict[str, str]) -> list[Block]:
    d = s.digits
    out: list[Block] = [
        Heading(s.title, 1),
        Text(f"Run: {inputs.run}. Every measured number comes from evaluate's summary.json (validator verdicts). "
             f"Models: {len(inputs.models)}; families: {len(inputs.families)}; plan-length bins: {len(inputs.bins)}."),
    ]  # fmt: skip
    if not inputs.models:
        return out + [Text("evaluate reported no models: nothing to show.")]
    out += [Heading("Overall"), overall_table(inputs, d)]
    out += [Heading("Success per task family (shaped like the paper's Table 1)"), table1(inputs, d, s.published)]
    out += [Heading("Progress score per task family"), per_family_table(inputs, "progress_score", d)]
    out += [Heading("Mean completion tokens per task family"), per_family_table(inputs, "mean_tokens", 1)]
    out += [Heading("Success per plan-length bin"), bin_table(inputs, d)]
    out += [Heading("Seen vs unseen families"), split_table(inputs, d)]
    if images:
        out.append(Heading("Pictures"))
        out += [Image(images[k], IMAGE_ALT[k]) for k in ("by_bin", "vs_tokens", "by_family") if k in images]
    out += [Heading("Domain quality (gen_domains)"), *quality_blocks(inputs, d)]
    out += [Heading("Dataset statistics (make_cot)"), *dataset_blocks(inputs.dataset, d)]
    out += [Heading("Training (sft, dpo, cpo)"), *training_blocks(inputs.training, d)]
    return out


def write_report(inputs: ReportInputs, out_dir: Path, s: Settings) -> dict[str, str]:
    """Write every output into out_dir; returns {output: file name}."""
    images = plots.write_all(inputs, out_dir, s.dpi, s.value_labels_max) if s.plots and inputs.models else {}
    doc = blocks(inputs, s, images)
    files = {"report": "report.md", "results": "results.json", **images}
    atomic_write_text(out_dir / "report.md", to_markdown(doc))
    if s.html:
        atomic_write_text(out_dir / "report.html", to_html(doc, out_dir, s.title))
        files["html"] = "report.html"
    atomic_write_json(out_dir / "results.json", build_results(inputs, s.published))
    # A rerun with plots or html switched off must not leave the last run's files looking current.
    for stale in {*plots.FILES.values(), "report.html"} - set(files.values()):
        (out_dir / stale).unlink(missing_ok=True)
    return files
