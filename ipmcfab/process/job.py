"""One call from command-line arguments to a planned protocol (what ``ipmcfab protocol`` runs)."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from ipmcfab.errors import ProcessError
from ipmcfab.geometry.coupon import stepped_coupon
from ipmcfab.geometry.inputs import load_face_groups, load_input
from ipmcfab.geometry.part import Part
from ipmcfab.process.options import ProtocolOptions
from ipmcfab.process.protocol import Protocol, parts_of, plan_protocol
from ipmcfab.process.unroll import unrolled_svg
from ipmcfab.progress import ProgressCallback
from ipmcfab.slicer.analysis import analyze_gcode
from ipmcfab.specs.chemistry import load_chemistry_recipe
from ipmcfab.specs.materials import load_material
from ipmcfab.specs.printer import load_printer

__all__ = ["protocol_job", "drawings", "witness_coupon_stl"]

_NO_DRAWING = "svg: the unrolled drawing is made for linear actuators; this input has none"


def protocol_job(
    source: str,
    options: ProtocolOptions | None = None,
    *,
    overrides: Sequence[str] = (),
    regions: str | None = None,
    material: str = "xr-resin",
    recipe: str = "carrico2019",
    recipe_overrides: Sequence[str] = (),
    printer: str = "ipmc-printer",
    gcode: str | None = None,
    drawing: bool = False,
    progress: ProgressCallback | None = None,
    mask_material: str | None = None,
    mask_mode: str | None = None,
) -> Protocol:
    """Load the input, material, recipe and printer by name and plan the protocol.

    source : preset, spec file or mesh (see :func:`ipmcfab.geometry.load_input`).
    options : the wet-protocol settings (:class:`~ipmcfab.process.options.ProtocolOptions`).
    overrides : ``key=value`` on the shape/robot spec; recipe_overrides on the recipe
    (``plating.salt_concentration_mol_per_l=0.003``). regions : face-groups JSON of a mesh.
    gcode : a G-code file of the part(s), for the filament length. drawing : the caller wants
    :func:`drawings`; refuse early when the input has no linear actuator. mask_material,
    mask_mode : the gaps are printed in this mask (:func:`~ipmcfab.process.masking.plan_masks`).
    """
    groups = load_face_groups(regions) if regions else None
    item = load_input(source, overrides, groups)
    if drawing and not any(p.kind == "linear_actuator" for p, _ in parts_of(item)):
        raise ProcessError(_NO_DRAWING, field="svg")
    mat = load_material(material)
    rec = load_chemistry_recipe(recipe, tuple(recipe_overrides))
    prn = load_printer(printer)
    diameter = prn.filament_diameter_mm
    masks = None
    if mask_material is not None or mask_mode is not None:  # the mask modules load only then
        from ipmcfab.process.masking import plan_masks

        masks = plan_masks(item, mask_material, rec, mask_mode, prn.nozzle_diameter_mm)
    gcode_mm3 = None
    if gcode is not None:
        path = Path(gcode)
        try:
            text = path.read_text(encoding="utf-8", errors="replace")
        except OSError as exc:
            raise ProcessError(f"{path}: cannot read the G-code: {exc}", field="gcode") from exc
        gcode_mm3 = analyze_gcode(text, diameter, mat.printing.density_g_cm3).filament_mm3
    return plan_protocol(
        item,
        mat,
        rec,
        options,
        filament_diameter_mm=diameter,
        gcode_part_mm3=gcode_mm3,
        progress=progress,
        masks=masks,
    )


def drawings(protocol: Protocol) -> dict[str, str]:
    """Unrolled SVG of every linear actuator in the protocol, by part name.

    Raises ProcessError when there is none (a mesh, a gripper) or it has no electrode pairs.
    """
    out = {}
    for plan in protocol.parts:
        part: Part = plan.part
        if part.kind == "linear_actuator":
            out[part.name] = unrolled_svg(part, plan.segmentation)
    if not out:
        raise ProcessError(_NO_DRAWING, field="svg")
    return out


def witness_coupon_stl(recipe: str = "carrico2019", recipe_overrides: Sequence[str] = ()) -> bytes:
    """The recipe's stepped witness coupon as binary STL (mm), to print beside the part."""
    hy = load_chemistry_recipe(recipe, tuple(recipe_overrides)).hydrolysis
    mesh = stepped_coupon(hy.coupon_width_mm, hy.coupon_step_length_mm, hy.coupon_steps_mm)
    data = mesh.export(file_type="stl")
    assert isinstance(data, bytes)
    return data
