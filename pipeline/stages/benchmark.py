"""benchmark: the paper's fixed test sets, drawn once by seed on the reference domains (B.2.1).

bw_classic 100 problems (lengths roughly normal over 0-20, family.yaml's), bw_hard
600 (200 each for stack, unstack and reorder, each uniform over the four intervals),
bw_align and each unseen family 200 (uniform over 0-10, 10-20, 20-30, 30+): the sets
of ``benchmark.sets``. Each set is drawn by the PDDL kind's sampler
(:class:`~pipeline.kinds.pddl.sample.FamilySampler`) on the family's reference
domain (``domains/<family>/domain.pddl``), never on a run's gen_domains output, so
the benchmark is the same whatever ``gen_domains.source`` is; its seed is derived
from ``benchmark.seed``, the family and the task type, not from ``sample.seed``.
A set drawn per task type shares its family's dedupe: no problem twice.

Outputs, as sample_problems writes them (so any run or model can be evaluated on
the folder: ``eval.benchmark=<run>/benchmark``): ``problems.jsonl`` (Problem
records, all of split ``eval``) and ``pddl/`` (``domains/<family>/domain.pddl``,
``problems/<family>/<id>.pddl``). The manifest's summary gives each set's quotas,
what was filled and what could not be.

With ``benchmark.folder`` the stage imports a plain folder of PDDL instead (PlanBench's, an IPC
domain's: :mod:`pipeline.benchmark_folder`), labelled by ``benchmark.labels`` (cached: a rerun labels
nothing again), into the same outputs: ``pddl/domains/<family>/<its domain files>`` and
``pddl/problems/<family>/<its problem files>``, each record's ``data`` saying its ``reference``
(optimal, best-known or none) and the file it came from (``source``).
"""

from __future__ import annotations

import logging
import shutil
from pathlib import Path

from omegaconf import DictConfig

from pipeline.benchmark_folder import folder_tasks, import_folder, references
from pipeline.errors import InputFileError, PipelineError, StageFailed
from pipeline.families import load_family
from pipeline.io import content_hash
from pipeline.outputs import Output
from pipeline.records import Problem
from pipeline.sampling.bins import split_by_ratio
from pipeline.sampling.quotas import FamilyPlan, length_problems
from pipeline.sampling.shortfall import check as check_shortfall
from pipeline.sampling.shortfall import shortfalls
from pipeline.schema import register as register_schema
from pipeline.schema.benchmark import Benchmark as BenchmarkSchema
from pipeline.stages import Stage, register

log = logging.getLogger("pipeline.benchmark")

# The group's schema, registered as a plugin's would be (pipeline.schema's registry of groups).
register_schema("benchmark", BenchmarkSchema)

# sample keys that shape sample_problems' training data only: they do not change a benchmark.
SAMPLE_IGNORED = (
    "sample.n",
    "sample.counts",
    "sample.families",
    "sample.holdout",
    "sample.benchmark_holdout",
    "sample.seed",
    "sample.eval_ratio",
    "sample.bins",
    "sample.train_ratio",
)


def _without_overrides(sample):
    """``sample`` without ``sample.families``: a benchmark draws by the family folders' sizes and lengths."""
    from omegaconf import open_dict

    plain = sample.copy()
    with open_dict(plain):
        plain.families = {}
    return plain


def set_plan(family, spec, bench, sample, count: int) -> FamilyPlan:
    """The quotas of ``count`` problems of one set (all of split eval), as ``spec.lengths`` says."""
    lo, hi = family.size_range((sample.generic.goal_atoms.min, sample.generic.goal_atoms.max))
    if spec.lengths == "uniform":
        edges = bench.bins
        quotas = {"eval": split_by_ratio(count, [1] * (len(edges) - 1))}
        return FamilyPlan(edges, quotas, range(lo, hi + 1), bench.max_length)
    length = family.length or {}
    edges = [float(v) for v in length.get("bins", sample.bins)]
    weights = list(length.get("eval_ratio") or [1] * (len(edges) - 1))
    labels = length.get("labels")
    return FamilyPlan(
        edges,
        {"eval": split_by_ratio(count, weights)},
        range(lo, hi + 1),
        length.get("max"),
        bool(length.get("closed", False)),
        [float(v) for v in labels] if labels is not None else None,
    )


def set_seed(seed: int, family: str, task_type: str | None) -> int:
    """The draws' seed of one set: from benchmark.seed, the family and the task type (31 bits)."""
    return int(content_hash(["benchmark", seed, family, task_type or ""], length=8), 16) & 0x7FFFFFFF


def groups(spec) -> list[tuple[str | None, int]]:
    """(task type or None for any, problems) of one set."""
    if spec.per_task_type is not None:
        return list(spec.per_task_type.items())
    return [(None, spec.n)]


