"""What printing the electrode gaps in a mask material costs and achieves (docs/masking.md).

For each part of the LBBL crawler (the linear actuator and the gripper presets), sliced once
with the precursor alone and once with ``fep-mask`` on its gaps (through-wall, the default),
prints: tool changes per layer; the G-code's estimated time (moves at feed) and the upper bound
of the reheat waits; filament per tool, split into part and tower/prime; and, per layer, the
coverage of the expected gap strips by T1's deposit, T1 outside them, T0's coverage of the rest
and T0 outside it (each tool's extrusion lines buffered by half their width; the expected strip
is the hull of the mesh's own gap faces, sliced by trimesh at mid-layer). It also prints the
mask plan's hydrolysis front and the strip a skin mask would need (``--mask-mode skin``).

Run: ``.venv/bin/python benchmarks/masking.py [--json out.json] [--part gripper --set
wall_mm=0.6]`` (``--set`` changes the parts' shape fields: held-out variants of the presets).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np
import shapely

from ipmcfab.geometry import load_input
from ipmcfab.process.masking import front_distance_um, plan_mask
from ipmcfab.slicer import analyze_gcode, slice_part
from ipmcfab.slicer.masked import slice_masked
from ipmcfab.specs.chemistry import load_chemistry_recipe
from ipmcfab.specs.mask import load_mask_material
from ipmcfab.specs.materials import load_material
from ipmcfab.specs.printer import load_printer

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from tests.masking import oracle  # noqa: E402  (the tests' oracle, independent of the mask code)

GROUPS = {
    "strips": "through-wall, layers with a strip",
    "lone": "through-wall, layers with only a lone gap's skin",
    "skin": "skin mode, layers with a gap on both faces",
    "skin_lone": "skin mode, layers with only a lone gap's skin",
}


def coverage(part, result) -> dict[str, dict[str, float]]:
    """Worst layer of each tool's coverage of its region and of its deposit outside it.

    The expected mask region of a layer is the oracle's (tests/masking/oracle.py, built from
    the mesh's gap faces). Through-wall plans give two groups of layers: ``strips`` (a strip
    through the wall, with any lone gap's skin) and ``lone`` (only skins of gaps with none
    across: the gripper's interior gap over its tab). A skin plan gives ``skin`` (the widened
    skins; ``skin_lone`` for layers whose gaps have none across, the gripper below its tab).
    T0's region is the rest of the section.
    """
    plan = result.plan
    rows: dict[str, list[tuple[float, float, float, float]]] = {}
    for layer in result.layers:
        z = layer.top_z_mm - 0.5 * layer.height_mm - result.offset_mm[2]
        if plan.mode == "skin":
            walls, _ = oracle.expected_strips(
                part, z, result.offset_mm, layer.section, plan.bead_mm, plan.skin_depth_mm
            )
            group = "skin" if walls.area > 1e-6 else "skin_lone"
            exp = oracle.skin_strips(
                part, z, result.offset_mm, layer.section, plan.front_mm, plan.skin_depth_mm
            )
        else:
            walls, lone = oracle.expected_strips(
                part, z, result.offset_mm, layer.section, plan.bead_mm, plan.skin_depth_mm
            )
            group = "strips" if walls.area > 1e-6 else "lone"
            exp = shapely.union(walls, lone)
        if exp.area < 1e-6:
            continue
        rest = shapely.difference(layer.section, exp)
        t1, t0 = oracle.tool_deposit(layer, 1), oracle.tool_deposit(layer, 0)
        rows.setdefault(group, []).append(
            (
                shapely.intersection(t1, exp).area / exp.area,
                shapely.difference(t1, exp).area / exp.area,
                shapely.intersection(t0, rest).area / rest.area,
                shapely.difference(t0, rest).area / rest.area,
            )
        )
    out = {}
    for group, values in rows.items():
        a = np.array(values)
        out[group] = {
            "layers_checked": len(values),
            "t1_coverage_min": float(a[:, 0].min()),
            "t1_outside_max": float(a[:, 1].max()),
            "t0_coverage_min": float(a[:, 2].min()),
            "t0_outside_max": float(a[:, 3].max()),
        }
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", help="also write the figures to this file")
    parser.add_argument(
        "--part", action="append", help="only this preset (repeatable; default both)"
    )
    parser.add_argument("--set", action="append", default=[], help="shape field: key=value")
    args = parser.parse_args()
    material, printer = load_material("xr-resin"), load_printer("ipmc-printer")
    mask, recipe = load_mask_material("fep-mask"), load_chemistry_recipe("carrico2019")
    out: dict[str, object] = {}
    wall = front_distance_um(400.0, recipe, 75.0) * 1e-3
    print(
        f"front after the bath for a 0.8 mm wall alone (depth 0.4 mm): {wall:.3f} mm; "
        f"skin rule t + 2 x dwell advance = {2 * wall:.3f} mm"
    )
    for name in args.part or ("linear-actuator", "gripper"):
        part = load_input(name, tuple(args.set))
        nozzle = printer.nozzle_diameter_mm
        plan = plan_mask(part, mask, recipe, "through-wall", nozzle_diameter_mm=nozzle)
        skin = plan_mask(part, mask, recipe, "skin", nozzle_diameter_mm=nozzle)
        single = analyze_gcode(slice_part(part, material, printer).gcode)
        result = slice_masked(part, material, plan, printer)
        skin_result = slice_masked(part, material, skin, printer)
        info = analyze_gcode(result.gcode)
        assert info.tools is not None
        wait = sum(t.reheat_wait_s for t in info.tools)
        fig = {
            "tool_changes_per_layer": sorted(set(result.tool_changes)),
            "tool_changes": info.tool_changes,
            "single_time_min": single.estimated_time_s / 60,
            "masked_time_min": info.estimated_time_s / 60,
            "reheat_wait_max_min": wait / 60,
            "single_filament_mm3": single.filament_mm3,
            "masked_filament_mm3": info.filament_mm3,
            "t0_part_mm3": info.tools[0].part_mm3,
            "t1_part_mm3": info.tools[1].part_mm3,
            "tower_and_prime_mm3": sum(t.auxiliary_mm3 for t in info.tools),
            "front_mm": plan.front_mm,
            "through_wall_strip_mm": sorted({round(g.strip_width_mm, 3) for g in plan.gaps}),
            "skin_strip_mm": sorted({round(g.strip_width_mm, 3) for g in skin.gaps}),
            "coverage": {**coverage(part, result), **coverage(part, skin_result)},
            "left_out_mm2": {
                mode: 0.0 if r.left_out is None else r.left_out.area_mm2
                for mode, r in (("through-wall", result), ("skin", skin_result))
            },
        }
        out[name] = fig
        print(f"\n{name}: {plan.hydrolysis_note}")
        print(
            f"  tool changes {fig['tool_changes']} ({fig['tool_changes_per_layer']} per layer); "
            f"time {fig['single_time_min']:.1f} -> {fig['masked_time_min']:.1f} min moving "
            f"(+{fig['masked_time_min'] / fig['single_time_min'] - 1:.0%}), plus reheat waits "
            f"<= {fig['reheat_wait_max_min']:.1f} min"
        )
        print(
            f"  filament {fig['single_filament_mm3']:.0f} -> {fig['masked_filament_mm3']:.0f} "
            f"mm^3 (+{fig['masked_filament_mm3'] / fig['single_filament_mm3'] - 1:.0%}): part "
            f"T0 {fig['t0_part_mm3']:.1f} + T1 {fig['t1_part_mm3']:.1f}, tower and prime "
            f"{fig['tower_and_prime_mm3']:.1f}"
        )
        print(
            f"  strips through-wall {fig['through_wall_strip_mm']} mm, skin would be "
            f"{fig['skin_strip_mm']} mm (front {fig['front_mm']:.3f} mm)"
        )
        for group, c in fig["coverage"].items():
            print(
                f"  {GROUPS[group]} ({c['layers_checked']} layers): T1 covers >= "
                f"{c['t1_coverage_min']:.4f}, outside <= {c['t1_outside_max']:.4f}; T0 covers >= "
                f"{c['t0_coverage_min']:.4f} of the rest, outside <= {c['t0_outside_max']:.4f}"
            )
        print(
            "  left out (narrower than the minimum bead): "
            + ", ".join(f"{m} {v:.2f} mm^2" for m, v in fig["left_out_mm2"].items())
        )
    if args.json:
        with open(args.json, "w", encoding="utf-8") as fh:
            json.dump(out, fh, indent=2)


if __name__ == "__main__":
    main()
