"""Learning curve of the learning quickstart: held-out success against training rows, per plan-length bin.

    python benchmarks/learning_curve.py [--sizes 250 500 1000 2000 all] [--outputs outputs/learning_curve]
                                        [--max-steps K] [--styles plan symbolic --style-rows 1000] [--quick]
    python benchmarks/learning_curve.py --render benchmarks/results/learning_curve.json

Every point is the real pipeline (``python -m pipeline stage=all experiment=quickstart``, one subprocess per
run), with the quickstart's settings but for what this script says:

- one run (``lc_data``) samples, solves and writes make_cot's rows once, builds the tiny base model and
  evaluates it (``eval.models=[base]``: the untrained point, a dashed line in the plot);
- each size N gets its own run folder ``lc_<N>`` holding copies of those stage folders; its chain runs with
  ``train.rows=<N>`` (``all``: every row) and ``eval.models=[sft]``. The runner skips the copied stages as
  complete (their config hashes and upstream manifests match: train.rows is not hashed by them), and the
  script checks it did, byte for byte, so every N trains on a nested, seeded subset of the SAME train split
  and is evaluated on the SAME held-out problems (sample.counts are never changed: they decide which
  problems are drawn). Epochs are the quickstart's, so a smaller N also trains fewer steps; ``--max-steps``
  gives every N the same number of optimizer steps instead (data size without the compute);
- ``--styles plan symbolic`` adds a comparison of cot.style at ``--style-rows`` rows: the plan point is the
  curve's own run at that N (or one more run), every other style a run ``lc_style_<style>_<N>`` with copies of
  gen_domains, sample_problems and solve (same problems, another make_cot and tokenizer), with room for its
  longer answers (``--style-max-length``, ``--style-max-new-tokens``).

Success is the validator's, on the held-out problems of ``--family`` (bw_classic), overall and per
plan-length bin (of the optimal plan), aggregated as evaluate's summary does (pipeline.evaluation.summary).
Writes ``<results>/<name>.json`` (every number), ``.md`` (the tables) and ``.png`` (success against
training rows, one line per bin and overall); ``--quick`` is a smoke test on small settings (its files are
named ``learning_curve_quick.*``). Run with ``OMP_NUM_THREADS`` set to the cores it may use. The default
sizes train 7,750 rows x 16 epochs in all, about twice the quickstart's sft (about 270 s on 2 cores): expect
about 13 minutes there (``--sizes 250 1000 2000 all`` took 11 min 47 s). A rerun with the same arguments
reuses every finished run (the runner skips them).
"""

from __future__ import annotations

import argparse
import filecmp
import json
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
TRAIN_STAGE = "sft"
ALL = "all"  # --sizes: every row of the train split (train.rows=null)

# --quick: a smoke test of the whole loop in a few minutes; the sizes then fit its 200 training problems.
QUICK = (
    "sample.counts.bw_classic.train=200",
    "sample.counts.bw_classic.eval=30",
    "sample.counts.prepare_experiment.eval=2",
    "sample.counts.reorganize_room.eval=2",
    "sample.counts.machine_parts_assembly.eval=2",
    "train.epochs=1",
)
QUICK_SIZES = ("50", "100", ALL)


# ---- the runs --------------------------------------------------------------------------------------------


def quickstart_stages(overrides: list[str]) -> list[str]:
    """The quickstart's chain (conf/experiment/quickstart.yaml's targets and what they need), as composed with the
    overrides."""
    from hydra import compose, initialize_config_dir

    from pipeline.stages import chain

    with initialize_config_dir(str(REPO / "conf"), version_base="1.3"):
        cfg = compose("config", overrides=["experiment=quickstart", *overrides])
    return chain(cfg)


