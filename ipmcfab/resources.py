"""Where the shipped presets (shapes/) and data (recipes/) live, and name lookup in them.

They are stored inside the package (``ipmcfab/data``) so an installed ipmcfab carries them;
the repository's top-level ``shapes`` and ``recipes`` are links to the same folders.
"""

from __future__ import annotations

from pathlib import Path

from ipmcfab.errors import SpecError

__all__ = ["data_dir", "shapes_dir", "recipes_dir", "find_preset", "find_recipe", "list_names"]


def data_dir() -> Path:
    """Return the folder holding ``shapes/`` and ``recipes/``."""
    return Path(__file__).resolve().parent / "data"


def shapes_dir() -> Path:
    """Return the folder of shape and robot presets."""
    return data_dir() / "shapes"


def recipes_dir() -> Path:
    """Return the folder of materials, printers and chemistry recipes."""
    return data_dir() / "recipes"


def list_names(folder: Path) -> list[str]:
    """Return the stems of the ``*.toml`` files in ``folder``, sorted."""
    return sorted(p.stem for p in folder.glob("*.toml"))


def _resolve(name_or_path: str | Path, folder: Path, what: str, plural: str) -> Path:
    candidate = Path(name_or_path)
    if candidate.suffix == ".toml" and candidate.is_file():
        return candidate
    named = folder / f"{Path(name_or_path).stem}.toml"
    if named.is_file() and candidate.parent == Path("."):
        return named
    if candidate.is_file():
        return candidate
    known = ", ".join(list_names(folder)) or "none"
    raise SpecError(f"unknown {what} {str(name_or_path)!r}: known {plural} are {known}")


def find_preset(name_or_path: str | Path) -> Path:
    """Resolve a shape/robot preset name (``linear-actuator``) or a path to a spec file."""
    return _resolve(name_or_path, shapes_dir(), "shape", "shapes")


def find_recipe(kind: str, name_or_path: str | Path) -> Path:
    """Resolve a recipe by kind (``materials``, ``printers``, ``chemistry``) and name or path."""
    singular = {"materials": "material", "printers": "printer", "chemistry": "chemistry"}
    what = singular.get(kind, kind)
    plural = {"chemistry": "chemistry recipes"}.get(kind, kind)
    return _resolve(name_or_path, recipes_dir() / kind, what, plural)
