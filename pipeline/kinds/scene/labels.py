"""Room labels (OrionNav §IV-A3): the LLM's prompt and its answer's reader, a rule-based prior, the truth.

The paper gives the LLM "the labels of all objects present in each area cluster ... along with a
curated list of candidate room labels and general guidelines"; :func:`label_prompt` does that and
:func:`read_label` reads the one-line answer ``Label: <room type>`` strictly (a bad answer is an
error text, never an exception). :data:`ROOM_PRIOR` is how likely each class is in each room type,
derived from the vocabulary the houses are furnished from (:mod:`pipeline.worlds.vocabulary`);
:func:`prior_label` (naive Bayes over a region's classes) is the labeller's fallback and the baseline the
LLM is compared with.
"""

from __future__ import annotations

import math
import re
from collections import Counter

from pipeline.kinds.scene.rooms import Region, instance_room, true_room
from pipeline.worlds import vocabulary as vocab

FORMATS = ("paper", "compact")
PIECES_PER_ROOM = 3  # about how many furniture pieces a room holds: a small object's chances of a neighbour
SMOOTHING = 0.01  # additive smoothing of the naive Bayes likelihoods
NO_EVIDENCE = "corridor"  # the prior's label for an area with no telling object
# The reasons read_label gives, the first words of its error text (the planner counts errors by reason).
LABEL_ERRORS = ("empty answer", "no label", "two labels", "unknown label")


def _room_prior(how=None) -> dict[str, dict[str, float]]:
    """room type -> class -> probability, for the scene kind's houses (``how``: their
    :class:`~pipeline.worlds.houses.Furnishing`, scenarios.FURNISHING). Furniture by the type's ``rooms`` weights
    (unlisted pieces ``how.unlisted``, as the generator draws them); a small object by the furniture it stands
    ``near``, weighted by how likely that furniture is in the room, plus ``how.object_base``. Each kind is half of
    a room's distribution (a room holds both), so rows sum to 1. Keys, balls and boxes are spread over any room:
    they carry no evidence and are left out."""
    if how is None:
        from pipeline.kinds.scene.scenarios import FURNISHING as how
    out = {}
    for room in vocab.ROOM_TYPES:
        furniture = {f: info["rooms"].get(room, how.unlisted) for f, info in vocab.FURNITURE.items()}
        total_f = sum(furniture.values())
        p_furniture = {f: w / total_f for f, w in furniture.items()}
        objects = {
            o: how.object_base + PIECES_PER_ROOM * sum(p_furniture.get(f, 0.0) * w for f, w in info["near"].items())
            for o, info in vocab.SMALL_OBJECTS.items()
        }
        total_o = sum(objects.values())
        row = {f: 0.5 * p for f, p in p_furniture.items()}
        row.update({o: 0.5 * w / total_o for o, w in objects.items()})
        out[room] = row
    return out


ROOM_PRIOR: dict[str, dict[str, float]] = _room_prior()
_KNOWN = frozenset(c for row in ROOM_PRIOR.values() for c in row)


def _check_candidates(candidates) -> list[str]:
    if isinstance(candidates, str) or not candidates or not all(isinstance(c, str) for c in candidates):
        raise ValueError(f"candidate room labels: expected a non-empty list of room types, got {candidates!r}")
    unknown = [c for c in candidates if c not in ROOM_PRIOR]
    if unknown:
        raise ValueError(f"candidate room labels {unknown} unknown: expected some of {', '.join(vocab.ROOM_TYPES)}")
    return list(dict.fromkeys(candidates))


def _check_fmt(fmt: str) -> None:
    if fmt not in FORMATS:
        raise ValueError(f"fmt={fmt!r}: expected one of {', '.join(FORMATS)}")


def class_likelihood(cls: str, room: str) -> float:
    """P(class | room type) under :data:`ROOM_PRIOR`, smoothed; the same for every room for a class it lacks."""
    if room not in ROOM_PRIOR:
        raise ValueError(f"room type {room!r} unknown: expected one of {', '.join(vocab.ROOM_TYPES)}")
    return (ROOM_PRIOR[room].get(cls, 0.0) + SMOOTHING) / (1.0 + SMOOTHING * len(_KNOWN))


def prior_label(classes: list[str], candidates) -> str:
    """The naive Bayes room type of a region's object classes (one entry per instance): the candidate with
    the highest sum of log P(class | room) (uniform room prior; ties: the earlier candidate).

    With no class that carries evidence (no objects, or only keys, balls and boxes, spread over any room)
    every candidate ties: the answer is ``corridor`` when it is a candidate (the houses' corridors are the
    rooms that often have no furniture, their objects drawn next to nothing), else the first candidate."""
    candidates = _check_candidates(candidates)
    counts = Counter(c for c in classes if c in _KNOWN)
    if not counts:
        return NO_EVIDENCE if NO_EVIDENCE in candidates else candidates[0]
    scores = {r: sum(n * math.log(class_likelihood(c, r)) for c, n in counts.items()) for r in candidates}
    return max(candidates, key=lambda r: scores[r])  # max keeps the first of equal scores


