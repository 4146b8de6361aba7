"""ipmcfab's slicer against PrusaSlicer 2.5 and CuraEngine 4.13 on the paper's parts and thin walls.

Each tool slices the linear actuator, the gripper, a 20 mm sphere and four thin-walled parts
(a tapered spike ending in a 0.3 mm tip, a slotted ring with a 0.6 mm wall, a plate with
0.3 mm ribs, a tube with a 1 mm hole) at matching settings (0.4 mm nozzle, 0.45 mm lines,
0.1 mm layers, 2 walls, 100 % rectilinear/lines infill, 300 C nozzle / 200 C bed, no
retraction, no skirt). Every tool's G-code is read back with ipmcfab's analyser and judged by
the same footprint reconstruction against the same mesh section (``ipmcfab.slicer.footprint``):
coverage, worst layer's coverage, overflow, volume.

Times are medians over ``--runs`` rounds; each round runs every tool once on the part, one
after another, so the machine's load (shared machines) falls on all of them alike, and the
load average is printed. ``ipmcfab`` is the slicer in this process (``slice_part``, G-code
text included); ``ipmcfab CLI``, ``prusa-slicer`` and ``CuraEngine`` are the commands a user
runs, start-up, imports, reading the STL and writing the G-code included. A tool that is not
installed is skipped with a message.

The package is byte-compiled first (``compileall``), as ``pip install`` leaves it: with
``PYTHONDONTWRITEBYTECODE`` set, an editable install would otherwise recompile ~40 modules on
every run of the command. After the table, the ratios to PrusaSlicer per part: the command's
wall and CPU time, and the in-process ``slice_part``'s wall time. Last, the start-up floor step
by step (the interpreter, each library the command needs, then a typer command with slice's
options that does nothing), timed in the same rounds as both commands on the spike.

Run: ``.venv/bin/python benchmarks/slicer.py [--runs 5] [--json out.json] [--parts NAME ...]
[--mesh FILE ...]``; ``--mesh`` adds mesh files of your own (mm) to the parts, e.g. trimesh's
public ``models/featuretype.STL`` scaled from inches (x 25.4).
CuraEngine needs Cura's ``fdmprinter.def.json``: set ``CURA_DEFINITIONS`` to its folder, or
extract Debian's ``cura`` package to /tmp/cura-pkg (``apt-get download cura && dpkg-deb -x
cura_*.deb /tmp/cura-pkg``).
"""

from __future__ import annotations

import argparse
import compileall
import functools
import json
import os
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

import shapely
import trimesh

import ipmcfab
from ipmcfab.geometry import Part, load_input
from ipmcfab.slicer import SliceSettings, compare_footprint, parse_moves, slice_part
from ipmcfab.slicer.pipeline import place_on_bed
from ipmcfab.specs.materials import load_material
from ipmcfab.specs.printer import load_printer

MATERIAL = load_material("xr-resin")
PRINTER = load_printer("ipmc-printer")
LAYER_MM = 0.1
WIDTH_MM = 0.45
CENTRE = (PRINTER.build_x_mm / 2, PRINTER.build_y_mm / 2)
P = MATERIAL.printing
BED_X, BED_Y = PRINTER.build_x_mm, PRINTER.build_y_mm

PRUSA_ARGS = [
    "--export-gcode", "--gcode-flavor", "marlin",
    "--nozzle-diameter", "0.4", "--filament-diameter", "1.75",
    "--layer-height", str(LAYER_MM), "--first-layer-height", str(LAYER_MM),
    "--extrusion-width", str(WIDTH_MM), "--first-layer-extrusion-width", str(WIDTH_MM),
    "--perimeters", "2", "--thin-walls",
    "--fill-density", "100%", "--fill-pattern", "rectilinear", "--infill-every-layers", "1",
    "--top-solid-layers", "0", "--bottom-solid-layers", "0", "--skirts", "0",
    "--temperature", f"{P.nozzle_temp_c:g}", "--first-layer-temperature", f"{P.nozzle_temp_c:g}",
    "--bed-temperature", f"{P.bed_temp_c:g}", "--first-layer-bed-temperature", f"{P.bed_temp_c:g}",
    "--retract-length", "0", "--max-volumetric-speed", f"{P.max_volumetric_flow_mm3_s:g}",
    "--perimeter-speed", "10", "--external-perimeter-speed", "10", "--infill-speed", "10",
    "--solid-infill-speed", "10", "--top-solid-infill-speed", "10", "--gap-fill-speed", "10",
    "--first-layer-speed", "5", "--travel-speed", "60",
    "--bed-shape", f"0x0,{BED_X:g}x0,{BED_X:g}x{BED_Y:g},0x{BED_Y:g}",
    "--max-print-height", f"{PRINTER.build_z_mm:g}", "--center", f"{CENTRE[0]:g},{CENTRE[1]:g}",
]  # fmt: skip