def pipeline(out: Path, run: str, stages: list[str], overrides: list[str]) -> float:
    """``python -m pipeline stage=all`` for one run; its output goes to ``<run>/benchmark.log``. Seconds."""
    cmd = [
        sys.executable,
        "-m",
        "pipeline",
        "stage=all",
        "experiment=quickstart",
        f"run={run}",
        f"outputs_dir={out}",
        f"stages=[{','.join(stages)}]",
        *overrides,
    ]
    (out / run).mkdir(parents=True, exist_ok=True)
    log = out / run / "benchmark.log"
    print(f"[learning_curve] {run}: {' '.join(cmd[3:])}", file=sys.stderr, flush=True)
    t0 = time.monotonic()
    with log.open("w") as f:
        done = subprocess.run(cmd, cwd=REPO, stdout=f, stderr=subprocess.STDOUT, check=False)
    seconds = time.monotonic() - t0
    if done.returncode:
        tail = "\n".join(log.read_text(errors="replace").splitlines()[-30:])
        raise SystemExit(f"run {run} failed (exit {done.returncode}); the end of {log}:\n{tail}")
    return seconds


def _same_manifests(out: Path, source: str, run: str, stages: list[str]) -> list[str]:
    """The stages whose manifest in ``run`` differs from (or lacks) the one in ``source``."""
    a, b = out / source, out / run
    return [
        s
        for s in stages
        if not (b / s / "manifest.json").is_file()
        or not filecmp.cmp(a / s / "manifest.json", b / s / "manifest.json", shallow=False)
    ]


def seed_run(out: Path, source: str, run: str, stages: list[str]) -> None:
    """Copy ``source``'s finished stage folders into the run folder ``run``.

    A folder of an earlier call whose copies are still ``source``'s is kept: the runner then skips its training
    and evaluation if they are complete for this config (a rerun resumes); any other is replaced."""
    target = out / run
    if target.exists():
        if not _same_manifests(out, source, run, stages):
            return
        shutil.rmtree(target)  # its upstream is another config's
    for stage in stages:
        shutil.copytree(out / source / stage, target / stage)


def check_reused(out: Path, source: str, run: str, stages: list[str]) -> None:
    """The copied stages were skipped, not redone: their manifests are still the source's, byte for byte."""
    redone = _same_manifests(out, source, run, stages)
    if redone:
        raise SystemExit(
            f"run {run}: stage(s) {', '.join(redone)} ran again instead of reusing {source}'s copy, so "
            "its problems or rows may differ from the other runs'; see its benchmark.log"
        )


def size_override(size: str) -> str:
    return f"train.rows={'null' if size == ALL else int(size)}"


# ---- reading a run ---------------------------------------------------------------------------------------


def _jsonl(path: Path) -> list[dict]:
    return [json.loads(x) for x in path.read_text().splitlines() if x.strip()]


def point(records: list[dict], model: str, family: str, bins: list[str]) -> dict:
    """Success of one model row on one family's held-out problems: overall and per plan-length bin, plus the
    ids of the problems (so the runs can be checked to share them)."""
    from pipeline.evaluation.summary import summarize

    mine = [r for r in records if r["model"] == model and r["family"] == family]
    if not mine:
        raise SystemExit(f"no evaluate results of model {model} on family {family}")
    row = {"name": model, "kind": mine[0].get("model_kind"), "baseline": mine[0].get("baseline"), "source": None}
    s = summarize(mine, [row], {family: mine[0]["family_split"]}, bins)["models"][model]
    return {"overall": s["overall"], "by_bin": s["by_bin"], "problems": sorted({r["problem_id"] for r in mine})}


def read_run(out: Path, run: str, model: str, family: str) -> dict:
    folder = out / run
    bins = json.loads((folder / "evaluate" / "summary.json").read_text())["bins"]
    p = point(_jsonl(folder / "evaluate" / "results.jsonl"), model, family, bins)
    if model == TRAIN_STAGE:
        m = json.loads((folder / TRAIN_STAGE / "metrics.json").read_text())
        config = json.loads((folder / TRAIN_STAGE / "manifest.json").read_text())["config"]["train"]
        p["train"] = {
            "rows_requested": config.get("rows"),
            "rows": m["rows"]["train"],
            "dropped_too_long": m["rows"]["dropped_too_long"]["train"],
            "steps": m["steps"],
            "epochs": m["epochs"],
            "seconds": m["seconds"],
            "train_loss_last": m["train_loss_last"],
            "eval_loss": m["eval_loss"],
        }
    p["run"] = run
    return p


