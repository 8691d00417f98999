"""What a procedural house is furnished with: room types, furniture, small objects and the priors tying them.

Pure data (no minigrid import): :mod:`pipeline.worlds.objects` registers every name here as a
MiniGrid object type and :mod:`pipeline.worlds.houses` draws houses from these priors. A furniture
piece is a rectangle of cells (``sizes``: rows x columns before a random 90° turn, tried in order); ``rooms`` weights
which room types hold it (a bed in a bedroom). A small object's ``near`` weights which furniture it is put
next to (a mug likelier by a kitchen counter), so a class tells where to look for it.
Names outside these tables (a vocabulary that extends them) get the ``DEFAULT_*`` priors.
"""

from __future__ import annotations

ROOM_TYPES = ("kitchen", "bedroom", "office", "living room", "bathroom", "corridor")

# name -> "wall": stands against a wall; "sizes": (rows, cols) footprints, tried in order until one fits and keeps
# the room walkable; "rooms": room type -> weight; "color": minigrid's color (the encoding's color channel);
# "rgb": how env.render() draws it.
FURNITURE: dict[str, dict] = {
    "table": {
        "sizes": [(2, 2), (2, 3), (1, 2)],
        "rooms": {"kitchen": 3, "living room": 2, "office": 1},
        "color": "yellow",
        "rgb": (160, 110, 60),
    },
    "sofa": {
        "wall": True,
        "sizes": [(1, 3), (1, 2)],
        "rooms": {"living room": 4, "office": 1},
        "color": "red",
        "rgb": (170, 60, 60),
    },
    "bed": {"wall": True, "sizes": [(2, 3), (2, 2)], "rooms": {"bedroom": 5}, "color": "blue", "rgb": (90, 120, 200)},
    "counter": {
        "wall": True,
        "sizes": [(1, 3), (1, 4), (1, 2)],
        "rooms": {"kitchen": 5, "bathroom": 1},
        "color": "grey",
        "rgb": (150, 150, 150),
    },
    "shelf": {
        "wall": True,
        "sizes": [(1, 2), (1, 3)],
        "rooms": {"living room": 2, "office": 2, "bedroom": 1, "kitchen": 1, "corridor": 1},
        "color": "purple",
        "rgb": (120, 70, 40),
    },
    "desk": {
        "wall": True,
        "sizes": [(1, 2), (1, 3)],
        "rooms": {"office": 5, "bedroom": 1},
        "color": "green",
        "rgb": (100, 140, 70),
    },
    "wardrobe": {
        "wall": True,
        "sizes": [(1, 2)],
        "rooms": {"bedroom": 4, "corridor": 1},
        "color": "purple",
        "rgb": (90, 50, 120),
    },
    "bathtub": {
        "wall": True,
        "sizes": [(2, 3), (1, 3)],
        "rooms": {"bathroom": 5},
        "color": "blue",
        "rgb": (200, 230, 240),
    },
    "toilet": {"wall": True, "sizes": [(1, 1)], "rooms": {"bathroom": 5}, "color": "grey", "rgb": (235, 235, 235)},
    "tv stand": {
        "wall": True,
        "sizes": [(1, 2), (1, 3)],
        "rooms": {"living room": 4, "bedroom": 1},
        "color": "grey",
        "rgb": (40, 40, 40),
    },
}

# name -> furniture -> weight of being put next to it, minigrid color, RGB
SMALL_OBJECTS: dict[str, dict] = {
    "apple": {"near": {"counter": 4, "table": 3}, "color": "red", "rgb": (220, 30, 30)},
    "mug": {"near": {"counter": 5, "table": 2, "desk": 2}, "color": "blue", "rgb": (60, 90, 230)},
    "book": {"near": {"shelf": 5, "desk": 3, "bed": 1, "sofa": 1}, "color": "green", "rgb": (30, 160, 60)},
    "plate": {"near": {"counter": 4, "table": 4}, "color": "grey", "rgb": (245, 245, 220)},
    "laptop": {"near": {"desk": 5, "sofa": 2, "bed": 1, "table": 1}, "color": "grey", "rgb": (70, 70, 90)},
    "pillow": {"near": {"bed": 5, "sofa": 4}, "color": "purple", "rgb": (230, 190, 230)},
    "plant": {"near": {"shelf": 2, "tv stand": 2, "desk": 1, "table": 1}, "color": "green", "rgb": (40, 200, 90)},
    "towel": {"near": {"bathtub": 5, "toilet": 2, "counter": 1}, "color": "yellow", "rgb": (250, 220, 120)},
}

# MiniGrid's own pickable objects (class "<color> <type>"): spread over any room, next to nothing in particular
MINIGRID_OBJECTS = ("ball", "box")  # keys only come with locked doors, so a key's color names the door it opens

DEFAULT_FURNITURE = {"sizes": [(1, 2)], "rooms": {}, "color": "grey", "rgb": (130, 110, 90)}  # any room, weight 1
DEFAULT_OBJECT = {"near": {}, "color": "grey", "rgb": (200, 200, 60)}  # next to any furniture, weight 1


def default_vocabulary() -> dict:
    """The full vocabulary: every room type, furniture piece and small object (with minigrid's ball and box)."""
    return {"rooms": list(ROOM_TYPES), "furniture": list(FURNITURE), "objects": [*SMALL_OBJECTS, *MINIGRID_OBJECTS]}


def furniture_info(name: str) -> dict:
    return FURNITURE.get(name, DEFAULT_FURNITURE)


def object_info(name: str) -> dict:
    return SMALL_OBJECTS.get(name, DEFAULT_OBJECT)


def resolve(vocabulary: dict | None) -> dict:
    """A vocabulary with every key present: missing keys (or None) take the default lists; unknown keys refused."""
    base = default_vocabulary()
    if not vocabulary:
        return base
    unknown = set(vocabulary) - set(base)
    if unknown:
        raise ValueError(f"vocabulary keys {sorted(unknown)} unknown: expected some of {sorted(base)}")
    out = {}
    for key, default in base.items():
        value = vocabulary.get(key)
        if value is None:
            out[key] = default
        elif isinstance(value, str) or not all(isinstance(v, str) for v in value):
            raise ValueError(f"vocabulary[{key!r}] must be a list of names, got {value!r}")
        else:
            out[key] = list(dict.fromkeys(value))
    bad_rooms = [r for r in out["rooms"] if r not in ROOM_TYPES]
    if bad_rooms:
        raise ValueError(f"vocabulary['rooms'] has unknown room types {bad_rooms}: expected some of {ROOM_TYPES}")
    if not out["rooms"]:
        raise ValueError("vocabulary['rooms'] is empty: a house needs at least one room type")
    return out
