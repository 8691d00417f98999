"""sample_problems: problems per family with plan-length bins and quotas, deduplicated, split.

For each family the stage draws problems (the family's generator, or random
walks from its example problem), labels each with its optimal plan length
(optimal planner within ``sample.optimal_timeout``; else the best plan of
``sample.fallback_mode`` with ``optimal: false``), and keeps it when its bin of
its split still needs problems. Sizes are steered towards the bins that are
short: each size keeps counts of the bins its draws landed in, and the next
sizes are drawn in proportion to how likely they are to fill what is missing.

Draws are cached in ``draws.jsonl`` by a hash of everything that determines
them, so a rerun or a resumed run replays them without solving again; the
selection is recomputed, in draw order, and is the same every time.

Output: ``problems.jsonl`` (one record per problem), ``problems/<family>/<id>.pddl``,
``domains/<family>/domain.pddl`` (the domain the problems belong to),
``rejected.jsonl`` (every draw not kept, with its reason) and the manifest with,
per family, quotas, what was filled, and the bins that could not be filled.
"""

from __future__ import annotations

import logging
import random
import shutil
from collections import Counter
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

from omegaconf import DictConfig

from pipeline.errors import PipelineError, StageFailed
from pipeline.families import Family, load_family
from pipeline.io import atomic_write_jsonl, atomic_write_text, content_hash
from pipeline.pddl import load_task
from pipeline.planners import MODES
from pipeline.sampling.bins import bin_labels, bin_of, family_quotas
from pipeline.sampling.draws import DrawSpec, run_draw
from pipeline.stages import Stage, register
from pipeline.progress import progress_bar

log = logging.getLogger("pipeline.sample_problems")


def _edges(values) -> list[float]:
    return [float(v) for v in values]


class FamilyPlan:
    """Bins, quotas and size steering for one family."""

    def __init__(self, family: Family, cfg: DictConfig):
        s = cfg.sample
        length = family.length or {}
        self.edges = _edges(length.get("bins", s.bins))
        ratio = list(length.get("train_ratio", s.train_ratio))
        self.labels = bin_labels(self.edges)
        self.max_length = length.get("max")
        self.quotas = family_quotas(s.n, len(self.labels), ratio, s.eval_ratio, family.unseen)
        self.filled = {split: [0] * len(self.labels) for split in self.quotas}
        if family.generator:
            lo, hi = family.size_range((2, 10))
        else:
            lo, hi = int(s.generic.goal_atoms.min), int(s.generic.goal_atoms.max)
            lo, hi = family.size_range((lo, hi))
        self.sizes = list(range(lo, hi + 1))
        self.hits = {size: [0] * len(self.labels) for size in self.sizes}
        self.tries = Counter()

    def deficit(self) -> list[int]:
        return [sum(self.quotas[sp][b] - self.filled[sp][b] for sp in self.quotas) for b in range(len(self.labels))]

    def done(self) -> bool:
        return not any(self.deficit())

    def choose_size(self, rng: random.Random) -> int:
        need = self.deficit()
        weights = []
        for size in self.sizes:
            t = self.tries[size]
            # Laplace-smoothed chance that this size lands in each bin, weighted by what is missing.
            p = [(self.hits[size][b] + 1 / len(need)) / (t + 1) for b in range(len(need))]
            weights.append(sum(n * q for n, q in zip(need, p)) ** 2 + 1e-9)
        return rng.choices(self.sizes, weights)[0]

    def record(self, size: int, length: int | None) -> None:
        self.tries[size] += 1
        b = None if length is None else bin_of(length, self.edges)
        if b is not None and size in self.hits:
            self.hits[size][b] += 1

    def place(self, b: int) -> str | None:
        """The split a problem of bin b goes to, or None when the bin is full in every split."""
        best, best_gap = None, 0.0
        for split in ("eval", "train"):
            want = self.quotas[split][b]
            gap = (want - self.filled[split][b]) / want if want else 0.0
            if gap > best_gap:
                best, best_gap = split, gap
        return best


def _domain_for(ctx, family: Family) -> Path:
    """The domain the problems are written for: the run's generated one if gen_domains made it, else the reference."""
    generated = ctx.run_dir / "gen_domains" / family.name / "domain.pddl"
    if (ctx.run_dir / "gen_domains" / "manifest.json").exists() and generated.exists():
        return generated
    return family.domain_file


