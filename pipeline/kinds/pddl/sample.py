"""The PDDL kind's sampler: draws, labels and selects one family's problems.

Draws (the family's generator, or random walks from its example problem,
labelled by the family's ``labeler`` within ``sample.optimal_timeout``, else the
best plan of ``sample.fallback_mode`` with ``optimal: false``) are pure: they go
through ``ctx.map`` in batches of ``sample.batch``, so the runner caches them by
content key and fans them out. Which draws are made depends on what earlier
ones filled (size steering, :class:`~pipeline.sampling.quotas.FamilyPlan`), so
the sampler maps one batch at a time and takes the results in draw order:
the selection (bins, quotas, dedupe, split) is recomputed on every run and is
the same every time. Draws not kept are rejected with their reason.

Files go under the stage's ``pddl`` output: ``domains/<family>/domain.pddl`` (the
domain the problems are written for) and ``problems/<family>/<id>.pddl``.
"""

from __future__ import annotations

import json
import logging
import random
import shutil
from collections import Counter
from pathlib import Path

from pipeline.families import Family
from pipeline.io import content_hash, write_if_changed
from pipeline.kinds import Sampled
from pipeline.progress import NullBar, progress_bar
from pipeline.records import Problem, Reason, Rejection
from pipeline.records.draw import Draw
from pipeline.sampling.draws import DraftSpec, DrawSpec, run_draw
from pipeline.sampling.quotas import FamilyPlan, as_sampled
from pipeline.stages.gen_domains import GenDomains
from pipeline.work import Item

log = logging.getLogger("pipeline.sample_problems")


def sample_family(ctx, family: Family) -> Sampled:
    sampler = FamilySampler(ctx, family)
    sampler.run()
    return Sampled(sampler.kept, sampler.summary())


def domain_source(ctx, family: Family) -> Path:
    """The domain the problems are written for: the run's generated one if gen_domains made it, else the reference."""
    if ctx.finished(GenDomains):
        generated = ctx.path(GenDomains.domain_files) / family.name / "domain.pddl"
        if generated.exists():
            return generated
    return family.domain_file


def draw_key(spec: DrawSpec, domain_hash: str) -> str:
    """Content hash of everything that determines a draw (its spec and the domain's text)."""
    return content_hash(("draw", spec.key_parts(), domain_hash))


