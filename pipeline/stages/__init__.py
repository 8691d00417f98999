"""The stage registry and the stage contract.

A stage is a small class: a ``name``, the stages it ``requires`` (and the
``optional`` ones it reads when they finished), the outputs it declares as
class attributes (``problems = Output("problems", "problems.jsonl", Problem)``,
or a tuple in ``outputs``: name, file, record type; each becomes a handle bound
to the stage, ``SampleProblems.problems``, that later stages read with
``ctx.read``), the config keys that change its results
(``config_keys``, hashed into the manifest), an optional ``validate_config``
returning every problem found, and its work:

- ``items(ctx)``: the items to do, each with its content key;
- ``work``: a pure, module-level function from one item's payload to an
  :class:`~pipeline.work.Outcome` (kept records, rejections), fanned out by the runner;
- ``finish(ctx, items, outcomes)``: writes the declared outputs and returns a summary.

The default ``run`` is exactly that; a stage whose items depend on earlier
outcomes (sample_problems steers its draws) overrides ``run`` and calls
``ctx.map`` itself. The runner owns the rest: the cache by content key,
fan-out, progress, ``rejected.jsonl``, the manifest. Stage modules register
themselves with :func:`register`; ``STAGE_MODULES`` lists the built-in ones,
imported when the registry is first read.

The chain's order is derived: every stage after the ones it reads (:meth:`Stage.after`,
and with a config :meth:`Stage.upstream`), ties in ``STAGE_MODULES`` order, then
plugins in registration order. ``chain(cfg)`` is what ``stage=all`` runs: the
target stages (``stages``; null: every registered one) and every stage they need.
"""

from __future__ import annotations

import heapq
import importlib
from collections.abc import Callable
from dataclasses import replace
from typing import TYPE_CHECKING, ClassVar

from omegaconf import DictConfig
from omegaconf.errors import OmegaConfBaseException

from pipeline.errors import ConfigError, PipelineError
from pipeline.kinds import kind_groups
from pipeline.outputs import Output

if TYPE_CHECKING:
    from pipeline.cost import CostRow
    from pipeline.runner import StageContext
    from pipeline.work import Item, Outcome

# The built-in stage modules (imported when the registry is first read). The chain's order comes from what
# each stage reads; this order only breaks ties (benchmark, which reads nothing, runs third).
STAGE_MODULES: list[str] = [
    "pipeline.stages.gen_domains",
    "pipeline.stages.sample_problems",
    "pipeline.stages.benchmark",  # the fixed test sets on the reference domains (eval.benchmark reads them)
    "pipeline.stages.solve",
    "pipeline.stages.make_cot",
    "pipeline.stages.base_model",
    "pipeline.stages.training",  # one stage per training method (pipeline.train.methods): sft, dpo, cpo, grpo
    "pipeline.stages.evaluate",
    "pipeline.stages.report",
]

_REGISTRY: dict[str, type[Stage]] = {}
_ORIGIN: dict[str, str] = {}  # stage name -> the module that registered it (ties in the chain order)
_importing: str | None = None
_loaded = False
_ordered: dict[str, type[Stage]] | None = None  # the registry in chain order, until a stage (un)registers


class with_kind_groups:  # lower case: read as a value, config_keys = with_kind_groups("solve", "planner")
    """``config_keys`` of a stage that asks the task kinds: its own keys, then every registered kind's config group
    (:func:`pipeline.kinds.kind_groups`: the built-in kinds', then a plugin kind's), looked up when the keys are
    read, not when the stage is defined (a plugin kind registers later). Each stage drops the groups of the kinds
    its run has no family of (``config_ignored``: :func:`pipeline.kinds.groups.unused_groups`)."""

    def __init__(self, *keys: str):
        self.keys = keys

    def __get__(self, obj, owner=None) -> tuple[str, ...]:
        return (*self.keys, *kind_groups())


