"""Task families: a folder under ``domains/`` named in ``families=[...]``, or any path to one.

A folder holds ``domain.pddl``, ``description.md``, example problems under
``problems/``, optional ``demos.jsonl`` and an optional ``family.yaml``::

    kind: pddl             # the task kind (pipeline.kinds); default pddl
    family_split: seen     # seen (train and eval) or unseen (eval only); default seen
    generator: pipeline.generators.blocksworld:generate   # "module:function"; default: the generic sampler
    labeler: bw-optimal    # optional planner mode that labels optimal lengths; default sample.labeler
    sizes: {min: 3, max: 30}      # range of the size knob (objects, blocks, ...); required with a generator
    task_types: [stack, unstack, reorder]
    vocabulary: {objects: [...], furniture: [...]}   # names the generator may use
    generator_args: {goal_moves: {share: 0.5, max: 10}}   # the generator's own settings (its module's check_args)
    length: {max: 60}             # optional: drop problems whose optimal length exceeds this

Only ``domain.pddl``, ``description.md`` and one example problem are required.

Obfuscated twins (PlanBench's Mystery Blocksworld): ``<family>@<style>`` or ``<family>@<style>-<seed>``
(``bw_classic@mystery``, ``bw_classic@random-3``; styles ``mystery`` and ``random``, seed 0 when none is
given) is the family with every name renamed by :class:`pipeline.pddl.obfuscate.ObfuscationMap`: its
domain, its example problems and every draft of its generator are mapped, its description is made from the
mapped domain (the base's description.md names what things are, so it is not kept), and it is always
``unseen`` (evaluation only). The twin is written once, as an ordinary family folder named like the family
(``bw_classic@mystery``), under the user's cache (``$XDG_CACHE_HOME`` or ``~/.cache``, else the temporary
folder): ``plan2evolve/families/<hash of the base's path and files, style and seed>/<name>/``, with
``obfuscation.yaml`` saying what it is the twin of; stages key it by that name like any family.
"""

from __future__ import annotations

import importlib
import importlib.util
import inspect
import os
import re
import tempfile
from collections.abc import Callable
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from typing import Any

import yaml

from pipeline import signals
from pipeline.errors import InputFileError, PipelineError
from pipeline.yamlfile import read_yaml

REPO_ROOT = Path(__file__).resolve().parents[1]
DOMAINS_DIR = REPO_ROOT / "domains"


def resolve_family(name: str) -> Path:
    """The folder of a family (an obfuscated twin's is written on first use); raises FileNotFoundError naming
    both places looked at."""
    as_path = Path(name).expanduser()
    if as_path.is_dir():
        return as_path.resolve()
    # A bundled family is a folder directly under domains/: "bw_classic/.." is domains/ itself, not a family
    # named "..", and "../x" is no bundled family.
    bundled = (DOMAINS_DIR / name).resolve()
    if bundled.is_dir() and bundled.parent == DOMAINS_DIR.resolve():
        return bundled
    twin = twin_spec(name)
    if twin is not None:
        return materialize_twin(*twin)
    raise FileNotFoundError(f"family '{name}' is neither a folder under {DOMAINS_DIR} nor a path to a folder")


def family_name(name: str) -> str:
    """The family's short name: its folder's name."""
    return resolve_family(name).name


def bundled_families() -> list[str]:
    return sorted(p.name for p in DOMAINS_DIR.iterdir() if p.is_dir()) if DOMAINS_DIR.is_dir() else []