@register
class Benchmark(Stage):
    name = "benchmark"
    config_keys = ("benchmark", "sample")
    config_ignore = SAMPLE_IGNORED
    problems = Output("problems", "problems.jsonl", Problem)
    pddl = Output("pddl", "pddl", format="folder")

    def config_ignored(self, cfg: DictConfig) -> tuple[str, ...]:
        # Drawing the sets: the import's keys change nothing (and runs drawn before they existed stay complete).
        if cfg.benchmark.folder is None:
            return (*self.config_ignore, "benchmark.folder", "benchmark.labels")
        # Importing a folder: what it holds and how it is labelled, none of the draws' keys.
        drawn = ("benchmark.seed", "benchmark.bins", "benchmark.max_length", "benchmark.sets")
        return (*self.config_ignore, *drawn, *(f"sample.{k}" for k in cfg.sample))

    def validate_config(self, cfg: DictConfig) -> list[str]:
        b, problems = cfg.benchmark, []
        if b.folder is not None:
            try:
                folder_tasks(Path(b.folder).expanduser())  # the layout only: the files are parsed when labelled
            except InputFileError as exc:
                return [f"benchmark.folder={b.folder}: {exc}"]
            return []
        if not b.sets:
            return ["benchmark.sets: empty; expected family -> {n, per_task_type, lengths}"]
        for ref, spec in b.sets.items():
            where = f"benchmark.sets.{ref}"
            if (spec.n is None) == (spec.per_task_type is None):
                problems.append(f"{where}: give exactly one of n and per_task_type")
                continue
            try:
                family = load_family(ref)
            except PipelineError as exc:
                problems.append(f"{where}: {exc}")
                continue
            if family.kind != "pddl":
                problems.append(f"{where}: the benchmark draws PDDL families only (kind {family.kind!r})")
            if spec.per_task_type is not None:
                unknown = sorted(set(spec.per_task_type) - set(family.task_types))
                if unknown:
                    problems.append(
                        f"{where}.per_task_type: unknown task type(s) {', '.join(unknown)}; "
                        f"{family.name} has {', '.join(family.task_types) or 'none'}"
                    )
            if spec.lengths == "family":
                # a benchmark draws by the family folder's length: sample.families shapes training data only
                problems += length_problems(family, _without_overrides(cfg.sample))
        return problems

    def run(self, ctx) -> dict:
        if ctx.cfg.benchmark.folder is not None:
            return self.import_folder(ctx, Path(ctx.cfg.benchmark.folder).expanduser().resolve())
        return self.draw(ctx)

    def import_folder(self, ctx, folder: Path) -> dict:
        """A plain PDDL folder, labelled, copied into pddl/ as the draws would be (domains/ and problems/ by family)."""
        files = ctx.output_path("pddl")
        problems = []
        for p in import_folder(ctx, folder, ctx.cfg.benchmark.labels, f"benchmark {folder.name}"):
            copied = {
                "domain_file": f"domains/{p.family}/{p.domain_file}",
                "problem_file": f"problems/{p.family}/{p.problem_file}",
            }
            for field, rel in copied.items():
                (files / rel).parent.mkdir(parents=True, exist_ok=True)
                shutil.copyfile(folder / getattr(p, field), files / rel)
            problems.append(p.replace(**copied))
        ctx.write("problems", problems)
        families: dict[str, int] = {}
        for p in problems:
            families[p.family] = families.get(p.family, 0) + 1
        log.info("benchmark %s: %d problems, reference lengths: %s", folder, len(problems), references(problems))
        return {
            "folder": str(folder),
            "problems": len(problems),
            "families": families,
            "references": references(problems),
        }

    def draw(self, ctx) -> dict:
        """The sets of benchmark.sets, drawn on the families' reference domains."""
        from pipeline.kinds.pddl.sample import FamilySampler

        b, sample = ctx.cfg.benchmark, ctx.cfg.sample
        ctx.output_path("pddl").mkdir(parents=True, exist_ok=True)
        problems: list[Problem] = []
        sets: dict[str, dict] = {}
        for ref, spec in b.sets.items():
            family = load_family(ref)
            seen: set[str] = set()  # one dedupe per family, across its task types
            parts = {}
            for task_type, count in groups(spec):
                plan = set_plan(family, spec, b, sample, count)
                sampler = FamilySampler(
                    ctx,
                    family,
                    plan=plan,
                    domain=family.domain_file,
                    task_types=[task_type] if task_type else None,
                    seed=set_seed(b.seed, family.name, task_type),
                    tag=f" benchmark {task_type}" if task_type else " benchmark",
                    seen=seen,
                )
                sampler.run()
                problems += sampler.kept
                parts[task_type or "any"] = sampler.summary()
            kept = sum(p["problems"] for p in parts.values())
            unfilled = {t: p["unfilled"] for t, p in parts.items() if p["unfilled"]}
            sets[family.name] = {
                "family_split": family.family_split,
                "problems": kept,
                "wanted": sum(n for _, n in groups(spec)),
                "unfilled": unfilled,
                "task_types": parts,
            }
            if unfilled:
                log.warning(
                    "benchmark %s: %d of %d problems; short: %s",
                    family.name,
                    kept,
                    sets[family.name]["wanted"],
                    unfilled,
                )
        if not problems:
            raise StageFailed("the benchmark drew no problem (see the warnings and rejected.jsonl)")
        ids = [p.id for p in problems]
        if len(set(ids)) != len(ids):  # ids name files: two alike would overwrite each other
            raise StageFailed("two benchmark problems got the same id; use sample.dedupe=renaming")
        ctx.write("problems", problems)
        short = [s for f, v in sets.items() for t, u in v["unfilled"].items() for s in shortfalls(u, f, t)]
        check_shortfall("benchmark", short, sample.allow_shortfall)
        return {
            "sets": sets,
            "problems": len(problems),
            "short_sets": sorted(f for f, s in sets.items() if s["unfilled"]),
        }