# CuraEngine's command line evaluates no formulas: every derived setting is given.
CURA_SETTINGS = {
    "machine_width": PRINTER.build_x_mm, "machine_depth": PRINTER.build_y_mm,
    "machine_height": PRINTER.build_z_mm, "machine_center_is_zero": "false",
    "machine_heated_bed": "true", "machine_nozzle_size": 0.4, "material_diameter": 1.75,
    "layer_height": LAYER_MM, "layer_height_0": LAYER_MM,
    "line_width": WIDTH_MM, "wall_line_width_0": WIDTH_MM, "wall_line_width_x": WIDTH_MM,
    "skin_line_width": WIDTH_MM, "infill_line_width": WIDTH_MM,
    "initial_layer_line_width_factor": 100, "wall_line_count": 2,
    "infill_sparse_density": 100, "infill_pattern": "lines", "infill_line_distance": WIDTH_MM,
    "top_layers": 0, "bottom_layers": 0,
    "material_print_temperature": P.nozzle_temp_c,
    "material_print_temperature_layer_0": P.nozzle_temp_c,
    "material_initial_print_temperature": P.nozzle_temp_c,
    "material_final_print_temperature": P.nozzle_temp_c,
    "material_bed_temperature": P.bed_temp_c, "material_bed_temperature_layer_0": P.bed_temp_c,
    "retraction_enable": "false", "adhesion_type": "none", "support_enable": "false",
    "speed_print": 10, "speed_infill": 10, "speed_wall": 10, "speed_wall_0": 10,
    "speed_wall_x": 10, "speed_topbottom": 10, "speed_layer_0": 5, "speed_print_layer_0": 5,
    "speed_travel": 60, "speed_travel_layer_0": 60,
}  # fmt: skip


def cura_definitions() -> Path | None:
    """Folder holding fdmprinter.def.json, or None."""
    candidates = [os.environ.get("CURA_DEFINITIONS", ""),
                  "/tmp/cura-pkg/usr/share/cura/resources/definitions",
                  "/usr/share/cura/resources/definitions"]  # fmt: skip
    for c in candidates:
        if c and (Path(c) / "fdmprinter.def.json").is_file():
            return Path(c)
    return None


def _prism(outline: shapely.Polygon, height_mm: float) -> trimesh.Trimesh:
    return trimesh.creation.extrude_polygon(outline, height_mm)


def thin_parts() -> dict[str, trimesh.Trimesh]:
    """Thin-walled parts of our own: every feature at least the 0.2 mm minimum bead."""
    # a tapered spike, 2 mm at the root to a 0.3 mm tip over 15 mm (a tentacle's end)
    spike = _prism(shapely.Polygon([(0, -1), (15, -0.15), (15, 0.15), (0, 1)]), 3.0)
    # a C-ring gripper: 0.6 mm wall (one bead) around a 10.8 mm bore, cut by a 1 mm slot
    ring = shapely.Point(0, 0).buffer(6.0, quad_segs=32) - shapely.Point(0, 0).buffer(
        5.4, quad_segs=32
    )
    slotted = _prism(ring - shapely.box(4.0, -0.5, 7.0, 0.5), 3.0)
    # a 20 x 12 x 0.6 mm plate with five 0.3 mm ribs, 1.5 mm tall, across it
    plate = trimesh.creation.box([20.0, 12.0, 0.6])
    plate.apply_translation([0, 0, 0.3])
    ribs = []
    for x in (-8.0, -4.0, 0.0, 4.0, 8.0):
        rib = trimesh.creation.box([0.3, 12.0, 1.5])
        rib.apply_translation([x, 0, 0.6 + 0.75])
        ribs.append(rib)
    ribbed = trimesh.boolean.union([plate, *ribs], engine="manifold")
    # a tube with a 1 mm hole (0.5 mm radius) and a 3 mm outer radius
    tube = trimesh.creation.annulus(r_min=0.5, r_max=3.0, height=3.0, sections=96)
    return {"spike-0.3": spike, "slotted-ring": slotted, "ribs-0.3": ribbed, "tube-hole-1": tube}