@dataclass
class Family:
    name: str
    path: Path
    kind: str = "pddl"
    family_split: str = "seen"  # seen | unseen
    generator: str | None = None
    labeler: str | None = None
    sizes: dict[str, int] | None = None
    task_types: list[str] = field(default_factory=list)
    vocabulary: dict[str, list[str]] = field(default_factory=dict)
    # The generator's own settings, read by it from the family; its module's check_args(args) says what is
    # wrong with them, and they are part of every draw's cache key (pipeline.sampling.draws).
    generator_args: dict[str, Any] = field(default_factory=dict)
    length: dict[str, Any] = field(default_factory=dict)

    @property
    def seed_name(self) -> str:
        """The name its draws are seeded by: its own (an obfuscated twin uses its base's)."""
        return self.name

    @property
    def domain_file(self) -> Path:
        return self.path / "domain.pddl"

    @property
    def description_file(self) -> Path:
        return self.path / "description.md"

    @property
    def example_problems(self) -> list[Path]:
        folder = self.path / "problems"
        return sorted(folder.glob("*.pddl")) if folder.is_dir() else []

    @property
    def demos_file(self) -> Path:
        return self.path / "demos.jsonl"

    @property
    def unseen(self) -> bool:
        return self.family_split == "unseen"

    def size_range(self, default: tuple[int, int]) -> tuple[int, int]:
        """The size knob's range: family.yaml's ``sizes``, else ``default`` (the config's, for the generic sampler)."""
        if not self.sizes:
            return int(default[0]), int(default[1])
        return int(self.sizes.get("min", default[0])), int(self.sizes.get("max", default[1]))

    def generator_fn(self) -> Callable | None:
        """The family's problem generator ("module:function"), or None for the generic sampler."""
        if not self.generator:
            return None
        return load_generator(self.generator, self.path / "family.yaml")


def load_generator(spec: str, where: Path | str) -> Callable:
    """The function a ``module:function`` spec names (``generate`` when only the module is given); InputFileError
    naming ``where`` (the family.yaml that names it) when it cannot be loaded."""
    module, _, attr = spec.partition(":")
    try:
        return getattr(importlib.import_module(module), attr or "generate")
    except (ImportError, AttributeError) as exc:
        raise InputFileError(f"{where}: generator '{spec}' cannot be loaded: {exc}") from None
    except (SystemExit, KeyboardInterrupt) as exc:  # its module tried to end the process on import
        if signals.from_signal(exc):
            raise
        words = signals.exit_words(exc)
        raise InputFileError(f"{where}: generator '{spec}' cannot be loaded: importing it {words}") from None


# What the embodied kinds' generators import when they draw, and how to get it.
MINIGRID = ("minigrid", "pip install -e '.[grid]' (minigrid and gymnasium)")


def generator_problems(family: Family, default: str, needs: tuple[str, str] | None = None) -> list[str]:
    """What is wrong with loading a family's generator (family.yaml's, else ``default``), as messages.

    ``needs``: (module, how to install it) that the generator imports only when it draws (minigrid for the
    embodied kinds), so its absence would show only mid-draw as a ModuleNotFoundError: checked here first.
    """
    if needs is not None and importlib.util.find_spec(needs[0]) is None:
        return [f"family {family.name}: its generator needs the {needs[0]} package, which is not installed: {needs[1]}"]
    where = family.path / "family.yaml"
    spec = family.generator or default
    try:
        fn = load_generator(spec, where)
    except InputFileError as exc:
        return [str(exc)]
    try:  # every generator is called with four arguments: (rng or seed, size, task_type, family or vocabulary)
        inspect.signature(fn).bind(None, None, None, None)
    except TypeError:
        return [f"{where}: generator '{spec}' takes {_signature(fn)}; it is called with 4 arguments: {GENERATOR_CALL}"]
    except ValueError:  # a builtin without a signature to read: left to the draw
        pass
    known = getattr(fn, "task_types", None)
    unknown = [t for t in family.task_types if known is not None and t not in known]
    if unknown:
        return [f"{where}: task_types: {', '.join(unknown)} not drawn by '{spec}' (it draws {', '.join(known)})"]
    return []


GENERATOR_CALL = "(rng or seed, size, task_type, family or vocabulary)"


def _signature(fn: Callable) -> str:
    try:
        return str(inspect.signature(fn))
    except (TypeError, ValueError):
        return "other arguments"


def load_family(name: str, require_domain: bool = True) -> Family:
    """Read a family folder and check it has what sampling, solving and evaluation need."""
    try:
        path = resolve_family(name)
    except FileNotFoundError as exc:
        raise InputFileError(str(exc)) from None
    if (path / TWIN_FILE).exists():
        return _load_twin(path)
    spec: dict[str, Any] = {}
    yaml_file = path / "family.yaml"
    if yaml_file.exists():
        spec = _read_spec(yaml_file)
    spec.pop("description", None)
    family = Family(name=path.name, path=path, **spec)
    if family.generator and not (family.sizes and "min" in family.sizes and "max" in family.sizes):
        raise InputFileError(f"{yaml_file}: a family with a generator gives its size range: sizes: {{min: N, max: M}}")
    from pipeline.kinds import kind

    missing = kind(family.kind).required_files(family)
    if not require_domain:  # the domain is to be generated (gen_domains.source=llm)
        missing = [m for m in missing if not m.startswith("domain.pddl")]
    if missing:
        raise InputFileError(f"family folder {path} is missing: " + "; ".join(missing))
    return family


