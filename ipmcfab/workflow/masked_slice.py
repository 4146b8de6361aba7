"""``ipmcfab slice --mask-material NAME``: what a user names, sliced for two tools.

Loaded only when a mask is asked for, so a plain ``ipmcfab slice`` imports nothing more.
The input must be a part with electrode regions (a shape or robot spec, a preset, or a mesh
with face groups); ``--set`` is routed as for :func:`~ipmcfab.slicer.jobs.slice_input`.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from ipmcfab.process.masking import plan_mask
from ipmcfab.progress import ProgressCallback
from ipmcfab.slicer.jobs import load_parts, slice_each, slice_stock
from ipmcfab.slicer.mask import resolve_mask_mode
from ipmcfab.slicer.masked import MaskedSliceResult, slice_masked
from ipmcfab.slicer.preview import preview_png
from ipmcfab.slicer.settings import SliceSettings
from ipmcfab.specs.mask import MaskMaterial, load_mask_material
from ipmcfab.specs.materials import Material
from ipmcfab.specs.printer import Printer

if TYPE_CHECKING:
    import trimesh

    from ipmcfab.geometry import Part
    from ipmcfab.geometry.assembly import Assembly
    from ipmcfab.workflow.results import PartBuild

__all__ = [
    "MaskedSliceJob",
    "slice_masked_input",
    "masked_preview_png",
    "material_objects",
    "masked_assembly_3mf",
    "masked_assembly_stage",
    "MASK_RECIPE",
]

#: The chemistry recipe whose Pt penetration, gap width and hydrolysis the mask plan reads.
MASK_RECIPE = "carrico2019"


@dataclass(frozen=True)
class MaskedSliceJob:
    """One masked ``ipmcfab slice`` run: one result per distinct part."""

    source: str
    is_robot: bool
    results: tuple[MaskedSliceResult, ...]
    material: Material
    mask: MaskMaterial
    printer: Printer
    settings: SliceSettings


def slice_masked_input(
    source: str | Path,
    mask_material: str,
    material: str = "xr-resin",
    printer: str = "ipmc-printer",
    layer_height_mm: float | None = None,
    overrides: tuple[str, ...] = (),
    progress: ProgressCallback | None = None,
    strict: bool = False,
    mask_mode: str | None = None,
    recipe: str = MASK_RECIPE,
) -> MaskedSliceJob:
    """Load ``source`` and slice each distinct part with ``mask_material`` on its gaps.

    mask_mode : one of ``MASK_MODES`` (None: ``DEFAULT_MASK_MODE``).
    """
    from ipmcfab.specs.chemistry import load_chemistry_recipe

    mode = resolve_mask_mode(mask_mode, mask_material)
    mask = load_mask_material(mask_material)
    routed, mat, prn, settings = slice_stock(material, printer, layer_height_mm, overrides)
    chemistry = load_chemistry_recipe(recipe)
    # A plain mesh has no electrode regions: the importer's Part is what the mask plan reads.
    is_robot, parts = load_parts(source, routed.spec)

    def slice_one(part: Part) -> MaskedSliceResult:
        plan = plan_mask(part, mask, chemistry, mode, nozzle_diameter_mm=prn.nozzle_diameter_mm)
        return slice_masked(part, mat, plan, prn, settings, progress, strict=strict)

    results = slice_each(parts, prn, slice_one)
    return MaskedSliceJob(str(source), is_robot, results, mat, mask, prn, settings)


def masked_preview_png(result: MaskedSliceResult, title: str) -> bytes:
    """The toolpath preview of a masked print, the mask's beads in their own colour."""
    flat = result.flat_layers()
    return preview_png([lp for lp, _ in flat], title, tools=[tools for _, tools in flat])


def material_objects(
    label: str, body: trimesh.Trimesh, strips: trimesh.Trimesh, material: str, mask: str
) -> tuple[tuple[str, str], dict[str, trimesh.Trimesh], dict[str, tuple[str, str]]]:
    """A masked part's two 3MF objects: (their names, name -> solid, name -> (material, colour)).

    ``<label> (<material>, T0)`` is the part without its strips, in the part's outer-wall
    colour; ``<label> mask (<mask>, T1)`` is the strips, in the mask's colour.
    """
    from ipmcfab.slicer.preview import MASK_COLOUR, ROLE_COLOURS

    own, printed = f"{label} ({material}, T0)", f"{label} mask ({mask}, T1)"
    objects = {own: body, printed: strips}
    materials = {own: (material, ROLE_COLOURS["external_perimeter"]), printed: (mask, MASK_COLOUR)}
    return (own, printed), objects, materials


def masked_assembly_3mf(
    assembly: Assembly,
    solids: Mapping[str, tuple[trimesh.Trimesh, trimesh.Trimesh]],
    material: str,
    mask: str,
) -> bytes:
    """The robot's 3MF in two materials: per module, its part in ``material`` and its mask.

    solids : part name -> (part without its strips, mask strips), in the part's frame (mm),
    as :func:`~ipmcfab.slicer.masksolid.material_solids` gives them. Each distinct part's two
    solids are stored once, each tied to its material (``<basematerials>``); each module is an
    item of two components at the module's placement. Objects and items are named as in the
    single-material assembly (:func:`~ipmcfab.geometry.export.assembly_file`).
    """
    from ipmcfab.geometry.export import object_labels
    from ipmcfab.geometry.threemf import threemf_bytes

    label = object_labels(assembly.parts)
    objects: dict[str, trimesh.Trimesh] = {}
    materials: dict[str, tuple[str, str]] = {}
    pair: dict[str, tuple[str, str]] = {}
    for key, part in assembly.parts.items():
        body, strips = solids[part.name]
        pair[key], part_objects, part_materials = material_objects(
            label[key], body, strips, material, mask
        )
        objects |= part_objects
        materials |= part_materials
    items = [
        (f"{k}-{letter}-{label[key]}", pair[key], matrix)
        for k, (letter, key, matrix) in enumerate(assembly.modules)
    ]
    return threemf_bytes(objects, items, materials)


def masked_assembly_stage(
    assembly: Assembly, parts: Sequence[PartBuild], material: str, mask: str, out: Path
) -> dict[str, str]:
    """Rewrite the robot's 3MF (``robot/<name>.3mf``) in two materials.

    parts : the built parts; each one's ``materials_3mf`` (its part and its mask, written by
    the masked slice stage) gives its two solids. Returns ``{"assembly": path}``.
    """
    from ipmcfab.geometry.threemf import read_threemf
    from ipmcfab.workflow.parts import write_file
    from ipmcfab.workflow.robot import ROBOT_FOLDER

    solids = {}
    for built in parts:
        (_, body), (_, strips) = read_threemf(out / built.files["materials_3mf"])
        solids[built.name] = (body, strips)
    data = masked_assembly_3mf(assembly, solids, material, mask)
    return {"assembly": write_file(out, f"{ROBOT_FOLDER}/{assembly.name}.3mf", data)}
