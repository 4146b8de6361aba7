"""Base model, TOML loading and ``--set`` overrides shared by every input file.

Every input file is a frozen pydantic model with ``extra="forbid"``: a misspelt key is an
error that names it. Loading goes through :func:`load_spec`, which turns every failure
(missing file, malformed TOML, empty file, invalid field) into a one-line
:class:`~ipmcfab.errors.SpecError` that names the file and the field.
"""

from __future__ import annotations

import tomllib
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Annotated, Any, TypeVar

from pydantic import AfterValidator, BaseModel, ConfigDict, Field, ValidationError, model_validator

from ipmcfab.errors import SpecError

__all__ = [
    "Spec",
    "Provenanced",
    "load_toml",
    "apply_overrides",
    "parse_spec",
    "load_spec",
    "format_validation_error",
    "FileName",
]

SpecT = TypeVar("SpecT", bound=BaseModel)


def _plain_file_name(value: str) -> str:
    # A name with "/" or ".." wrote the part's files outside the -o folder.
    if value in (".", "..") or any(c in value for c in "/\\\x00"):
        raise ValueError(
            f"{value!r} names the output files: use one plain name, without '/' or '\\'"
        )
    return value


#: A spec's ``name`` that becomes output file names: one path component, never a path.
FileName = Annotated[str, Field(min_length=1), AfterValidator(_plain_file_name)]


class Spec(BaseModel):
    """Base of every input model: immutable, unknown keys refused."""

    model_config = ConfigDict(frozen=True, extra="forbid")


class Provenanced(Spec):
    """A table of constants, each of which must say where it comes from.

    ``provenance`` maps every other field name to a string starting with ``source:`` (the
    paper's section, a datasheet) or ``assumption:`` (why the value was chosen).
    """

    provenance: dict[str, str]

    @model_validator(mode="after")
    def _every_constant_has_provenance(self) -> Provenanced:
        fields = [name for name in type(self).model_fields if name != "provenance"]
        missing = [name for name in fields if name not in self.provenance]
        if missing:
            raise ValueError(
                f"provenance has no entry for {', '.join(missing)}: "
                "add 'source: ...' or 'assumption: ...' for each"
            )
        unknown = [name for name in self.provenance if name not in fields]
        if unknown:
            raise ValueError(f"provenance names unknown field(s) {', '.join(unknown)}")
        for name, text in self.provenance.items():
            if not text.startswith(("source:", "assumption:")):
                raise ValueError(
                    f"provenance.{name} must start with 'source:' or 'assumption:', got {text!r}"
                )
        return self

    def provenance_of(self, field: str) -> str:
        """Return the provenance string of ``field``."""
        return self.provenance[field]


def load_toml(path: str | Path) -> dict[str, Any]:
    """Read a TOML file into a dict; any failure is a one-line :class:`SpecError`."""
    path = Path(path)
    if not path.is_file():
        raise SpecError(f"{path}: no such file")
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise SpecError(f"{path}: cannot read: {exc}") from exc
    if not text.strip():
        raise SpecError(f"{path}: file is empty")
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise SpecError(f"{path}: malformed TOML: {exc}") from exc
    if not data:
        raise SpecError(f"{path}: file has no keys")
    return data


def _parse_value(text: str) -> Any:
    """Parse an override value as a TOML literal, falling back to a bare string."""
    try:
        return tomllib.loads(f"v = {text}")["v"]
    except tomllib.TOMLDecodeError:
        return text


def apply_overrides(data: Mapping[str, Any], overrides: Iterable[str]) -> dict[str, Any]:
    """Return a copy of ``data`` with ``key=value`` overrides applied.

    Dotted keys reach into tables (``pocket.depth_mm=2``). Values are TOML literals
    (``3``, ``1.5``, ``true``, ``"text"``) or bare strings. The override is validated with
    the rest of the spec when it is parsed.
    """
    result: dict[str, Any] = _deep_copy(data)
    for item in overrides:
        if "=" not in item:
            raise SpecError(f"--set {item!r}: expected key=value")
        key, _, raw = item.partition("=")
        key = key.strip()
        if not key:
            raise SpecError(f"--set {item!r}: empty key")
        parts = key.split(".")
        table = result
        for part in parts[:-1]:
            child = table.setdefault(part, {})
            if not isinstance(child, dict):
                raise SpecError(f"--set {key}: {part} is not a table")
            table = child
        table[parts[-1]] = _parse_value(raw.strip())
    return result


def _deep_copy(data: Mapping[str, Any]) -> dict[str, Any]:
    return {k: _deep_copy(v) if isinstance(v, Mapping) else v for k, v in data.items()}


def format_validation_error(exc: ValidationError) -> str:
    """Render a pydantic error as ``field: message`` pairs on one line."""
    parts = []
    for err in exc.errors():
        loc = ".".join(str(p) for p in err["loc"]) or "(top level)"
        msg = err["msg"].removeprefix("Value error, ")
        if err["type"] == "extra_forbidden":
            msg = "unknown field"
        parts.append(f"{loc}: {msg}")
    return "; ".join(parts)


def parse_spec(model: type[SpecT], data: Mapping[str, Any], source: str | Path) -> SpecT:
    """Validate ``data`` against ``model``; errors name ``source`` and the field."""
    try:
        return model.model_validate(data)
    except ValidationError as exc:
        raise SpecError(f"{source}: {format_validation_error(exc)}") from exc


def load_spec(model: type[SpecT], path: str | Path, overrides: Iterable[str] = ()) -> SpecT:
    """Load ``path`` as TOML, apply ``overrides`` and validate it as ``model``."""
    data = apply_overrides(load_toml(path), overrides)
    return parse_spec(model, data, path)
