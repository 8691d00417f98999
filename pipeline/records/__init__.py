"""Typed records: one dataclass per record kind, one name per concept, one JSON adapter.

Every record a stage writes or caches is a :class:`Record`. ``to_json`` and
``from_json`` are the only serialisation: field names are the interface of the
JSONL files (see DESIGN.md, "Records"). Reading refuses unknown and missing
fields with the file and line, so a renamed field never passes silently.
"""

from pipeline.records.base import Record, from_json_line, record_type
from pipeline.records.cot import CotRecord, PreferencePair
from pipeline.records.domain import DomainAttempt, DomainResult
from pipeline.records.draw import Draw
from pipeline.records.evaluation import EvalAnswer
from pipeline.records.problem import Problem
from pipeline.records.rejection import Reason, Rejection
from pipeline.records.solution import Solution

__all__ = [
    "CotRecord",
    "DomainAttempt",
    "DomainResult",
    "Draw",
    "EvalAnswer",
    "PreferencePair",
    "Problem",
    "Reason",
    "Record",
    "Rejection",
    "Solution",
    "from_json_line",
    "record_type",
]
