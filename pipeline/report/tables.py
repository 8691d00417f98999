"""The report's tables, built as neutral blocks from evaluate's summary.

Every value is taken as evaluate computed it (the validator's verdicts,
aggregated there); this module only chooses rows, columns and rounding.
"""

from __future__ import annotations

from pipeline.evaluation.summary import POOLED
from pipeline.report import published
from pipeline.report.document import MISSING, Block, GroupLabel, Heading, Row, Table, Text, fmt
from pipeline.report.inputs import ReportInputs, order_families
from pipeline.report.stats import CI_LABEL, group_interval, group_rate

PUBLISHED_LABEL = "published figures (paper Table 1), not measured here"
CI = "95% CI"  # the column beside a success rate: its Wilson interval (pipeline.report.stats)
CI_NOTE = "95% CI: the success rate's 95% Wilson score interval over its problems."
TASK_TYPE_ORDER = ("stack", "unstack", "reorder")  # the paper's bw test sets (B.2.1); other types follow as met


def family_label(family: str) -> str:
    return published.DISPLAY_NAMES.get(family, family)


def _group(m: dict, part: str, key: str) -> dict:
    return (m.get(part) or {}).get(key) or {}


def pooled(inputs: ReportInputs) -> bool:
    """Whether the overall figures are shares of their problems (a mean of family rates has no Wilson interval)."""
    return (inputs.overall or {}).get("how", POOLED) == POOLED


def overall_table(inputs: ReportInputs, digits: int) -> Table:
    header = [
        "model",
        "kind",
        "baseline",
        "n",
        "success rate",
        CI,
        "progress score",
        "valid rate",
        "mean tokens",
        "goal progress score",
        "mean length (solved)",
        "mean cost (solved)",
    ]
    rows = []
    for name, m in inputs.models.items():
        o = m["overall"]
        solved = (m.get("kind_metrics") or {}).get("overall") or {}  # the solved answers' length and cost
        rows.append(
            Row(
                [
                    name,
                    str(m.get("kind", MISSING)),
                    str(m.get("baseline", MISSING)),
                    fmt(o.get("n"), 0),
                    fmt(o.get("success_rate"), digits),
                    group_interval(o, digits) if pooled(inputs) else MISSING,
                    fmt(o.get("progress_score"), digits),
                    fmt(o.get("valid_rate"), digits),
                    fmt(o.get("mean_tokens"), 1),
                    fmt(o.get("goal_progress_score"), digits),
                    fmt(solved.get("length"), 1),
                    fmt(solved.get("cost"), 1),
                ]
            )
        )
    note = (
        "Success and progress score are the paper's two metrics (eqs. 9-10); the goal progress score is the "
        "progress score against the PDDL goal atoms only (– where the results predate it). Length and cost are "
        "means over the solved answers (cost: the domain's :action-costs total, the length without costs). "
        + CI_NOTE
        + ("" if pooled(inputs) else " None here: the overall rate is a mean of family rates, not a share.")
    )
    return Table(header, rows, note=note)


def _split_groups(families: dict[str, str]) -> list[tuple[str, int]]:
    groups: list[tuple[str, int]] = []
    for split in families.values():
        label = split if split in ("seen", "unseen") else "other"
        if groups and groups[-1][0] == label:
            groups[-1] = (label, groups[-1][1] + 1)
        else:
            groups.append((label, 1))
    return groups


def _paper_families(inputs: ReportInputs, with_published: bool) -> dict[str, str]:
    families = dict(inputs.families)
    if with_published:  # the paper's families get columns even when this run has no problems of theirs
        for fam, split in published.SPLITS.items():
            families.setdefault(fam, split)
        families = order_families(families)
    return families


def _paper_shaped(inputs: ReportInputs, digits: int, families: dict[str, str]) -> tuple[list, list, list]:
    """Header, spanning groups and this run's rows of a table shaped like the paper's Tables 1-4."""
    header = ["model"] + [family_label(f) for f in families] + ["success rate", "progress score"]
    groups = [("", 1)] + _split_groups(families) + [("overall", 2)]
    rows: list[Row | GroupLabel] = []
    for name, m in inputs.models.items():
        cells = [fmt(_group(m, "by_family", f).get("success_rate"), digits) for f in families]
        o = m["overall"]
        rows.append(Row([name, *cells, fmt(o.get("success_rate"), digits), fmt(o.get("progress_score"), digits)]))
    return header, groups, rows


