"""Small hand-made scenes for the scene kind's language tests (graph, commands, prompts, answers, policies).

Instances and regions are stand-ins of the same shape as mapping.Instance and rooms.Region (duck typing), so
these tests do not depend on the mapping code.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from pipeline.kinds.scene.graph import build_graph
from pipeline.kinds.scene.policies import PlannerView

# P(class | room type): a small stand-in for labels.ROOM_PRIOR (kitchen > office > bedroom for a mug)
PRIOR = {
    "kitchen": {"mug": 0.5, "table": 0.3, "counter": 0.6},
    "office": {"mug": 0.2, "book": 0.4, "desk": 0.6},
    "bedroom": {"mug": 0.05, "bed": 0.7},
    "living room": {"mug": 0.1, "sofa": 0.6},
}


@dataclass
class Inst:
    id: str
    cls: str
    cells: set = field(default_factory=set)

    @property
    def location(self):
        cs = sorted(self.cells)
        return (sum(c for c, _ in cs) / len(cs), sum(r for _, r in cs) / len(cs))


@dataclass(frozen=True)
class Reg:
    cells: frozenset
    members: tuple
    center: tuple


def inst(id_: str, *cells) -> Inst:
    return Inst(id_, id_.rsplit("-", 1)[0], set(cells))


def house(with_mug: bool = True, loose: bool = True):
    """kitchen-1 (table, counter[, mug]), office-1 (desk, book), bedroom-1 (bed); a red ball in no room."""
    objs = [
        inst("table-1", (2, 2), (3, 2), (2, 3), (3, 3)),
        inst("counter-1", (1, 5), (2, 5), (3, 5)),
        inst("desk-1", (10, 2), (11, 2)),
        inst("book-1", (10, 3)),
        inst("bed-1", (3, 10), (4, 10)),
    ]
    kitchen = ["table-1", "counter-1"]
    if with_mug:
        objs.append(inst("mug-1", (2, 4)))
        kitchen.append("mug-1")
    if loose:
        objs.append(inst("red ball-1", (7, 7)))
    regions = [
        ("kitchen", Reg(frozenset(), tuple(kitchen), (2.4, 3.6))),
        ("office", Reg(frozenset(), ("desk-1", "book-1"), (10.3, 2.3))),
        ("bedroom", Reg(frozenset(), ("bed-1",), (3.5, 10.0))),
    ]
    return build_graph(regions, objs)


def view(graph, target="mug", kind="object", history=(), searched=(), explored_all=False, **kw) -> PlannerView:
    query = {"scenario": "B", "kind": kind, "target": target, "instruction": f"find a {target}"}
    return PlannerView(query, graph, list(history), None, set(searched), explored_all, **kw)


def truth(target_rooms=(0,), full=None) -> dict:
    """True rooms: kitchen-1 is room 0, office-1 room 1, bedroom-1 room 2."""
    return {
        "target_rooms": list(target_rooms),
        "room_of_region": {"kitchen-1": 0, "office-1": 1, "bedroom-1": 2},
        "full_graph": full,
    }
