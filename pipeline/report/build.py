"""Assemble the report: the blocks in order, rendered as Markdown and HTML, the PNGs and results.json."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from pipeline.report import compare, drops, grid, grid_plot, holdout, overall, plots, provenance, scene, scene_plot
from pipeline.report.document import Block, Heading, Image, Text, to_markdown
from pipeline.report.html import to_html
from pipeline.report.inputs import ReportInputs
from pipeline.report.results import build_results
from pipeline.report.runs import this_run
from pipeline.report.tables import (
    bin_table,
    dataset_blocks,
    overall_table,
    per_family_table,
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
    grid_episodes: int = 3  # report.grid_episodes: grid episodes drawn with their trajectories
    scene_episodes: int = 4  # report.scene_episodes: scene-graph search episodes drawn (maps, rooms, paths)


def blocks(inputs: ReportInputs, s: Settings, images: dict[str, str], grid_section: list[Block] = ()) -> list[Block]:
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
    split = holdout.blocks(inputs.sampling)
    if split:
        out += [Heading("Train and held-out problems"), *split]
    out += [Heading("Success per task family (shaped like the paper's Table 1)"), table1(inputs, d, s.published)]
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
    out += list(grid_section)  # grid episodes' own tables and pictures (grid.section: [] without any)
    if inputs.compared:
        out += [Heading(COMPARE_H), *compare.blocks([this_run(inputs), *inputs.compared], d)]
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


def render(inputs: ReportInputs, out_dir: Path, s: Settings, answers: list | None = None) -> Rendered:
    """Draw the pictures into out_dir and render the rest (the overall columns as ``s`` asks). ``answers``:
    evaluate's results (grid.read_answers), for the grid navigation section; None or no grid episodes: none."""
    overall.apply(inputs.models, s.overall, list(s.overall_exclude))
    inputs.overall = overall.describe(s.overall, list(s.overall_exclude), inputs.families)
    compared = [this_run(inputs), *inputs.compared] if inputs.compared else None
    images = plots.write_all(inputs, out_dir, s.dpi, s.value_labels_max, compared) if s.plots and inputs.models else {}
    episodes = grid.grid_answers(answers or [])
    # Always called: with plots off or no grid episodes it draws nothing and removes an earlier report's pictures.
    drawn = grid_plot.write_all(episodes if s.plots else [], out_dir, s.grid_episodes, s.dpi, list(inputs.models))
    section = grid.section(episodes, s.digits, inputs.models, inputs.bins, drawn)
    scenes = scene.scene_answers(answers or [])
    scene_drawn = scene_plot.write_all(scenes if s.plots else [], out_dir, s.scene_episodes, s.dpi, list(inputs.models))
    scene_section = scene.section(scenes, s.digits, inputs.models, scene_drawn, s.published)
    doc = blocks(inputs, s, images, [*section, *scene_section])
    # the stage lists them all
    images = {**images, **{Path(file).stem: file for file, _ in [*drawn.images, *scene_drawn.images]}}
    html = to_html(doc, out_dir, s.title) if s.html else None
    results = build_results(inputs, s.published)
    if section:  # grid episodes' numbers beside the summary's (PDDL-only results.json unchanged)
        results["grid"] = {
            **grid.results(episodes, inputs.models, inputs.bins),
            "pictures": [f for f, _ in drawn.images],
        }
    if scene_section:  # scene episodes' numbers, with the OrionNav paper's figures marked "published"
        results["scene"] = {**scene.results(scenes, inputs.models), "pictures": [f for f, _ in scene_drawn.images]}
    return Rendered(to_markdown(doc), html, results, images)
