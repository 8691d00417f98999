"""The SymbOnly baseline's answer: raw states and actions, no language (the paper's ablation in section 8)."""

from __future__ import annotations

from pipeline.cot.template import assemble


def symbolic_cot(plan: list[str], states: list[list[str]]) -> str:
    """``states`` is the plan's trace (len(plan) + 1 lists of atom strings)."""
    lines = [f"State 0: {' '.join(states[0])}"]
    for k, action in enumerate(plan):
        lines.append(f"Action {k + 1}: {action}")
        lines.append(f"State {k + 1}: {' '.join(states[k + 1])}")
    return assemble("\n".join(lines), plan)
