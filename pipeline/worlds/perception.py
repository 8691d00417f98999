"""Noisy perception on MiniGrid observations: what a learned detector would hand the map, frame by frame.

R2C's base model reads objects through a pre-trained Mask-RCNN and its "+GT Seg." row through ground-truth
segmentation; MiniGrid's egocentric ``obs["image"]`` is ground truth. :class:`Perception` makes the base row's
counterpart (ours: the rates and their shapes are our choice, not the paper's): before an observation is written
into the agent's map, each object cell in view

- is missed (seen as empty floor) with a chance that grows linearly with its distance from the agent, from
  ``miss_near`` next to it to ``miss_far`` at the view's edge;
- is given another object class with chance ``confusion`` (another colour of a key, ball or box; another type
  for the house's furniture and small objects);
- and each empty floor cell in view shows an object that is not there with chance ``false_positive``.

Walls, doors and floor are never noised (they are the map's geometry, not detections), nor is the agent's own
cell. Errors are per frame: the map keeps what the last view of a cell said, so a later, nearer look corrects a
miss or a ghost, as a real mapping loop would. The draws come from one seeded generator per episode, so an
episode played twice with the same moves sees the same frames.
"""

from __future__ import annotations

import random

import numpy as np

STRUCTURE = ("unseen", "empty", "wall", "floor", "door", "goal", "lava", "agent")
COLORED = ("key", "ball", "box")


class Perception:
    """A noisy detector for one episode (``noise``: a block with miss_near, miss_far, confusion, false_positive)."""

    def __init__(self, noise, seed: str):
        from minigrid.core.constants import COLOR_TO_IDX, OBJECT_TO_IDX

        self.noise = noise
        self.rng = random.Random(f"perception/{seed}")
        self._structure = {OBJECT_TO_IDX[t] for t in STRUCTURE if t in OBJECT_TO_IDX}
        self._colored = {OBJECT_TO_IDX[t] for t in COLORED}
        self._colors = sorted(COLOR_TO_IDX.values())
        self._empty = OBJECT_TO_IDX["empty"]
        # The other object types: those registered for the house's furniture and small objects (objects.py).
        self._types = sorted(i for i in OBJECT_TO_IDX.values() if i not in self._structure | self._colored)

    def observe(self, image: np.ndarray) -> np.ndarray:
        """The frame as the noisy detector reports it (a copy; ``image`` is MiniGrid's ``(view, view, 3)``)."""
        out = np.array(image, copy=True)
        view = out.shape[0]
        agent = (view // 2, view - 1)
        n = self.noise
        for vx in range(view):
            for vy in range(view):
                if (vx, vy) == agent:
                    continue
                t = int(out[vx, vy, 0])
                if t == self._empty:
                    if n.false_positive and self.rng.random() < n.false_positive:
                        out[vx, vy] = self._ghost()
                    continue
                if t in self._structure:
                    continue
                far = max(abs(vx - agent[0]), abs(vy - agent[1])) / max(1, view - 1)
                if self.rng.random() < n.miss_near + (n.miss_far - n.miss_near) * far:
                    out[vx, vy] = (self._empty, 0, 0)
                elif n.confusion and self.rng.random() < n.confusion:
                    out[vx, vy] = self._confused(out[vx, vy])
        return out

    def _ghost(self) -> tuple[int, int, int]:
        kinds = [*self._colored, *self._types]
        return (self.rng.choice(kinds), self.rng.choice(self._colors), 0)

    def _confused(self, code) -> tuple[int, int, int]:
        t, color, state = (int(v) for v in code)
        if t in self._colored:
            return (t, self.rng.choice([c for c in self._colors if c != color]), state)
        others = [x for x in self._types if x != t]
        return (self.rng.choice(others), color, state) if others else (t, color, state)


# ---- detections (the scene kind's object map) -----------------------------------------------------------------
def noisy_detections(
    found: list,
    free: set[tuple[int, int]],
    agent: tuple[int, int],
    radius: int,
    noise,
    classes: list[str],
    size_of,
    rng: random.Random,
    make,
) -> list:
    """One frame's object detections as a noisy detector reports them (the scene kind's counterpart of
    :meth:`Perception.observe`, on detections ``(cls, cell)`` instead of image cells; ours, as the rates are):

    - a detection is missed with a chance growing linearly with its distance from the agent (``miss_near`` to
      ``miss_far`` at ``radius``), plus ``small_miss`` for small objects (``size_of(cls) == "small"``);
    - a kept one gets another class with chance ``confusion`` (one of ``classes`` of the same size class: a
      detector confuses a mug with a cup, not with a wardrobe) and is moved to a neighbouring free cell with
      chance ``jitter``;
    - and each free floor cell in view (``free``) shows a spurious one with chance ``false_positive``.

    ``make(cls, cell)`` builds a detection; ``found`` holds objects with ``cls`` and ``cell``."""
    out = []
    by_size: dict[str, list[str]] = {}
    for c in classes:
        by_size.setdefault(size_of(c), []).append(c)
    occupied = {d.cell for d in found}
    for d in found:
        far = min(1.0, max(abs(d.cell[0] - agent[0]), abs(d.cell[1] - agent[1])) / max(1, radius))
        miss = noise.miss_near + (noise.miss_far - noise.miss_near) * far
        if size_of(d.cls) == "small":
            miss += noise.small_miss
        if rng.random() < miss:
            continue
        cls, cell = d.cls, d.cell
        if noise.confusion and rng.random() < noise.confusion:
            others = [c for c in by_size.get(size_of(cls), []) if c != cls]
            cls = rng.choice(others) if others else cls
        if noise.jitter and rng.random() < noise.jitter:
            near = [(cell[0] + dx, cell[1] + dy) for dx, dy in NEIGHBOUR_STEPS if (cell[0] + dx, cell[1] + dy) in free]
            cell = rng.choice(near) if near else cell
        out.append(make(cls, cell))
    if noise.false_positive and classes:
        for cell in sorted(free - occupied - {tuple(agent)}):
            if rng.random() < noise.false_positive:
                out.append(make(rng.choice(classes), cell))
    return out


NEIGHBOUR_STEPS = ((1, 0), (-1, 0), (0, 1), (0, -1))