def _published_rows(table: dict[str, dict], families: dict[str, str]) -> list[Row]:
    return [
        Row(
            [
                published.display_label(model),
                *[fmt(p["by_family"].get(f), 2) for f in families],
                fmt(p["success_rate"], 2),
                fmt(p["progress_score"], 2),
            ]
        )
        for model, p in table.items()
    ]


def table1(inputs: ReportInputs, digits: int, with_published: bool) -> Table:
    """Shaped like the paper's Table 1: success per family (seen, then unseen), then overall success and progress."""
    families = _paper_families(inputs, with_published)
    header, groups, rows = _paper_shaped(inputs, digits, families)
    note = ""
    if with_published:
        rows.append(GroupLabel(PUBLISHED_LABEL))
        rows += _published_rows(published.table1(), families)
        note = (
            f"Rows marked [paper] are {PUBLISHED_LABEL}: {published.SOURCE}, measured by the paper's "
            "authors with their models and problem sets." + published.disagreements("Table 1")
        )
    return Table(header, rows, groups=groups, note=note)


def family_success_table(inputs: ReportInputs, digits: int) -> Table:
    """Table 1's success rates of this run with their 95% Wilson intervals, per family and overall."""
    families = inputs.families
    header = ["model"] + [family_label(f) for f in families] + ["overall"]
    groups = [("", 1)] + _split_groups(families) + [("", 1)]
    rows = []
    for name, m in inputs.models.items():
        cells = [
            group_rate(_group(m, "by_family", f), digits) if _group(m, "by_family", f) else MISSING for f in families
        ]
        o = m["overall"]
        rows.append(
            Row([name, *cells, group_rate(o, digits) if pooled(inputs) else fmt(o.get("success_rate"), digits)])
        )
    note = f"Success rate {CI_LABEL}: the 95% Wilson score interval over the family's problems."
    return Table(header, rows, groups=groups, note=note)


def published_tables(inputs: ReportInputs, digits: int) -> Table:
    """This run's rows, then the paper's Tables 2-4 as published (baselines, teacher-student, RL variants)."""
    families = _paper_families(inputs, True)
    header, groups, rows = _paper_shaped(inputs, digits, families)
    for name, (compares, _) in published.TABLES.items():
        if name == "Table 1":  # shown with the Table 1-shaped table
            continue
        rows.append(GroupLabel(f"paper {name}: {compares} (published figures, not measured here)"))
        rows += _published_rows(published.table(name), families)
    note = (
        "Rows marked [paper] were measured by the paper's authors (Tables 2-4 as printed; Table 2 heads BW Align "
        "'Align')." + published.disagreements(*(name for name in published.TABLES if name != "Table 1"))
    )
    return Table(header, rows, groups=groups, note=note)


def task_type_tables(inputs: ReportInputs, digits: int) -> list[Block]:
    """Per task type within each family that has several (bw_hard: stack, unstack, reorder, as the paper's
    test sets are drawn), success and progress score with n."""
    blocks: list[Block] = []
    for fam in inputs.families:
        met = list(dict.fromkeys(t for m in inputs.models.values() for t in _group(m, "by_task_type", fam)))
        types = sorted(
            met,
            key=lambda t: (TASK_TYPE_ORDER.index(t) if t in TASK_TYPE_ORDER else len(TASK_TYPE_ORDER), met.index(t)),
        )
        if len(types) < 2:
            continue
        whats = ("success rate", CI, "progress score", "n")
        header = ["model"] + [f"{t} {what}" for t in types for what in whats]
        rows = []
        for name, m in inputs.models.items():
            cells = [name]
            for t in types:
                g = _group(m, "by_task_type", fam).get(t) or {}
                cells += [
                    fmt(g.get("success_rate"), digits),
                    group_interval(g, digits),
                    fmt(g.get("progress_score"), digits),
                    fmt(g.get("n"), 0),
                ]
            rows.append(Row(cells))
        blocks += [Heading(family_label(fam), 3), Table(header, rows, note=CI_NOTE)]
    if not blocks:
        return [
            Text(
                "No family has answers of several task types (results written before task types were "
                "recorded lack them)."
            )
        ]
    return blocks


def twin_base(family: str) -> str | None:
    """The base of an obfuscated twin's name (``bw_classic@mystery-3`` -> ``bw_classic``), else None."""
    return family.split("@", 1)[0] if "@" in family else None