def parts() -> dict[str, trimesh.Trimesh]:
    """The benchmark's meshes, placed on the bed as every tool will print them."""
    meshes: dict[str, trimesh.Trimesh] = {}
    for name in ("linear-actuator", "gripper"):
        part = load_input(name)
        assert isinstance(part, Part)
        meshes[name] = part.mesh
    meshes["sphere-20"] = trimesh.creation.icosphere(subdivisions=4, radius=10.0)
    meshes.update(thin_parts())
    return {k: place_on_bed(m, PRINTER)[0] for k, m in meshes.items()}


def _cpu_s() -> float:
    """CPU seconds (user + system) of this process and of its finished children."""
    own = resource.getrusage(resource.RUSAGE_SELF)
    kids = resource.getrusage(resource.RUSAGE_CHILDREN)
    return own.ru_utime + own.ru_stime + kids.ru_utime + kids.ru_stime


def timed_rounds(
    jobs: dict[str, Callable[[], str]], runs: int
) -> dict[str, tuple[float, float, str]]:
    """Per tool, the median wall and CPU time (s) over ``runs`` rounds, and the last G-code.

    Each round runs every tool once, in turn, so that load from other work on the machine
    falls on all tools alike. CPU time (user + system, the command's threads summed) is
    much less disturbed by that load than wall time.
    """
    times: dict[str, list[float]] = {tool: [] for tool in jobs}
    cpus: dict[str, list[float]] = {tool: [] for tool in jobs}
    texts: dict[str, str] = {}
    for _ in range(runs):
        for tool, run in jobs.items():
            start, cpu = time.perf_counter(), _cpu_s()
            texts[tool] = run()
            times[tool].append(time.perf_counter() - start)
            cpus[tool].append(_cpu_s() - cpu)
    return {
        tool: (statistics.median(times[tool]), statistics.median(cpus[tool]), texts[tool])
        for tool in jobs
    }


def run_ipmcfab(mesh: trimesh.Trimesh, work: Path) -> str:
    return slice_part(mesh, MATERIAL, PRINTER, SliceSettings(layer_height_mm=LAYER_MM)).gcode


def run_ipmcfab_cli(mesh: trimesh.Trimesh, work: Path) -> str:
    stl, out = work / "part.stl", work / "ipmcfab.gcode"
    if not stl.exists():
        mesh.export(stl)
    command = Path(sys.executable).with_name("ipmcfab")
    subprocess.run(
        [str(command), "slice", str(stl), "-o", str(out), "--quiet",
         "--layer-height-mm", str(LAYER_MM), "--set", f"extrusion_width_mm={WIDTH_MM}"],
        check=True, capture_output=True,
    )  # fmt: skip
    return out.read_text()


def run_prusa(mesh: trimesh.Trimesh, work: Path) -> str:
    stl, out = work / "part.stl", work / "prusa.gcode"
    if not stl.exists():
        mesh.export(stl)
    subprocess.run(["prusa-slicer", *PRUSA_ARGS, "--output", str(out), str(stl)],
                   check=True, capture_output=True)  # fmt: skip
    return out.read_text()


def run_cura(mesh: trimesh.Trimesh, work: Path) -> str:
    stl, out = work / "part-cura.stl", work / "cura.gcode"
    if not stl.exists():
        moved = mesh.copy()
        moved.apply_translation([-CENTRE[0], -CENTRE[1], 0.0])  # Cura adds the bed centre back
        moved.export(stl)
    defs = cura_definitions()
    args = ["CuraEngine", "slice", "-j", str(defs / "fdmprinter.def.json")]  # type: ignore[operator]
    for key, value in CURA_SETTINGS.items():
        args += ["-s", f"{key}={value}"]
    args += ["-e0", "-s", "machine_nozzle_size=0.4", "-s", "material_diameter=1.75"]
    subprocess.run([*args, "-l", str(stl), "-o", str(out)], check=True, capture_output=True)
    return out.read_text()


