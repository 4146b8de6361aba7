"""`ipmcfab estimate` with bands: the whole command's wall time, and where it goes.

Run:  .venv/bin/python benchmarks/estimate.py [--repeats 7]

1. The whole command ``ipmcfab estimate crawler-lbbl`` (a fresh interpreter each time, as a
   user runs it; every estimated row carries its 5-95 % band from N_SAMPLES draws), and the
   same with ``--calibration`` (a calibration of the shipped Table 1 dataset, made first).
   Prints the median and the best wall time and the median CPU time of the child.
2. In process: importing the estimate package, the estimate without its bands, the bands
   alone (drawing the constants and rescaling both parts), and the grip's Coulomb balance the
   command prints for a robot (importing the dynamics and the check), medians of
   ``--repeats``.

The claim in docs/estimate.md ("under 1 s as a whole command") is the median of part 1 on a
quiet machine; a loaded machine (other jobs on its cores) shows more.
"""

from __future__ import annotations

import argparse
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROBOT = "crawler-lbbl"


def _command(args: list[str], repeats: int) -> tuple[float, float, float]:
    exe = Path(sys.executable).with_name("ipmcfab")
    walls, cpus = [], []
    for _ in range(repeats):
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        start = time.perf_counter()
        subprocess.run([str(exe), *args], check=True, capture_output=True)
        walls.append(time.perf_counter() - start)
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        cpus.append(after.ru_utime - before.ru_utime + after.ru_stime - before.ru_stime)
    return float(np.median(walls)), float(np.min(walls)), float(np.median(cpus))


def _in_process(repeats: int) -> None:
    start = time.perf_counter()
    from ipmcfab.estimate.bands import body_row_samples
    from ipmcfab.estimate.report import estimate_input
    from ipmcfab.estimate.table import part_samples, row_band

    imported = time.perf_counter() - start
    report = estimate_input(ROBOT)  # warm: geometry caches, first-call costs
    plain, bands = [], []
    for _ in range(repeats):
        start = time.perf_counter()
        report = estimate_input(ROBOT)
        plain.append(time.perf_counter() - start)
        start = time.perf_counter()
        body, leg = report.parts
        b = part_samples(body, report.constants[0])
        g = part_samples(leg, report.constants[1])
        assert b is not None and g is not None
        row_band(body_row_samples(b, g, 0.0, g))
        bands.append(time.perf_counter() - start)
    start = time.perf_counter()
    from ipmcfab.dynamics.chain import chain_model
    from ipmcfab.dynamics.grip import grip_check

    dynamics_import = time.perf_counter() - start
    grips = []
    for _ in range(repeats):
        start = time.perf_counter()
        assert report.parameters is not None and report.parts[0].alpha_n_per_c is not None
        grip_check(chain_model(report.parameters, report.parts[0].alpha_n_per_c))
        grips.append(time.perf_counter() - start)
    print(
        f"in process: import {imported * 1e3:.0f} ms; estimate_input (rows with bands) "
        f"{np.median(plain) * 1e3:.1f} ms; bands alone {np.median(bands) * 1e3:.2f} ms; "
        f"grip check: import {dynamics_import * 1e3:.0f} ms, check {np.median(grips) * 1e3:.2f} ms"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=7)
    args = parser.parse_args()
    print(f"machine: {os.cpu_count()} cores, load average {os.getloadavg()[0]:.2f}")
    wall, best, cpu = _command(["estimate", ROBOT], args.repeats)
    print(f"ipmcfab estimate {ROBOT}: median {wall:.3f} s, best {best:.3f} s, cpu {cpu:.3f} s")
    with tempfile.TemporaryDirectory() as folder:
        cal = Path(folder) / "calibration.toml"
        _command(["calibrate", "-o", str(cal)], 1)
        wall, best, cpu = _command(["estimate", ROBOT, "--calibration", str(cal)], args.repeats)
        print(
            f"ipmcfab estimate {ROBOT} --calibration: median {wall:.3f} s, best {best:.3f} s, "
            f"cpu {cpu:.3f} s"
        )
        wall, best, cpu = _command(["calibrate"], 1)
        print(f"ipmcfab calibrate (Table 1, LBBL records): {wall:.2f} s, cpu {cpu:.2f} s")
    _in_process(args.repeats)


if __name__ == "__main__":
    main()
