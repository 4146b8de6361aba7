"""Slicing settings: everything the pipeline needs besides the part, material and printer.

Defaults suit an ionomer membrane: solid (100 %) infill, two perimeters, no retraction (the
retraction comes from the material), relative extrusion. Every field can be changed with
``ipmcfab slice --set name=value``.
"""

from __future__ import annotations

from typing import Literal

from pydantic import Field

from ipmcfab.errors import SliceError
from ipmcfab.slicer.flow import ROUNDING
from ipmcfab.specs.base import Spec, apply_overrides, parse_spec
from ipmcfab.specs.materials import Material
from ipmcfab.specs.printer import Printer

__all__ = [
    "SliceSettings",
    "settings_from_overrides",
    "check_compatible",
    "MAX_LAYER_FRACTION",
    "MIN_LAYER_FRACTION",
    "MIN_BEAD_FRACTION",
    "FULL_MELT_LAYER_FRACTION",
]

#: Highest layer height as a fraction of the nozzle bore. assumption: the common rule of
#: thumb (PrusaSlicer warns above ~0.75-0.8 x nozzle); a taller bead no longer touches the
#: layer below under the nozzle flat.
MAX_LAYER_FRACTION = 0.8
#: Lowest layer height (the first layer's too) as a fraction of the nozzle bore. assumption:
#: a tenth of the bore (0.04 mm on a 0.4 mm nozzle) is already below the Z and bed-levelling
#: error of most printers (a few hundredths of a mm), so a thinner layer puts the nozzle on
#: the bed or the part; PrusaSlicer's stock 0.4 mm profiles stop at 0.07 mm.
MIN_LAYER_FRACTION = 0.1
#: Narrowest bead laid on its own (a thin wall, fin, rib or tip), as a fraction of the nozzle
#: bore. assumption: half the bore (0.2 mm on a 0.4 mm nozzle). A bead narrower than the bore
#: is a strand drawn down by the moving nozzle; down to half the bore that is a draw of 4 in
#: area, which a melt strand takes, and the nozzle flat still irons it onto the layer below.
#: Arachne (Cura 5, PrusaSlicer 2.6) prints features down to a quarter of the bore but widens
#: their bead to 85 % of it, over-filling them; here the bead keeps the feature's own width.
MIN_BEAD_FRACTION = 0.5
#: Layer height, as a fraction of the nozzle bore, from which a wall printed as one bead gets
#: its whole melt. assumption: half the bore (0.2 mm): the rounded sides then leave over 5 %
#: of a 0.8 mm wall empty, beyond the 3 % volume tolerance, while at 0.1 mm (2.7 %) the
#: footprint can stay within 2 % of the section and the volume within 3 % both.
FULL_MELT_LAYER_FRACTION = 0.5


