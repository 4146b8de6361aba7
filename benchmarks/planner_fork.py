"""The forked planner against planning alone, and the batch size it streams, per part.

``slice_part`` can plan the islands in a forked child while this process orders and writes
the layers (``ipmcfab.slicer.forks``). This script times, in this one process and in
interleaved rounds, ``slice_part(fork=False)`` (this process plans alone, on GEOS threads)
against ``fork=True`` at several batch sizes, on the parts of ``benchmarks/slicer.py``, and
prints each part's island vertices (what ``FORK_MIN_VERTICES`` is compared with), the median
times and their ratios. It checks on the way that every configuration writes the same G-code.

The machine must have two free cores for the figures to mean anything: run it alone.

Run: ``OPENBLAS_NUM_THREADS=1 .venv/bin/python benchmarks/planner_fork.py [--runs 9]``
(one BLAS thread, as ``ipmcfab slice`` asks for: a fork is made only while this process runs
no other Python thread, and OpenBLAS's pool would make every timing noisier).
"""

from __future__ import annotations

import argparse
import gc
import statistics
import sys
import time
from pathlib import Path

from ipmcfab.slicer import SliceSettings, pipeline, slice_part
from ipmcfab.slicer.forks import fork_is_safe
from ipmcfab.slicer.meshes import SolidMesh
from ipmcfab.slicer.regions import layer_regions
from ipmcfab.slicer.toolpaths import island_jobs

sys.path.insert(0, str(Path(__file__).parent))
import slicer as parts_of  # noqa: E402  (benchmarks/slicer.py: the same parts)

BATCHES = (500, 1000, 2000, 4000, 8000)


def island_vertices(mesh: object, settings: SliceSettings) -> int:
    """The vertices of a part's distinct islands, as slice_part counts them."""
    solid = SolidMesh.from_trimesh(mesh, "part")  # type: ignore[arg-type]
    layers = pipeline.slice_layers(solid, settings.layer_height_mm, settings.first_layer_mm())
    regions = layer_regions(layers, settings.solid_layers, settings.infill_density >= 1.0)
    width = settings.width_mm(parts_of.PRINTER.nozzle_diameter_mm)
    return pipeline._vertices(island_jobs(regions, settings, width))


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--runs", type=int, default=9)
    args = parser.parse_args()
    if not fork_is_safe():
        print("no safe fork here (not Linux, or one CPU): nothing to compare")
        return 0
    gc.disable()  # as ipmcfab slice runs
    settings = SliceSettings(layer_height_mm=parts_of.LAYER_MM, extrusion_width_mm=0.45)
    default_batch = pipeline.STREAM_BATCH_VERTICES
    configs: dict[str, tuple[bool, int]] = {"alone": (False, 0)}
    configs.update({f"fork {b}": (True, b) for b in BATCHES})
    print(f"median of {args.runs} interleaved rounds, seconds; ratio = forked / alone")
    forked = [c for c in configs if c != "alone"]
    print(f"{'part':<16} {'vertices':>8} {'alone':>7} " + " ".join(f"{c:>11}" for c in forked))
    for name, mesh in parts_of.parts().items():
        times: dict[str, list[float]] = {c: [] for c in configs}
        texts: dict[str, str] = {}
        for _ in range(args.runs):
            for label, (fork, batch) in configs.items():
                pipeline.STREAM_BATCH_VERTICES = batch or default_batch
                start = time.perf_counter()
                texts[label] = slice_part(
                    mesh, parts_of.MATERIAL, parts_of.PRINTER, settings, fork=fork
                ).gcode
                times[label].append(time.perf_counter() - start)
        pipeline.STREAM_BATCH_VERTICES = default_batch
        assert len(set(texts.values())) == 1, f"{name}: the configurations wrote different G-code"
        alone = statistics.median(times["alone"])
        cells = [f"{statistics.median(t):5.3f} {statistics.median(t) / alone:4.2f}x"
                 for label, t in times.items() if label != "alone"]  # fmt: skip
        vertices = island_vertices(mesh, settings)
        print(f"{name:<16} {vertices:>8} {alone:7.3f} " + " ".join(cells), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
