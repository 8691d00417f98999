"""Prompts: Jinja2 templates under ``prompts/``, one file per use, each with a system and a user block."""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path

import jinja2

PROMPTS_DIR = Path(__file__).resolve().parents[1] / "prompts"


@lru_cache(maxsize=1)
def _env() -> jinja2.Environment:
    # StrictUndefined: a template variable the caller forgot is an error, not an empty string.
    return jinja2.Environment(
        loader=jinja2.FileSystemLoader(str(PROMPTS_DIR)),
        undefined=jinja2.StrictUndefined,
        keep_trailing_newline=False,
        trim_blocks=True,
        lstrip_blocks=True,
    )


def names() -> list[str]:
    return sorted(p.stem for p in PROMPTS_DIR.glob("*.j2"))


def render_chat(name: str, **variables) -> list[dict]:
    """The chat messages (system, user) of prompt ``name`` with its variables filled in."""
    template = _env().get_template(f"{name}.j2")
    ctx = template.new_context(variables)
    messages = []
    for role in ("system", "user"):
        block = template.blocks.get(role)
        if block is None:
            raise KeyError(f"prompt {name}.j2 has no '{role}' block")
        messages.append({"role": role, "content": "".join(block(ctx)).strip()})
    return messages
