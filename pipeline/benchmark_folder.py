"""A benchmark as users have it: a plain folder of PDDL (PlanBench's, an IPC domain's) read as Problem records.

Layouts, found by reading the files (a domain is a file that starts ``(define (domain``, whatever its name;
a problem one that starts ``(define (problem``), in the folder and its subfolders:

- one domain for every problem: ``domain.pddl`` beside ``pNN.pddl`` (IPC), ``domain.pddl`` and ``problems/*.pddl``,
  ``generated_domain.pddl`` and ``instance-N.pddl`` (PlanBench);
- a domain per problem (IPC): ``domain_pNN.pddl``, ``domain-pNN.pddl`` or ``pNN-domain.pddl`` beside ``pNN*.pddl``.

:func:`folder_tasks` reads the layout (cheap: no parsing, so a config check can run it); :func:`import_folder`
parses and labels every problem through the stage's ``ctx.map`` (cached by the files' content and the label
settings, so a rerun labels nothing again): the ``labels.mode`` search first (an optimal mode's plan is the
reference: ``data["reference"] = "optimal"``), else the ``labels.fallback_mode`` planner's plan (``best-known``),
else none (``none``: reference_length 0, bin ``unlabelled``). ``labeler`` names the planner that gave it.
The records' files are relative to the folder itself, so evaluate reads them where they are.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

from pipeline.errors import InputFileError, PipelineError
from pipeline.io import content_hash
from pipeline.pddl.parse import domain_name_of, problem_domain_of, read_text, strip_comments
from pipeline.records import Problem
from pipeline.work import Item, Outcome

# Bumped when the records an import makes change shape: their cache entries are then made again.
LABEL_FORMAT = 1
UNLABELLED = "unlabelled"  # the length bin of a problem no planner solved within its limits

_DEFINE = re.compile(r"\s*\(\s*define\s*\(\s*(domain|problem)\b", re.IGNORECASE)
# What is left of a per-problem domain's name once "domain" is taken off: the problem it is for (domain_p01 -> p01).
_DOMAIN_WORD = re.compile(r"^domain[-_.]?|[-_.]?domain$", re.IGNORECASE)


@dataclass(frozen=True)
class FolderTask:
    """One problem of a plain folder and its domain; files relative to the folder (posix)."""

    id: str
    family: str  # the domain's name, as (define (domain NAME)) says
    domain_file: str
    problem_file: str
    key: str  # content hash of the two files' text


def stage_shaped(folder: Path) -> bool:
    """Whether ``folder`` is in the benchmark stage's shape (problems.jsonl and pddl/) rather than plain PDDL."""
    return (folder / "problems.jsonl").exists()


def _pddl_files(folder: Path) -> list[Path]:
    """The .pddl files under ``folder`` (hidden folders, such as .git, left out), in path order."""
    found = (p for p in folder.rglob("*") if p.suffix.lower() == ".pddl" and p.is_file())
    return sorted(p for p in found if not any(s.startswith(".") for s in p.relative_to(folder).parts))


def _kind(path: Path, text: str) -> str:
    m = _DEFINE.match(strip_comments(text))
    if m is None:
        raise InputFileError(
            f"{path}:1: neither a domain nor a problem: expected (define (domain NAME) ...) "
            "or (define (problem NAME) ...)"
        )
    return m.group(1).lower()


def _line_of(text: str, pattern: str) -> int:
    m = re.search(pattern, strip_comments(text), re.IGNORECASE)
    return text.count("\n", 0, m.start()) + 1 if m else 1