def twin_gap_table(inputs: ReportInputs, digits: int) -> Table | None:
    """Each obfuscated twin beside its base, per model row: the same problems renamed (PlanBench's Mystery gap).

    None when no evaluated family is a twin whose base was evaluated too.
    """
    pairs = [(twin_base(f), f) for f in inputs.families if twin_base(f) in inputs.families]
    if not pairs:
        return None
    header = [
        "model",
        "family",
        "twin",
        "success (family)",
        "success (twin)",
        "gap",
        "progress (family)",
        "progress (twin)",
        "n (family)",
        "n (twin)",
        f"{CI} (family)",
        f"{CI} (twin)",
    ]
    rows = []
    for name, m in inputs.models.items():
        for base, twin in pairs:
            b, t = _group(m, "by_family", base), _group(m, "by_family", twin)
            gap = (
                b["success_rate"] - t["success_rate"]
                if b.get("success_rate") is not None and t.get("success_rate") is not None
                else None
            )
            rows.append(
                Row(
                    [
                        name,
                        family_label(base),
                        twin,
                        fmt(b.get("success_rate"), digits),
                        fmt(t.get("success_rate"), digits),
                        fmt(gap, digits),
                        fmt(b.get("progress_score"), digits),
                        fmt(t.get("progress_score"), digits),
                        fmt(b.get("n"), 0),
                        fmt(t.get("n"), 0),
                        group_interval(b, digits),
                        group_interval(t, digits),
                    ]
                )
            )
    note = (
        "A twin is its family with every name renamed (families=[<family>@mystery]); it draws its base's "
        "problems, renamed, so the gap is the cost of meaningless names. The n differ where the family's "
        "evaluation split is a share of its problems and the twin's (unseen) is all of them. " + CI_NOTE
    )
    return Table(header, rows, note=note)


def per_family_table(inputs: ReportInputs, metric: str, digits: int) -> Table:
    """One metric per family and overall (the paper's B.4 tables: progress score, tokens)."""
    families = inputs.families
    header = ["model"] + [family_label(f) for f in families] + ["overall"]
    groups = [("", 1)] + _split_groups(families) + [("", 1)]
    rows = []
    for name, m in inputs.models.items():
        cells = [fmt(_group(m, "by_family", f).get(metric), digits) for f in families]
        rows.append(Row([name, *cells, fmt(m["overall"].get(metric), digits)]))
    return Table(header, rows, groups=groups)


def bin_table(inputs: ReportInputs, digits: int) -> Table:
    """Success per optimal-plan-length bin; n beside each rate, since bins hold very different counts."""
    rows = []
    for name, m in inputs.models.items():
        cells = []
        for b in inputs.bins:
            g = _group(m, "by_bin", b)
            if not g.get("n"):
                cells.append(MISSING)
            else:
                cells.append(f"{group_rate(g, digits)} (n={g['n']})")
        rows.append(Row([name, *cells]))
    note = f"Bins are optimal plan lengths; – marks a bin without problems. Success rate {CI_LABEL} (n=problems)."
    return Table(["model"] + list(inputs.bins), rows, note=note)


def split_table(inputs: ReportInputs, digits: int) -> Table:
    header = ["model"]
    for split in ("seen", "unseen"):
        header += [f"{split} n", f"{split} success rate", f"{split} {CI}", f"{split} progress score"]
    rows = []
    for name, m in inputs.models.items():
        cells = [name]
        for split in ("seen", "unseen"):
            g = _group(m, "by_split", split)
            cells += [
                fmt(g.get("n"), 0),
                fmt(g.get("success_rate"), digits),
                group_interval(g, digits),
                fmt(g.get("progress_score"), digits),
            ]
        rows.append(Row(cells))
    return Table(header, rows, note=CI_NOTE)


def quality_blocks(inputs: ReportInputs, digits: int) -> list[Block]:
    if not inputs.quality:
        if inputs.domain_source is None:
            return [Text("gen_domains has not run for this run: no domain quality to show.")]
        return [
            Text(
                f"gen_domains ran with source={inputs.domain_source} and measured no domain quality "
                "(quality is measured for generated or learned domains that have a reference domain)."
            )
        ]
    header = ["family", "source", "status", "soundness", "completeness", "problems"]
    rows = []
    for fam, result in inputs.quality.items():
        q = result["quality"]
        rows.append(
            Row(
                [
                    fam,
                    str(result.get("source", MISSING)),
                    str(result.get("status", MISSING)),
                    fmt(q.get("soundness"), digits),
                    fmt(q.get("completeness"), digits),
                    fmt(q.get("problems"), 0),
                ]
            )
        )
    note = (
        "Soundness: share of problems where the reference domain accepts the generated domain's plans; "
        "completeness: share where the generated domain accepts the reference plans."
    )
    return [Table(header, rows, note=note)]