class Stage:
    name: ClassVar[str]
    requires: ClassVar[tuple[str, ...]] = ()
    # Stages read only when they finished in this run (their manifests then join the upstream hashes).
    optional: ClassVar[tuple[str, ...]] = ()
    # What the stage writes, bound to it (from its Output attributes, in order, or as given); the first is its
    # main output (its records are the manifest's "kept"). Each is also a class attribute: Solve.solutions.
    outputs: ClassVar[tuple[Output, ...]] = ()
    # The pure per-item function of the default run (module-level, so worker processes can pickle it).
    work: ClassVar[Callable[..., Outcome] | None] = None
    # Top-level config keys whose values change this stage's results; None means all but the shared ones.
    config_keys: ClassVar[tuple[str, ...] | None] = None
    # Dotted keys inside config_keys that do not change this stage's results (not hashed).
    config_ignore: ClassVar[tuple[str, ...]] = ()
    # The schemas of the stage's own blocks by dotted path (a training method's train.<name>): ctx.cfg builds
    # them as these dataclasses (validate_config checks them).
    config_blocks: ClassVar[dict[str, type]] = {}

    def __init_subclass__(cls, **kwargs):
        super().__init_subclass__(**kwargs)
        _bind_outputs(cls)

    @classmethod
    def output(cls, name: str) -> Output:
        """The declared output ``name`` (for a name known only at run time: ``registry()[method].output("model")``)."""
        for out in cls.outputs:
            if out.name == name:
                return out
        names = ", ".join(o.name for o in cls.outputs) or "none"
        raise PipelineError(f"stage '{cls.name}' declares no output '{name}' (it declares: {names})")

    def validate_config(self, cfg: DictConfig) -> list[str]:
        """Every problem with the stage's part of the config (empty when fine)."""
        return []

    def config_ignored(self, cfg: DictConfig) -> tuple[str, ...]:
        """Dotted keys not hashed for this stage: ``config_ignore`` plus any the config makes irrelevant."""
        return self.config_ignore

    def upstream(self, cfg: DictConfig) -> tuple[str, ...]:
        """The stages whose outputs this run of the stage reads: ``requires`` plus any the config adds.

        Their manifests must exist, and their hashes go into this stage's manifest, so that
        ``stage=all`` reruns it when one of them changed (e.g. evaluate after sft was retrained).
        """
        return self.requires

    def after(self) -> tuple[str, ...]:
        """The stages a chain runs before this one: every stage it may read, whatever the config.

        ``requires`` and ``optional`` by default; a stage whose ``upstream`` depends on the config names
        every stage it might add (evaluate: the benchmark, the base model and every training method).
        """
        return (*self.requires, *self.optional)

    def cost(self, cfg: DictConfig) -> list[CostRow]:
        """The LLM generations this stage makes at most, from the config alone (:mod:`pipeline.cost`); none here."""
        return []

    def items(self, ctx: StageContext) -> list[Item]:
        """The items of this run, each keyed by a content hash of what determines its outcome."""
        raise NotImplementedError(f"stage {self.name} has no items(); override run() or items()")

    def finish(self, ctx: StageContext, items: list[Item], outcomes: list[Outcome]) -> dict | None:
        """Write the declared outputs from the outcomes; return a summary for the manifest."""
        raise NotImplementedError(f"stage {self.name} has no finish()")

    def run(self, ctx: StageContext) -> dict | None:
        """Do the work; returns a summary dict that goes into the manifest."""
        items = self.items(ctx)
        outcomes = ctx.map(type(self).work, items, progress=self.name)
        return self.finish(ctx, items, outcomes)


def _bind_outputs(cls: type[Stage]) -> None:
    """Bind the class's outputs to its stage: its own Output attributes (in order) or ``outputs`` as given,
    else the ones it inherits (a training method's stage: those of every training stage), each then also
    a class attribute of its name."""
    own = [(key, v) for key, v in vars(cls).items() if isinstance(v, Output)]
    listed = vars(cls).get("outputs")
    if own and listed is not None:
        raise TypeError(f"{cls.__name__}: declare outputs as Output attributes or in `outputs`, not both")
    for key, out in own:
        if key != out.name:
            raise TypeError(f"{cls.__name__}.{key}: the attribute holds output '{out.name}'; name them alike")
    outs = [out for _, out in own] if own else list(listed if listed is not None else cls.outputs)
    name = getattr(cls, "name", None)
    bound = tuple(replace(out, stage=name) for out in outs)
    for out in bound:
        taken = getattr(cls, out.name, None)
        if taken is not None and not isinstance(taken, Output):
            raise TypeError(f"{cls.__name__}: output '{out.name}' would hide its attribute {out.name}; rename it")
        setattr(cls, out.name, out)
    cls.outputs = bound


def register(cls: type[Stage]) -> type[Stage]:
    global _ordered
    if not getattr(cls, "name", None):
        raise TypeError(f"{cls.__name__} has no stage name")
    if any(out.stage != cls.name for out in cls.outputs):  # a name set after the class was made
        _bind_outputs(cls)
    _REGISTRY[cls.name] = cls
    # A stage class made elsewhere (the training methods') ranks as the built-in module that made it.
    _ORIGIN[cls.name] = cls.__module__ if cls.__module__ in STAGE_MODULES else _importing or cls.__module__
    _ordered = None
    return cls


def _load_builtin() -> None:
    global _loaded, _importing
    if not _loaded:
        _loaded = True
        for module in STAGE_MODULES:
            _importing = module
            try:
                importlib.import_module(module)
            finally:
                _importing = None


def _rank() -> dict[str, int]:
    """Each registered stage's place among ties: built-in ones in STAGE_MODULES order, then plugins as they
    registered (registration order alone would depend on which module some caller happened to import first)."""
    modules = {module: i for i, module in enumerate(STAGE_MODULES)}
    names = sorted(_REGISTRY, key=lambda n: modules.get(_ORIGIN.get(n, ""), len(modules)))  # stable
    return {n: i for i, n in enumerate(names)}