class FamilySampler:
    """Draws, labels and selects the problems of one family.

    By default it serves sample_problems: the family's plan under ``sample`` (and ``sample.counts``), the run's
    domain (:func:`domain_source`), the family's task types, ``sample.seed``. The benchmark stage passes its own
    ``plan``, the reference ``domain``, one task type, its ``seed``, a ``tag`` (its file names and progress
    title) and the ``seen`` set it shares across one family's task types (no problem twice in a benchmark).
    """

    def __init__(
        self,
        ctx,
        family: Family,
        *,
        plan: FamilyPlan | None = None,
        domain: Path | None = None,
        task_types: list[str] | None = None,
        seed: int | None = None,
        tag: str = "",
        seen: set[str] | None = None,
    ):
        self.ctx, self.family = ctx, family
        self.s = s = ctx.cfg.sample
        self.plan = plan if plan is not None else FamilyPlan.for_family(family, s)
        self.domain_src = domain if domain is not None else domain_source(ctx, family)
        self.files = ctx.output_path("pddl")
        self.domain_file = f"domains/{family.name}/domain.pddl"  # relative to the pddl folder
        self.domain_hash = content_hash(self.domain_src.read_text())
        self.labeler = family.labeler or s.labeler
        self.seed = s.seed if seed is None else seed
        self.title = f"sample {family.name}{tag}"
        name = family.seed_name  # a twin steers as its base does: the same draws, renamed
        steering = f"{self.seed}/{name}/steering" if not tag else f"{self.seed}/{name}{tag}/steering"
        self.rng = random.Random(steering)
        self.task_types = (list(task_types) if task_types is not None else list(family.task_types)) or [""]
        self.budget = self.plan.total * s.max_draws_per_problem
        self.index = 0
        self.seen: set[str] = seen if seen is not None else set()
        # sample.holdout=renaming: the split each renaming class went to, so a class is never in both splits
        self.class_split: dict[str, str] = {}
        self.by_class = s.holdout == "renaming"
        # per split, the exact and renaming keys of the problems kept: the summary says how the splits overlap
        self.split_keys: dict[str, tuple[set[str], set[str]]] = {"train": (set(), set()), "eval": (set(), set())}
        # sample.benchmark_holdout: the renaming keys of the run's benchmark problems of this family (training only)
        self.benchmark: set[str] | None = None
        if plan is None and s.benchmark_holdout:
            self.benchmark = benchmark_keys(ctx, family, self.domain_src)
        # sample.families.<name>.generator_args (training draws only: a benchmark draws by the folder's)
        self.generator_args: str | None = None
        if plan is None:
            sampled = as_sampled(family, s).generator_args
            if sampled != family.generator_args:
                self.generator_args = json.dumps(sampled, sort_keys=True)
        self.kept: list[Problem] = []
        self.reasons: Counter = Counter()
        self.stale = 0  # draws in a row that filled nothing

    def run(self) -> None:
        target = self.files / self.domain_file
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(self.domain_src, target)
        give_up = self.s.give_up_after
        with progress_bar(self.plan.total, self.title) as bar:
            while not self.plan.done() and self.index < self.budget and self.stale < give_up:
                self._batch(bar)
        unfilled = self.plan.unfilled()
        name = self.title.removeprefix("sample ")
        if unfilled:
            why = (
                f"no draw filled a bin for the last {self.stale} draws"
                if self.stale >= give_up
                else "the draw budget ran out"
            )
            log.warning("sample %s: bins not filled after %d draws (%s): %s", name, self.index, why, unfilled)
        else:
            log.info("sample %s: %d problems, every bin filled (%d draws)", name, len(self.kept), self.index)

    def _spec(self) -> DrawSpec:
        s, generic = self.s, self.s.generic
        draft = DraftSpec(
            family=str(self.family.path),
            domain_file=str(self.domain_src),
            seed=self.seed,
            index=self.index,
            size=self.plan.choose_size(self.rng),
            task_type=self.rng.choice(self.task_types),
            max_walk=generic.max_walk,
            pre_walk=generic.pre_walk,
            generator_args=self.generator_args,
        )
        self.index += 1
        return DrawSpec(
            draft,
            self.labeler,
            s.optimal_timeout,
            s.fallback_mode,
            s.fallback_timeout,
            self.ctx.cfg.planner.memory_mb,
            s.generator_timeout,
        )

    def _batch(self, bar) -> None:
        """Draw one batch (the runner fans it out and caches it), then take the results in draw order."""
        specs = [self._spec() for _ in range(min(self.s.batch, self.budget - self.index))]
        items = [Item(draw_key(spec, self.domain_hash), spec) for spec in specs]
        # The family's bar counts kept problems, not draws: the map advances none of its own.
        outcomes = self.ctx.map(run_draw, items, progress=NullBar())
        for item, outcome in zip(items, outcomes, strict=False):
            if self.plan.done():
                continue  # drawn in this batch but not needed: cached for later runs
            self._take(item.key, outcome.records[0], bar)

    def _take(self, key: str, draw: Draw, bar) -> None:
        plan = self.plan
        plan.record(draw.size, draw.reference_length)
        verdict = self._verdict(draw)
        self.stale = self.stale + 1 if verdict else 0
        if verdict:
            reason, detail = verdict
            self.reasons[reason] += 1
            info = {"draw": draw.index, "size": draw.size, "reference_length": draw.reference_length}
            self.ctx.reject(Rejection(reason, detail, key=key, family=self.family.name, info=info))
            return
        b = plan.bin(draw.reference_length)
        split = self._split(draw, b)
        plan.fill(split, b)
        self.seen.add(self._fingerprint(draw))
        self.class_split.setdefault(draw.renaming_key, split)
        exact, renaming = self.split_keys.setdefault(split, (set(), set()))
        exact.add(draw.exact_key)
        renaming.add(draw.renaming_key)
        self.kept.append(self._problem(draw, key, split, plan.label(draw.reference_length)))
        bar.advance()

    def _split(self, draw: Draw, b: int) -> str | None:
        """The split a draw of bin ``b`` goes to: where its renaming class already is (sample.holdout=renaming),
        else the one shortest of its quota; None when that split's bin is full."""
        fixed = self._class_split(draw)
        if fixed is None:
            return self.plan.place(b)
        return fixed if self.plan.filled[fixed][b] < self.plan.quotas[fixed][b] else None

    def _class_split(self, draw: Draw) -> str | None:
        """With sample.holdout=renaming, the split the draw's renaming class went to (None: none yet, or exact)."""
        return self.class_split.get(draw.renaming_key) if self.by_class else None

    def _fingerprint(self, draw: Draw) -> str:
        return draw.renaming_key if self.s.dedupe == "renaming" else draw.exact_key

    def _verdict(self, draw: Draw) -> tuple[Reason, str] | None:
        """Why a draw is not kept, or None to keep it."""
        plan = self.plan
        if not draw.labelled:
            return draw.failure, draw.detail
        length = draw.reference_length
        if plan.max_length is not None and length > plan.max_length:
            return Reason.TOO_LONG, f"reference length {length} > {plan.max_length}"
        b = plan.bin(length)
        if b is None:
            return Reason.OUTSIDE_BINS, f"reference length {length} is outside the bins"
        if self._fingerprint(draw) in self.seen:
            upto = " (up to renaming)" if self.s.dedupe == "renaming" else ""
            return Reason.DUPLICATE, f"same problem as one already kept{upto}"
        if self.benchmark is not None and draw.renaming_key in self.benchmark:
            return Reason.IN_BENCHMARK, "a renaming of a benchmark problem (sample.benchmark_holdout)"
        fixed = self._class_split(draw)
        if fixed == "eval":
            # held out: one problem a renaming class, so that n held-out problems are n different problems
            return Reason.DUPLICATE, "a renaming of a held-out problem (the eval split keeps one a class)"
        if self._split(draw, b) is None:
            where = f" in the {fixed} split, where problems equal to it up to renaming are" if fixed else ""
            return Reason.BIN_FULL, f"bin {plan.labels[b]} already has its quota{where}"
        return None

    def _problem(self, draw: Draw, key: str, split: str, label: str) -> Problem:
        family = self.family
        # Named by the renaming class, as dedupe=renaming keeps one problem a class; with dedupe=exact a class
        # may hold several problems, so they are named by their exact key.
        pid = f"{family.name}-{(draw.exact_key if self.s.dedupe == 'exact' else draw.renaming_key)[:12]}"
        problem_file = f"problems/{family.name}/{pid}.pddl"
        write_if_changed(self.files / problem_file, draw.problem)  # a rerun's files are there already
        return Problem(
            id=pid,
            family=family.name,
            family_split=family.family_split,
            split=split,
            task_kind=family.kind,
            task_type=draw.task_type,
            size=draw.size,
            reference_length=draw.reference_length,
            optimal_length=draw.reference_length if draw.optimal else None,
            optimal=draw.optimal,
            length_bin=label,
            labeler=draw.labeler,
            reference_plan=draw.plan,
            key=key,
            domain_file=self.domain_file,
            problem_file=problem_file,
            objects=draw.objects,
            init=draw.init,
            goal=draw.goal,
            target=draw.target,
        )

    def summary(self) -> dict:
        plan, kept = self.plan, self.kept
        return {
            "family_split": self.family.family_split,
            "domain": str(self.domain_src),
            "labeler": self.labeler,
            "problems": len(kept),
            "quotas": plan.by_label(plan.quotas),
            "filled": plan.by_label(plan.filled),
            "unfilled": plan.unfilled(),
            "draws": self.index,
            "dropped": {str(r): n for r, n in self.reasons.items()},
            "optimal_share": round(sum(p.optimal for p in kept) / len(kept), 4) if kept else None,
            "holdout": self.holdout(),
        }

    def holdout(self) -> dict:
        """How the eval split stands apart from the train split, counted on the kept problems' fingerprints:
        eval problems equal to a train problem (by dedupe none are), and eval problems that are a renaming of one
        (by ``sample.holdout=renaming`` none are; with ``exact`` some may be); with sample.benchmark_holdout,
        the kept problems that are a renaming of a benchmark problem (none) and the benchmark's classes checked."""
        (train_exact, train_renaming), (eval_exact, eval_renaming) = self.split_keys["train"], self.split_keys["eval"]
        eval_problems = [p for p in self.kept if p.split == "eval"]
        against = {}
        if self.benchmark is not None:
            against = {
                "benchmark_classes": len(self.benchmark),
                "in_benchmark": len((train_renaming | eval_renaming) & self.benchmark),
            }
        return {
            "rule": self.s.holdout,
            "dedupe": self.s.dedupe,
            "train": sum(p.split == "train" for p in self.kept),
            "eval": len(eval_problems),
            "eval_in_train": len(eval_exact & train_exact),
            "eval_classes": len(eval_renaming),
            "eval_classes_in_train": len(eval_renaming & train_renaming),
            **against,
        }


def benchmark_keys(ctx, family: Family, domain: Path) -> set[str]:
    """The renaming keys of the run's benchmark problems of ``family``, read against ``domain`` (the one the
    training draws are written for), so that a training draw and a benchmark problem alike up to renaming
    objects get the same key whichever domain file each was written for."""
    from pipeline.errors import AtomError, StageFailed
    from pipeline.problems import cached_domain, record_instance
    from pipeline.sampling.canonical import renaming_key
    from pipeline.stages import registry  # not the benchmark module: it imports this one (its sampler)

    _, dom = cached_domain(str(domain))
    keys = set()
    for p in ctx.read(registry()["benchmark"].problems, keep=lambda line: line.get("family") == family.name):
        try:
            task = record_instance(dom, p)
        except AtomError as exc:
            raise StageFailed(
                f"sample.benchmark_holdout: benchmark problem {p.id} cannot be read against {domain}: {exc}"
            ) from None
        keys.add(renaming_key(task))
    return keys