@register
class SampleProblems(Stage):
    name = "sample_problems"
    config_keys = ("families", "sample")
    records_file = "draws.jsonl"  # cache of labelled draws; problems.jsonl is the output
    rejected_file = None

    def validate_config(self, cfg: DictConfig) -> list[str]:
        problems = []
        s = cfg.get("sample")
        if s is None:
            return ["sample: missing (conf/sample/default.yaml)"]
        if not isinstance(s.n, int) or s.n < 1:
            problems.append(f"sample.n={s.n!r}: expected a whole number >= 1")
        if not isinstance(s.seed, int):
            problems.append(f"sample.seed={s.seed!r}: expected a whole number")
        if not (0 <= float(s.eval_ratio) < 1):
            problems.append(f"sample.eval_ratio={s.eval_ratio!r}: expected a number in [0, 1)")
        try:
            edges = [float(e) for e in s.bins]
        except (TypeError, ValueError):
            edges = []
        if len(edges) < 2 or any(b <= a for a, b in zip(edges, edges[1:])):
            problems.append(f"sample.bins={list(s.bins)}: expected increasing bin edges such as [0,10,20,30,inf]")
        elif len(s.train_ratio) != len(edges) - 1:
            problems.append(f"sample.train_ratio has {len(s.train_ratio)} entries for {len(edges) - 1} bins")
        if s.dedupe not in ("exact", "renaming"):
            problems.append(f"sample.dedupe={s.dedupe!r}: expected exact or renaming")
        if s.fallback_mode not in MODES:
            problems.append(f"sample.fallback_mode={s.fallback_mode!r}: expected one of {', '.join(MODES)}")
        for key in ("optimal_timeout", "fallback_timeout"):
            if not isinstance(s[key], (int, float)) or s[key] <= 0:
                problems.append(f"sample.{key}={s[key]!r}: expected seconds > 0")
        for ref in cfg.families or []:
            try:
                family = load_family(ref)
                for example in family.example_problems:
                    load_task(family.domain_file, example)
            except PipelineError as exc:
                problems.append(f"family '{ref}': {exc}")
        return problems

    def run(self, ctx) -> dict:
        cfg = ctx.cfg
        summary: dict = {"families": {}}
        problems: list[dict] = []
        rejected: list[dict] = []
        keys_used: list[str] = []
        workers = int(cfg.workers)
        pool = ProcessPoolExecutor(max_workers=workers) if workers > 1 else None
        try:
            for ref in cfg.families:
                sampler = FamilySampler(ctx, ref, pool)
                sampler.run()
                problems += sampler.kept
                rejected += sampler.dropped
                keys_used += sampler.keys_used
                summary["families"][sampler.family.name] = sampler.summary()
        finally:
            if pool is not None:
                pool.shutdown(cancel_futures=True)
        ctx.store.finalize(keys_used)
        atomic_write_jsonl(ctx.dir / "problems.jsonl", problems)
        atomic_write_jsonl(ctx.dir / "rejected.jsonl", rejected)
        failed = [f for f, fs in summary["families"].items() if fs["problems"] == 0]
        summary["failed_families"] = failed
        if failed and len(failed) == len(summary["families"]):
            raise StageFailed(f"no family produced a problem ({', '.join(failed)}); see {ctx.dir / 'rejected.jsonl'}")
        c = ctx.store.counts()
        summary["counts"] = {
            "records": len(problems),
            "rejected": len(rejected),
            "draws_computed": c["computed"],
            "draws_reused": c["reused"],
        }
        return summary


