"""Rendering a :class:`~ipmcfab.process.protocol.Protocol` as a dict (JSON) and as Markdown.

Both are built from the same fields; Markdown rounds for reading (times to 0.1 min, masses to
the precision of a lab balance), JSON keeps full precision.
"""

from __future__ import annotations

from dataclasses import asdict
from typing import TYPE_CHECKING, Any

import numpy as np

from ipmcfab.process.segmentation import Segmentation

if TYPE_CHECKING:
    from ipmcfab.process.protocol import Protocol

__all__ = ["protocol_dict", "protocol_markdown", "segmentation_dict", "hours"]


def hours(minutes: float) -> str:
    """``470.8`` (min) as ``"7 h 51 min"``; under an hour ``"42 min"``. The toolkit's one."""
    h, m = divmod(round(minutes), 60)
    return f"{h} h {m:02d} min" if h else f"{m} min"


def _clean(value: Any) -> Any:
    if isinstance(value, dict):
        return {str(k): _clean(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_clean(v) for v in value]
    if isinstance(value, np.ndarray):
        return _clean(value.tolist())
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, float) and not np.isfinite(value):
        return None
    return value


def segmentation_dict(seg: Segmentation) -> dict[str, Any]:
    """The segmentation as plain data (cut centrelines as lists of [x, y, z] mm)."""
    return _clean(
        {
            "part": seg.part_name,
            "kind": seg.kind,
            "motions": list(seg.motions),
            "gap_width_mm": seg.gap_width_mm,
            "regions": [asdict(r) for r in seg.regions],
            "plated_area_mm2": seg.plated_area_mm2,
            "cuts": [
                {
                    "between": list(c.between),
                    "width_mm": c.width_mm,
                    "modelled_in_mesh": c.modelled,
                    "length_mm": c.length_mm,
                    "centreline_mm": c.centreline_mm,
                    "printed": c.printed,
                    "strip_width_mm": c.strip_width_mm,
                }
                for c in seg.cuts
            ],
            "mask_area_mm2": seg.mask_area_mm2,
            "mask_edge_mm": seg.mask_edge_mm,
            "mask_material": seg.mask_material,
            "mask_mode": seg.mask_mode,
            "wiring": [asdict(ch) for ch in seg.channels],
        }
    )


def protocol_dict(p: Protocol) -> dict[str, Any]:
    """Every number of the protocol as plain data."""
    parts = [
        {
            "name": pp.part.name,
            "kind": pp.part.kind,
            "count": pp.count,
            "volume_mm3": pp.part.volume_mm3,
            "polymer_g": pp.polymer_g,
            "plated_area_mm2": pp.part.plated_area_mm2,
            "penetration_depth_mm": pp.depth.depth_mm,
            "deepest_point_mm": list(pp.depth.deepest_point_mm),
            "nearest_surface_mm": list(pp.depth.nearest_surface_mm),
            "depth_tolerance_mm": pp.depth.tolerance_mm,
            "depth_method": pp.depth.method,
            "depth_error_bound_mm": pp.depth.error_bound_mm,
            "active_depth_mm": pp.active_depth.depth_mm,
            "active_deepest_point_mm": list(pp.active_depth.deepest_point_mm),
            "segmentation": segmentation_dict(pp.segmentation),
        }
        for pp in p.parts
    ]
    plating = asdict(p.plating)
    return _clean(
        {
            "name": p.name,
            "recipe": p.recipe_name,
            "material": p.material_name,
            "parts": parts,
            "options": p.options.model_dump(),
            "depth_basis": p.depth_basis,
            "hydrolysis": asdict(p.hydrolysis),
            "whole_hydrolysis": asdict(p.whole_hydrolysis),
            "active_hydrolysis": asdict(p.active_hydrolysis),
            "bath": asdict(p.bath),
            "conversion": asdict(p.conversion),
            "plating": plating,
            "filament": asdict(p.filament) if p.filament else None,
            "steps": [asdict(s) for s in p.steps],
            "wiring": [asdict(w) for w in p.wiring],
            "total_min": p.total_min,
            "hands_on_min": p.hands_on_min,
            "warnings": list(p.warnings),
            "provenance": p.provenance,
        }
    )


def _steps_md(p: Protocol) -> list[str]:
    lines = ["## Steps", ""]
    for s in p.steps:
        temp = f"{s.temperature_c:g} C" if s.temperature_c is not None else "bench"
        lines += [
            f"### {s.number}. {s.title}",
            "",
            f"- start: +{s.start_min:.1f} min ({hours(s.start_min)}); duration: "
            f"{s.duration_min:.1f} min ({hours(s.duration_min)}); hands-on: "
            f"{s.hands_on_min:.1f} min; temperature: {temp}",
        ]
        for r in s.reagents:
            note = f" ({r.note})" if r.note else ""
            lines.append(f"- reagent: {r.amount:.3f} {r.unit} {r.name}{note}")
        lines.append(f"- do: {s.instructions}")
        for at, text in s.schedule:
            lines.append(f"  - at +{at:.0f} min: {text}")
        if s.check:
            lines.append(f"- check before going on: {s.check}")
        for note in s.safety:
            lines.append(f"- safety: {note}")
        lines.append("")
    return lines


