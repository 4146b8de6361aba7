"""Base model, TOML loading and ``key=value`` overrides shared by every input file.

Every input file is a frozen pydantic model with ``extra="forbid"``: a misspelt key is an
error that names it. Loading goes through :func:`load_spec`, which turns every failure
(missing file, malformed TOML, empty file, invalid field) into a one-line
:class:`~ipmcfab.errors.SpecError` that names the file and the field.
"""

from __future__ import annotations

import math
import tomllib
import types
import typing
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Annotated, Any, TypeVar

from pydantic import (
    AfterValidator,
    BaseModel,
    ConfigDict,
    Field,
    ValidationError,
    ValidationInfo,
    field_validator,
    model_validator,
)

from ipmcfab.errors import SpecError
from ipmcfab.io import input_file

__all__ = [
    "Spec",
    "Provenanced",
    "load_toml",
    "apply_overrides",
    "parse_spec",
    "load_spec",
    "format_validation_error",
    "FileName",
    "MAX_NAME_CHARS",
    "MAX_TABLE_DEPTH",
]

#: Longest ``name`` of a spec (characters). A name becomes file names with suffixes of up to
#: 13 characters (``.regions.json``); file systems allow 255 bytes, and a UTF-8 character takes
#: up to 4. Chosen: 60 characters is room for any descriptive name, and far from the limit.
MAX_NAME_CHARS = 60
#: Deepest nesting of tables in an input file or override. The deepest spec (a material's
#: ``[printing]``) is 2 deep; 32 is far beyond any real file and far below Python's recursion
#: limit, which a file of 5000 nested tables exceeded.
MAX_TABLE_DEPTH = 32

SpecT = TypeVar("SpecT", bound=BaseModel)


def _plain_file_name(value: str) -> str:
    # A name with "/" or ".." wrote the part's files outside the -o folder; a newline in a
    # file name breaks shells and every one-line message that quotes it.
    if value in (".", "..") or any(c in value for c in "/\\") or not value.isprintable():
        raise ValueError(
            f"{value!r} names the output files: use one plain name, without '/', '\\' or "
            "control characters (newline, tab)"
        )
    if len(value) > MAX_NAME_CHARS:
        raise ValueError(
            f"is {len(value)} characters long; it names the output files: "
            f"use at most {MAX_NAME_CHARS}"
        )
    return value


def _number_types(annotation: Any) -> set[type]:
    """The builtin scalar types a field's annotation admits (through Optional, tuple, ...)."""
    if annotation in (bool, int, float, str):
        return {annotation}
    found: set[type] = set()
    if typing.get_origin(annotation) in (
        typing.Union,
        types.UnionType,
        tuple,
        list,
        typing.Annotated,
    ):
        for arg in typing.get_args(annotation):
            found |= _number_types(arg)
    return found


#: A spec's ``name`` that becomes output file names: one path component, never a path.
FileName = Annotated[str, Field(min_length=1), AfterValidator(_plain_file_name)]


class Spec(BaseModel):
    """Base of every input model: immutable, unknown keys refused, numbers strict and finite.

    A number field takes an int or a float, never a boolean (``wall_mm = true`` was read as
    1.0 mm) or a string; NaN and infinity are refused (TOML spells them ``nan`` and ``inf``).
    """

    # defer_build: a model's validator is built when it first validates, not when its module
    # is imported, so a command pays only for the models it reads (measured: 7 ms of
    # ``ipmcfab slice``'s start-up).
    model_config = ConfigDict(frozen=True, extra="forbid", allow_inf_nan=False, defer_build=True)

    @field_validator("*", mode="before")
    @classmethod
    def _numbers_are_numbers(cls, value: Any, info: ValidationInfo) -> Any:
        field = cls.model_fields.get(info.field_name or "")
        if field is None:
            return value
        kinds = _number_types(field.annotation)
        if not kinds & {int, float} or kinds & {bool, str}:
            return value
        for item in value if isinstance(value, (list, tuple)) else (value,):
            if isinstance(item, bool):
                raise ValueError(f"{str(item).lower()} is a boolean: give a number")
            if isinstance(item, str):
                raise ValueError(f"{item!r} is text: give a number (without quotes)")
        return value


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
    path = input_file(path, "TOML file", SpecError)
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise SpecError(f"{path}: cannot read: {_reason(exc)}") from exc
    if not text.strip():
        raise SpecError(f"{path}: file is empty")
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise SpecError(f"{path}: malformed TOML: {exc}") from exc
    except RecursionError:
        raise SpecError(_too_deep(str(path))) from None
    if not data:
        raise SpecError(f"{path}: file has no keys")
    if _depth(data) > MAX_TABLE_DEPTH:
        raise SpecError(_too_deep(str(path)))
    return data


def _reason(exc: BaseException) -> str:
    return getattr(exc, "strerror", None) or str(exc)


