"""The whole wet protocol of a part or a robot: plan it, then render it.

A robot's parts go through **one** set of baths together (they are hydrolysed and plated at
the same time): the bath immerses every printed piece side by side, the hydrolysis time is set
by the deepest part (the others simply dwell longer), the KOH and Pt amounts count every piece,
and the segmentation and wiring are listed per distinct part. This is the cheapest way to make
a robot; plan the parts one by one (call :func:`plan_protocol` on each Part) to change it.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from ipmcfab.errors import ProcessError
from ipmcfab.geometry.assembly import Assembly
from ipmcfab.geometry.part import Part
from ipmcfab.process.depth import PenetrationDepth, penetration_depth
from ipmcfab.process.filament import FilamentPlan, plan_filament
from ipmcfab.process.hydrolysis import (
    Bath,
    Conversion,
    HydrolysisTime,
    bath_volume_ml,
    check_temperature,
    conversion,
    hydrolysis_bath,
    hydrolysis_time,
)
from ipmcfab.process.options import MAX_BATH_ML, MIN_BATH_ML, ProtocolOptions
from ipmcfab.process.plating import PlatingLoad, PlatingPlan, plan_plating
from ipmcfab.process.render import hours
from ipmcfab.process.segmentation import (
    Segmentation,
    paper_polarity_note,
    segment,
    with_printed_gaps,
)
from ipmcfab.process.steps import (
    Step,
    finishing_steps,
    hydrolysis_steps,
    number_steps,
    plating_steps,
)
from ipmcfab.progress import ProgressCallback, report
from ipmcfab.specs.chemistry import ChemistryRecipe
from ipmcfab.specs.materials import Material

if TYPE_CHECKING:  # a plan without a mask imports no slicer code
    from ipmcfab.slicer.mask import MaskPlan

__all__ = ["PartPlan", "WireRow", "Protocol", "plan_protocol", "parts_of", "wiring_table"]


@dataclass(frozen=True)
class WireRow:
    """One drive channel of the whole device.

    channel : 0-based over the device. module : "B1", "L2" (robot, counted rear to front per
    letter) or the part's name. part : part name. pair, exterior, interior : what it drives.
    polarity : {motion: {"exterior": "+"/"-", "interior": ...}} ("+" = anode), forward first.
    forward_anode : the electrode on "+" when the drive is positive (extend / open).
    drive : the actuator whose voltage drives this pair, named as the dynamics and the build's
    waveforms name it ("body 1", "leg 2"; the part's name for a single part).
    """

    channel: int
    module: str
    part: str
    pair: int
    exterior: str
    interior: str
    polarity: dict[str, dict[str, str]]
    forward_anode: str = "exterior"
    drive: str = ""


@dataclass(frozen=True)
class PartPlan:
    """One distinct part in the baths: how many copies, its depths and its segmentation.

    depth : the whole part's (every point converts). active_depth : the electroded walls'
    (the deepest point whose nearest surface is an exterior electrode; equals depth for a part
    plated all over, and for a voxelised large mesh, where it is not separated).
    """

    part: Part
    count: int
    depth: PenetrationDepth
    active_depth: PenetrationDepth
    segmentation: Segmentation
    polymer_g: float


@dataclass(frozen=True)
class Protocol:
    """A planned protocol: the numbers of every stage and the numbered steps.

    name : what was planned. recipe_name, material_name : what it used. options : the settings.
    parts : the distinct parts. hydrolysis : the time the protocol uses, for the depth of
    ``depth_basis`` ("whole" or "active"); whole_hydrolysis, active_hydrolysis : both.
    bath, conversion, plating, filament : the stages.
    steps : numbered, with start offsets. warnings : things the user must read.
    provenance : recipe field -> "source: ..."/"assumption: ...", for every number used.
    """

    name: str
    recipe_name: str
    material_name: str
    options: ProtocolOptions
    parts: tuple[PartPlan, ...]
    depth_basis: str
    hydrolysis: HydrolysisTime
    whole_hydrolysis: HydrolysisTime
    active_hydrolysis: HydrolysisTime
    bath: Bath
    conversion: Conversion
    plating: PlatingPlan
    filament: FilamentPlan | None
    steps: tuple[Step, ...]
    wiring: tuple[WireRow, ...]
    warnings: tuple[str, ...]
    provenance: dict[str, str]

    @property
    def total_min(self) -> float:
        """Wall-clock time from the first step's start to the last step's end (min)."""
        return float(sum(s.duration_min for s in self.steps))

    @property
    def hands_on_min(self) -> float:
        """Attended time over all steps (min)."""
        return float(sum(s.hands_on_min for s in self.steps))

    def to_dict(self) -> dict[str, Any]:
        """Plain JSON-ready dict with every number of the protocol."""
        from ipmcfab.process.render import protocol_dict

        return protocol_dict(self)

    def to_markdown(self) -> str:
        """The protocol for people, carrying the same numbers as :meth:`to_dict`."""
        from ipmcfab.process.render import protocol_markdown

        return protocol_markdown(self)


def parts_of(item: Part | Assembly) -> list[tuple[Part, int]]:
    """The distinct parts of a part or a robot, each with its number of printed copies."""
    if isinstance(item, Part):
        return [(item, 1)]
    counts = Counter(key for _, key, _ in item.modules)
    return [(item.parts[key], counts[key]) for key in item.parts if counts[key]]


def wiring_table(
    item: Part | Assembly, segmentations: dict[str, Segmentation]
) -> tuple[WireRow, ...]:
    """Channels of every module (robot) or of the part, numbered in chain order.

    segmentations : by part name.
    """
    if isinstance(item, Part):
        modules = [(item.name, item.name, item)]
    else:
        seen: Counter[str] = Counter()
        modules = []
        for letter, key, _ in item.modules:
            seen[letter] += 1
            kind = "body" if letter == "B" else "leg"
            label = f"{letter}{seen[letter]}"
            modules.append((label, f"{kind} {seen[letter]}", item.parts[key]))
    rows: list[WireRow] = []
    for label, drive, part in modules:
        for ch in segmentations[part.name].channels:
            rows.append(
                WireRow(
                    len(rows),
                    label,
                    part.name,
                    ch.pair,
                    ch.exterior,
                    ch.interior,
                    ch.polarity,
                    ch.forward_anode,
                    drive,
                )
            )
    return tuple(rows)


def _provenance(recipe: ChemistryRecipe, material: Material) -> dict[str, str]:
    out = {}
    for section in ("hydrolysis", "plating", "segmentation", "filament", "protocol"):
        for field, text in getattr(recipe, section).provenance.items():
            out[f"{section}.{field}"] = text
    if material.chemistry is not None:
        for field, text in material.chemistry.provenance.items():
            out[f"material.chemistry.{field}"] = text
    out["material.printing.density_g_cm3"] = material.printing.provenance["density_g_cm3"]
    return out


def _electrode_faces(part: Part) -> np.ndarray:
    """(n_faces,) bool: the exterior electrodes (all plated faces when none is exterior)."""
    plated = np.array([r.plated for r in part.regions])[part.face_regions]
    exterior = np.array([r.plated and r.side == "exterior" for r in part.regions])
    faces = exterior[part.face_regions]
    return faces if faces.any() else plated


def _part_plans(
    item: Part | Assembly,
    recipe: ChemistryRecipe,
    density: float,
    progress: ProgressCallback | None,
    masks: Mapping[str, MaskPlan] | None = None,
) -> list[PartPlan]:
    pieces = parts_of(item)
    plans = []
    for i, (part, count) in enumerate(pieces):
        report(progress, i, len(pieces), f"depth of {part.name}")
        if part.volume_mm3 <= 0:
            raise ProcessError(f"part {part.name!r} has no volume: nothing to hydrolyse")
        depth = penetration_depth(part.mesh)
        faces = _electrode_faces(part)
        active = (
            depth if faces.all() or not faces.any() else penetration_depth(part.mesh, faces=faces)
        )
        seg = segment(part, recipe.segmentation.gap_width_mm)
        mask = (masks or {}).get(part.name)
        if mask is not None:
            strips = {g.between: g.strip_width_mm for g in mask.gaps}
            seg = with_printed_gaps(seg, strips, mask.mask.name, mask.mode)
        grams = part.volume_mm3 * density * 1e-3
        plans.append(PartPlan(part, count, depth, active, seg, grams))
    report(progress, len(pieces), len(pieces), "amounts")
    return plans


def _bath_ml(
    plans: list[PartPlan], polymer_g: float, recipe: ChemistryRecipe, options: ProtocolOptions
) -> tuple[float, str]:
    """The bath volume (mL) and what set it, checked against the parts and lab glassware."""
    if options.bath_ml is None:
        extents = np.repeat([p.part.mesh.extents for p in plans], [p.count for p in plans], axis=0)
        volume, basis = bath_volume_ml(extents, polymer_g, recipe.hydrolysis)
        if volume > MAX_BATH_ML:
            raise ProcessError(
                f"the pieces need a {volume:.0f} mL bath ({basis}), more than the "
                f"{MAX_BATH_ML:g} mL lab glassware holds: plan them in batches, or set bath_ml",
                field="bath_ml",
            )
        return max(volume, MIN_BATH_ML), basis
    parts_ml = sum(p.part.volume_mm3 * p.count for p in plans) / 1000.0
    if options.bath_ml <= parts_ml:
        raise ProcessError(
            f"bath_ml {options.bath_ml:g} is less than the parts' own volume ({parts_ml:.3g} mL): "
            "they cannot be immersed; leave bath_ml out for a bath sized from the parts",
            field="bath_ml",
        )
    return options.bath_ml, "user"


def _where(plan: PartPlan, depth: PenetrationDepth) -> str:
    x, y, z = depth.deepest_point_mm
    bound = (
        f" (voxel depth, within {depth.error_bound_mm:.3f} mm)" if depth.method == "voxel" else ""
    )
    return (
        f"{depth.depth_mm:.3f} mm deep at ({x:.2f}, {y:.2f}, {z:.2f}) mm in {plan.part.name}{bound}"
    )


def _hydrolysis_times(
    plans: list[PartPlan], recipe: ChemistryRecipe, options: ProtocolOptions
) -> tuple[HydrolysisTime, HydrolysisTime, str, str]:
    """Times for the deepest whole-part and active depths, and where each deepest point is."""
    temp, model = options.temperature_c, options.model
    whole = max(plans, key=lambda p: p.depth.depth_mm)
    active = max(plans, key=lambda p: p.active_depth.depth_mm)
    whole_time = hydrolysis_time(whole.depth.depth_mm * 1e3, recipe.hydrolysis, temp, model)
    active_time = hydrolysis_time(
        active.active_depth.depth_mm * 1e3, recipe.hydrolysis, temp, model
    )
    return whole_time, active_time, _where(whole, whole.depth), _where(active, active.active_depth)


def _depth_note(basis: str, whole: HydrolysisTime, active: HydrolysisTime) -> str:
    """Which depth governs the hydrolysis time, and what the other would take."""
    if abs(whole.depth_um - active.depth_um) < 1e-6:
        return (
            f"hydrolysis depth {whole.depth_um:.0f} um: the electroded walls and the whole part "
            "need the same"
        )
    if basis == "whole":
        return (
            f"hydrolysis is timed for the whole part ({whole.depth_um:.0f} um, "
            f"{hours(whole.total_min)}), as the paper's 'fully ionomeric' asks; the electroded "
            f"walls alone need {active.depth_um:.0f} um ({hours(active.total_min)}): the rest "
            "(blocks, protrusions) carries no electrode, and an unconverted core there only "
            "stays softer and swells less; set hydrolysis_depth = active to time it for the walls"
        )
    return (
        f"hydrolysis is timed for the electroded walls ({active.depth_um:.0f} um, "
        f"{hours(active.total_min)}); the whole part needs {whole.depth_um:.0f} um "
        f"({hours(whole.total_min)}), so the deeper blocks keep an unconverted core: softer, "
        "swelling less, a press fit that changes; the paper converts everything"
    )


def plan_protocol(
    item: Part | Assembly,
    material: Material,
    recipe: ChemistryRecipe,
    options: ProtocolOptions | None = None,
    *,
    filament_diameter_mm: float = 1.75,
    gcode_part_mm3: float | None = None,
    progress: ProgressCallback | None = None,
    masks: Mapping[str, MaskPlan] | None = None,
) -> Protocol:
    """Plan the hydrolysis, plating and segmentation of a part or a robot.

    item : a Part or an Assembly (all its pieces share the baths; see the module docstring).
    material : needs a ``[chemistry]`` section. recipe : a chemistry recipe.
    options : the user's settings (:class:`~ipmcfab.process.options.ProtocolOptions`).
    filament_diameter_mm : the printer's filament. gcode_part_mm3 : volume the G-code deposits
    (all pieces), used for the filament length instead of the mesh volume.
    masks : part name -> its :class:`~ipmcfab.slicer.mask.MaskPlan` when its gaps are printed
    in a mask material (``slice --mask-material``): those gaps are not cut, the mask's step is
    added, and a skin mask's widened strips come off the plated area.
    Raises ProcessError (one line, ``field`` set) for settings the recipe or the part cannot take.
    """
    opts = options or ProtocolOptions()
    if material.chemistry is None:
        raise ProcessError(
            f"material {material.name!r} has no [chemistry] section: add its "
            "equivalent_weight_g_per_eq",
            field="material",
        )
    check_temperature(recipe.hydrolysis, opts.temperature_c)
    ew = material.chemistry.equivalent_weight_g_per_eq
    density = material.printing.density_g_cm3
    plans = _part_plans(item, recipe, density, progress, masks)
    polymer_g = sum(p.polymer_g * p.count for p in plans)
    volume, basis = _bath_ml(plans, polymer_g, recipe, opts)
    whole, active, whole_where, active_where = _hydrolysis_times(plans, recipe, opts)
    depth_basis = opts.hydrolysis_depth or recipe.hydrolysis.depth_basis
    time, where = (whole, whole_where) if depth_basis == "whole" else (active, active_where)
    bath = hydrolysis_bath(volume, polymer_g, ew, recipe.hydrolysis, basis)
    conv = conversion(polymer_g, ew)
    masked = masks or {}
    plated = sum(
        (p.part.plated_area_mm2 - _strip_area(masked.get(p.part.name))) * p.count for p in plans
    )
    load = PlatingLoad(volume, plated, plated / 2.0, polymer_g, density, ew, time.depth_um)
    plating = plan_plating(recipe.plating, load, opts)
    filament = plan_filament(
        recipe.filament,
        filament_diameter_mm,
        density,
        gcode_part_mm3 or sum(p.part.volume_mm3 * p.count for p in plans),
        "G-code" if gcode_part_mm3 else "mesh volume",
    )
    steps = (
        hydrolysis_steps(recipe, time, bath, conv, where, opts.witness_coupon)
        + plating_steps(recipe, plating)
        + finishing_steps(recipe, [(p.segmentation, p.count) for p in plans])
    )
    return Protocol(
        name=item.name,
        recipe_name=recipe.name,
        material_name=material.name,
        options=opts,
        parts=tuple(plans),
        depth_basis=depth_basis,
        hydrolysis=time,
        whole_hydrolysis=whole,
        active_hydrolysis=active,
        bath=bath,
        conversion=conv,
        plating=plating,
        filament=filament,
        steps=number_steps(steps),
        wiring=wiring_table(item, {p.part.name: p.segmentation for p in plans}),
        warnings=_warnings(plans, bath, plating, _depth_note(depth_basis, whole, active))
        + _mask_notes(plans, masked),
        provenance=_provenance(recipe, material),
    )


def _strip_area(mask: MaskPlan | None) -> float:
    """Face area (mm^2) a mask's strips take from the plated area beyond the designed gaps."""
    return 0.0 if mask is None else mask.strip_area_mm2


def _mask_notes(plans: list[PartPlan], masks: Mapping[str, MaskPlan]) -> tuple[str, ...]:
    """What a printed mask changes in the electrode's numbers, part by part."""
    notes = []
    for p in plans:
        mask = masks.get(p.part.name)
        if mask is None:
            continue
        head = (
            f"part {p.part.name!r}: {len(mask.gaps)} gaps printed in {mask.mask.name} "
            f"({mask.mode}); nothing is cut there. In the stain check the mask strips stay "
            + (
                "white: that is the mask, not unconverted precursor"
                if mask.mode == "through-wall"
                else "white, and so does the band of precursor the skin keeps unconverted "
                "under each strip (by design); elsewhere the section must stain"
            )
        )
        extra = mask.strip_area_mm2
        if extra <= 0:
            notes.append(
                f"{head}. The hydrolysis front cannot enter the mask, so the strips are the "
                "designed gaps, not widened (a skin mask would be: "
                f"{mask.hydrolysis_note}). The plated area, hence C, and the through-wall R "
                "of each pair are unchanged; the strips also cut the ionic path between "
                "neighbouring pairs, which the estimate does not model"
            )
        else:
            share = extra / max(p.part.plated_area_mm2, 1e-12)
            notes.append(
                f"{head}. {mask.hydrolysis_note[0].upper()}{mask.hydrolysis_note[1:]}, also "
                "sideways under the skin, so the skin strips are "
                f"{mask.widening_mm:.2f} mm wider than the gaps and "
                f"take {extra:.0f} mm2 ({100 * share:.1f} %) off the plated area: C, "
                f"proportional to that area, drops by {100 * share:.1f} % (the estimate uses "
                "the designed regions, so its C is that much high); the through-wall R of a "
                "pair is unchanged"
            )
    return tuple(notes)


def _warnings(
    plans: list[PartPlan], bath: Bath, plating: PlatingPlan, depth_note: str
) -> tuple[str, ...]:
    warnings = [depth_note, *bath.warnings, *plating.notes]
    for p in plans:
        if p.depth.method == "voxel":
            warnings.append(
                f"part {p.part.name!r} has {len(p.part.mesh.faces)} faces: its depth comes from "
                f"a voxel grid, {p.depth.depth_mm:.3f} mm within {p.depth.error_bound_mm:.3f} mm "
                "(the active depth is not separated on it)"
            )
        note = paper_polarity_note(p.segmentation)
        if note is not None:
            warnings.append(note)
        if p.part.kind not in ("linear_actuator", "gripper") and len(p.segmentation.channels) > 1:
            warnings.append(
                f"wiring of {p.part.name!r}: every pair is wired exterior + for the forward "
                "motion, the paper's convention; no mechanics model covers an imported mesh, "
                "and on a closed ring pairs where the bending moment changes sign need the "
                "opposite polarity (a generated linear actuator gets it from its geometry)"
            )
        if not p.segmentation.channels:
            warnings.append(
                f"part {p.part.name!r} has no interior/exterior electrode pair: it is plated all "
                "over; give face groups to segment it"
            )
    return tuple(warnings)
