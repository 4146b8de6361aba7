"""order_group against its previous form (a numpy row of distances per step), same process.

``baseline_order_group`` below is order_group as it was before the near-candidate lists: for
a group of more than 256 entry candidates it computed one rounded row of distances per
chosen path. Both run on the same groups in the same process, alternating, over ``--runs``
rounds; each round times every group of a set once with each; the medians of the rounds'
totals and their ratio are printed, and every order (paths, reversals, seams, end position)
is checked identical between the two.

Sets of groups:

* ``featuretype``: the groups of more than 128 paths of trimesh's featuretype.STL scaled x25.4
  at 0.1 mm, from a pickle of (paths, position, seam) tuples (``--groups``), else captured
  by slicing the STL (``--stl``), else skipped with a message;
* ``sphere-20``: every group of benchmarks/slicer.py's 20 mm sphere at 0.1 mm (small groups:
  the matrix regime, which must not get slower);
* ``synthetic``: solid infill of 24 seeded plates with holes (ipmcfab's own rectilinear lines at
  45 degrees, 0.45 mm apart), 130-350 lines a group, built here, so the script runs on a
  fresh clone.

``--sweep`` also times the matrix and the near lists on synthetic groups of 100-600
candidates (the crossover that sets MATRIX_MAX).

Run: ``.venv/bin/python benchmarks/ordering.py [--runs 9] [--sweep]``.
"""

from __future__ import annotations

import argparse
import math
import os
import pickle
import statistics
import sys
import time
from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np
import shapely
import trimesh
from numpy.typing import NDArray

from ipmcfab.slicer import SliceSettings, ordering, slice_part, toolpaths
from ipmcfab.slicer.infill import rectilinear_lines
from ipmcfab.slicer.ordering import DISTANCE_DECIMALS, Seam, order_group, place_seam
from ipmcfab.slicer.paths import ExtrusionPath

sys.path.insert(0, str(Path(__file__).resolve().parent))
import slicer as slicer_bench  # noqa: E402  (benchmarks/slicer.py: its parts and settings)

Group = tuple[list[ExtrusionPath], NDArray[np.float64], Seam]
Result = tuple[list[ExtrusionPath], NDArray[np.float64]]

#: The matrix size of the baseline (unchanged by this work).
BASELINE_MATRIX_MAX = 256


def _baseline_row(
    xs: NDArray[np.float64],
    ys: NDArray[np.float64],
    x: float | NDArray[np.float64],
    y: float | NDArray[np.float64],
) -> NDArray[np.float64]:
    d = np.subtract(xs, x)
    dy = np.subtract(ys, y)
    np.multiply(d, d, out=d)
    np.multiply(dy, dy, out=dy)
    np.add(d, dy, out=d)
    return np.round(d, DISTANCE_DECIMALS, out=d)


def baseline_order_group(
    paths: Sequence[ExtrusionPath], position: NDArray[np.float64], seam: Seam
) -> Result:
    """order_group before the near-candidate lists (a copy of it, for the comparison)."""
    if not paths:
        return [], position
    n = len(paths)
    pos = np.asarray(position, dtype=float)
    if n == 1:
        only = paths[0]
        if only.closed:
            only = place_seam(only, pos, seam)
        else:
            px, py = pos.tolist()
            (sx, sy), (ex, ey) = only.points[0].tolist(), only.points[-1].tolist()
            to_end = ordering._rounded((ex - px) * (ex - px) + (ey - py) * (ey - py))
            if to_end < ordering._rounded((sx - px) * (sx - px) + (sy - py) * (sy - py)):
                only = only.reversed()
        return [only], only.end
    starts: list[list[float]] = []
    ends: list[list[float]] = []
    end_of = [-1] * n
    path_of = list(range(n))
    for i, p in enumerate(paths):
        pts = p.points
        if p.closed:
            starts.append(pts[:-1].mean(axis=0).tolist())
        else:
            starts.append(pts[0].tolist())
            end_of[i] = n + len(ends)
            ends.append(pts[-1].tolist())
            path_of.append(i)
    xs, ys = np.array(starts + ends).T.copy()
    matrix = (
        _baseline_row(xs, ys, xs[:, None], ys[:, None]) if len(xs) <= BASELINE_MATRIX_MAX else None
    )
    dead = np.zeros(len(xs))
    row = _baseline_row(xs, ys, *pos.tolist())
    out: list[ExtrusionPath] = []
    inf = math.inf
    for _ in range(n):
        k = int((row + dead).argmin())
        chosen = path_of[k]
        path = paths[chosen]
        other = end_of[chosen]
        dead[chosen] = inf
        if other < 0:
            path = place_seam(path, pos, seam)
            here = -1
        else:
            dead[other] = inf
            if k >= n:
                path = path.reversed()
                here = chosen
            else:
                here = other
        out.append(path)
        pos = path.end
        if here >= 0 and matrix is not None:
            row = matrix[here]
        else:
            row = _baseline_row(xs, ys, *pos.tolist())
    return out, pos


