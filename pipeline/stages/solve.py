"""solve: for every sampled problem, the optimal (or best known), FF-style and suboptimal plans.

Per problem:
- ``optimal``: the plan sample_problems labelled it with, replayed here (kind
  ``optimal`` when the labeller proved it optimal; else kind ``suboptimal``
  with ``best_known: true``);
- ``ff``: Fast Downward's FF-style search (``planner.mode``, default ff);
- up to ``solve.variants`` further distinct valid plans from the satisficing
  searches in ``solve.variant_modes`` (kind ``suboptimal``): the paper trains
  on optimal and suboptimal solutions.

Every plan is replayed by the pipeline's validator, which writes its state
trace. Problems run in parallel in ``workers`` processes; results are cached in
``work.jsonl`` per problem (keyed by the problem's content and the solve
settings), so an interrupted run resumes. Output: ``solutions.jsonl`` (one
record per plan) and ``rejected.jsonl`` (planner calls that found nothing, with
their status; a problem without any plan).
"""

from __future__ import annotations

import logging
import time
from collections import Counter
from concurrent.futures import ProcessPoolExecutor

from omegaconf import DictConfig, OmegaConf

from pipeline.errors import StageFailed
from pipeline.io import atomic_write_jsonl, content_hash, read_jsonl
from pipeline.pddl import PlanningTask, simulate
from pipeline.pddl.ground import parse_literal
from pipeline.planners import MODES, Session
from pipeline.progress import progress_bar
from pipeline.sampling.draws import cached_domain
from pipeline.stages import Stage, register

log = logging.getLogger("pipeline.solve")


def problem_task(problem: dict, stage_dir: str) -> PlanningTask:
    """The problem's task, built from its record's atoms (the PDDL file is for the planners)."""
    domain_text, dom = cached_domain(f"{stage_dir}/{problem['domain_file']}")
    with open(f"{stage_dir}/{problem['problem_file']}", encoding="utf-8") as f:
        problem_text = f.read()
    goal = [parse_literal(g) for g in problem["goal"]]
    strips = dom.instance(
        problem["objects"],
        [parse_literal(a)[1] for a in problem["init"]],
        [a for pos, a in goal if pos],
        [a for pos, a in goal if not pos],
    )
    return PlanningTask(domain_text, problem_text, problem["domain_file"], problem["problem_file"], None, strips)


def _replay(task: PlanningTask, plan: list[str]) -> list[list[str]] | None:
    try:
        states = simulate(task.strips, plan)
    except ValueError:
        return None
    if not task.strips.is_goal(states[-1]):
        return None
    return [task.strips.state_strings(s) for s in states]


class _Plans:
    """The plans of one problem being collected: no plan twice, failures kept with their status."""

    def __init__(self, problem: dict):
        self.base = {
            "problem_id": problem["id"],
            "family": problem["family"],
            "split": problem["split"],
            "length_bin": problem["length_bin"],
            "optimal_length": problem["optimal_length"],
        }
        self.solutions: list[dict] = []
        self.failures: list[dict] = []
        self.seen: set[tuple[str, ...]] = set()

    def keep(self, kind: str, plan: list[str], states, planner: str, seconds: float, **extra) -> None:
        self.seen.add(tuple(plan))
        self.solutions.append({**self.base, "kind": kind, "plan": plan, "length": len(plan), "states": states,
                               "planner": planner, "seconds": round(seconds, 4), **extra})  # fmt: skip

    def fail(self, kind: str, status: str, reason: str) -> None:
        self.failures.append({**self.base, "kind": kind, "status": status, "reason": reason})

    def variants(self) -> int:
        return sum(1 for s in self.solutions if s["kind"] == "suboptimal" and not s.get("best_known"))


def solve_problem(job: tuple[dict, str, dict, dict]) -> dict:
    """All plans of one problem: {"solutions": [...], "failures": [...]}. Never raises for planner trouble."""
    problem, stage_dir, solve_cfg, planner_cfg = job
    task = problem_task(problem, stage_dir)
    plans = _Plans(problem)
    reference = problem.get("reference_plan")
    if reference:
        t0 = time.monotonic()
        states = _replay(task, reference)
        if states is None:
            plans.fail("optimal", "invalid", "the sample stage's plan does not validate")
        elif problem["optimal"]:
            plans.keep("optimal", reference, states, problem["labeler"], time.monotonic() - t0)
        else:
            plans.keep("suboptimal", reference, states, problem["labeler"], time.monotonic() - t0, best_known=True)
    timeout = float(solve_cfg["timeout"])
    with Session(task, int(planner_cfg["memory_mb"])) as session:
        ff = session.solve(planner_cfg["mode"], timeout)
        if not ff.status.found:
            plans.fail("ff", ff.status.value, ff.message)
        elif tuple(ff.plan) in plans.seen:  # the FF plan is the optimal one: say so
            plans.keep("ff", ff.plan, ff.states, ff.planner, ff.seconds, same_as="optimal")
        else:
            plans.keep("ff", ff.plan, ff.states, ff.planner, ff.seconds)
        for mode in solve_cfg["variant_modes"]:
            if plans.variants() >= int(solve_cfg["variants"]):
                break
            r = session.solve(mode, timeout)
            if not r.status.found:
                plans.fail("suboptimal", r.status.value, f"{mode}: {r.message}")
            elif tuple(r.plan) not in plans.seen:
                plans.keep("suboptimal", r.plan, r.states, r.planner, r.seconds)
    return {"solutions": plans.solutions, "failures": plans.failures}


