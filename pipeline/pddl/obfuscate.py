"""Obfuscated twins of a PDDL domain: every name renamed, consistently and invertibly (PlanBench's Mystery BW).

PlanBench's Mystery Blocksworld keeps a domain's structure and replaces its names with meaningless words;
models that plan well in the original do much worse there, which measures how much they lean on the names.
:class:`ObfuscationMap` is such a renaming, built from a domain's text, a style and a seed:

- ``mystery``: the domain's own names (its domain name, types, predicates, actions, constants) become
  words of :data:`MYSTERY_WORDS`, shuffled by the seed;
- ``random``: they become random lower-case strings drawn from the seed.

Every other name (a problem's objects and name) goes through a seeded substitution cipher, letter for
letter and digit for digit, behind the prefix ``o-``: so names the domain never saw (a generator's objects)
map the same way in every problem, without a table; ``?variables`` go through the cipher alone. Both parts are
injective and their images are disjoint (domain images have no ``-``; cipher images all start ``o-``), so
the whole map is one-to-one on names; :meth:`ObfuscationMap.inverse` maps back, and a name no original name
maps to comes back as ``!name``, which is no PDDL name (a plan holding it is invalid, as it should be).

PDDL keywords (``:action``, ``:strips``, ...), the reserved words (``and``, ``not``, ``either``, ``object``,
``define`` ...) and numbers are never renamed. Names are lower-cased (PDDL is case-insensitive and the
parser lower-cases them); comments are dropped, since they usually say what the names mean.
"""

from __future__ import annotations

import random
import re
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field, replace
from functools import cached_property
from typing import Any

from pipeline.errors import PipelineError
from pipeline.pddl.ground import Atom
from pipeline.pddl.parse import domain_name_of, parse_domain, strip_comments

STYLES = ("mystery", "random")

# Words that are PDDL syntax, or names the parser gives a meaning: never renamed, and never an image.
# Word tables, kept compact by hand: the formatter would put each word on a line of its own.
# fmt: off
RESERVED = frozenset({
    "define", "domain", "problem", "and", "or", "not", "imply", "exists", "forall", "when", "either", "object",
    "number", "at", "over", "start", "end", "all", "always", "sometime", "within", "preference", "minimize",
    "maximize", "increase", "decrease", "assign", "scale-up", "scale-down", "total-time", "total-cost", "-", "=",
})

# Meaningless English words for ``mystery`` (PlanBench's own among them: province, planet, harmony, pain,
# craves, attack, succumb, overcome, feast). None is a PDDL word, none holds '-', none names a thing the
# bundled domains are about.
MYSTERY_WORDS = (
    "province", "planet", "harmony", "pain", "craves", "attack", "succumb", "overcome", "feast", "whisper",
    "lantern", "orbit", "velvet", "meadow", "quiver", "saga", "ember", "nectar", "riddle", "tundra", "glimmer",
    "fathom", "marble", "pulse", "tango", "hollow", "zenith", "quarry", "sorrow", "breeze", "cobalt", "dune",
    "echo", "fable", "garnet", "haven", "ivory", "jubilee", "karma", "lagoon", "mirage", "nimbus", "oracle",
    "paragon", "quartz", "raven", "sable", "tempest", "umbra", "vortex", "willow", "xenon", "yonder", "zephyr",
    "amber", "basil", "canyon", "dwell", "elixir", "fjord", "gossamer", "halcyon", "indigo", "jasper", "kindle",
    "lullaby", "mosaic", "nebula", "opal", "pinnacle", "quench", "rustle", "solace", "thistle", "unfurl",
    "verdant", "wander", "yearn", "zest", "anthem", "bramble", "cascade", "dapple", "eclipse", "flicker",
    "grotto", "hearth", "inkling", "jostle", "knoll", "lilt", "murmur", "nuance", "obelisk", "pebble", "quill",
    "ripple", "sonnet", "trellis", "upsurge", "vesper", "wistful", "yarrow", "zircon", "alcove", "bellow",
    "cinder", "dither", "ferment", "gallant", "hinder", "illume", "jargon", "kestrel", "languish", "mingle",
    "nestle", "oblige", "parley", "quibble", "ravish", "saunter", "tarry", "usher", "vex", "wane", "yodel",
    "zealot", "arbor", "bask", "chide", "dally", "enthrall", "falter", "glean", "hover", "imbue", "jest",
    "kudos", "loiter", "muse", "nudge", "ogle", "ponder", "quell", "revel", "scoff", "thrive", "uproot", "vouch",
    "waft", "yawn", "zigzag", "auburn", "brine", "clover", "drizzle", "fennel", "ginger", "heron", "iris",
    "juniper", "lichen", "mantle", "nutmeg", "olive", "plume", "quince", "russet", "saffron", "tansy", "umber",
    "vellum", "wicker", "yew", "zinnia",
)
# fmt: on