#: A typer command with ``ipmcfab slice``'s eleven parameters, parsing the benchmark's
#: arguments and validating one pydantic model, and doing nothing else: the least any typer
#: + pydantic command line with these options costs. typer builds a pydantic TypeAdapter per
#: parameter when it parses them, and pydantic's first validator loads importlib.metadata.
TYPER_COMMAND = """
from pathlib import Path
import pydantic, typer
class M(pydantic.BaseModel):
    layer_height_mm: float
app = typer.Typer(add_completion=False)
@app.callback()
def root(version: bool = typer.Option(False, "--version")) -> None: pass
@app.command("slice")
def s(source: str = typer.Argument(...), out: str = typer.Option(None, "-o"),
      material: str = typer.Option("m"), printer: str = typer.Option("p"),
      layer_height_mm: float = typer.Option(0.1), set_: list[str] = typer.Option([], "--set"),
      preview: Path = typer.Option(None), quiet: bool = typer.Option(False),
      strict: bool = typer.Option(False), mask_material: str | None = typer.Option(None),
      mask_mode: str | None = typer.Option(None)) -> None:
    M(layer_height_mm=layer_height_mm)
app(["slice", "part.stl", "-o", "part.gcode", "--quiet", "--layer-height-mm", "0.1",
     "--set", "extrusion_width_mm=0.45"], standalone_mode=False)
"""

#: What every run of the command pays before it reads the part, step by step: the
#: interpreter, then each library ``ipmcfab slice`` needs added to the ones above it (the
#: differences are each library's own import cost), then typer's and pydantic's work on a
#: command with slice's options (:data:`TYPER_COMMAND`). The last line is the floor.
FLOOR = {
    "python": "pass",
    "+ numpy": "import numpy",
    "+ shapely": "import numpy, shapely",
    "+ manifold3d": "import numpy, shapely, manifold3d",
    "+ pydantic": "import numpy, shapely, manifold3d, pydantic.main",
    "+ typer": "import numpy, shapely, manifold3d, pydantic.main, typer",
    "+ typer command": "import numpy, shapely, manifold3d\n" + TYPER_COMMAND,
}


#: The part whose commands are timed beside the floor: the smallest, where start-up dominates.
FLOOR_PART = "spike-0.3"


def print_floor(runs: int, tools: dict[str, Callable[[trimesh.Trimesh, Path], str]]) -> None:
    """Median wall and CPU time (s) of the start-up steps in :data:`FLOOR`.

    The rounds also run ``tools`` (the commands: ipmcfab's, PrusaSlicer's) on the smallest
    part, :data:`FLOOR_PART`, so the floor and the whole runs it is compared with share the
    machine's load.
    """
    # as the slice command's entry point and body ask
    env = {**os.environ, "OPENBLAS_NUM_THREADS": "1", "PYDANTIC_DISABLE_PLUGINS": "__all__"}
    mesh = place_on_bed(thin_parts()[FLOOR_PART], PRINTER)[0]
    with tempfile.TemporaryDirectory() as tmp:
        jobs: dict[str, Callable[[], str]] = {
            name: functools.partial(_run_code, code, env) for name, code in FLOOR.items()
        }
        jobs.update(
            {f"{tool} {FLOOR_PART}": functools.partial(run, mesh, Path(tmp))
             for tool, run in tools.items()}
        )  # fmt: skip
        results = timed_rounds(jobs, runs)
    print("\nstart-up floor (median; each line adds one library to the line above), and the")
    print(f"commands on {FLOOR_PART} in the same rounds")
    previous = 0.0
    for name, (wall, cpu, _) in results.items():
        step = f"  (+{cpu - previous:5.3f} s cpu)" if name in FLOOR else ""
        print(f"{name:<26} wall {wall:5.3f} s  cpu {cpu:5.3f} s{step}")
        previous = cpu


def _run_code(code: str, env: dict[str, str]) -> str:
    subprocess.run([sys.executable, "-c", code], check=True, env=env)
    return ""


