"""Reading G-code back (``analyze_gcode``, ``parse_moves``): this tree against an older commit.

``ipmcfab slice`` reads every program it writes with ``analyze_gcode`` to print its summary,
so the analyser's time is part of the command's. This times the analyser of the working tree
against the one in ``--ref`` (default: dad2397, the last commit before the bulk scan of plain
move lines) on the same texts, in the same process: ipmcfab's G-code of the benchmark parts
of ``benchmarks/slicer.py`` (sliced here with ``slice_part``), PrusaSlicer's of the same
parts when ``prusa-slicer`` is installed, and any G-code files given. Each repetition times
the old and the new analyser one after the other (CPU time of this process,
``time.process_time``), so load from other work falls on both alike; the table gives the
medians and their ratio. Both analysers must agree exactly (``GcodeInfo`` and every
``Moves`` array, bit for bit), or the run fails.

Run: ``.venv/bin/python benchmarks/gcode_info.py [--runs 15] [--parts sphere-20 ...]
[--ref dad2397] [FILE.gcode ...]``.
"""

from __future__ import annotations

import argparse
import functools
import importlib.util
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from types import ModuleType
from typing import Any

sys.path.insert(0, str(Path(__file__).parent))
import slicer as bench  # benchmarks/slicer.py: the parts and how each tool is run

from ipmcfab.slicer import analysis

BASE_REF = "dad2397"


def old_analysis(ref: str, folder: Path) -> ModuleType:
    """ipmcfab/slicer/analysis.py as it was at git ``ref``, imported as a module of its own."""
    source = subprocess.run(
        ["git", "show", f"{ref}:ipmcfab/slicer/analysis.py"],
        cwd=Path(__file__).parent,
        check=True,
        capture_output=True,
        text=True,
    ).stdout
    path = folder / "analysis_old.py"
    path.write_text(source)
    spec = importlib.util.spec_from_file_location("analysis_old", path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules["analysis_old"] = module  # dataclasses look their module up
    spec.loader.exec_module(module)
    return module


def fingerprint(parse: Callable[[str], tuple[Any, dict[str, Any]]], text: str) -> str:
    """Every Moves array (as bytes), the roles and the facts, for an exact comparison."""
    moves, facts = parse(text)
    arrays = [getattr(moves, k).tobytes() for k in ("x0", "y0", "z0", "x1", "y1", "z1")]
    arrays += [getattr(moves, k).tobytes() for k in ("de", "feed_mm_s", "role", "tool")]
    return repr((arrays, moves.roles, sorted(map(str, facts.items()))))


def median_cpu_s(runs: int, jobs: dict[str, Callable[[], object]]) -> dict[str, float]:
    """Median CPU seconds of each job, the jobs taking turns in every repetition."""
    times: dict[str, list[float]] = {name: [] for name in jobs}
    for _ in range(runs):
        for name, job in jobs.items():
            start = time.process_time()
            job()
            times[name].append(time.process_time() - start)
    return {name: statistics.median(t) for name, t in times.items()}


def texts(parts: list[str], files: list[Path], work: Path) -> dict[str, str]:
    """The G-code to read: ipmcfab's and PrusaSlicer's of each part, then the files."""
    meshes = bench.parts()
    out: dict[str, str] = {}
    prusa = shutil.which("prusa-slicer") is not None
    if not prusa:
        print("prusa-slicer not installed: its G-code only from the files given")
    for name in parts:
        out[f"ipmcfab {name}"] = bench.run_ipmcfab(meshes[name], work)
        if prusa:
            folder = work / name
            folder.mkdir()
            out[f"prusa {name}"] = bench.run_prusa(meshes[name], folder)
    for f in files:
        out[f"file {f.name}"] = f.read_text()
    return out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("files", nargs="*", type=Path, help="more G-code files to read")
    ap.add_argument("--runs", type=int, default=15, help="repetitions (median; default 15)")
    ap.add_argument("--ref", default=BASE_REF, help=f"git ref of the old analyser ({BASE_REF})")
    ap.add_argument(
        "--parts",
        nargs="*",
        default=["sphere-20", "linear-actuator", "gripper"],
        help="benchmark parts to slice (benchmarks/slicer.py names; default: the three largest)",
    )
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        old = old_analysis(args.ref, Path(tmp))
        programs = texts(args.parts, args.files, Path(tmp))
    print(f"analyze_gcode and parse_moves: {args.ref} (old) vs this tree (new)")
    print(f"CPU s, median of {args.runs}\n")
    print(f"{'G-code':<28} {'lines':>6} {'step':<14} {'old s':>7} {'new s':>7} {'old/new':>8}")
    for label, text in programs.items():
        if fingerprint(old.parse_moves, text) != fingerprint(analysis.parse_moves, text):
            raise SystemExit(f"{label}: parse_moves differs from {args.ref}'s")
        if repr(old.analyze_gcode(text).as_dict()) != repr(analysis.analyze_gcode(text).as_dict()):
            raise SystemExit(f"{label}: analyze_gcode differs from {args.ref}'s")
        lines = text.count("\n")
        for step in ("analyze_gcode", "parse_moves"):
            jobs = {
                "old": functools.partial(getattr(old, step), text),
                "new": functools.partial(getattr(analysis, step), text),
            }
            t = median_cpu_s(args.runs, jobs)
            print(
                f"{label:<28} {lines:>6} {step:<14} {t['old']:7.4f} {t['new']:7.4f} "
                f"{t['old'] / t['new']:8.2f}",
                flush=True,
            )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