def _domain_for(problem: Path, domains: list[Path], folder: Path) -> Path:
    """The domain of one problem when the folder holds several: the one named for it, else the only one nearest."""
    if len(domains) == 1:
        return domains[0]
    stem = problem.stem.lower()
    named = []
    for d in domains:
        if d.parent not in (problem.parent, *problem.parent.parents):
            continue
        key = _DOMAIN_WORD.sub("", d.stem.lower())
        # pNN-domain.pddl is IPC's for pNN-airport1-p1.pddl too: the key followed by a separator counts
        if key and (stem == key or (stem.startswith(key) and stem[len(key)] in "-_.")):
            named.append((len(key), d))
    if named:
        return max(named, key=lambda kd: kd[0])[1]
    for where in (problem.parent, *problem.parent.parents):
        near = [d for d in domains if d.parent == where]
        if len(near) == 1:
            return near[0]
        # IPC's schedule and miconic-fulladl keep the original beside the domain the track ran (orig-domain.pddl,
        # domain.pddl): the one named domain.pddl is the folder's domain, as in Fast Downward's benchmark suite.
        named_domain = [d for d in near if d.name.lower() == "domain.pddl"]
        if len(named_domain) == 1:
            return named_domain[0]
        if near:
            names = ", ".join(d.name for d in near[:3]) + (f" and {len(near) - 3} more" if len(near) > 3 else "")
            raise InputFileError(
                f"{problem}: which domain? {where} holds several ({names}) and none is named for this problem "
                f"(expected domain_{problem.stem}.pddl, domain-{problem.stem}.pddl or {problem.stem}-domain.pddl)"
            )
        if where == folder:
            break
    raise InputFileError(f"{problem}: no domain file beside it or above it in {folder}")


def folder_tasks(folder: Path) -> list[FolderTask]:
    """The problems of a plain PDDL folder, each with its domain; a bad folder is an InputFileError naming the file."""
    if not folder.is_dir():
        raise InputFileError(f"{folder}: no such folder")
    texts = {p: read_text(p) for p in _pddl_files(folder)}
    if not texts:
        raise InputFileError(
            f"{folder}: no .pddl file in it; expected a domain file (define (domain ...)) beside its problem files"
        )
    kinds = {p: _kind(p, t) for p, t in texts.items()}
    domains = [p for p, k in kinds.items() if k == "domain"]
    problems = [p for p, k in kinds.items() if k == "problem"]
    if not domains:
        raise InputFileError(
            f"{folder}: no domain file among its {len(problems)} problem file(s); expected one that starts "
            "(define (domain NAME) ...), such as domain.pddl beside the problems"
        )
    if not problems:
        raise InputFileError(f"{folder}: a domain ({domains[0].name}) but no problem file (define (problem NAME) ...)")
    stems = [p.stem for p in problems]
    unique = len(set(stems)) == len(stems)
    tasks = []
    for p in problems:
        d = _domain_for(p, domains, folder)
        family, named = domain_name_of(texts[d]), problem_domain_of(texts[p])
        if named is not None and named != family:
            line = _line_of(texts[p], r"\(\s*:domain")
            raise InputFileError(f"{p}:{line}: (:domain {named}) names another domain than {d} defines ({family})")
        rel = p.relative_to(folder)
        # Ids name files (stage=benchmark copies the problems under them): the stem when it is unique, else the path.
        pid = p.stem if unique else rel.with_suffix("").as_posix().replace("/", "-")
        tasks.append(
            FolderTask(
                pid,
                family,
                d.relative_to(folder).as_posix(),
                rel.as_posix(),
                content_hash([texts[d], texts[p]]),
            )
        )
    return tasks


@dataclass(frozen=True)
class LabelJob:
    """One problem to parse and label (the payload of a map)."""

    folder: str
    task: FolderTask
    labels: dict  # benchmark.labels: mode, timeout, fallback_mode, fallback_timeout, bins
    memory_mb: int


def _length_bin(length: int, edges: list[float]) -> str:
    from pipeline.sampling.bins import bin_labels, bin_of

    b = bin_of(length, edges)
    return bin_labels(edges)[b] if b is not None else f"{length}"  # past the last edge: a bin of its own


