"""Assemble the report: the blocks in order, rendered as Markdown and HTML, the PNGs and results.json."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from pipeline.kinds import ReportPart, ReportView, kinds
from pipeline.report import compare, drops, holdout, overall, plots, problem_pairs, provenance
from pipeline.report.document import Block, Heading, Image, Text, to_markdown
from pipeline.report.html import to_html
from pipeline.report.inputs import ReportInputs
from pipeline.report.results import build_results
from pipeline.report.runs import this_run
from pipeline.report.tables import (
    bin_table,
    dataset_blocks,
    family_success_table,
    overall_table,
    per_family_table,
    pooled,
    published_tables,
    quality_blocks,
    split_table,
    table1,
    task_type_tables,
    training_blocks,
    twin_gap_table,
)
from pipeline.train.methods import methods

IMAGE_ALT = {
    "by_bin": "Success rate per plan-length bin, per model",
    "vs_tokens": "Success rate against mean completion tokens, per model (the paper's Figure 2)",
    "by_family": "Success rate per task family, per model",
    "cot_quality": "Overall success rate and progress score by who wrote the alignment CoTs (the paper's Figure 3)",
}
COMPARE_H = "Runs compared: CoT quality by aligner (the paper's Figure 3)"


@dataclass
class Settings:
    title: str
    digits: int
    published: bool
    plots: bool
    html: bool
    dpi: int
    value_labels_max: int
    overall: str = "pooled"  # report.overall
    overall_exclude: tuple[str, ...] = ()  # report.overall_exclude
    # The report group as configured: the task kinds' sections read their own keys in it (TaskKind.report_keys).
    config: Mapping[str, Any] = field(default_factory=dict)


def blocks(inputs: ReportInputs, s: Settings, images: dict[str, str], kind_sections: list[Block] = ()) -> list[Block]:
    d = s.digits
    out: list[Block] = [
        Heading(s.title, 1),
        Text(
            f"Run: {inputs.run}. Every measured number comes from evaluate's summary.json (validator verdicts). "
            f"Models: {len(inputs.models)}; families: {len(inputs.families)}; plan-length bins: {len(inputs.bins)}."
        ),
    ]
    warning = drops.warning(inputs.training)
    if warning is not None:  # loud and first: the models were trained on less than the dataset
        out.append(warning)
    if not inputs.models:
        return out + [Text("evaluate reported no models: nothing to show.")]
    out += [
        Text(provenance.scores_sentence(inputs.models)),
        Text(provenance.extractor_sentence(inputs.eval_config, inputs.models)),
    ]
    out += [Heading("Overall"), Text(overall.sentence(inputs.overall)), overall_table(inputs, d)]
    out += problem_pairs.blocks(inputs, d)
    split = holdout.blocks(inputs.sampling)
    if split:
        out += [Heading("Train and held-out problems"), *split]
    out += [Heading("Success per task family (shaped like the paper's Table 1)"), table1(inputs, d, s.published)]
    out += [Heading("Success per task family with 95% Wilson intervals", 3), family_success_table(inputs, d)]
    if s.published:
        out += [Heading("The paper's Tables 2-4 beside this run's rows"), published_tables(inputs, d)]
    out += [Heading("Progress score per task family"), per_family_table(inputs, "progress_score", d)]
    if provenance.has_target_scores(inputs.models):
        out += [
            Heading("Goal progress score per task family (PDDL goal atoms only, not a paper metric)"),
            per_family_table(inputs, "goal_progress_score", d),
        ]
    out += [Heading("Mean completion tokens per task family"), per_family_table(inputs, "mean_tokens", 1)]
    out += [Heading("Per task type"), *task_type_tables(inputs, d)]
    twins = twin_gap_table(inputs, d)
    if twins is not None:
        out += [Heading("Families and their obfuscated twins"), twins]
    out += [Heading("Success per plan-length bin"), bin_table(inputs, d)]
    out += [Heading("Seen vs unseen families"), split_table(inputs, d)]
    if images:
        out.append(Heading("Pictures"))
        out += [Image(images[k], IMAGE_ALT[k]) for k in ("by_bin", "vs_tokens", "by_family") if k in images]
    out += list(kind_sections)  # the task kinds' own sections (TaskKind.report_section: none without their episodes)
    if inputs.compared:
        out += [Heading(COMPARE_H), *compare.blocks([this_run(inputs), *inputs.compared], d, pooled(inputs))]
        if "cot_quality" in images:
            out.append(Image(images["cot_quality"], IMAGE_ALT["cot_quality"]))
    out += [Heading("Domain quality (gen_domains)"), *quality_blocks(inputs, d)]
    out += [Heading("Dataset statistics (make_cot)"), *dataset_blocks(inputs.dataset, d)]
    names = ", ".join(methods())
    out += [Heading(f"Training ({names})"), *training_blocks(inputs.training, d, names)]
    dropped = drops.table(inputs.training)
    if dropped:
        out += [Heading("Rows dropped over train.max_length", 3), *dropped]
    return out


@dataclass
class Rendered:
    """The report's contents; the pictures are already written (the HTML inlines them)."""

    markdown: str
    html: str | None  # None with report.html=false
    results: dict  # results.json
    images: dict[str, str]  # picture kind (plots.FILES) -> file name in the report folder


def kind_parts(inputs: ReportInputs, out_dir: Path, s: Settings, answers: list) -> dict[str, ReportPart]:
    """Every registered kind's part of the report (pictures drawn into out_dir), by kind name in registration order."""
    view = ReportView(s.digits, s.plots, s.dpi, s.published, tuple(inputs.models), tuple(inputs.bins), s.config)
    return {name: k.report_section(answers, view, out_dir) for name, k in kinds().items()}


def render(inputs: ReportInputs, out_dir: Path, s: Settings, answers: list | None = None) -> Rendered:
    """Draw the pictures into out_dir and render the rest (the overall columns as ``s`` asks). ``answers``:
    evaluate's results that the task kinds' sections read (TaskKind.report_keep); None or none of a kind's: no
    section of it."""
    overall.apply(inputs.models, s.overall, list(s.overall_exclude))
    inputs.overall = overall.describe(s.overall, list(s.overall_exclude), inputs.families)
    compared = [this_run(inputs), *inputs.compared] if inputs.compared else None
    images = plots.write_all(inputs, out_dir, s.dpi, s.value_labels_max, compared) if s.plots and inputs.models else {}
    parts = kind_parts(inputs, out_dir, s, answers or [])
    doc = blocks(inputs, s, images, [b for part in parts.values() for b in part.blocks])
    # the stage lists them all
    images = {**images, **{Path(file).stem: file for part in parts.values() for file, _ in part.pictures}}
    html = to_html(doc, out_dir, s.title) if s.html else None
    results = build_results(inputs, s.published)
    pairs = problem_pairs.results(inputs)
    if pairs:  # beside "models", which keeps evaluate's numbers as they were
        results["paired"] = pairs
    for name, part in parts.items():  # a kind's numbers beside the summary's (PDDL-only results.json unchanged)
        if part.results is not None:
            results[name] = part.results
    return Rendered(to_markdown(doc), html, results, images)
