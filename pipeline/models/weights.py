"""A model folder's weights must be safetensors: pickle weights (``pytorch_model.bin``) are refused.

Unpickling runs whatever code the file holds, the very thing ``trust_remote_code=false`` keeps out
(:mod:`pipeline.models.remote_code`); a folder with only pickle weights is refused before anything loads,
with how to convert it. Hub ids are loaded with ``use_safetensors=True`` (:data:`LOAD_KWARGS`), so
transformers refuses a hub model's pickle weights too.
"""

from __future__ import annotations

from pathlib import Path

from pipeline.errors import PipelineError

# Every model load's from_pretrained gets these: safetensors or nothing, also for what is not a local folder.
LOAD_KWARGS = {"use_safetensors": True}

_PICKLE = ("pytorch_model*.bin", "pytorch_model.bin.index.json")


class PickleWeightsRefused(PipelineError):
    def __init__(self, what: str, path: str, found: str):
        self.what, self.path, self.found = what, path, found
        super().__init__(
            f"{what}: the folder's weights are pickle ({found}), which can run code when loaded; safetensors "
            'expected: convert it once where you trust the file, e.g. python -c "from transformers import '
            f"AutoModelForCausalLM as M; M.from_pretrained('{path}').save_pretrained('OUT')\""
        )

    def __reduce__(self):  # rebuilt from its parts in a worker's parent, not from the whole message
        return (type(self), (self.what, self.path, self.found))


def pickle_only(path: str | Path) -> str | None:
    """The name of the pickle weights file of a local folder that has no ``*.safetensors``; else None."""
    p = Path(path).expanduser()
    if not p.is_dir() or any(p.glob("*.safetensors")):
        return None
    found = sorted(f.name for pattern in _PICKLE for f in p.glob(pattern))
    return found[0] if found else None


def refuse_pickle(path: str | Path, what: str) -> None:
    """Raise PickleWeightsRefused when the local folder ``path`` holds only pickle weights (``what``: its key)."""
    found = pickle_only(path)
    if found is not None:
        raise PickleWeightsRefused(what, str(path), found)
