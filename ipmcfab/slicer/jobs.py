"""Slice what a user names: a shape/robot spec, a preset, or a mesh file (``ipmcfab slice``).

``--set key=value`` overrides are routed by their key: ``material.<field>`` to the material
file (``material.printing.nozzle_temp_c=310``), ``printer.<field>`` to the printer file, a
:class:`~ipmcfab.slicer.settings.SliceSettings` field (``perimeters=3``) to the slicer, and
anything else to the input spec (``wall_mm=1.0``; on a robot ``body.wall_mm=1.0``).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Protocol, TypeVar

from ipmcfab.errors import PrintabilityError
from ipmcfab.progress import ProgressCallback
from ipmcfab.slicer.meshes import SolidMesh, read_clean_stl
from ipmcfab.slicer.pipeline import SliceResult, slice_part
from ipmcfab.slicer.settings import SliceSettings, settings_from_overrides
from ipmcfab.specs.materials import Material, load_material
from ipmcfab.specs.printer import Printer, load_printer

if TYPE_CHECKING:
    from ipmcfab.geometry import Part

__all__ = [
    "SliceJob",
    "RoutedOverrides",
    "route_overrides",
    "slice_stock",
    "load_parts",
    "slice_each",
    "slice_input",
]


class _Named(Protocol):
    @property
    def name(self) -> str: ...


PartT = TypeVar("PartT", bound=_Named)
ResultT = TypeVar("ResultT")


@dataclass(frozen=True)
class RoutedOverrides:
    """``--set`` items split by where they go (each a tuple of ``key=value`` strings)."""

    material: tuple[str, ...]
    printer: tuple[str, ...]
    settings: tuple[str, ...]
    spec: tuple[str, ...]


@dataclass(frozen=True)
class SliceJob:
    """Everything one ``ipmcfab slice`` run produced: one result per distinct part."""

    source: str
    is_robot: bool
    results: tuple[SliceResult, ...]
    material: Material
    printer: Printer
    settings: SliceSettings


def route_overrides(items: tuple[str, ...]) -> RoutedOverrides:
    """Split ``key=value`` items by key (see the module docstring)."""
    material, printer, settings, spec = [], [], [], []
    fields = set(SliceSettings.model_fields)
    for item in items:
        key = item.partition("=")[0].strip()
        head, _, rest = item.partition(".")
        if head == "material" and "=" in rest:
            material.append(rest)
        elif head == "printer" and "=" in rest:
            printer.append(rest)
        elif key in fields:
            settings.append(item)
        else:
            spec.append(item)
    return RoutedOverrides(tuple(material), tuple(printer), tuple(settings), tuple(spec))


def slice_stock(
    material: str, printer: str, layer_height_mm: float | None, overrides: tuple[str, ...]
) -> tuple[RoutedOverrides, Material, Printer, SliceSettings]:
    """The routed ``--set`` items and the material, printer and settings they modify."""
    routed = route_overrides(tuple(overrides))
    mat = load_material(material, routed.material)
    prn = load_printer(printer, routed.printer)
    settings = settings_from_overrides(routed.settings, layer_height_mm=layer_height_mm)
    return routed, mat, prn, settings


def load_parts(source: str | Path, spec_overrides: tuple[str, ...]) -> tuple[bool, list[Part]]:
    """(is it a robot, its distinct parts) of a spec, preset or mesh file, through the importer."""
    from ipmcfab.geometry import Assembly, load_input

    loaded = load_input(source, spec_overrides)
    if isinstance(loaded, Assembly):
        return True, list(loaded.parts.values())
    return False, [loaded]


def slice_each(
    parts: Sequence[PartT], printer: Printer, slice_one: Callable[[PartT], ResultT]
) -> tuple[ResultT, ...]:
    """``slice_one`` of each part; a part's :class:`PrintabilityError` names it and ``printer``."""
    results = []
    for part in parts:
        try:
            results.append(slice_one(part))
        except PrintabilityError as exc:
            msg = f"{part.name} on {printer.name}: {exc}"
            raise PrintabilityError(msg, field=exc.field) from exc
    return tuple(results)


def slice_input(
    source: str | Path,
    material: str = "xr-resin",
    printer: str = "ipmc-printer",
    layer_height_mm: float | None = None,
    overrides: tuple[str, ...] = (),
    progress: ProgressCallback | None = None,
    strict: bool = False,
) -> SliceJob:
    """Load ``source`` and slice it; a robot gives one result per distinct part.

    A feature narrower than the minimum bead is left out and said in each result's
    ``left_out``; ``strict`` refuses the part instead. Raises the loaders'
    :class:`SpecError`/:class:`MeshError`, a :class:`PrintabilityError` for a part the printer
    cannot make (larger than the build volume, nothing wide enough to print, or left-out
    features under ``strict``), and the slicer's errors; nothing is written.
    """
    routed, mat, prn, settings = slice_stock(material, printer, layer_height_mm, overrides)
    # A clean binary STL is sliced as it is; anything else goes through the importer, which
    # repairs what it can (and imports trimesh, which the clean path never needs).
    clean = None
    if str(source).lower().endswith(".stl") and not routed.spec:
        clean = read_clean_stl(source)
    parts: Sequence[Part | SolidMesh]
    if clean is not None:
        is_robot, parts = False, [clean]
    else:
        is_robot, parts = load_parts(source, routed.spec)
    results = slice_each(
        parts, prn, lambda part: slice_part(part, mat, prn, settings, progress, strict=strict)
    )
    return SliceJob(
        source=str(source),
        is_robot=is_robot,
        results=results,
        material=mat,
        printer=prn,
        settings=settings,
    )
