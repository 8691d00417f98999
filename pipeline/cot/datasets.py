"""make_cot's training data as ``datasets`` folders: the schema (once), the writer and the reader.

``sft/``: rows of ``messages`` (system, user, assistant) with metadata;
``preference/``: TRL's conversational preference rows (``prompt``, ``chosen``,
``rejected``) with metadata. Both have the splits ``train`` and ``eval``.
"""

from __future__ import annotations

import shutil
from pathlib import Path

from pipeline.errors import InputFileError, PipelineError
from pipeline.records import CotRecord, PreferencePair

SPLITS = ("train", "eval")
COLUMNS = {"sft": ("messages",), "preference": ("prompt", "chosen", "rejected")}
_META = ("problem_id", "family", "length_bin", "style")


def features(name: str):
    from datasets import Features, Value

    msg = [{"role": Value("string"), "content": Value("string")}]
    meta = {k: Value("string") for k in _META}
    if name == "sft":
        return Features({"messages": msg, **meta, "plan_kind": Value("string")})
    return Features({"prompt": msg, "chosen": msg, "rejected": msg, **meta, "rejected_kind": Value("string")})


def _import_datasets():
    try:
        import datasets
    except ImportError:
        raise PipelineError(
            'make_cot writes `datasets` folders: install the train extra (pip install torch==2.13.0 -e ".[train]")'
        ) from None
    datasets.disable_progress_bars()  # the stages have their own progress lines
    return datasets


def save_datasets(sft_dir: Path, preference_dir: Path, sft: list[CotRecord], pairs: list[PreferencePair]) -> None:
    """Both folders, each replaced atomically (written beside, then renamed)."""
    datasets = _import_datasets()
    for name, rows, final in (("sft", sft, sft_dir), ("preference", pairs, preference_dir)):
        feats = features(name)
        splits = {}
        for split in SPLITS:
            chosen = [r.to_json() for r in rows if r.split == split]
            # from_dict with explicit features: an empty split still has its columns
            splits[split] = datasets.Dataset.from_dict({k: [r[k] for r in chosen] for k in feats}, features=feats)
        tmp = final.parent / f".{final.name}.tmp"
        shutil.rmtree(tmp, ignore_errors=True)
        # one shard per split: datasets writes an empty split as 0 shards, which load_from_disk cannot read
        datasets.DatasetDict(splits).save_to_disk(str(tmp), num_shards={split: 1 for split in splits})
        shutil.rmtree(final, ignore_errors=True)
        tmp.rename(final)


def load_datasets(folder: Path, name: str, hint: str = "rerun make_cot (force=true)"):
    """The DatasetDict in ``folder`` (``name``: sft | preference), checked for its splits and columns."""
    datasets = _import_datasets()
    if not folder.is_dir():
        raise InputFileError(f"{folder}: missing (make_cot finished without its {name} dataset); {hint}")
    try:
        dd = datasets.load_from_disk(str(folder))
    except (OSError, ValueError) as exc:  # not a saved dataset: say which folder
        raise InputFileError(f"{folder}: not a saved datasets folder: {exc}".splitlines()[0]) from None
    if not isinstance(dd, datasets.DatasetDict) or any(s not in dd for s in SPLITS):
        raise InputFileError(f"{folder}: expected a DatasetDict with splits {', '.join(SPLITS)}")
    for split in SPLITS:
        lacking = [c for c in COLUMNS[name] if c not in dd[split].column_names]
        if lacking:
            raise InputFileError(f"{folder} ({split}): missing column(s) {', '.join(lacking)}")
    return dd