def _too_deep(source: str) -> str:
    return f"{source}: tables nest more than {MAX_TABLE_DEPTH} deep: no ipmcfab file does"


def _depth(value: Any, limit: int = MAX_TABLE_DEPTH + 1) -> int:
    """Nesting depth of tables and arrays in ``value``, counted up to ``limit``."""
    if limit <= 0 or not isinstance(value, (Mapping, list)):
        return 0
    items = value.values() if isinstance(value, Mapping) else value
    return 1 + max((_depth(v, limit - 1) for v in items), default=0)


class Overridden(dict[str, Any]):
    """A spec's data after ``key=value`` overrides: remembers which key came from which one."""

    overrides: dict[str, str]


def _parse_value(text: str) -> Any:
    """Parse an override value as a TOML literal, falling back to a bare string."""
    try:
        value = tomllib.loads(f"v = {text}")["v"]
    except (tomllib.TOMLDecodeError, RecursionError):
        return text
    return value if _depth(value) <= MAX_TABLE_DEPTH else text


def apply_overrides(data: Mapping[str, Any], overrides: Iterable[str]) -> dict[str, Any]:
    """Return a copy of ``data`` with ``key=value`` overrides applied.

    Dotted keys reach into tables (``pocket.depth_mm=2``). Values are TOML literals
    (``3``, ``1.5``, ``true``, ``"text"``) or bare strings. The override is validated with
    the rest of the spec when it is parsed, and an error in an overridden field names the
    override, not the file (:func:`parse_spec` reads them from the returned :class:`Overridden`).
    """
    if _depth(data) > MAX_TABLE_DEPTH:
        raise SpecError(_too_deep("the spec"))
    result = Overridden(_deep_copy(data))
    result.overrides = dict(getattr(data, "overrides", {}))
    for item in overrides:
        if "=" not in item:
            raise SpecError(f"override {item!r}: expected key=value")
        key, _, raw = item.partition("=")
        key = key.strip()
        if not key:
            raise SpecError(f"override {item!r}: empty key")
        parts = key.split(".")
        if len(parts) > MAX_TABLE_DEPTH:
            raise SpecError(f"override {key}: " + _too_deep("the key").removeprefix("the key: "))
        table: dict[str, Any] = result
        for part in parts[:-1]:
            child = table.setdefault(part, {})
            if not isinstance(child, dict):
                raise SpecError(f"override {key}: {part} is not a table")
            table = child
        table[parts[-1]] = _parse_value(raw.strip())
        result.overrides[key] = item.strip()
    return result


def _deep_copy(data: Mapping[str, Any]) -> dict[str, Any]:
    return {k: _deep_copy(v) if isinstance(v, Mapping) else v for k, v in data.items()}


def _problem(err: Any) -> str:
    """The actual problem of one pydantic error, in words (NaN is not 'too large')."""
    value = err.get("input")
    if isinstance(value, float) and math.isnan(value):
        return "not a number (nan): give a finite number"
    if isinstance(value, float) and math.isinf(value):
        return f"{value} is infinite: give a finite number"
    if err["type"] == "extra_forbidden":
        return "unknown field"
    return str(err["msg"]).removeprefix("Value error, ")


def format_validation_error(exc: ValidationError) -> str:
    """Render a pydantic error as ``field: message`` pairs on one line."""
    return "; ".join(f"{_location(err)}: {_problem(err)}" for err in exc.errors())


def _location(err: Any) -> str:
    return ".".join(str(p) for p in err["loc"]) or "(top level)"


def _override_of(loc: str, overrides: Mapping[str, str]) -> str | None:
    for key, item in overrides.items():
        if loc == key or loc.startswith(key + ".") or key.startswith(loc + "."):
            return item
    return None


def parse_spec(model: type[SpecT], data: Mapping[str, Any], source: str | Path) -> SpecT:
    """Validate ``data`` against ``model``; errors name ``source`` and the field.

    An error in a field set by an override (see :func:`apply_overrides`) names the override
    (``override wall_mm=nan``), so a bad value is not blamed on the file it overrides.
    """
    try:
        return model.model_validate(data)
    except ValidationError as exc:
        overrides = getattr(data, "overrides", {})
        parts, fields = [], []
        for err in exc.errors():
            loc = _location(err)
            fields.append(loc)
            item = _override_of(loc, overrides)
            where = f"override {item} (on {source})" if item else str(source)
            parts.append(f"{where}: {loc}: {_problem(err)}")
        field = fields[0] if len(set(fields)) == 1 and fields[0] != "(top level)" else None
        raise SpecError("; ".join(parts), field=field) from exc
    except RecursionError:
        raise SpecError(_too_deep(str(source))) from None


def load_spec(model: type[SpecT], path: str | Path, overrides: Iterable[str] = ()) -> SpecT:
    """Load ``path`` as TOML, apply ``overrides`` and validate it as ``model``."""
    data = apply_overrides(load_toml(path), overrides)
    return parse_spec(model, data, path)