@register
class Solve(Stage):
    name = "solve"
    requires = ("sample_problems",)
    config_keys = ("solve", "planner")
    records_file = "work.jsonl"  # cache of finished problems; solutions.jsonl is the output
    rejected_file = None

    def validate_config(self, cfg: DictConfig) -> list[str]:
        s = cfg.get("solve")
        if s is None:
            return ["solve: missing (conf/solve/default.yaml)"]
        problems = []
        if not isinstance(s.variants, int) or s.variants < 0:
            problems.append(f"solve.variants={s.variants!r}: expected a whole number >= 0")
        for m in s.variant_modes:
            if m not in MODES:
                problems.append(f"solve.variant_modes: unknown mode '{m}'; choose from {', '.join(MODES)}")
        if not isinstance(s.timeout, (int, float)) or s.timeout <= 0:
            problems.append(f"solve.timeout={s.timeout!r}: expected seconds > 0")
        return problems

    def run(self, ctx) -> dict:
        upstream = ctx.upstream_dir("sample_problems")
        problems = list(read_jsonl(upstream / "problems.jsonl"))
        solve_cfg = OmegaConf.to_container(ctx.cfg.solve, resolve=True)
        planner_cfg = OmegaConf.to_container(ctx.cfg.planner, resolve=True)
        store = ctx.store
        keys = [ctx.key("solve", p["id"], content_hash(p), solve_cfg, planner_cfg) for p in problems]
        todo = [(k, p) for k, p in zip(keys, problems) if not store.has(k)]
        jobs = [(p, str(upstream), solve_cfg, planner_cfg) for _, p in todo]
        workers = int(ctx.cfg.workers)
        t0 = time.monotonic()
        with progress_bar(len(problems), "solve") as bar:
            bar.advance(len(problems) - len(todo))
            if workers > 1 and len(jobs) > 1:
                with ProcessPoolExecutor(max_workers=workers) as pool:
                    for (key, _), result in zip(todo, pool.map(solve_problem, jobs, chunksize=4)):
                        store.add(key, result)
                        bar.advance()
            else:
                for (key, _), job in zip(todo, jobs):
                    store.add(key, solve_problem(job))
                    bar.advance()
        seconds = time.monotonic() - t0
        store.finalize(keys)
        solutions, rejected = [], []
        per_family: dict[str, Counter] = {}
        for key, p in zip(keys, problems):
            work = store.get(key)
            solutions += work["solutions"]
            rejected += work["failures"]
            c = per_family.setdefault(p["family"], Counter())
            c["problems"] += 1
            if not work["solutions"]:
                c["unsolved"] += 1
                rejected.append({"problem_id": p["id"], "family": p["family"], "kind": "all",
                                 "status": "unsolved", "reason": "no planner found a valid plan"})  # fmt: skip
            for sol in work["solutions"]:
                c[sol["kind"]] += 1
        atomic_write_jsonl(ctx.dir / "solutions.jsonl", solutions)
        atomic_write_jsonl(ctx.dir / "rejected.jsonl", rejected)
        if problems and all(c["unsolved"] == c["problems"] for c in per_family.values()):
            raise StageFailed(f"no problem was solved; see {ctx.dir / 'rejected.jsonl'}")
        for fam, c in per_family.items():
            if c["unsolved"]:
                log.warning("solve %s: %d of %d problems have no plan", fam, c["unsolved"], c["problems"])
        kinds = Counter(s["kind"] for s in solutions)
        return {
            "families": {f: dict(c) for f, c in per_family.items()},
            "problems_per_minute": round(len(todo) / seconds * 60, 1) if todo and seconds > 0 else None,
            "counts": {
                "records": len(solutions),
                "rejected": len(rejected),
                "problems": len(problems),
                "problems_computed": len(todo),
                **{f"plans_{k}": v for k, v in kinds.items()},
            },
        }