# ---- the LLM labeller -------------------------------------------------------------------------------------
_GUIDELINES = (
    "Choose exactly one label from the candidate list: the room type these objects are most typical of.",
    "Judge the objects together, not one by one: a bed with pillows is a bedroom even if a book lies there.",
    "Large furniture (bed, counter, bathtub, desk, sofa) says more about a room than small objects do.",
    "A corridor holds few objects, mostly shelves and wardrobes.",
    "Label rooms the same way across the whole floor: write the label exactly as it is in the list.",
)
COMPACT_SYSTEM = "Label the room from its objects. Answer: Label: <room>"


def _object_list(classes: list[str]) -> str:
    counts = Counter(classes)
    return ", ".join(c if n == 1 else f"{c} ({n})" for c, n in sorted(counts.items())) or "none"


def label_prompt(classes: list[str], candidates, fmt: str = "paper") -> list[dict]:
    """System and user messages asking for the room label of one area: its objects' labels (one entry per
    instance) and the candidate room labels; the answer is one line ``Label: <room type>``."""
    _check_fmt(fmt)
    candidates = _check_candidates(candidates)
    if fmt == "compact":
        user = f"objects {_object_list(classes)}\nrooms {', '.join(candidates)}"
        return [{"role": "system", "content": COMPACT_SYSTEM}, {"role": "user", "content": user}]
    system = "\n".join(
        [
            "You label the rooms of a robot's map of an indoor floor. The map's objects were clustered into areas;",
            "you are given the labels of the objects in one area and a list of candidate room labels.",
            "Guidelines:",
            *(f"- {g}" for g in _GUIDELINES),
            "Answer with one line: Label: <room label>",
        ]
    )
    user = f"Objects in this area: {_object_list(classes)}.\nCandidate room labels: {', '.join(candidates)}."
    return [{"role": "system", "content": system}, {"role": "user", "content": user}]


_LABEL_LINE = re.compile(r"^\s*\**\s*label\s*\**\s*:\s*(.*)$", re.IGNORECASE)


def _normal(value: str) -> str:
    value = value.strip().strip("*`'\"").strip().rstrip(".").strip().strip("*`'\"").strip()
    return re.sub(r"\s+", " ", value).lower()


def read_label(text: str | None, candidates) -> tuple[str | None, str | None]:
    """(label, None) for an answer with one ``Label: <candidate>`` line (case, quotes and a final period
    aside); else (None, error): the error starts with its reason, one of :data:`LABEL_ERRORS`."""
    candidates = _check_candidates(candidates)
    if text is None or not str(text).strip():
        return None, "empty answer: expected one line 'Label: <room label>'"
    found = [m.group(1) for m in (_LABEL_LINE.match(line) for line in str(text).splitlines()) if m]
    if not found:
        return None, "no label: expected one line 'Label: <room label>'"
    if len(found) > 1:
        return None, f"two labels: {len(found)} 'Label:' lines, expected one"
    value = _normal(found[0])
    if value in candidates:
        return value, None
    named = [c for c in candidates if re.search(rf"\b{re.escape(c)}\b", value)]
    if len(named) > 1:
        return None, f"two labels: {value!r} names {', '.join(named)}; expected one"
    if not value:
        return None, f"empty answer: the 'Label:' line is empty; expected one of {', '.join(candidates)}"
    return None, f"unknown label: {value!r} is not one of {', '.join(candidates)}"


def label_answer(label: str, fmt: str = "paper") -> str:
    """The answer text a labelling call is trained on (what :func:`read_label` reads back)."""
    _check_fmt(fmt)
    if label not in ROOM_PRIOR:
        raise ValueError(f"room label {label!r} unknown: expected one of {', '.join(vocab.ROOM_TYPES)}")
    return f"Label: {label}"


# ---- the truth -------------------------------------------------------------------------------------------
def true_label(region: Region, instances, spec: dict) -> str | None:
    """The true room type of a region: the type most of its members stand in; for a region with no members
    (an empty connectivity region), the type of the room most of its cells are in. None when neither is known.
    Ties go to the lower room index."""
    by_id = {i.id: i for i in instances}
    rooms = Counter()
    for m in region.members:
        room = instance_room(spec, by_id[m]) if m in by_id and by_id[m].cells else None
        if room is not None:
            rooms[spec["rooms"][room]["type"]] += 1
    if not rooms and not region.members:
        for cell in region.cells:
            room = true_room(spec, cell)
            if room is not None:
                rooms[spec["rooms"][room]["type"]] += 1
    if not rooms:
        return None
    order = {t: k for k, t in reversed(list(enumerate(r["type"] for r in spec["rooms"])))}
    return min(rooms, key=lambda t: (-rooms[t], order[t]))


def label_accuracy(pairs) -> float | None:
    """The share of (predicted, true) label pairs that agree; pairs with no true label are left out (None
    predicted counts as wrong). None when no pair can be scored."""
    scored = [(p, t) for p, t in pairs if t is not None]
    if not scored:
        return None
    return sum(p == t for p, t in scored) / len(scored)