def _segmentation_md(seg: Segmentation, count: int) -> list[str]:
    lines = [f"### {seg.part_name} ({seg.kind}, x{count})", ""]
    lines += ["| region | side | pair | area (mm2) |", "|---|---|---|---|"]
    lines += [f"| {r.name} | {r.side} | {r.pair} | {r.area_mm2:.2f} |" for r in seg.regions]
    lines += [
        "",
        f"Plated area {seg.plated_area_mm2:.2f} mm2; unplated faces to mask or abrade "
        f"{seg.mask_area_mm2:.1f} mm2.",
        "",
    ]
    if seg.cuts:
        lines += [
            "| cut between | width (mm) | length (mm) | from | start (mm) | end (mm) | made by |",
            "|---|---|---|---|---|---|---|",
        ]
        for c in seg.cuts:
            a, b = c.centreline_mm[0], c.centreline_mm[-1]
            src = "mesh gap" if c.modelled else "recipe"
            how = (
                f"printed in {seg.mask_material}, {c.strip_width_mm:.2f} mm strip"
                if c.printed and c.strip_width_mm is not None
                else "cut after plating"
            )
            lines.append(
                f"| {c.between[0]} / {c.between[1]} | {c.width_mm:.2f} | {c.length_mm:.2f} | "
                f"{src} | ({a[0]:.2f}, {a[1]:.2f}, {a[2]:.2f}) | ({b[0]:.2f}, {b[1]:.2f}, "
                f"{b[2]:.2f}) | {how} |"
            )
        lines.append("")
    if seg.channels:
        m0, m1 = seg.motions
        lines += [f"| channel | pair | + for {m0} | - for {m0} | {m1} |", "|---|---|---|---|---|"]
        for ch in seg.channels:
            plus, minus = _plus_minus(ch.exterior, ch.interior, ch.forward_anode)
            lines.append(f"| {ch.channel} | {ch.pair} | {plus} | {minus} | reverse polarity |")
        lines.append("")
    return lines


def _plus_minus(exterior: str, interior: str, forward_anode: str) -> tuple[str, str]:
    """The electrodes on + and on - for the forward drive."""
    return (exterior, interior) if forward_anode == "exterior" else (interior, exterior)


def _parts_md(p: Protocol) -> list[str]:
    lines = [
        "## Parts",
        "",
        "| part | copies | volume (mm3) | polymer (g) | depth, whole (mm) | depth, electroded "
        "walls (mm) | deepest point (mm) |",
        "|---|---|---|---|---|---|---|",
    ]
    for pp in p.parts:
        x, y, z = pp.depth.deepest_point_mm
        bound = f" +/- {pp.depth.error_bound_mm:.3f}" if pp.depth.method == "voxel" else ""
        lines.append(
            f"| {pp.part.name} | {pp.count} | {pp.part.volume_mm3:.1f} | {pp.polymer_g:.3f} | "
            f"{pp.depth.depth_mm:.3f}{bound} | {pp.active_depth.depth_mm:.3f} | "
            f"({x:.2f}, {y:.2f}, {z:.2f}) |"
        )
    return lines + [""]


def _hydrolysis_md(p: Protocol) -> list[str]:
    h, w, a = p.hydrolysis, p.whole_hydrolysis, p.active_hydrolysis
    low, high = sorted(h.total_band_min)
    band = (
        f" Over Ea {h.activation_band_kj_per_mol[0]:g}-{h.activation_band_kj_per_mol[1]:g} "
        f"kJ/mol: {low:.1f}-{high:.1f} min ({hours(low)} to {hours(high)})."
        if high - low > 1e-6
        else ""
    )
    return [
        "## Hydrolysis model",
        "",
        f"{h.description}.",
        "",
        "| depth basis | depth (um) | total (min) | |",
        "|---|---|---|---|",
        f"| whole part | {w.depth_um:.1f} | {w.total_min:.1f} ({hours(w.total_min)}) | "
        f"{'**governs**' if p.depth_basis == 'whole' else ''} |",
        f"| electroded walls | {a.depth_um:.1f} | {a.total_min:.1f} ({hours(a.total_min)}) | "
        f"{'**governs**' if p.depth_basis == 'active' else ''} |",
        "",
        f"Depth {h.depth_um:.1f} um -> {h.reaction_min:.1f} min + {h.dwell_min:.1f} min dwell = "
        f"**{h.total_min:.1f} min** at {h.temperature_c:g} C.{band}",
        "",
    ]