def print_ratios(rows: list[dict[str, object]]) -> None:
    """Per part, ipmcfab's times over PrusaSlicer's (the issue's bounds: command <= 1,
    in-process slice_part <= 0.5)."""
    by = {(r["part"], r["tool"]): r for r in rows}
    parts_seen = list(dict.fromkeys(r["part"] for r in rows))
    if not any((p, "prusa-slicer") in by for p in parts_seen):
        return
    print("\nratios to prusa-slicer (median times)")
    print(f"{'part':<16} {'command wall':>12} {'command cpu':>12} {'slice_part wall':>16}")
    for part in parts_seen:
        cli, inproc = by.get((part, "ipmcfab CLI")), by.get((part, "ipmcfab"))
        cells = [
            f"{cli['ratio_to_prusa']:12.2f}" if cli else f"{'-':>12}",
            f"{cli['cpu_ratio_to_prusa']:12.2f}" if cli else f"{'-':>12}",
            f"{inproc['ratio_to_prusa']:16.2f}" if inproc else f"{'-':>16}",
        ]
        print(f"{part:<16} {' '.join(cells)}")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--runs", type=int, default=5)
    parser.add_argument("--json", type=Path, default=None)
    parser.add_argument("--parts", nargs="*", default=None)
    parser.add_argument(
        "--mesh", nargs="*", type=Path, default=[],
        help="also slice these mesh files (mm), e.g. a public model; named by file stem",
    )  # fmt: skip
    args = parser.parse_args()
    meshes = dict(parts())
    for path in args.mesh:
        if not path.is_file():
            parser.error(f"--mesh {path}: no such file")
        meshes[path.stem] = place_on_bed(trimesh.load_mesh(path), PRINTER)[0]
    tools: dict[str, Callable[[trimesh.Trimesh, Path], str]] = {"ipmcfab": run_ipmcfab}
    if Path(sys.executable).with_name("ipmcfab").exists():
        tools["ipmcfab CLI"] = run_ipmcfab_cli
    else:
        print("skipped the ipmcfab command: no console script next to this Python")
    if shutil.which("prusa-slicer"):
        tools["prusa-slicer"] = run_prusa
    else:
        print("skipped prusa-slicer: not installed")
    if shutil.which("CuraEngine") and cura_definitions():
        tools["CuraEngine"] = run_cura
    else:
        print("skipped CuraEngine: not installed or fdmprinter.def.json not found (see --help)")
    compileall.compile_dir(Path(ipmcfab.__file__).parent, quiet=1)
    rows = []
    print(f"load average at start: {' '.join(f'{v:.2f}' for v in os.getloadavg())}")
    header = (
        f"{'part':<16} {'tool':<13} {'wall s':>7} {'x prusa':>8} {'cpu s':>6} {'x prusa':>8} "
        f"{'coverage':>9} {'worst':>7} {'overflow':>9} {'volume':>7} {'layers':>6}"
    )
    print(header)
    print("-" * len(header))
    for part, mesh in meshes.items():
        if args.parts and part not in args.parts and part not in {p.stem for p in args.mesh}:
            continue
        with tempfile.TemporaryDirectory() as tmp:
            jobs = {tool: functools.partial(run, mesh, Path(tmp)) for tool, run in tools.items()}
            results = timed_rounds(jobs, args.runs)
        prusa, prusa_cpu, _ = results.get("prusa-slicer", (float("nan"), float("nan"), ""))
        for tool, (seconds, cpu, text) in results.items():
            report = compare_footprint(parse_moves(text)[0], mesh, PRINTER.filament_diameter_mm)
            ratio, cpu_ratio = seconds / prusa, cpu / prusa_cpu
            rows.append({"part": part, "tool": tool, "wall_s": seconds, "ratio_to_prusa": ratio,
                         "cpu_s": cpu, "cpu_ratio_to_prusa": cpu_ratio,
                         "coverage": report.coverage, "worst_layer": report.worst_layer_coverage,
                         "overflow": report.overflow, "volume_ratio": report.volume_ratio,
                         "layers": report.layers})  # fmt: skip
            print(
                f"{part:<16} {tool:<13} {seconds:7.2f} {ratio:8.2f} {cpu:6.2f} {cpu_ratio:8.2f} "
                f"{report.coverage:9.4f} "
                f"{report.worst_layer_coverage:7.4f} {report.overflow:9.4f} "
                f"{report.volume_ratio:7.3f} {report.layers:6d}",
                flush=True,
            )
    print(f"load average at end: {' '.join(f'{v:.2f}' for v in os.getloadavg())}")
    print_ratios(rows)
    print_floor(args.runs, {k: v for k, v in tools.items() if k in ("ipmcfab CLI", "prusa-slicer")})
    if args.json:
        args.json.write_text(json.dumps(rows, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