def captured_groups(mesh: trimesh.Trimesh, layer_height_mm: float, min_paths: int) -> list[Group]:
    """Every group of at least ``min_paths`` paths that slicing ``mesh`` orders."""
    groups: list[Group] = []

    def capture(paths: list[ExtrusionPath], position: NDArray[np.float64], seam: Seam) -> Result:
        if len(paths) >= min_paths:
            groups.append((list(paths), np.array(position, dtype=float), seam))
        return order_group(paths, position, seam)

    original = toolpaths.order_group
    toolpaths.order_group = capture  # type: ignore[assignment]
    try:
        settings = SliceSettings(layer_height_mm=layer_height_mm)
        slice_part(mesh, slicer_bench.MATERIAL, slicer_bench.PRINTER, settings)
    finally:
        toolpaths.order_group = original  # type: ignore[assignment]
    return groups


def featuretype_groups(pickled: Path, stl: Path) -> list[Group] | None:
    if pickled.exists():
        with pickled.open("rb") as f:
            return pickle.load(f)  # type: ignore[no-any-return]
    if stl.exists():
        mesh = trimesh.load(stl)
        return captured_groups(mesh, 0.1, 129)
    print(f"featuretype: skipped (neither {pickled} nor {stl} exists)")
    return None


def _plate(seed: int) -> shapely.Polygon:
    """A plate (50-80 mm) with round and square holes, seeded."""
    rng = np.random.default_rng(seed)
    w, h = rng.uniform(50, 80, 2)
    plate = shapely.box(0, 0, w, h)
    for _ in range(int(rng.integers(2, 6))):
        x, y = rng.uniform(8, w - 8), rng.uniform(8, h - 8)
        r = rng.uniform(2, 7)
        hole = (
            shapely.Point(x, y).buffer(r, 16)
            if rng.random() < 0.5
            else shapely.box(x - r, y - r, x + r, y + r)
        )
        plate = plate.difference(hole)
    return plate  # type: ignore[no-any-return]


def synthetic_groups(count: int = 24) -> list[Group]:
    """Solid-infill groups like a big part's: lines 0.45 mm apart at 45 degrees over plates."""
    groups: list[Group] = []
    rng = np.random.default_rng(15)
    for k in range(count):
        area = _plate(k)
        box = area.bounds
        # a band of the plate, so groups span 130-350 lines
        cut = shapely.box(
            box[0], box[1], box[0] + rng.uniform(0.3, 1.0) * (box[2] - box[0]), box[3]
        )
        area = area.intersection(cut)
        lines = rectilinear_lines(area, area.buffer(0.1), 0.45, 45.0 + 90.0 * (k % 2))
        paths = [ExtrusionPath(seg, np.array([0.45]), "solid_infill") for seg in lines]
        start = np.array([box[0] - 1.0, box[1] - 1.0])
        groups.append((paths, start, "rear"))
    return groups


