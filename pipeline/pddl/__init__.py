"""PDDL core: parsing (unified-planning), grounding, plan text, validation."""

from pipeline.pddl.ground import GroundAction, StripsTask, format_atom
from pipeline.pddl.parse import PlanningTask, domain_task, load_task, parse_domain, parse_task
from pipeline.pddl.plan_text import PlanStep, extract_final, format_plan, parse_plan
from pipeline.pddl.validate import Verdict, simulate, trace, validate_actions, validate_plan_text, validate_steps

__all__ = [
    "GroundAction",
    "PlanStep",
    "PlanningTask",
    "StripsTask",
    "Verdict",
    "domain_task",
    "extract_final",
    "format_atom",
    "format_plan",
    "load_task",
    "parse_domain",
    "parse_plan",
    "parse_task",
    "simulate",
    "trace",
    "validate_actions",
    "validate_plan_text",
    "validate_steps",
]
