"""executor: how a stage's fan-out (``StageContext.map``) runs its items (conf/executor/; pipeline/executor.py).

Every key is speed-only: the executor changes where and how fast the per-item
function runs, never what it returns (the runner stores outcomes in item order
whichever executor computed them), so no key here is hashed into a stage.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from pipeline.schema.fields import choices, rule

Kind = choices("ExecutorKind", ("local", "ray"))


def _address(value: str) -> str | None:
    if value == "auto" or value.startswith("ray://") or ":" in value:
        return None
    return "expected auto, ray://HOST:PORT (Ray Client) or HOST:PORT of a cluster's head (null: a local Ray)"


@dataclass
class Executor:
    kind: Kind = field(metadata=rule(speed=True))
    address: str | None = field(metadata=rule(min_len=1, check=_address, speed=True))
    num_cpus_per_task: float = field(metadata=rule(gt=0, speed=True))
    max_in_flight: int | None = field(
        metadata=rule(min=1, speed=True, expect="a whole number >= 1 (null: 2x the cluster's CPUs)")
    )
    max_retries: int = field(metadata=rule(min=0, speed=True))
    runtime_env: dict[str, Any] | None = field(metadata=rule(speed=True))
    include_dashboard: bool = field(metadata=rule(speed=True))
