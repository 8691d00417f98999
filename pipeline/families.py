"""Task families: a folder under ``domains/`` named in ``families=[...]``, or any path to one."""

from __future__ import annotations

from pathlib import Path

REPO_ROOT = Path(__file__).resolve().parents[1]
DOMAINS_DIR = REPO_ROOT / "domains"


def resolve_family(name: str) -> Path:
    """The folder of a family; raises FileNotFoundError naming both places looked at."""
    as_path = Path(name).expanduser()
    if as_path.is_dir():
        return as_path.resolve()
    bundled = DOMAINS_DIR / name
    if bundled.is_dir():
        return bundled
    raise FileNotFoundError(f"family '{name}' is neither a folder under {DOMAINS_DIR} nor a path to a folder")


def family_name(name: str) -> str:
    """The family's short name: its folder's name."""
    return resolve_family(name).name


def bundled_families() -> list[str]:
    return sorted(p.name for p in DOMAINS_DIR.iterdir() if p.is_dir()) if DOMAINS_DIR.is_dir() else []