def _counter_table(title: str, counts: dict, key: str) -> list[Block]:
    rows = [Row([str(k), fmt(v, 0)]) for k, v in counts.items()]
    return [Heading(title, 3), Table([key, "records"], rows)]


def dataset_blocks(stats: dict | None, digits: int) -> list[Block]:
    """make_cot's stats.json, showing whichever of its parts exist."""
    if stats is None:
        return [Text("make_cot has not run for this run (or wrote no stats.json): no dataset statistics to show.")]
    blocks: list[Block] = []
    counts = stats.get("counts")
    if isinstance(counts, dict) and counts:
        splits = list(dict.fromkeys(s for c in counts.values() if isinstance(c, dict) for s in c))
        rows = [
            Row([name, *[fmt((c or {}).get(s) if isinstance(c, dict) else None, 0) for s in splits]])
            for name, c in counts.items()
        ]
        blocks += [Heading("Datasets", 3), Table(["dataset", *splits], rows)]
    for part, title, key in (
        ("by_family", "Records per family", "family"),
        ("by_bin", "Records per plan-length bin", "bin"),
        ("by_style", "Records per chain-of-thought style", "style"),
    ):
        if isinstance(stats.get(part), dict) and stats[part]:
            blocks += _counter_table(title, stats[part], key)
    checks = stats.get("checks")
    if isinstance(checks, dict) and checks.get("judged"):  # LLM answers, judged by the mechanical checks
        rows = [Row([k, fmt(checks.get(k), 0)]) for k in ("judged", "passed", "kept") if k in checks]
        rows += [Row([f"failed: {k}", fmt(v, 0)]) for k, v in (checks.get("failed") or {}).items()]
        title = f"Mechanical checks of the LLM's answers (cot.checks={checks.get('mode', MISSING)})"
        note = (
            "judged: answers with something to keep; passed: every check; kept: trained on (every judged answer "
            "under record, the passed ones under filter); one answer can fail several checks."
        )
        blocks += [Heading(title, 3), Table(["statistic", "answers"], rows, note=note)]
    tokens = stats.get("tokens")
    if isinstance(tokens, dict) and tokens:
        rows = [Row([str(k), fmt(v, 1) if isinstance(v, float) else str(v)]) for k, v in tokens.items()]
        blocks += [Heading("Tokens per training record (whole chat)", 3), Table(["statistic", "value"], rows)]
    return blocks or [Text("make_cot's stats.json holds no statistics this report knows how to show.")]


def training_blocks(training: dict[str, dict], digits: int, names: str) -> list[Block]:
    """One row per training stage that ran: its method, start, rows, steps and losses (from its metrics).

    ``names``: the training methods, as the text names them when none ran."""
    if not training:
        return [Text(f"No training stage ({names}) has run for this run.")]
    header = [
        "stage",
        "method",
        "starts from",
        "rows trained",
        "dropped too long",
        "steps",
        "train loss first",
        "train loss last",
        "eval loss",
        "tokens/s",
    ]
    rows = []
    for stage, m in training.items():
        r = m.get("rows") if isinstance(m.get("rows"), dict) else {}
        dropped = r.get("dropped_too_long") if isinstance(r.get("dropped_too_long"), dict) else {}
        rows.append(
            Row(
                [
                    stage,
                    str(m.get("method", MISSING)),
                    str(m.get("init", MISSING)),
                    fmt(r.get("train"), 0),
                    fmt(dropped.get("train"), 0),
                    fmt(m.get("steps"), 0),
                    fmt(m.get("train_loss_first"), digits),
                    fmt(m.get("train_loss_last"), digits),
                    fmt(m.get("eval_loss"), digits),
                    fmt(m.get("tokens_per_second"), 0),
                ]
            )
        )
    return [
        Table(header, rows, note="Losses are per token of the answers (cross-entropy), from each stage's metrics.json.")
    ]