def _read_spec(yaml_file: Path) -> dict[str, Any]:
    """family.yaml's keys, checked against :class:`pipeline.schema.family.FamilyFile`; InputFileError naming
    ``FILE:LINE`` and the key of each problem (on one line) before any of it is used."""
    from pipeline.schema.family import family_file_problems

    spec, lines = read_yaml(yaml_file)
    if spec is None:
        return {}
    if not isinstance(spec, dict):
        raise InputFileError(f"{yaml_file}: expected a mapping of keys such as family_split, sizes, vocabulary")
    problems = family_file_problems(spec)
    if problems:
        raise InputFileError("; ".join(f"{yaml_file}{_line_of(p, lines)}: {p}" for p in problems))
    return spec


def _line_of(problem: str, lines: dict[str, int]) -> str:
    """``:LINE`` of the key a schema problem names (``sizes.min=-3: ...``), or of its nearest parent given."""
    key = re.split(r"[=:]", problem, maxsplit=1)[0]
    while key:
        if key in lines:
            return f":{lines[key]}"
        key = re.sub(r"(\.[^.\[]*|\[\d+\])$", "", key)  # its parent: sizes.min -> sizes, x[0] -> x
    return ""


# ---- obfuscated twins -------------------------------------------------------------------------------
TWIN_FILE = "obfuscation.yaml"  # in a twin's folder: {base, style, seed}; what makes a folder a twin
TWIN_FORMAT = 1  # part of a twin folder's hash: bump it when what is written there changes
TWIN_SYNTAX = "<family>@<style> or <family>@<style>-<seed> (style mystery or random, seed a whole number)"


def twin_spec(name: str) -> tuple[str, str, int, str] | None:
    """``<base>@<style>[-<seed>]`` as (base, style, seed, twin name); None for a name without '@'.

    The twin's name is the base folder's name with the suffix as given (``-0`` kept when written).
    Raises FileNotFoundError (what resolve_family's callers catch) for an unknown style or a bad seed.
    """
    from pipeline.pddl.obfuscate import STYLES

    base, sep, suffix = str(name).rpartition("@")
    if not sep or not base:
        return None
    style, dash, seed = suffix.partition("-")
    if style not in STYLES or (dash and not seed.isdigit()):
        raise FileNotFoundError(f"family '{name}': an obfuscated family is written {TWIN_SYNTAX}")
    return base, style, int(seed or 0), f"{Path(base).name}@{suffix}"


def twin_root() -> Path:
    """Where twins are written: the user's cache, else (not writable) the temporary folder."""
    cache = Path(os.environ.get("XDG_CACHE_HOME") or Path("~/.cache").expanduser())
    for root in (
        cache / "plan2evolve" / "families",
        Path(tempfile.gettempdir()) / f"plan2evolve-{os.getuid()}" / "families",
    ):
        try:
            root.mkdir(parents=True, exist_ok=True)
        except OSError:
            continue
        if os.access(root, os.W_OK | os.X_OK):
            return root
    raise FileNotFoundError(f"no writable folder for obfuscated families (tried {cache} and the temporary folder)")