def sized_groups(candidates: int, count: int) -> list[Group]:
    """Synthetic infill groups of about ``candidates`` entry candidates (half as many lines)."""
    out: list[Group] = []
    side = candidates / 7.5  # a square with a hole: about 3.75 lines per mm of side
    square = shapely.box(0, 0, side, side)
    area = square.difference(shapely.Point(side / 2, side / 2).buffer(side / 5))
    for k in range(count):
        lines = rectilinear_lines(area, area.buffer(0.1), 0.45, 45.0 + 7.0 * k)
        paths = [ExtrusionPath(seg, np.array([0.45]), "solid_infill") for seg in lines]
        out.append((paths, np.array([-1.0, -1.0]), "rear"))
    return out


def _same(a: Result, b: Result) -> bool:
    return (
        len(a[0]) == len(b[0])
        and all(
            p.points.tobytes() == q.points.tobytes()
            and p.widths.tobytes() == q.widths.tobytes()
            and p.closed == q.closed
            for p, q in zip(a[0], b[0], strict=True)
        )
        and np.asarray(a[1]).tobytes() == np.asarray(b[1]).tobytes()
    )


def compare(
    name: str,
    groups: list[Group],
    runs: int,
    old: Callable[..., Result] = baseline_order_group,
    new: Callable[..., Result] = order_group,
) -> tuple[float, float]:
    """Median totals (s) of ``old`` and ``new`` over ``groups``; asserts identical orders."""
    times: dict[str, list[float]] = {"old": [], "new": []}
    results: dict[str, list[Result]] = {}
    for _ in range(runs):
        for label, fn in (("old", old), ("new", new)):
            t0 = time.perf_counter()
            results[label] = [fn(*g) for g in groups]
            times[label].append(time.perf_counter() - t0)
    same = all(_same(a, b) for a, b in zip(results["old"], results["new"], strict=True))
    t_old, t_new = statistics.median(times["old"]), statistics.median(times["new"])
    sizes = [len(g[0]) for g in groups]
    print(
        f"{name:12s} {len(groups):4d} groups of {min(sizes)}-{max(sizes)} paths: "
        f"old {t_old * 1e3:8.1f} ms  new {t_new * 1e3:8.1f} ms  "
        f"old/new {t_old / t_new:5.2f}  identical: {same}"
    )
    if not same:
        raise SystemExit(f"{name}: the orders differ")
    return t_old, t_new


def sweep(runs: int) -> None:
    """Matrix against near lists per group size (candidates), both in the current module."""
    print("candidates  matrix ms/group  near lists ms/group")
    saved = ordering.MATRIX_MAX
    try:
        for c in (100, 150, 200, 250, 300, 400, 600):
            groups = sized_groups(c, 6)
            real = sum(2 * len(g[0]) for g in groups) // len(groups)
            medians = []
            for limit in (10**9, 0):  # every group as a matrix, then none
                ordering.MATRIX_MAX = limit
                times = []
                for _ in range(runs):
                    t0 = time.perf_counter()
                    for g in groups:
                        order_group(*g)
                    times.append((time.perf_counter() - t0) / len(groups))
                medians.append(statistics.median(times))
            print(f"{real:10d}  {medians[0] * 1e3:15.3f}  {medians[1] * 1e3:19.3f}")
    finally:
        ordering.MATRIX_MAX = saved


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=9)
    parser.add_argument("--groups", type=Path, default=Path("/work/wt/featuretype-groups.pkl"))
    parser.add_argument("--stl", type=Path, default=Path("/work/wt/featuretype-in.stl"))
    parser.add_argument("--sweep", action="store_true")
    args = parser.parse_args()
    print(f"load average {os.getloadavg()[0]:.2f}; medians of {args.runs} rounds")
    sets: dict[str, list[Group] | None] = {
        "featuretype": featuretype_groups(args.groups, args.stl),
        "sphere-20": captured_groups(slicer_bench.parts()["sphere-20"], 0.1, 1),
        "synthetic": synthetic_groups(),
    }
    for name, groups in sets.items():
        if groups:
            compare(name, groups, args.runs)
    if args.sweep:
        sweep(args.runs)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