OBJECT_PREFIX = "o-"  # what every cipher image starts with; no domain image holds '-'
UNMAPPED = "!"  # the inverse's mark on a name that no original name maps to
_LETTERS = "abcdefghijklmnopqrstuvwxyz"
_DIGITS = "0123456789"
_CIPHER_SPAN = 32  # positions with their own substitution; later ones reuse them cyclically
_TOKEN = re.compile(r"[^\s()]+")
_COMMENT = re.compile(r";[^\n]*")


class ObfuscationError(PipelineError, ValueError):
    """A renaming that cannot be made (an unknown style, a domain outside the PDDL fragment)."""


def _is_name(token: str) -> bool:
    """A token the map renames: a PDDL name (letter first), not a keyword (':...') nor a reserved word."""
    return bool(token) and token[0].isalpha() and token not in RESERVED


def domain_names(domain_text: str) -> list[str]:
    """The domain's own names, sorted: its name, types, predicates, actions and constants (every name token
    outside comments that is not a keyword, a reserved word, a number or a ``?variable``)."""
    return sorted(
        {t for t in (m.group(0).lower() for m in _TOKEN.finditer(strip_comments(domain_text))) if _is_name(t)}
    )


def _images(style: str, count: int, rng: random.Random) -> list[str]:
    if style == "mystery":
        words = list(MYSTERY_WORDS)
        rng.shuffle(words)
        # More names than words: the words again with a number (feast2), still distinct and hyphen-free.
        return [words[i % len(words)] + (str(i // len(words) + 1) if i >= len(words) else "") for i in range(count)]
    out: list[str] = []
    seen: set[str] = set()
    while len(out) < count:
        word = "".join(rng.choice(_LETTERS) for _ in range(7))
        if word not in seen and word not in RESERVED:
            seen.add(word)
            out.append(word)
    return out


def _permutations(rng: random.Random) -> tuple[tuple[str, str], ...]:
    """Per position, a shuffled copy of the letters and of the digits (the cipher's substitution there)."""
    out = []
    for _ in range(_CIPHER_SPAN):
        letters, digits = list(_LETTERS), list(_DIGITS)
        rng.shuffle(letters)
        rng.shuffle(digits)
        out.append(("".join(letters), "".join(digits)))
    return tuple(out)


@dataclass(frozen=True)
class ObfuscationMap:
    """A one-to-one renaming of PDDL names; map texts, atoms, plans and drafts with it (see the module doc).

    Build with :meth:`for_domain`; ``inverse()`` is the map back.
    """

    style: str
    seed: int
    symbols: Mapping[str, str]  # the domain's own names -> their images
    cipher: tuple[tuple[str, str], ...] = field(repr=False)
    inverted: bool = False

    @classmethod
    def for_domain(cls, domain_text: str, style: str = "mystery", seed: int = 0, domain_file: str = "domain.pddl"):
        """The map of a domain: ``style`` (mystery | random) and ``seed`` fix every image."""
        if style not in STYLES:
            raise ObfuscationError(f"obfuscation style {style!r} is not one of {', '.join(STYLES)}")
        parse_domain(domain_text, domain_file)  # only domains of the fragment: their twins parse alike
        names = domain_names(domain_text)
        rng = random.Random(f"obfuscate/{style}/{int(seed)}")
        symbols = dict(zip(names, _images(style, len(names), rng), strict=True))
        return cls(style, int(seed), symbols, _permutations(rng))

    def inverse(self) -> ObfuscationMap:
        return replace(self, inverted=not self.inverted)

    @cached_property
    def _back(self) -> dict[str, str]:
        return {v: k for k, v in self.symbols.items()}

    # ---- names --------------------------------------------------------------------------------------
    def _encode(self, text: str, back: bool) -> str:
        out = []
        for i, c in enumerate(text):
            letters, digits = self.cipher[i % _CIPHER_SPAN]
            if c in _LETTERS:
                out.append(_LETTERS[letters.index(c)] if back else letters[_LETTERS.index(c)])
            elif c in _DIGITS:
                out.append(_DIGITS[digits.index(c)] if back else digits[_DIGITS.index(c)])
            else:
                out.append(c)  # '-', '_' and anything else stay: a bijection per position all the same
        return "".join(out)

    def name(self, name: str) -> str:
        """The image of one name (a ``?variable`` keeps its '?'); keywords, reserved words and numbers stay."""
        n = name.lower()
        if n.startswith("?"):  # a variable: its own namespace, so the cipher alone (no prefix) keeps it apart
            return "?" + self._encode(n[1:], back=self.inverted)
        if not _is_name(n):
            return n
        if self.inverted:
            return self._unname(n)
        return self.symbols.get(n) or OBJECT_PREFIX + self._encode(n, back=False)

    def _unname(self, n: str) -> str:
        if n in self._back:
            return self._back[n]
        if n.startswith(OBJECT_PREFIX) and len(n) > len(OBJECT_PREFIX):
            original = self._encode(n[len(OBJECT_PREFIX) :], back=True)
            if _is_name(original) and original not in self.symbols:
                return original
        return UNMAPPED + n

    # ---- texts, atoms, plans -----------------------------------------------------------------------
    def text(self, pddl: str) -> str:
        """A domain, a problem, an atom or a plan step as text, every name mapped and comments dropped."""
        return _TOKEN.sub(lambda m: self.name(m.group(0)), _COMMENT.sub("", pddl))

    def atom(self, atom: Atom) -> Atom:
        pred, args = atom
        return self.name(pred), tuple(self.name(a) for a in args)

    def atoms(self, atoms: Iterable[Atom]) -> list[Atom]:
        return [self.atom(a) for a in atoms]

    def plan(self, steps: Iterable[str]) -> list[str]:
        """A plan as ``(action arg ...)`` strings (the records' format)."""
        return [self.text(s) for s in steps]

    def objects(self, objects: Mapping[str, str]) -> dict[str, str]:
        """An objects-to-types mapping."""
        return {self.name(o): self.name(t) for o, t in objects.items()}

    def value(self, value: Any) -> Any:
        """Any nesting of lists, tuples and dicts: strings mapped as text (dict keys kept), numbers kept.
        For a draft's ``meta``, whose towers and certified plans name objects and actions."""
        if isinstance(value, str):
            return self.text(value)
        if isinstance(value, dict):
            return {k: self.value(v) for k, v in value.items()}
        if isinstance(value, (list, tuple)):
            return type(value)(self.value(v) for v in value)
        return value

    def draft(self, draft):
        """A generator's :class:`~pipeline.generators.Draft` for the twin: its text, objects, atoms, target
        and meta mapped (task type and size kept)."""

        def opt(atoms):
            return None if atoms is None else self.atoms(atoms)

        return replace(
            draft,
            problem=self.text(draft.problem),
            meta=self.value(draft.meta),
            objects=None if draft.objects is None else self.objects(draft.objects),
            init=opt(draft.init),
            goal_pos=opt(draft.goal_pos),
            goal_neg=self.atoms(draft.goal_neg),
            target=opt(draft.target),
        )


def describe(domain_text: str, domain_file: str = "domain.pddl") -> str:
    """A description of a (mapped) domain made from its text alone: its predicates and its actions with
    their parameters, preconditions and effects, in the domain's own (meaningless) names.

    The base family's description.md names what things are, so the twin cannot keep it; this one says only
    what the PDDL says, as PlanBench's Mystery prompts do.
    """
    from pipeline.cot.prompt import problem_prompt
    from pipeline.pddl.parse import domain_task

    task = domain_task(domain_text, domain_file)
    shown = problem_prompt(domain_text, task)
    name = domain_name_of(domain_text)
    return (
        f"# {name}\n\nA planning domain whose names carry no meaning: every predicate, action, type and object "
        "was renamed. What the actions do is given by their preconditions and effects alone.\n\n"
        f"Predicates: {shown.predicates}\n\nActions:\n{shown.actions}\n"
    )
