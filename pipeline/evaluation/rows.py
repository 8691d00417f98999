"""The rows of an evaluation: which model answers, from where, and a fingerprint of what it is.

``eval.models`` entries:
- ``sft`` | ``dpo`` | ``cpo``: the model that stage saved under ``<run>/<stage>/model``;
- ``base``: ``model.path``, or (train=tiny, no model.path) the tiny base model sft built;
- ``planner``: the symbolic planner (``eval.planner_mode``), the upper reference;
- ``llm``: the run's ``llm`` config as it is (an OpenAI-compatible endpoint, recorded answers, ...);
- anything else: a local model folder.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from omegaconf import DictConfig, OmegaConf

from pipeline.errors import ConfigError, MissingUpstreamError
from pipeline.io import content_hash, file_hash

TRAINED = ("sft", "dpo", "cpo")


@dataclass(frozen=True)
class Row:
    name: str  # the label in results and reports
    kind: str  # stage | path | endpoint | llm | planner
    source: str  # model folder, endpoint URL, backend, or planner mode
    fingerprint: str  # changes when the model does (a trained stage's manifest hash, the llm config, ...)


def folder_fingerprint(path: Path) -> str:
    """Changes when the model in the folder does: name, size and mtime of every file (weights are not read)."""
    files = sorted(p for p in path.rglob("*") if p.is_file())
    return content_hash([(str(p.relative_to(path)), p.stat().st_size, p.stat().st_mtime_ns) for p in files])


def _folder_row(name: str, kind: str, path: Path, fingerprint: str) -> Row:
    from pipeline.llm.transformers_backend import check_model_dir

    check_model_dir(str(path))  # a clear error before anything loads
    return Row(name, kind, str(path), f"{fingerprint}:{folder_fingerprint(path)}")


def resolve_row(spec: str, cfg: DictConfig, run_dir: Path) -> Row:
    if spec in TRAINED:
        manifest = run_dir / spec / "manifest.json"
        if not manifest.exists():
            raise MissingUpstreamError("evaluate", spec, cfg.run, str(manifest))
        return _folder_row(spec, "stage", run_dir / spec / "model", file_hash(manifest))
    if spec == "base":
        if cfg.model.path:
            return _folder_row("base", "path", Path(cfg.model.path).expanduser(), str(cfg.model.path))
        tiny = run_dir / "sft" / "base_model"
        if not (run_dir / "sft" / "manifest.json").exists() or not tiny.is_dir():
            raise ConfigError([("eval.models: 'base' needs model.path, or a finished sft stage that built the "
                               f"tiny base model ({tiny})")])  # fmt: skip
        return _folder_row("base", "path", tiny, file_hash(run_dir / "sft" / "manifest.json"))
    if spec == "planner":
        return Row(
            "planner",
            "planner",
            str(cfg.eval.planner_mode),
            f"{cfg.eval.planner_mode}:{cfg.eval.planner_timeout}",
        )
    if spec == "llm":
        llm = OmegaConf.to_container(cfg.llm, resolve=True)
        kind = "endpoint" if llm.get("backend") == "openai" else "llm"
        source = llm.get("base_url") if kind == "endpoint" else llm.get("backend")
        name = str(llm.get("model") or llm.get("backend"))
        return Row(name, kind, str(source), repr(sorted(llm.items())))
    path = Path(spec).expanduser()
    return _folder_row(path.name or spec, "path", path, f"{path.resolve()}")


def resolve_rows(cfg: DictConfig, run_dir: Path) -> list[Row]:
    rows = [resolve_row(str(spec), cfg, run_dir) for spec in cfg.eval.models]
    names = [r.name for r in rows]
    dupes = sorted({n for n in names if names.count(n) > 1})
    if dupes:
        raise ConfigError([f"eval.models: two rows are both named {d!r}" for d in dupes])
    return rows


def model_llm_config(row: Row, cfg: DictConfig) -> dict | DictConfig:
    """The llm config that answers for a model row."""
    if row.kind in ("llm", "endpoint"):
        return cfg.llm
    e = cfg.eval
    out = {"backend": e.backend, "model": row.source, "dtype": e.dtype}
    if e.backend == "transformers":
        out.update(device=e.device, batch_size=int(e.batch_size))
    return out