def materialize_twin(base_ref: str, style: str, seed: int, name: str) -> Path:
    """The twin's folder, written (atomically, file by file, ``obfuscation.yaml`` last) unless it is there.

    Its path is fixed by the base's path and files, the style and the seed, so every process finds the same
    folder and a changed base gets a new one.
    """
    from pipeline.io import atomic_write_text, content_hash
    from pipeline.pddl.obfuscate import ObfuscationMap, describe

    try:
        base = load_family(base_ref)
    except InputFileError as exc:
        raise FileNotFoundError(f"family '{name}': its base family: {exc}") from None
    if base.kind != "pddl":
        raise FileNotFoundError(f"family '{name}': only PDDL families have obfuscated twins (kind {base.kind})")
    if not base.generator:
        # The generic sampler (pipeline.sampling.draws.generic_draft) names its problems after the family,
        # and '@' is no PDDL name: its twin's every draw would fail to parse. Refused here, said plainly.
        raise FileNotFoundError(
            f"family '{name}': obfuscated twins are made of families with a generator "
            f"(family.yaml generator:); {base.path} has none"
        )
    domain = base.domain_file.read_text(encoding="utf-8")
    examples = [p.read_text(encoding="utf-8") for p in base.example_problems]
    # The base's path too: obfuscation.yaml names it, so two checkouts sharing a cache keep their own twins.
    key = content_hash(("twin", TWIN_FORMAT, str(base.path), style, seed, domain, examples))
    folder = twin_root() / key / name
    if (folder / TWIN_FILE).exists():
        return folder
    try:
        omap = ObfuscationMap.for_domain(domain, style, seed, str(base.domain_file))
        mapped = omap.text(domain).strip() + "\n"
        atomic_write_text(folder / "domain.pddl", mapped)
        atomic_write_text(folder / "description.md", describe(mapped, str(folder / "domain.pddl")))
        for i, text in enumerate(examples):  # numbered: the base's file names may say what they are
            atomic_write_text(folder / "problems" / f"example-{i + 1:02d}.pddl", omap.text(text).strip() + "\n")
    except PipelineError as exc:
        raise FileNotFoundError(f"family '{name}': cannot obfuscate {base.domain_file}: {exc}") from None
    spec = {"base": str(base.path), "style": style, "seed": seed}
    atomic_write_text(folder / TWIN_FILE, yaml.safe_dump(spec, sort_keys=False))
    return folder


def _twin_labeler(labeler: str | None) -> str | None:
    """The base's labeller, unless it reads the domain's names (bw-optimal): then sample.labeler's."""
    from pipeline.planners import MODES

    mode = MODES.get(labeler) if labeler else None
    return None if mode is None or mode.backend == "blocksworld" else labeler


@dataclass
class ObfuscatedFamily(Family):
    """A base family with every name renamed (see the module doc): its files are the twin's folder's; its
    generator is the base's, each draft mapped."""

    base: Family | None = None
    style: str = "mystery"
    seed: int = 0

    @property
    def seed_name(self) -> str:
        # The base's: the twin draws the base's problems, renamed, so the two are paired problem by problem.
        return self.base.seed_name if self.base is not None else self.name

    @cached_property
    def obfuscation(self):
        from pipeline.pddl.obfuscate import ObfuscationMap

        domain = self.base.domain_file.read_text(encoding="utf-8")
        return ObfuscationMap.for_domain(domain, self.style, self.seed, str(self.base.domain_file))

    def generator_fn(self) -> Callable | None:
        gen = self.base.generator_fn()  # a twin's base has one (materialize_twin)

        def generate(rng, size: int, task_type: str, family: Family):
            return self.obfuscation.draft(gen(rng, size, task_type, self.base))

        return generate


def _load_twin(path: Path) -> ObfuscatedFamily:
    file = path / TWIN_FILE
    try:
        spec = yaml.safe_load(file.read_text(encoding="utf-8")) or {}
        base_ref, style, seed = str(spec["base"]), str(spec["style"]), int(spec["seed"])
    except (yaml.YAMLError, KeyError, TypeError, ValueError) as exc:
        raise InputFileError(f"{file}: expected base, style and seed of an obfuscated family ({exc})") from None
    base = load_family(base_ref)
    return ObfuscatedFamily(
        name=path.name,
        path=path,
        kind=base.kind,
        family_split="unseen",
        generator=base.generator,
        labeler=_twin_labeler(base.labeler),
        sizes=base.sizes,
        task_types=list(base.task_types),
        length=dict(base.length),
        base=base,
        style=style,
        seed=seed,
    )


def family_problems(names: list[str]) -> list[str]:
    """Every problem of a run's ``families`` list on disk: a name that resolves to no family folder, and two
    names with the same folder name (stages key a family by it: its domain file, its problems would merge)."""
    problems: list[str] = []
    by_folder: dict[str, list[str]] = {}  # folder name -> the names given for it
    for i, name in enumerate(names):
        try:
            by_folder.setdefault(resolve_family(name).name, []).append(name)  # family_name(), resolving once
        except FileNotFoundError as exc:
            problems.append(f"families[{i}]={name!r}: {exc}")
    if problems:
        return problems
    clashes = [f"{', '.join(given)} (both '{folder}')" for folder, given in by_folder.items() if len(given) > 1]
    return [f"families={names!r}: two families with the same folder name: {'; '.join(clashes)}"] if clashes else []