def _bath_md(p: Protocol) -> list[str]:
    b, c = p.bath, p.conversion
    return [
        "## Bath",
        "",
        f"{b.volume_ml:.1f} mL ({b.volume_basis}), {b.mass_g:.2f} g at {b.density_g_ml:g} g/mL: "
        f"KOH pellets {b.koh_pellets_g:.2f} g ({b.koh_g:.2f} g KOH + {b.pellet_water_g:.2f} g "
        f"water), DMSO {b.dmso_g:.2f} g ({b.dmso_ml:.2f} mL), water {b.water_g:.2f} g "
        f"({b.water_ml:.2f} mL). Composition "
        + ", ".join(f"{k} {v:.2f} wt%" for k, v in b.composition_wt_pct.items())
        + f". KOH used by the conversion {b.koh_consumed_g:.4f} g (excess "
        f"{b.koh_excess_ratio:.0f}x). Dry-mass gain on conversion {c.dry_mass_gain_g:.4f} g "
        f"({c.dry_mass_gain_pct:.2f} %).",
        "",
    ]


def _platinum_md(p: Protocol) -> list[str]:
    pl = p.plating
    return [
        "## Platinum",
        "",
        f"Per cycle: {pl.salt_g_per_cycle:.3f} g salt ({pl.salt_g_per_l:.2f} g/L, by "
        f"{pl.salt_basis}), {pl.pt_g_per_cycle:.4f} g Pt offered; plated area "
        f"{pl.plated_area_mm2:.1f} mm2, membrane area {pl.membrane_area_mm2:.1f} mm2 (the area "
        f"rule's basis: each membrane is plated on two faces); uptake ceiling "
        f"{pl.capacity_pt_g * 1e3:.2f} mg (whole body), {pl.surface_capacity_pt_g * 1e3:.2f} mg "
        f"(surface layer); expected uptake {pl.expected_uptake_pt_g * 1e3:.2f} mg; area rule "
        f"{pl.area_dose_pt_g * 1e3:.2f} mg. {pl.cycles} cycles"
        + (" and the developing bath" if pl.develop else "")
        + f": salt bought {pl.salt_cost_usd:.2f} USD at {pl.salt_price_usd_per_g:g} USD per g of "
        f"salt; Pt expected in the part worth {pl.deposited_cost_usd:.2f} USD at "
        f"{pl.pt_price_usd_per_g:g} USD/g of metal. Final counter-ion {pl.counter_ion}+.",
        "",
    ]


def _timeline_md(p: Protocol) -> list[str]:
    lines = [
        "## Timeline",
        "",
        "| step | start (min) | end (min) | hands-on (min) |",
        "|---|---|---|---|",
    ]
    lines += [
        f"| {s.number}. {s.title} | {s.start_min:.1f} | {s.start_min + s.duration_min:.1f} | "
        f"{s.hands_on_min:.1f} |"
        for s in p.steps
    ]
    return lines + [""]


def _wiring_md(p: Protocol) -> list[str]:
    if not p.wiring:
        return []
    lines = [
        "### Wiring of the device",
        "",
        "A positive drive voltage (the waveform of the actuator named under drive) goes "
        "to + and moves the actuator forward (a body extends, a gripper opens).",
        "",
        "| channel | module | drive | + for a positive drive | - | polarity |",
        "|---|---|---|---|---|---|",
    ]
    for w in p.wiring:
        plus, minus = _plus_minus(w.exterior, w.interior, w.forward_anode)
        pol = "; ".join(
            f"{motion}: exterior {v['exterior']}, interior {v['interior']}"
            for motion, v in w.polarity.items()
        )
        lines.append(f"| {w.channel} | {w.module} | {w.drive} | {plus} | {minus} | {pol} |")
    return lines + [""]


def _filament_md(p: Protocol) -> list[str]:
    if not p.filament:
        return []
    f = p.filament
    return [
        "## Filament (before printing)",
        "",
        f"Extrude at {f.extrusion_temp_c:g} C through a {f.die_diameter_mm:g} mm die at "
        f"{f.extrusion_speed_mm_s:g} mm/s; draw at {f.draw_speed_mm_s:.2f} mm/s for "
        f"{f.diameter_mm:g} mm filament ({f.grams_per_m:.3f} g/m). Make {f.length_m:.3f} m "
        f"({f.mass_g:.2f} g): {f.part_mm3:.1f} mm3 from the {f.volume_source} + "
        f"{f.waste_margin_pct:g} %.",
        "",
    ]


def protocol_markdown(p: Protocol) -> str:
    """The protocol as Markdown."""
    lines = [
        f"# Wet protocol: {p.name}",
        "",
        f"Recipe `{p.recipe_name}`, material `{p.material_name}`. Total wall-clock "
        f"{p.total_min:.1f} min ({hours(p.total_min)}), hands-on {p.hands_on_min:.1f} min "
        f"({hours(p.hands_on_min)}).",
        "",
    ]
    if p.warnings:
        lines += ["## Read first", ""] + [f"- {w}" for w in p.warnings] + [""]
    lines += _parts_md(p) + _hydrolysis_md(p) + _bath_md(p) + _platinum_md(p)
    lines += _steps_md(p) + _timeline_md(p)
    lines += ["## Segmentation and wiring", ""]
    for pp in p.parts:
        lines += _segmentation_md(pp.segmentation, pp.count)
    lines += _wiring_md(p) + _filament_md(p)
    lines += ["## Sources and assumptions", ""]
    lines += [f"- `{k}`: {v}" for k, v in p.provenance.items()]
    return "\n".join(lines) + "\n"