def same_problems(points: list[dict]) -> list[str]:
    """The held-out problem ids every point shares; an error if any point was evaluated on others."""
    first = points[0]["problems"]
    for p in points[1:]:
        if p["problems"] != first:
            raise SystemExit(f"run {p['run']} was evaluated on other problems than {points[0]['run']}")
    return first


# ---- the table and the plot (pure: from a summary) -------------------------------------------------------


def bins_of(summary: dict) -> list[str]:
    """The plan-length bins that have held-out problems, in the order evaluate listed them."""
    return [b for b in summary["bins"] if summary["heldout"]["by_bin"].get(b)]


def _rate(group: dict | None) -> str:
    return f"{group['success_rate']:.2f}" if group and group.get("n") else "-"


def table(summary: dict) -> str:
    """Markdown: one row per training size (and the untrained base), success overall and per bin."""
    bins = bins_of(summary)
    h = summary["heldout"]
    budget = f"{summary['max_steps']} optimizer steps each" if summary.get("max_steps") else "the quickstart's epochs"
    title = (
        f"Held-out success on {h['problems']} {summary['family']} problems (the same for every size), "
        f"{budget}{' (--quick)' if summary.get('quick') else ''}."
    )
    heads = ["train rows", "steps", "train s", "eval loss", "success", *(f"{b} (n={h['by_bin'][b]})" for b in bins)]
    out = [title, "", "| " + " | ".join(heads) + " |", "|" + " ---: |" * len(heads)]
    if summary.get("base"):
        b = summary["base"]
        out.append(
            "| 0 (base) | 0 | - | - | "
            + " | ".join([_rate(b["overall"])] + [_rate(b["by_bin"].get(x)) for x in bins])
            + " |"
        )
    for p in summary["sizes"]:
        t = p["train"]
        loss = f"{t['eval_loss']:.3f}" if t["eval_loss"] is not None else "-"  # on the whole eval split, every N
        out.append(
            f"| {t['rows']} | {t['steps']} | {t['seconds']:.0f} | {loss} | "
            + " | ".join([_rate(p["overall"])] + [_rate(p["by_bin"].get(x)) for x in bins])
            + " |"
        )
    if summary.get("styles"):
        asked = summary["styles"][0]["train"]["rows_requested"]
        out += [
            "",
            f"cot.style at {asked or 'all'} training rows (rows over train.max_length are dropped):",
            "",
            "| "
            + " | ".join(["style", "rows (dropped)", "steps", "train s", "success", "progress", "mean tokens", *bins])
            + " |",
            "| --- |" + " ---: |" * (6 + len(bins)),
        ]
        for p in summary["styles"]:
            t, o = p["train"], p["overall"]
            out.append(
                f"| {p['style']} | {t['rows']} ({t['dropped_too_long']}) | {t['steps']} | {t['seconds']:.0f} | "
                f"{_rate(o)} | {o['progress_score']:.2f} | "
                f"{o['mean_tokens']:.0f} | " + " | ".join(_rate(p["by_bin"].get(x)) for x in bins) + " |"
            )
    return "\n".join(out)


