"""make_cot's training data as one dataset in the Hugging Face Hub's layout: the schema (once), the writer, the reader.

The stage folder is the dataset: ``sft/`` and ``preference/`` hold one Parquet
file per split (``<split>-00000-of-00001.parquet``, the names ``push_to_hub``
gives), and the dataset card (``README.md``) opens with the YAML header the
Hub reads, ``configs:`` (each config's data files per split) and
``dataset_info:`` (features, rows per split), written with ``datasets``' own
classes as ``push_to_hub`` writes them. So ``datasets.load_dataset(folder,
"sft")`` loads it offline, and the folder can be pushed as it is.

``sft``: rows of ``messages`` (system, user, assistant) with metadata;
``preference``: TRL's conversational preference rows (``prompt``, ``chosen``,
``rejected``) with metadata. Both have the splits ``train`` and ``eval``.
``datasets`` cannot load a split without rows (its builder finds "no data"),
so an empty split has no file and is left out of the header, and a config
without any rows (no preference pairs from direct answers) is left out whole;
:func:`load_datasets` gives such splits back empty, with their columns.

The header also records ``plan2evolve_rows``, a digest of the rows the files were written from
(:func:`rows_digest`): a rerun whose rows are the same finds it (:func:`written_header`) and keeps the
files as they are, without importing ``datasets``.

A run made before this layout has ``save_to_disk`` folders (``sft/dataset_dict.json``):
:func:`load_datasets` still reads those.
"""

from __future__ import annotations

import hashlib
import re
import shutil
from collections.abc import Iterable
from pathlib import Path

from pipeline.errors import InputFileError, PipelineError
from pipeline.io import canonical_json
from pipeline.records import CotRecord, PreferencePair

SPLITS = ("train", "eval")
CONFIGS = ("sft", "preference")
COLUMNS = {"sft": ("messages",), "preference": ("prompt", "chosen", "rejected")}
_META = ("problem_id", "family", "length_bin", "style")
CARD = "README.md"  # the Hub's dataset card: its YAML header makes the folder one dataset


def features(name: str):
    from datasets import Features, Value

    msg = [{"role": Value("string"), "content": Value("string")}]
    meta = {k: Value("string") for k in _META}
    if name == "sft":
        return Features({"messages": msg, **meta, "plan_kind": Value("string")})
    return Features({"prompt": msg, "chosen": msg, "rejected": msg, **meta, "rejected_kind": Value("string")})


def shard_name(split: str) -> str:
    """A split's one Parquet file, named as ``push_to_hub`` names a single shard."""
    return f"{split}-00000-of-00001.parquet"


def _import_datasets():
    try:
        import datasets
    except ImportError:
        raise PipelineError(
            'make_cot writes `datasets` folders: install the train extra (pip install torch==2.13.0 -e ".[train]")'
        ) from None
    datasets.disable_progress_bars()  # the stages have their own progress lines
    return datasets


# Rows a Parquet batch: what the writer holds as Arrow at a time (the rows' JSON of one batch, never a split's).
BATCH = 1000
# Bump when features() or the files' layout changes: an unchanged rerun then rewrites the files all the same.
LAYOUT = 2


def save_datasets(root: Path, sft: Iterable[CotRecord], pairs: Iterable[PreferencePair], batch: int = BATCH):
    """``root/sft/`` and ``root/preference/`` (each replaced atomically: written beside, then renamed); returns
    the dataset card's header (a ``huggingface_hub.DatasetCardData`` with ``configs`` and ``dataset_info``) for
    the card in ``root/README.md``, which the caller writes.

    The rows go to their split's Parquet file ``batch`` at a time, through ``datasets``' own writer (the features'
    schema and metadata ``to_parquet`` gives), so the rows are never all held as JSON or Arrow at once."""
    datasets = _import_datasets()
    from datasets.info import DatasetInfosDict
    from datasets.splits import SplitDict, SplitInfo
    from datasets.utils.metadata import MetadataConfigs
    from huggingface_hub import DatasetCardData

    infos, configs = {}, {}
    for name, rows in (("sft", sft), ("preference", pairs)):
        feats = features(name)
        final = Path(root) / name
        tmp = final.parent / f".{final.name}.tmp"
        shutil.rmtree(tmp, ignore_errors=True)
        tmp.mkdir(parents=True)
        info = datasets.DatasetInfo(
            config_name=name, features=feats, splits=SplitDict(), download_size=0, dataset_size=0
        )
        files = []
        for split, (n, nbytes) in _write_splits(tmp, feats, rows, batch).items():
            # The sizes push_to_hub records: the rows' Arrow bytes, and the bytes of the file to download.
            info.splits.add(SplitInfo(name=split, num_bytes=nbytes, num_examples=n))
            info.download_size += (tmp / shard_name(split)).stat().st_size
            info.dataset_size += nbytes
            files.append({"split": split, "path": f"{name}/{split}-*"})
        shutil.rmtree(final, ignore_errors=True)
        tmp.rename(final)
        if files:
            info.size_in_bytes = info.download_size + info.dataset_size
            infos[name] = info
            configs[name] = {"data_files": files}
    data = DatasetCardData()
    DatasetInfosDict(infos).to_dataset_card_data(data)
    MetadataConfigs(configs).to_dataset_card_data(data)
    return data


