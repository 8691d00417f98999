"""A quota that could not be met: a warning by default, the stage's failure with ``sample.allow_shortfall=false``.

A family whose bins run dry (every problem of a short length already drawn, up to renaming, or the draw budget
spent) ends with fewer problems than its quotas ask. The quickstarts accept that (the run goes on, the manifest
says what is short); a run that must reproduce the paper's counts (``experiment=paper``) fails instead, naming
each family, bin and shortfall, so that numbers drawn from fewer problems are never reported as the paper's.
"""

from __future__ import annotations

from pipeline.errors import StageFailed


def shortfalls(unfilled: dict[str, dict[str, int]], family: str, part: str = "") -> list[str]:
    """One phrase a short bin: ``unfilled`` is a sampler's ``{split: {bin: missing}}``."""
    where = f"{family} {part}".strip()
    return [f"{where} {split} bin {b}: {n} short" for split, bins in unfilled.items() for b, n in bins.items()]


def check(stage: str, short: list[str], allowed: bool) -> None:
    """Fail the stage (StageFailed, exit 1) over the short bins unless ``sample.allow_shortfall`` allows them."""
    if short and not allowed:
        raise StageFailed(
            f"{stage}: quotas not met ({'; '.join(short)}); the draws are cached, so a rerun with more blocks or "
            "other sizes draws only what is new; sample.allow_shortfall=true accepts fewer problems"
        )
