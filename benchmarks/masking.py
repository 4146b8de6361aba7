"""What printing the electrode gaps in a mask material costs and achieves (docs/masking.md).

For each part of the LBBL crawler (the linear actuator and the gripper presets), sliced once
with the precursor alone and once with ``fep-mask`` on its gaps (through-wall, the default),
prints: tool changes per layer; the G-code's estimated time (moves at feed) and the upper bound
of the reheat waits; filament per tool, split into part and tower/prime; and, per layer, the
coverage of the expected gap strips by T1's deposit, T1 outside them, T0's coverage of the rest
and T0 outside it (each tool's extrusion lines buffered by half their width; the expected strip
is the hull of the mesh's own gap faces, sliced by trimesh at mid-layer). It also prints the
mask plan's hydrolysis front and the strip a skin mask would need (``--mask-mode skin``).

Run: ``.venv/bin/python benchmarks/masking.py [--json out.json]``.
"""

from __future__ import annotations

import argparse
import json

import numpy as np
import shapely
import trimesh

from ipmcfab.geometry import load_input
from ipmcfab.process.masking import front_distance_um, plan_mask
from ipmcfab.slicer import analyze_gcode, slice_part
from ipmcfab.slicer.masked import slice_masked
from ipmcfab.specs.chemistry import load_chemistry_recipe
from ipmcfab.specs.mask import load_mask_material
from ipmcfab.specs.materials import load_material
from ipmcfab.specs.printer import load_printer


def deposit(paths) -> shapely.Geometry:
    """Union of every segment buffered by half its width (round caps)."""
    beads = [
        shapely.LineString([a, b]).buffer(w / 2)
        for p in paths
        for a, b, w in zip(p.points[:-1], p.points[1:], p.widths, strict=True)
    ]
    return shapely.union_all(beads) if beads else shapely.Polygon()


def gap_faces(part) -> np.ndarray:
    """Faces of the gap strips: unplated faces joined smoothly (< 30 deg) into a strip that
    borders two different plated regions smoothly (the block, top and pocket faces do not)."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    mesh = part.mesh
    labels = np.asarray(part.face_regions)
    plated = np.array([r.plated for r in part.regions])[labels]
    adj = mesh.face_adjacency
    smooth = mesh.face_adjacency_angles < np.deg2rad(30)
    both = smooth & ~plated[adj[:, 0]] & ~plated[adj[:, 1]]
    n = len(mesh.faces)
    graph = coo_matrix((np.ones(both.sum()), (adj[both, 0], adj[both, 1])), shape=(n, n))
    _, comp = connected_components(graph, directed=False)
    touch = smooth & (plated[adj[:, 0]] != plated[adj[:, 1]])
    bare = np.where(plated[adj[touch, 0]], adj[touch, 1], adj[touch, 0])
    other = np.where(plated[adj[touch, 0]], adj[touch, 0], adj[touch, 1])
    keep = [c for c in np.unique(comp[bare]) if len(np.unique(labels[other[comp[bare] == c]])) == 2]
    return np.flatnonzero(~plated & np.isin(comp, keep))


def expected_strips(part, z_part: float, offset: np.ndarray, section) -> shapely.Geometry:
    """Hull of each gap arc and its nearest partner arc across the wall, at z_part."""
    gap = part.mesh.submesh([gap_faces(part)], append=True)
    lines = trimesh.intersections.mesh_plane(gap, [0, 0, 1], [0, 0, z_part])
    if len(lines) == 0:
        return shapely.Polygon()
    merged = shapely.line_merge(
        shapely.union_all([shapely.LineString(s[:, :2] + offset[:2]) for s in lines])
    )
    arcs = [g for g in shapely.get_parts(merged) if g.length < 4.0]
    # The arcs of one gap (its faces on both sides of the wall, in however many pieces the
    # cut gave) lie within a wall's thickness of each other; each cluster's hull is a strip.
    clusters = shapely.get_parts(shapely.union_all([a.buffer(0.6) for a in arcs]))
    hulls = [
        shapely.convex_hull(shapely.union_all([a for a in arcs if a.intersects(c)]))
        for c in clusters
    ]
    return shapely.intersection(shapely.union_all(hulls), section)


def coverage(part, result) -> dict[str, float]:
    rows = []
    for layer in result.layers:
        z = layer.top_z_mm - 0.5 * layer.height_mm - result.offset_mm[2]
        exp = expected_strips(part, z, result.offset_mm, layer.section)
        if exp.area < 1e-6:
            continue
        rest = shapely.difference(layer.section, exp)
        t1 = deposit([p for r in layer.runs if r.tool == 1 for p in r.paths.paths])
        t0 = deposit([p for r in layer.runs if r.tool == 0 for p in r.paths.paths])
        rows.append(
            (
                shapely.intersection(t1, exp).area / exp.area,
                shapely.difference(t1, exp).area / exp.area,
                shapely.intersection(t0, rest).area / rest.area,
                shapely.difference(t0, rest).area / rest.area,
            )
        )
    a = np.array(rows)
    return {
        "layers_checked": len(rows),
        "t1_coverage_min": float(a[:, 0].min()),
        "t1_outside_max": float(a[:, 1].max()),
        "t0_coverage_min": float(a[:, 2].min()),
        "t0_outside_max": float(a[:, 3].max()),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", help="also write the figures to this file")
    args = parser.parse_args()
    material, printer = load_material("xr-resin"), load_printer("ipmc-printer")
    mask, recipe = load_mask_material("fep-mask"), load_chemistry_recipe("carrico2019")
    out: dict[str, object] = {}
    wall = front_distance_um(400.0, recipe, 75.0) * 1e-3
    print(
        f"front after the bath for a 0.8 mm wall alone (depth 0.4 mm): {wall:.3f} mm; "
        f"skin rule t + 2 x dwell advance = {2 * wall:.3f} mm"
    )
    for name in ("linear-actuator", "gripper"):
        part = load_input(name)
        bead = mask.masking.bead_width_ratio * printer.nozzle_diameter_mm
        plan = plan_mask(part, mask, recipe, "through-wall", bead)
        skin = plan_mask(part, mask, recipe, "skin", bead)
        single = analyze_gcode(slice_part(part, material, printer).gcode)
        result = slice_masked(part, material, plan, printer)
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
            **coverage(part, result),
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
        print(
            f"  per layer ({fig['layers_checked']} with a gap): T1 covers >= "
            f"{fig['t1_coverage_min']:.4f} of the strips, outside <= {fig['t1_outside_max']:.4f}; "
            f"T0 covers >= {fig['t0_coverage_min']:.4f} of the rest, outside <= "
            f"{fig['t0_outside_max']:.4f}"
        )
    if args.json:
        with open(args.json, "w", encoding="utf-8") as fh:
            json.dump(out, fh, indent=2)


if __name__ == "__main__":
    main()