def _write_splits(folder: Path, feats, rows: Iterable, batch: int) -> dict[str, tuple[int, int]]:
    """Each split's rows into ``folder/<split>-00000-of-00001.parquet``, ``batch`` at a time; per split with rows
    (in SPLITS order), its rows and their Arrow bytes. A split without rows gets no file."""
    from datasets.arrow_writer import ParquetWriter

    writers: dict[str, ParquetWriter] = {}  # split -> its file's writer, opened at the split's first row
    pending: dict[str, list[dict]] = {split: [] for split in SPLITS}

    def flush(split: str) -> None:
        if split not in writers:
            writers[split] = ParquetWriter(features=feats, path=str(folder / shard_name(split)))
        writers[split].write_batch({k: [r[k] for r in pending[split]] for k in feats})
        pending[split].clear()

    for row in rows:
        pending[row.split].append(row.to_json())
        if len(pending[row.split]) >= batch:
            flush(row.split)
    for split in SPLITS:
        if pending[split]:
            flush(split)
    return {split: writers[split].finalize() for split in SPLITS if split in writers}


def rows_digest(run: str, sft: Iterable[CotRecord], pairs: Iterable[PreferencePair]) -> str:
    """A digest of everything the dataset files and the card's header are made from: the rows, the run (the
    header's name), the layout and the ``datasets`` version (read from its metadata: nothing imported)."""
    from importlib import metadata

    h = hashlib.sha256(canonical_json([LAYOUT, metadata.version("datasets"), run]).encode())
    for name, rows in (("sft", sft), ("preference", pairs)):
        h.update(name.encode())
        for r in rows:
            h.update(canonical_json(r.to_json()).encode())
            h.update(b"\n")
    return f"sha256:{h.hexdigest()}"


_HEAD_END = "\n---\n"
_ROWS = re.compile(r"^plan2evolve_rows: ['\"]?(sha256:[0-9a-f]{64})['\"]?$", re.MULTILINE)


def written_header(root: Path, digest: str, splits: dict[str, set[str]]) -> str | None:
    """The YAML header of the card in ``root`` when it records ``digest`` and the files it declares are there
    (``splits``: config -> the splits with rows): the dataset is written already, and an unchanged rerun neither
    writes it again nor imports ``datasets`` (4-10 s, most of such a rerun: issue 33). Else None."""
    card = Path(root) / CARD
    try:
        text = card.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError):
        return None
    end = text.find(_HEAD_END, 4)
    if not text.startswith("---\n") or end < 0:
        return None
    head = text[: end + len(_HEAD_END)]
    found = _ROWS.search(head)
    if found is None or found.group(1) != digest:
        return None
    for name in CONFIGS:
        folder = Path(root) / name
        if not folder.is_dir() or any(not (folder / shard_name(s)).is_file() for s in splits.get(name, ())):
            return None
    return head


def _empty(datasets, name: str):
    return datasets.Dataset.from_dict({k: [] for k in features(name)}, features=features(name))


def _one_line(exc: Exception) -> str:
    return (str(exc).strip().splitlines() or [type(exc).__name__])[0]


def load_datasets(root: Path, name: str, hint: str = "rerun make_cot (force=true)"):
    """The DatasetDict ``name`` (sft | preference) of the make_cot folder ``root``, checked for its splits and
    columns; a split (or a whole config) without rows comes back empty. Reads an old run's ``save_to_disk``
    folder ``root/<name>/`` too."""
    datasets = _import_datasets()
    root = Path(root)
    if (root / name / "dataset_dict.json").is_file():  # a run made before the Hub layout
        return _checked(_load_from_disk(datasets, root / name), root / name, name)
    card = root / CARD
    if not card.is_file():
        raise InputFileError(f"{card}: missing (make_cot finished without its dataset card); {hint}")
    import yaml
    from datasets.utils.metadata import MetadataConfigs
    from huggingface_hub import DatasetCard

    no_configs = f"{card}: its YAML header declares no `configs:` (not make_cot's dataset); {hint}"
    if not card.read_text(encoding="utf-8").startswith("---"):  # no header at all (huggingface_hub would warn)
        raise InputFileError(no_configs)
    try:
        configs = MetadataConfigs.from_dataset_card_data(DatasetCard.load(card).data)
    except (OSError, ValueError, yaml.YAMLError) as exc:
        raise InputFileError(f"{card}: not a dataset card: {_one_line(exc)}; {hint}") from None
    if not configs:
        raise InputFileError(no_configs)
    # datasets resolves every declared config's files to load any one of them: each folder must be there
    for declared in configs:
        if not (root / declared).is_dir():
            raise InputFileError(
                f"{root / declared}: missing (make_cot finished without its {declared} dataset); {hint}"
            )
    if name not in configs:  # make_cot leaves out a config without rows
        dd = datasets.DatasetDict({split: _empty(datasets, name) for split in SPLITS})
    else:
        try:
            dd = datasets.load_dataset(str(root), name)
        except (OSError, ValueError, datasets.exceptions.DatasetsError) as exc:
            raise InputFileError(f"{root} ({name}): the dataset does not load: {_one_line(exc)}; {hint}") from None
        for split in SPLITS:
            if split not in dd:  # a split without rows has no file
                dd[split] = _empty(datasets, name)
    return _checked(dd, root, name)


def _load_from_disk(datasets, folder: Path):
    try:
        return datasets.load_from_disk(str(folder))
    except (OSError, ValueError) as exc:  # not a saved dataset: say which folder
        raise InputFileError(f"{folder}: not a saved datasets folder: {_one_line(exc)}") from None


def _checked(dd, where: Path, name: str):
    datasets = _import_datasets()
    if not isinstance(dd, datasets.DatasetDict) or any(s not in dd for s in SPLITS):
        raise InputFileError(f"{where}: expected a DatasetDict with splits {', '.join(SPLITS)}")
    for split in SPLITS:
        lacking = [c for c in COLUMNS[name] if c not in dd[split].column_names]
        if lacking:
            raise InputFileError(f"{where} ({split}): missing column(s) {', '.join(lacking)}")
    return dd