def plot(summary: dict, path: Path, dpi: int = 120) -> None:
    """Success against training rows (log axis): one line per plan-length bin, overall in black, base dashed."""
    import matplotlib

    matplotlib.use("Agg")  # before pyplot: headless machines
    import matplotlib.pyplot as plt

    sizes = summary["sizes"]
    xs = [p["train"]["rows"] for p in sizes]
    bins = bins_of(summary)
    cmap = plt.get_cmap("tab10")
    fig, ax = plt.subplots(figsize=(6.5, 4.2))
    for i, b in enumerate(bins):
        pts = [
            (x, p["by_bin"][b]["success_rate"])
            for x, p in zip(xs, sizes, strict=False)
            if p["by_bin"].get(b, {}).get("n")
        ]
        ax.plot(
            [x for x, _ in pts],
            [y for _, y in pts],
            marker="o",
            color=cmap(i % 10),
            linewidth=1.2,
            label=f"plan length {b} (n={summary['heldout']['by_bin'][b]})",
        )
    ax.plot(
        xs,
        [p["overall"]["success_rate"] for p in sizes],
        marker="s",
        color="black",
        linewidth=2.2,
        label=f"overall (n={summary['heldout']['problems']})",
    )
    if summary.get("base"):
        ax.axhline(
            summary["base"]["overall"]["success_rate"],
            color="#777",
            linestyle="--",
            linewidth=1,
            label="base (untrained), overall",
        )
    if len(set(xs)) > 1:
        ax.set_xscale("log")
    ax.set_xticks(xs)
    ax.set_xticklabels([str(x) for x in xs])
    ax.minorticks_off()
    ax.set_ylim(0, 1.05)  # a fixed 0..1 axis, as the report's plots: an all-zero curve still reads as zero
    ax.set_xlabel("training rows (sft)")
    ax.set_ylabel("held-out success rate")
    ax.set_title(f"{summary['family']}: success vs training rows")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0), frameon=False)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=dpi, bbox_inches="tight")
    plt.close(fig)


def write(summary: dict, results: Path, name: str) -> list[Path]:
    results.mkdir(parents=True, exist_ok=True)
    paths = [results / f"{name}.json", results / f"{name}.md", results / f"{name}.png"]
    paths[0].write_text(json.dumps(summary, indent=2) + "\n")
    paths[1].write_text(table(summary) + "\n")
    plot(summary, paths[2])
    return paths


# ---- main ------------------------------------------------------------------------------------------------


def measure(a) -> dict:
    out = a.outputs.resolve()
    overrides = [*(QUICK if a.quick else ()), *a.override]
    if a.max_steps:
        overrides.append(f"train.max_steps={a.max_steps}")
    chain = quickstart_stages(overrides)
    if TRAIN_STAGE not in chain or "evaluate" not in chain:
        raise SystemExit(f"the quickstart's stages {chain} lack {TRAIN_STAGE} or evaluate")
    upstream = chain[: chain.index(TRAIN_STAGE)]
    t0 = time.monotonic()
    data = "lc_data"
    pipeline(out, data, [*upstream, *(["evaluate"] if a.base else [])], [*overrides, "eval.models=[base]"])
    base = read_run(out, data, "base", a.family) if a.base else None
    sizes = []
    for size in a.sizes:
        run = f"lc_{size}"
        seed_run(out, data, run, upstream)
        pipeline(out, run, [*upstream, TRAIN_STAGE, "evaluate"], [*overrides, size_override(size), "eval.models=[sft]"])
        check_reused(out, data, run, upstream)
        sizes.append(read_run(out, run, TRAIN_STAGE, a.family))
    styles = []
    for style in a.styles or ():
        if style == "plan" and str(a.style_rows) in a.sizes:  # the curve's own point
            p = dict(sizes[a.sizes.index(str(a.style_rows))])
        else:
            run = f"lc_style_{style}_{a.style_rows}"
            # a traced style has its own make_cot (and tokenizer, base model): only the problems are shared
            shared = upstream[: upstream.index("make_cot")] if style != "plan" and "make_cot" in upstream else upstream
            seed_run(out, data, run, shared)
            # the tiny model's context holds the longest row and a prompt (tens of tokens) plus the longest answer
            positions = max(a.style_max_length, a.style_max_new_tokens + 256)
            room = (
                []
                if style == "plan"
                else [
                    f"train.max_length={a.style_max_length}",
                    f"train.tiny.max_positions={positions}",
                    f"eval.max_new_tokens={a.style_max_new_tokens}",
                ]
            )
            pipeline(
                out,
                run,
                [*upstream, TRAIN_STAGE, "evaluate"],
                [*overrides, f"cot.style={style}", *room, size_override(a.style_rows), "eval.models=[sft]"],
            )
            check_reused(out, data, run, shared)
            p = read_run(out, run, TRAIN_STAGE, a.family)
        styles.append({"style": style, **p})
    problems = same_problems([*([base] if base else []), *sizes, *styles])
    by_bin = {b: g["n"] for b, g in sizes[0]["by_bin"].items()}
    bins = json.loads((out / sizes[0]["run"] / "evaluate" / "summary.json").read_text())["bins"]
    for p in [*([base] if base else []), *sizes, *styles]:
        p.pop("problems")
    return {
        "benchmark": "learning_curve",
        "experiment": "quickstart",
        "family": a.family,
        "quick": a.quick,
        "overrides": overrides,
        "max_steps": a.max_steps,
        "outputs": str(out),
        "heldout": {"problems": len(problems), "by_bin": by_bin, "same_for_every_run": True},
        "bins": bins,
        "base": base,
        "sizes": sizes,
        "styles": styles,
        "omp_num_threads": os.environ.get("OMP_NUM_THREADS"),
        "cpu_count": os.cpu_count(),
        "seconds": round(time.monotonic() - t0, 1),
    }