class SliceSettings(Spec):
    """How to slice (all lengths mm, angles degrees).

    Defaults, each an assumption: 1.125 x nozzle width (PrusaSlicer's default ratio); two
    loops; solid infill (an ionomer membrane must have no voids); ``infill_overlap`` 0.1 x
    width (PrusaSlicer uses 0.25; at 100 % infill that much excess melt per line end puts a
    small part 3-5 % over its volume); ``edge_compensation`` 0.25 (recovers a quarter of the
    rounded-side loss while the footprint stays within 2 % of the section, measured on the
    presets); a 0.4 mm hop (one nozzle diameter); a 40 mm prime line.

    Variable-width beads (the idea behind Arachne): wherever a stretch is too narrow for a
    loop, one bead follows its middle with the local width, between ``min_bead_width_mm``
    (default :data:`MIN_BEAD_FRACTION` x nozzle; narrower features are left out and reported)
    and ``max_bead_width_mm`` (default 2 x the extrusion width: the widest gap left between
    loops before infill lines take over is just under two spacings). A bead that is a whole
    wall is widened until its melt is within ``thin_wall_melt_deficit`` (default 0.015) of the
    wall's, which leaves half of the 3 % volume tolerance to the wall's ends and junctions,
    but by at most ``thin_wall_widening`` (0.018) x its width (a one-bead wall has no
    neighbour to take the widening, which stands out of both faces: 1.8 % keeps its footprint
    within the 2 % overflow bound, with 0.2 % left for the round caps at its free ends;
    chosen with the slotted ring of ``benchmarks/slicer.py`` in view, whose two free ends take
    it to 0.0196); its rounded sides cannot fill the wall's square edges. From layers of
    ``thin_wall_full_melt_from_mm`` up (default :data:`FULL_MELT_LAYER_FRACTION` x nozzle,
    0.2 mm) it gets its whole melt: there the sides would leave 5 % of a 0.8 mm wall empty, and
    a void in a membrane is a leak path, so volume and coverage win over the footprint (the
    widened bead stands out of the wall by up to h (1 - pi/4) / W of the section).
    """

    layer_height_mm: float = Field(default=0.1, gt=0, le=2, description="Layer height (mm).")
    first_layer_height_mm: float | None = Field(
        default=None, gt=0, le=2, description="First layer height (mm); None = layer height."
    )
    extrusion_width_mm: float | None = Field(
        default=None, gt=0, le=5, description="Bead width (mm); None = 1.125 x nozzle."
    )
    perimeters: int = Field(default=2, ge=0, le=20, description="Loops around each island.")
    infill_density: float = Field(
        default=1.0, gt=0, le=1, description="Infill density (1 = solid, the ionomer default)."
    )
    solid_layers: int = Field(
        default=3, ge=0, le=50, description="Solid top/bottom layers when infill is sparse."
    )
    infill_angle_deg: float = Field(
        default=45.0, ge=-180, le=180, description="Infill direction of even layers (deg)."
    )
    infill_overlap: float = Field(
        default=0.1, ge=0, le=1, description="Infill overlap with the innermost loop (x width)."
    )
    edge_compensation: float = Field(
        default=0.25,
        ge=0,
        le=1,
        description="Share of the rounded-side loss h(1 - pi/4) added to outline beads' width.",
    )
    thin_wall_widening: float = Field(
        default=0.018,
        ge=0,
        le=0.2,
        description="Largest widening of a one-bead wall below the full-melt layer height "
        "(x its width).",
    )
    thin_wall_melt_deficit: float = Field(
        default=0.015,
        ge=0,
        le=1,
        description="Melt a one-bead wall may lack (x its own); its bead is widened to meet it.",
    )
    thin_wall_full_melt_from_mm: float | None = Field(
        default=None,
        gt=0,
        le=5,
        description="Layer height (mm) from which a one-bead wall gets its whole melt; "
        "None = 0.5 x nozzle.",
    )
    min_bead_width_mm: float | None = Field(
        default=None,
        gt=0,
        le=5,
        description="Narrowest bead laid on its own (mm); None = 0.5 x nozzle. Narrower "
        "features are left out and reported.",
    )
    max_bead_width_mm: float | None = Field(
        default=None, gt=0, le=10, description="Widest variable bead (mm); None = 2 x width."
    )
    seam: Literal["rear", "nearest"] = Field(
        default="rear", description="Loop start: rearmost vertex (aligned) or nearest."
    )
    relative_e: bool = Field(default=True, description="Relative extrusion (M83) or absolute.")
    avoid_crossing_holes: bool = Field(default=True, description="Route travel around holes.")
    z_hop_mm: float = Field(
        default=0.4, ge=0, le=10, description="Lift for travel that cannot go around (mm)."
    )
    prime_length_mm: float = Field(
        default=40.0, ge=0, le=150, description="Prime line length at the bed edge (mm)."
    )
    bed_margin_mm: float = Field(
        default=5.0, ge=0, le=50, description="Distance of the prime line from the bed edge."
    )
    flavor: Literal["marlin", "reprapfirmware", "klipper"] | None = Field(
        default=None, description="G-code dialect; None = the printer's."
    )

    def first_layer_mm(self) -> float:
        """Height of the first layer (mm)."""
        return self.first_layer_height_mm or self.layer_height_mm

    def width_mm(self, nozzle_diameter_mm: float) -> float:
        """Bead width (mm) for a nozzle."""
        return self.extrusion_width_mm or 1.125 * nozzle_diameter_mm

    def min_bead_mm(self, nozzle_diameter_mm: float) -> float:
        """Narrowest bead laid on its own (mm) for a nozzle."""
        return self.min_bead_width_mm or MIN_BEAD_FRACTION * nozzle_diameter_mm

    def thin_wall_deficit(self, nozzle_diameter_mm: float, height_mm: float) -> float:
        """Melt a one-bead wall may lack at layers ``height_mm`` tall (share of its own)."""
        full = self.thin_wall_full_melt_from_mm or FULL_MELT_LAYER_FRACTION * nozzle_diameter_mm
        return 0.0 if height_mm >= full - 1e-9 else self.thin_wall_melt_deficit

    def max_bead_mm(self, nozzle_diameter_mm: float) -> float:
        """Widest variable-width bead (mm) for a nozzle."""
        return self.max_bead_width_mm or 2.0 * self.width_mm(nozzle_diameter_mm)


