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
    length: {max: 60}             # optional: drop problems whose optimal length exceeds this

Only ``domain.pddl``, ``description.md`` and one example problem are required.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from pipeline.errors import InputFileError

REPO_ROOT = Path(__file__).resolve().parents[1]
DOMAINS_DIR = REPO_ROOT / "domains"

FAMILY_KEYS = {"kind", "family_split", "generator", "labeler", "sizes", "task_types", "vocabulary", "length",
               "description"}  # fmt: skip


def resolve_family(name: str) -> Path:
    """The folder of a family; raises FileNotFoundError naming both places looked at."""
    as_path = Path(name).expanduser()
    if as_path.is_dir():
        return as_path.resolve()
    bundled = DOMAINS_DIR / name
    if bundled.is_dir():
        return bundled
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
    length: dict[str, Any] = field(default_factory=dict)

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
        module, _, attr = self.generator.partition(":")
        try:
            return getattr(importlib.import_module(module), attr or "generate")
        except (ImportError, AttributeError) as exc:
            raise InputFileError(f"{self.path / 'family.yaml'}: generator '{self.generator}' cannot be loaded: {exc}") from None


def load_family(name: str, require_domain: bool = True) -> Family:
    """Read a family folder and check it has what sampling, solving and evaluation need."""
    try:
        path = resolve_family(name)
    except FileNotFoundError as exc:
        raise InputFileError(str(exc)) from None
    spec: dict[str, Any] = {}
    yaml_file = path / "family.yaml"
    if yaml_file.exists():
        try:
            spec = yaml.safe_load(yaml_file.read_text()) or {}
        except yaml.YAMLError as exc:
            mark = getattr(exc, "problem_mark", None)
            where = f":{mark.line + 1}:{mark.column + 1}" if mark else ""
            raise InputFileError(f"{yaml_file}{where}: not valid YAML ({getattr(exc, 'problem', exc)})") from None
        if not isinstance(spec, dict):
            raise InputFileError(f"{yaml_file}: expected a mapping of keys such as split, sizes, vocabulary")
        unknown = sorted(set(spec) - FAMILY_KEYS)
        if unknown:
            raise InputFileError(f"{yaml_file}: unknown key(s) {', '.join(unknown)}; known: {', '.join(sorted(FAMILY_KEYS))}")
    spec.pop("description", None)
    family = Family(name=path.name, path=path, **spec)
    if family.family_split not in ("seen", "unseen"):
        raise InputFileError(f"{yaml_file}: family_split must be 'seen' or 'unseen', got {family.family_split!r}")
    if family.generator and not (family.sizes and "min" in family.sizes and "max" in family.sizes):
        raise InputFileError(f"{yaml_file}: a family with a generator gives its size range: sizes: {{min: N, max: M}}")
    from pipeline.kinds import kind

    missing = kind(family.kind).required_files(family)
    if not require_domain:  # the domain is to be generated (gen_domains.source=llm)
        missing = [m for m in missing if not m.startswith("domain.pddl")]
    if missing:
        raise InputFileError(f"family folder {path} is missing: " + "; ".join(missing))
    return family