def parse(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument(
        "--sizes",
        nargs="+",
        help=f"training rows per point, or {ALL} (default 250 500 1000 2000 all; --quick: {' '.join(QUICK_SIZES)})",
    )
    ap.add_argument(
        "--outputs",
        type=Path,
        default=REPO / "outputs" / "learning_curve",
        help="outputs_dir of the runs (default outputs/learning_curve)",
    )
    ap.add_argument("--results", type=Path, default=REPO / "benchmarks" / "results", help="where the files go")
    ap.add_argument("--name", help="file names (default learning_curve, --quick: learning_curve_quick)")
    ap.add_argument("--family", default="bw_classic", help="the held-out family scored (default bw_classic)")
    ap.add_argument("--max-steps", type=int, default=0, help="optimizer steps for every size (default: epochs)")
    ap.add_argument("--no-base", dest="base", action="store_false", help="do not evaluate the untrained model")
    ap.add_argument(
        "--styles",
        nargs="*",
        choices=["plan", "symbolic", "template"],
        help="also compare these cot.style values at --style-rows rows",
    )
    ap.add_argument("--style-rows", default="1000", help="training rows of the style comparison")
    # 3-5 blocks in the compact format: symbolic rows run to ~460 tokens (plan rows ~120), answers to ~410
    ap.add_argument("--style-max-length", type=int, default=640, help="train.max_length for a traced style")
    ap.add_argument("--style-max-new-tokens", type=int, default=512, help="eval.max_new_tokens for a traced style")
    ap.add_argument(
        "--override",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="one more pipeline override for every run (repeatable)",
    )
    ap.add_argument("--quick", action="store_true", help="smoke test: 200 training problems, 1 epoch")
    ap.add_argument("--render", type=Path, help="rewrite the table and plot of a saved JSON, run nothing")
    a = ap.parse_args(argv)
    a.sizes = [str(s) for s in (a.sizes or (QUICK_SIZES if a.quick else ("250", "500", "1000", "2000", ALL)))]
    for s in [*a.sizes, a.style_rows]:
        if s != ALL and not (s.isdigit() and int(s) >= 1):
            ap.error(f"size {s!r}: expected a whole number >= 1 or {ALL}")
    a.name = a.name or ("learning_curve_quick" if a.quick else "learning_curve")
    return a


def main(argv=None) -> int:
    a = parse(argv)
    if a.render:
        summary = json.loads(a.render.read_text())
        paths = write(summary, a.render.parent, a.render.stem)
    else:
        summary = measure(a)
        paths = write(summary, a.results, a.name)
    print(table(summary))
    print(f"\nwrote {', '.join(str(p) for p in paths)}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
