"""A model folder's own code (``auto_map`` in its config.json, a ``modeling_*.py`` beside it) runs only when the
run allows it: ``trust_remote_code=true`` (false by default).

Every tokenizer and model load passes the run's setting to transformers (and vLLM) explicitly. Left unset,
transformers asks on standard input whether to run the code, so a piped ``y`` (``yes |``, a script's stdin) ran
it in the middle of a stage. With ``False`` it raises instead; :func:`load` turns that into one line naming the key.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from pipeline.errors import RemoteCodeRefused

KEY = "trust_remote_code"


def is_refusal(exc: BaseException) -> bool:
    """Whether transformers (or vLLM through it) refused to run a folder's code: its message names the argument."""
    return isinstance(exc, ValueError) and KEY in str(exc)


def load(loader: Callable[..., Any], path: Any, trust: bool, what: str, **kwargs: Any) -> Any:
    """``loader(path, trust_remote_code=trust, **kwargs)`` (a ``from_pretrained``); a refusal is RemoteCodeRefused."""
    try:
        return loader(path, trust_remote_code=bool(trust), **kwargs)
    except ValueError as exc:
        if not trust and is_refusal(exc):
            raise RemoteCodeRefused(what) from None
        raise