class FamilySampler:
    """Draws, labels and selects the problems of one family."""

    def __init__(self, ctx, ref: str, pool):
        self.ctx, self.ref, self.pool = ctx, ref, pool
        self.s = ctx.cfg.sample
        self.family = load_family(ref)
        self.plan = FamilyPlan(self.family, ctx.cfg)
        self.domain_src = _domain_for(ctx, self.family)
        self.domain_dst = ctx.dir / "domains" / self.family.name / "domain.pddl"
        self.domain_hash = content_hash(self.domain_src.read_text())
        self.optimal_mode = self.family.labeler or "optimal"
        self.rng = random.Random(f"{self.s.seed}/{self.family.name}/steering")
        self.task_types = list(self.family.task_types) or [""]
        self.budget = self.s.n * int(self.s.max_draws_per_problem)
        self.index = 0
        self.seen: set[str] = set()
        self.kept: list[dict] = []
        self.dropped: list[dict] = []
        self.reasons: Counter = Counter()
        self.keys_used: list[str] = []
        self.stale = 0  # draws in a row that filled nothing

    def run(self) -> None:
        self.domain_dst.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(self.domain_src, self.domain_dst)
        with progress_bar(self.s.n, f"sample {self.family.name}") as bar:
            while not self.plan.done() and self.index < self.budget and self.stale < int(self.s.give_up_after):
                self._batch(bar)
        unfilled = self.unfilled()
        if unfilled:
            why = "no draw filled a bin for the last %d draws" % self.stale if self.stale >= int(self.s.give_up_after) \
                else "the draw budget ran out"
            log.warning("sample %s: bins not filled after %d draws (%s): %s", self.family.name, self.index, why, unfilled)
        else:
            log.info("sample %s: %d problems, every bin filled (%d draws)", self.family.name, len(self.kept), self.index)

    def _spec(self) -> DrawSpec:
        s = self.s
        spec = DrawSpec(
            family=self.ref, domain_file=str(self.domain_src), seed=int(s.seed), index=self.index,
            size=self.plan.choose_size(self.rng), task_type=self.rng.choice(self.task_types),
            optimal_mode=self.optimal_mode, optimal_timeout=float(s.optimal_timeout),
            fallback_mode=s.fallback_mode, fallback_timeout=float(s.fallback_timeout),
            memory_mb=int(self.ctx.cfg.planner.memory_mb), max_walk=int(s.generic.max_walk),
            pre_walk=int(s.generic.pre_walk),
        )  # fmt: skip
        self.index += 1
        return spec

    def _batch(self, bar) -> None:
        """Draw one batch (in parallel), then take the results in draw order."""
        store = self.ctx.store
        specs = [self._spec() for _ in range(min(int(self.s.batch), self.budget - self.index))]
        keys = [draw_key(spec, self.domain_hash) for spec in specs]
        todo = [(k, sp) for k, sp in zip(keys, specs) if not store.has(k)]
        run = self.pool.map if self.pool else map
        for (key, _), result in zip(todo, run(run_draw, [sp for _, sp in todo])):
            store.add(key, result)
        for key, spec in zip(keys, specs):
            self.keys_used.append(key)
            if self.plan.done():
                continue  # drawn in this batch but not needed: cached for later runs
            self._take(key, spec, store.get(key), bar)

    def _take(self, key: str, spec: DrawSpec, result: dict, bar) -> None:
        plan, dedupe = self.plan, self.s.dedupe
        length = result.get("optimal_length")
        plan.record(spec.size, length)
        reason = self._verdict(result)
        self.stale = self.stale + 1 if reason else 0
        if reason:
            self.reasons[reason.split(":")[0]] += 1
            self.dropped.append({"key": key, "family": self.family.name, "draw": spec.index, "size": spec.size,
                                 "status": result.get("status"), "reason": reason,
                                 "optimal_length": length})  # fmt: skip
            return
        b = bin_of(length, plan.edges)
        split = plan.place(b)
        plan.filled[split][b] += 1
        self.seen.add(result["renaming_key"] if dedupe == "renaming" else result["exact_key"])
        self.kept.append(self._record(result, key, split, plan.labels[b]))
        bar.advance()

    def _verdict(self, result: dict) -> str | None:
        """Why a draw is not kept, or None to keep it."""
        plan, dedupe = self.plan, self.s.dedupe
        if result["status"] != "labelled":
            return f"{result['status']}: {result.get('reason', '')}"
        length = result["optimal_length"]
        if plan.max_length is not None and length > plan.max_length:
            return f"too long: optimal length {length} > {plan.max_length}"
        b = bin_of(length, plan.edges)
        if b is None:
            return f"outside the bins: optimal length {length}"
        fingerprint = result["renaming_key"] if dedupe == "renaming" else result["exact_key"]
        if fingerprint in self.seen:
            return "duplicate: same problem as one already kept" + (" (up to renaming)" if dedupe == "renaming" else "")
        if plan.place(b) is None:
            return f"bin full: bin {plan.labels[b]} already has its quota"
        return None

    def _record(self, result: dict, key: str, split: str, label: str) -> dict:
        ctx, family = self.ctx, self.family
        pid = f"{family.name}-{result['renaming_key'][:12]}"
        path = ctx.dir / "problems" / family.name / f"{pid}.pddl"
        atomic_write_text(path, result["problem"])
        return {
            "id": pid,
            "family": family.name,
            "family_split": family.family_split,
            "split": split,
            "task_type": result["task_type"],
            "size": result["size"],
            "domain_file": str(self.domain_dst.relative_to(ctx.dir)),
            "problem_file": str(path.relative_to(ctx.dir)),
            "objects": result["objects"],
            "init": result["init"],
            "goal": result["goal"],
            "optimal_length": result["optimal_length"],  # the best known length when optimal is false
            "optimal": result["optimal"],
            "length_bin": label,
            "labeler": result["labeler"],
            "reference_plan": result["plan"],
            "draw_key": key,
        }

    def unfilled(self) -> dict:
        plan = self.plan
        out = {}
        for split, quota in plan.quotas.items():
            short = {plan.labels[b]: q - plan.filled[split][b] for b, q in enumerate(quota) if plan.filled[split][b] < q}
            if short:
                out[split] = short
        return out

    def summary(self) -> dict:
        plan = self.plan
        return {
            "split": self.family.family_split,
            "domain": str(self.domain_src),
            "labeler": self.optimal_mode,
            "problems": len(self.kept),
            "quotas": {sp: dict(zip(plan.labels, q)) for sp, q in plan.quotas.items()},
            "filled": {sp: dict(zip(plan.labels, f)) for sp, f in plan.filled.items()},
            "unfilled": self.unfilled(),
            "draws": self.index,
            "dropped": dict(self.reasons),
            "optimal_share": round(sum(r["optimal"] for r in self.kept) / len(self.kept), 4) if self.kept else None,
        }


def draw_key(spec: DrawSpec, domain_hash: str) -> str:
    """Content hash of everything that determines a draw (its spec and the domain's text)."""
    return content_hash(("draw", spec.key_parts(), domain_hash))


