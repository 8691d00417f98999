"""What the task kinds' episode sections share: the rows' order, and a few episodes drawn as pictures.

A closed-loop kind's report section (:meth:`pipeline.kinds.TaskKind.report_section`) reads evaluate's answers
one episode each; its rows follow evaluate's order (:func:`model_order`), and it may draw the first few episodes
(:func:`write_episode_pictures`, with a drawing function of its own).
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path

from pipeline.errors import ConfigError
from pipeline.records import EvalAnswer


def model_order(answers: list[EvalAnswer], first: Iterable[str] = ()) -> list[str]:
    """The rows in ``first``'s order (evaluate's summary), then any other in the order the answers name them."""
    seen = {a.model for a in answers}
    return list(dict.fromkeys([m for m in first if m in seen] + [a.model for a in answers]))


@dataclass
class Pictures:
    """The episodes drawn: the images (file, alt text) in order and why some episodes or panels were skipped."""

    images: list[tuple[str, str]] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)


def write_episode_pictures(
    episodes: dict[str, list],
    out_dir: Path,
    count: int,
    dpi: int,
    *,
    setting: str,
    file: str,
    pattern: str,
    draw_one,
    alt,
    lacks: str,
) -> Pictures:
    """Draw the first ``count`` drawable episodes (problem id -> panels, each with ``.model``, ``.why``) as ``file``
    (numbered from 1) with ``draw_one(pid, panels, path, dpi)``; removes the ``pattern`` files an earlier report
    wrote and this one did not. ``setting`` is the report key of ``count``, ``alt(pid, panels)`` a picture's
    text, ``lacks`` what an undrawable episode has none of."""
    if isinstance(count, bool) or not isinstance(count, int) or count < 0:
        raise ConfigError([f"{setting}: expected a whole number >= 0 (episodes drawn), got {count!r}"])
    out = Pictures()
    for pid, panels in episodes.items():
        if len(out.images) >= count:
            break
        skipped = [p for p in panels if p.why is not None]
        if len(skipped) == len(panels):
            out.notes.append(
                f"Episode {pid} is not drawn: no row has {lacks} to draw "
                f"({'; '.join(f'{p.model}: {p.why}' for p in skipped)})."
            )
            continue
        name = file.format(len(out.images) + 1)
        draw_one(pid, panels, out_dir / name, dpi)
        out.images.append((name, alt(pid, panels)))
        out.notes += [f"Episode {pid}, row {p.model}: not drawn ({p.why})." for p in skipped]
    written = {name for name, _ in out.images}
    for old in out_dir.glob(pattern):
        if old.name not in written:
            old.unlink(missing_ok=True)
    return out