def _order(names, before: Callable[[str], tuple[str, ...]]) -> list[str]:
    """``names`` with every stage after those of ``before(name)`` among them, ties by :func:`_rank`."""
    rank = _rank()
    names = set(names)
    waits = {n: {b for b in before(n) if b in names and b != n} for n in names}
    ready = [(rank[n], n) for n in names if not waits[n]]
    heapq.heapify(ready)
    out: list[str] = []
    while ready:
        _, n = heapq.heappop(ready)
        out.append(n)
        for m in names:
            if n in waits[m]:
                waits[m].discard(n)
                if not waits[m]:
                    heapq.heappush(ready, (rank[m], m))
    if len(out) < len(names):
        stuck = sorted(set(names) - set(out), key=rank.get)
        raise ConfigError([f"stages: {', '.join(stuck)} read each other in a cycle; no order runs them"])
    return out


def registry() -> dict[str, type[Stage]]:
    """The registered stages in chain order (see :func:`chain`)."""
    global _ordered
    _load_builtin()
    if _ordered is None:
        _ordered = dict(_REGISTRY)  # what a stage's after() sees of the registry while the order is derived
        try:
            stages = {n: cls() for n, cls in _REGISTRY.items()}
            _ordered = {n: _REGISTRY[n] for n in _order(stages, lambda n: stages[n].after())}
        except BaseException:
            _ordered = None
            raise
    return _ordered


def _needs(stage: Stage, cfg: DictConfig) -> tuple[str, ...]:
    """The stages this run of ``stage`` reads (``upstream(cfg)``); ``requires`` where the config is too broken to
    say (the config check that follows names its problems)."""
    try:
        return tuple(stage.upstream(cfg))
    except (PipelineError, OmegaConfBaseException, AttributeError, KeyError, TypeError, ValueError):
        return stage.requires


def chain(cfg: DictConfig | None = None) -> list[str]:
    """The stages in chain order; with a config, what ``stage=all`` runs.

    Without a config: every registered stage, each after the stages it may read (:meth:`Stage.after`), ties
    in ``STAGE_MODULES`` order, plugins after the built-in ones in registration order. With one: the
    targets (``cfg.stages``; null: every registered stage) and every stage they need (``upstream(cfg)``,
    transitively), in that order, each also after the stages its config makes it read. An ``optional``
    stage runs only when it is a target or needed by one.
    """
    stages = registry()
    if cfg is None:
        return list(stages)
    given = cfg.get("stages")
    if given is not None and len(given) == 0:  # not null: `or` would make an empty list the whole chain
        raise ConfigError(["stages=[]: expected a non-empty list of stage names or null (every stage)"])
    targets = [str(s) for s in (stages if given is None else given)]
    unknown = [n for n in targets if n not in stages]
    if unknown:
        raise ConfigError([f"stages: unknown stage(s) {', '.join(unknown)}; registered: {', '.join(stages)}"])
    made: dict[str, Stage] = {}
    todo = [(name, None) for name in targets]
    while todo:
        name, reader = todo.pop()
        if name in made:
            continue
        if name not in stages:
            raise ConfigError([f"stage '{reader}' reads unknown stage '{name}'; registered: {', '.join(stages)}"])
        made[name] = stages[name]()
        todo += [(up, name) for up in _needs(made[name], cfg)]
    return _order(made, lambda n: (*made[n].after(), *_needs(made[n], cfg)))


def _reads(name: str, cfg: DictConfig, stages: dict[str, type[Stage]]) -> set[str]:
    """Every stage ``name`` reads in this run, directly or through others (its needs and its optional stages)."""
    seen: set[str] = set()
    todo = [name]
    while todo:
        stage = stages[todo.pop()]()
        for up in (*_needs(stage, cfg), *stage.optional):
            if up in stages and up not in seen and up != name:
                seen.add(up)
                todo.append(up)
    return seen


def related(name: str, cfg: DictConfig) -> tuple[list[str], list[str]]:
    """The stages ``name`` reads in this run (upstream), and those that read it (downstream), in chain order.

    The run-level lock's question (pipeline.runner): while one of them runs, ``name`` must not start, or one would
    read what the other is rewriting (``force=true`` of sample_problems wiped the solutions solve was writing).
    """
    stages = registry()
    up = _reads(name, cfg, stages)
    down = {other for other in stages if other != name and name in _reads(other, cfg, stages)}
    return [n for n in stages if n in up], [n for n in stages if n in down]


def unregister(name: str) -> None:
    """Remove a stage (for tests that register their own)."""
    global _ordered
    _REGISTRY.pop(name, None)
    _ORIGIN.pop(name, None)
    _ordered = None