def label_problem(job: LabelJob) -> Outcome:
    """Parse one problem and label it with the first planner that finds a plan (pure: runs in workers)."""
    from pipeline.pddl import format_atom, parse_task
    from pipeline.planners import SolveStatus, solve

    t, folder, lab = job.task, Path(job.folder), job.labels
    domain, problem = folder / t.domain_file, folder / t.problem_file
    try:
        task = parse_task(read_text(domain), read_text(problem), str(domain), str(problem))
        s = task.strips
    except PipelineError as exc:  # as a plain InputFileError: it crosses process boundaries whole
        raise InputFileError(str(exc)) from None
    except ValueError as exc:  # grounding refuses what the parser let through
        raise InputFileError(f"{problem}: {exc}") from None
    r = solve(task, lab["mode"], lab["timeout"], job.memory_mb)
    labeler = r.planner
    if not r.status.found and r.status is not SolveStatus.UNSOLVABLE:
        # A call of its own, not a Session's: a translation the first limit cut short would fail it too.
        first = f"{lab['mode']} search: {r.status.value}"
        r = solve(task, lab["fallback_mode"], lab["fallback_timeout"], job.memory_mb)
        labeler = f"{r.planner} ({first})"
    if r.status.found:
        reference = "optimal" if r.optimal else "best-known"
        length, plan, bin_ = len(r.plan), list(r.plan), _length_bin(len(r.plan), lab["bins"])
    else:  # unsolvable, or no plan within the limits: evaluated all the same, with no reference length
        reference, length, plan, bin_ = "none", 0, [], UNLABELLED
        labeler = f"none ({labeler}: {r.status.value})"
    return Outcome.keep(
        Problem(
            id=t.id,
            family=t.family,
            # A brought benchmark is held out: evaluation only, its family unseen in training.
            family_split="unseen",
            split="eval",
            task_kind="pddl",
            task_type="",
            size=len([o for o in s.objects if o not in s.constants]),
            reference_length=length,
            optimal_length=length if reference == "optimal" else None,
            optimal=reference == "optimal",
            length_bin=bin_,
            labeler=labeler,
            reference_plan=plan,
            key=t.key,
            domain_file=t.domain_file,
            problem_file=t.problem_file,
            objects={o: ty for o, ty in sorted(s.objects.items()) if o not in s.constants},
            init=[format_atom(a) for a in sorted(s.init_atoms)],
            goal=[format_atom(a) for a in s.goal_pos] + [f"(not {format_atom(a)})" for a in s.goal_neg],
            data={"reference": reference, "source": t.problem_file},
        )
    )


def import_folder(ctx, folder: Path, labels, progress: str, limit: int | None = None) -> list[Problem]:
    """Every problem of a plain folder as a labelled Problem record (files relative to ``folder``), in file order;
    with ``limit`` the first that many of each family only (the others are not labelled at all).

    ``labels``: the typed ``benchmark.labels`` block. The labels are computed through ``ctx.map``, keyed by the
    files' content and the label settings: a rerun of the stage reads them back."""
    tasks, per_family = [], {}
    for t in folder_tasks(folder):
        per_family[t.family] = per_family.get(t.family, 0) + 1
        if limit is None or per_family[t.family] <= limit:
            tasks.append(t)
    settings = {
        "mode": str(labels.mode),
        "timeout": float(labels.timeout),
        "fallback_mode": str(labels.fallback_mode),
        "fallback_timeout": float(labels.fallback_timeout),
        "bins": [float(v) for v in labels.bins],
    }
    memory = int(ctx.cfg.planner.memory_mb)
    items = [
        Item(
            ctx.key("benchmark folder", LABEL_FORMAT, t.id, t.domain_file, t.problem_file, t.key, settings),
            LabelJob(str(folder), t, settings, memory),
        )
        for t in tasks
    ]
    return [o.records[0] for o in ctx.map(label_problem, items, progress=progress)]


def references(problems: list[Problem]) -> dict[str, int]:
    """How many problems have each kind of reference (optimal, best-known, none)."""
    out: dict[str, int] = {}
    for p in problems:
        ref = p.data.get("reference", "optimal" if p.optimal else "best-known")
        out[ref] = out.get(ref, 0) + 1
    return out