def settings_from_overrides(overrides: tuple[str, ...] = (), **values: object) -> SliceSettings:
    """Build settings from keyword values and ``key=value`` overrides (one-line errors)."""
    data = apply_overrides({k: v for k, v in values.items() if v is not None}, overrides)
    return parse_spec(SliceSettings, data, "slice settings (--set)")


def check_compatible(settings: SliceSettings, material: Material, printer: Printer) -> None:
    """Raise :class:`SliceError` when the settings, material and printer cannot work together."""
    nozzle = printer.nozzle_diameter_mm
    limit = MAX_LAYER_FRACTION * nozzle
    floor = MIN_LAYER_FRACTION * nozzle
    for name, value in (
        ("layer_height_mm", settings.layer_height_mm),
        ("first_layer_height_mm", settings.first_layer_mm()),
    ):
        if value > limit + 1e-9:
            raise SliceError(
                f"{name} = {value:g} mm is above {MAX_LAYER_FRACTION} x the {nozzle} mm nozzle "
                f"of printer {printer.name} ({limit:.3f} mm): use a thinner layer or a larger "
                "nozzle",
                field=name,
            )
        if value < floor - 1e-9:
            raise SliceError(
                f"{name} = {value:g} mm is below {MIN_LAYER_FRACTION} x the {nozzle} mm nozzle "
                f"of printer {printer.name} ({floor:.3f} mm): a thinner layer is within the "
                "printer's Z error and puts the nozzle on the bed",
                field=name,
            )
    p = material.printing
    if p.nozzle_temp_c > printer.max_nozzle_temp_c:
        raise SliceError(
            f"material {material.name}: printing.nozzle_temp_c = {p.nozzle_temp_c:g} C is beyond "
            f"printer {printer.name} max_nozzle_temp_c = {printer.max_nozzle_temp_c:g} C: "
            "choose a hotter printer or a cooler material"
        )
    if p.bed_temp_c > printer.max_bed_temp_c:
        raise SliceError(
            f"material {material.name}: printing.bed_temp_c = {p.bed_temp_c:g} C is beyond "
            f"printer {printer.name} max_bed_temp_c = {printer.max_bed_temp_c:g} C: "
            "choose a printer with a hotter bed"
        )
    if p.retract_length_mm > 0 and p.retract_speed_mm_s <= 0:
        raise SliceError(
            f"material {material.name}: printing.retract_length_mm = {p.retract_length_mm:g} "
            "needs printing.retract_speed_mm_s > 0"
        )
    width = settings.width_mm(nozzle)
    if width < nozzle * 0.6 or width > nozzle * 3:
        raise SliceError(
            f"extrusion_width_mm = {width} mm is outside 0.6..3 x the {nozzle} mm nozzle",
            field="extrusion_width_mm",
        )
    low, high = settings.min_bead_mm(nozzle), settings.max_bead_mm(nozzle)
    rounded = 1.5 * max(settings.layer_height_mm, settings.first_layer_mm()) * ROUNDING
    if not rounded < low <= width <= high:
        raise SliceError(
            f"min_bead_width_mm = {low:g} mm and max_bead_width_mm = {high:g} mm must bracket "
            f"the {width:g} mm extrusion width, and the minimum must exceed 1.5 x the bead's "
            f"rounded sides ({rounded:.3f} mm at this layer height)",
            field="min_bead_width_mm",
        )
