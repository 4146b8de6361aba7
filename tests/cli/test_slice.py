"""`ipmcfab slice` and `ipmcfab gcode-info` through the CLI: outputs and one-line errors."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import trimesh
from typer.testing import CliRunner

from ipmcfab.cli import app

runner = CliRunner()


@pytest.fixture()
def box_stl(tmp_path: Path) -> Path:
    path = tmp_path / "box.stl"
    trimesh.creation.box([6.0, 4.0, 1.0]).export(path)
    return path


def test_slice_writes_gcode_preview_and_summary(tmp_path: Path, box_stl: Path) -> None:
    out, png = tmp_path / "box.gcode", tmp_path / "box.png"
    r = runner.invoke(
        app,
        [
            "slice",
            str(box_stl),
            "-o",
            str(out),
            "--preview",
            str(png),
            "--quiet",
            "--layer-height-mm",
            "0.2",
            "--set",
            "perimeters=3",
        ],
    )
    assert r.exit_code == 0, r.stderr
    assert out.read_text().count(";LAYER:") == 5
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "layers              5" in r.stdout and "nozzle 300 C, bed 200 C" in r.stdout
    info = runner.invoke(app, ["gcode-info", str(out), "--json"])
    data = json.loads(info.stdout)
    assert data["layers"] == 5 and data["max_nozzle_temp_c"] == 300
    assert data["part_mm3"] == pytest.approx(24.0, rel=0.03)


def test_material_override_and_flavor(tmp_path: Path, box_stl: Path) -> None:
    out = tmp_path / "box.gcode"
    r = runner.invoke(
        app,
        [
            "slice",
            str(box_stl),
            "-o",
            str(out),
            "--quiet",
            "--set",
            "material.printing.nozzle_temp_c=310",
            "--set",
            "flavor=klipper",
            "--set",
            "relative_e=false",
        ],
    )
    assert r.exit_code == 0, r.stderr
    text = out.read_text()
    assert "M109 S310" in text and "TURN_OFF_HEATERS" in text and "M82" in text


def _bad(args: list[str], tmp_path: Path, match: str) -> None:
    out = tmp_path / "bad.gcode"
    r = runner.invoke(app, ["slice", *args, "-o", str(out), "--quiet"])
    assert r.exit_code == 2, r.stdout + r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ") and match in lines[0], r.stderr
    assert not out.exists() and not list(tmp_path.glob(".bad.gcode*"))


def test_bad_inputs_are_one_line_errors_and_write_nothing(tmp_path: Path, box_stl: Path) -> None:
    # two loose triangles: nothing a hole filler can close
    holey = tmp_path / "open.stl"
    trimesh.Trimesh(vertices=np.eye(4, 3), faces=[[0, 1, 2], [0, 1, 3]]).export(holey)
    big = tmp_path / "big.stl"
    trimesh.creation.box([260.0, 10.0, 2.0]).export(big)
    _bad([str(holey)], tmp_path, "watertight")
    _bad([str(big)], tmp_path, "build volume")
    _bad([str(box_stl), "--layer-height-mm", "0.35"], tmp_path, "0.8 x")
    _bad(
        [str(box_stl), "--set", "material.printing.nozzle_temp_c=340"],
        tmp_path,
        "max_nozzle_temp_c",
    )
    _bad([str(box_stl), "--material", "pla"], tmp_path, "unknown material")
    _bad([str(box_stl), "--set", "perimeters=-1"], tmp_path, "perimeters")


def test_gcode_info_errors(tmp_path: Path) -> None:
    r = runner.invoke(app, ["gcode-info", str(tmp_path / "missing.gcode")])
    assert r.exit_code == 2 and "no such file" in r.stderr
    junk = tmp_path / "junk.gcode"
    junk.write_text("not gcode\n")
    r = runner.invoke(app, ["gcode-info", str(junk)])
    assert r.exit_code == 2 and "no G0/G1" in r.stderr


@pytest.mark.slow
def test_robot_gives_one_gcode_per_distinct_part(tmp_path: Path) -> None:
    folder = tmp_path / "robot"
    r = runner.invoke(
        app, ["slice", "crawler-lbbl", "-o", str(folder), "--quiet", "--layer-height-mm", "0.3"]
    )
    assert r.exit_code == 0, r.stderr
    assert sorted(p.name for p in folder.glob("*.gcode")) == [
        "gripper.gcode",
        "linear-actuator.gcode",
    ]


@pytest.mark.parametrize(
    ("option", "fragment"),
    [
        (["-o", "/proc/ipmcfab-x.gcode"], "cannot write"),
        (["--preview", "/proc/ipmcfab-x.png"], "cannot write"),
        (["--preview", "{tmp}"], "is a folder"),
        (["-o", "{tmp}/gcode/"], "is a folder"),  # a folder that does not exist yet
    ],
)
def test_unwritable_outputs_are_one_line_and_change_nothing(
    tmp_path: Path, box_stl: Path, option: list[str], fragment: str
) -> None:
    out = tmp_path / "box.gcode"
    out.write_text("previous")
    args = [a.replace("{tmp}", str(tmp_path)) for a in option]
    if "-o" not in args:
        args += ["-o", str(out)]
    r = runner.invoke(app, ["slice", str(box_stl), "--quiet", "--layer-height-mm", "0.3", *args])
    assert r.exit_code == 2 and "Traceback" not in r.stderr
    assert r.stderr.startswith("error: ") and r.stderr.count("\n") == 1 and fragment in r.stderr
    assert out.read_text() == "previous"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["box.gcode", "box.stl"]


@pytest.mark.slow
def test_robot_output_never_replaces_a_file_or_the_users_other_files(tmp_path: Path) -> None:
    a_file = tmp_path / "mine.stl"
    a_file.write_text("solid")
    base = ["slice", "crawler-lbbl", "--quiet", "--layer-height-mm", "0.3"]
    r = runner.invoke(app, [*base, "-o", str(a_file)])
    assert r.exit_code == 2 and "is a file" in r.stderr and r.stderr.count("\n") == 1
    assert a_file.read_text() == "solid"
    folder = tmp_path / "build"
    folder.mkdir()
    (folder / "notes.txt").write_text("mine")
    r = runner.invoke(app, [*base, "-o", str(folder)])
    assert r.exit_code == 0, r.stderr
    assert sorted(p.name for p in folder.iterdir()) == [
        "gripper.gcode",
        "linear-actuator.gcode",
        "notes.txt",
    ]


def test_thin_walls_print_and_what_is_too_thin_is_reported(tmp_path: Path) -> None:
    # 0.3 mm walls: one bead each, under one extrusion width but above the 0.2 mm minimum bead
    out = tmp_path / "thin.gcode"
    base = ["slice", "linear-actuator", "--quiet", "--layer-height-mm", "0.2"]
    r = CliRunner().invoke(app, [*base, "--set", "wall_mm=0.3", "-o", str(out)])
    assert r.exit_code == 0, r.stderr
    assert "warning" not in r.stderr and out.exists()
    # 0.15 mm walls are below it: left out, one warning line naming the part, where and how much
    r = CliRunner().invoke(app, [*base, "--set", "wall_mm=0.15", "-o", str(out)])
    assert r.exit_code == 0, r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("warning: linear-actuator: ")
    assert "mm^2" in lines[0] and "layers 0-" in lines[0] and " x " in lines[0]
    info = CliRunner().invoke(app, ["gcode-info", str(out), "--json"])
    data = json.loads(info.stdout)
    assert data["left_out_mm2"] > 0 and data["left_out_layers"][0] == 0
    # --strict refuses, in one line, and writes nothing
    out.unlink()
    r = CliRunner().invoke(app, [*base, "--set", "wall_mm=0.15", "--strict", "-o", str(out)])
    assert r.exit_code == 2 and len(r.stderr.strip().splitlines()) == 1
    assert "linear-actuator on ipmc-printer" in r.stderr and "--strict" in r.stderr
    assert not out.exists()


def test_absurd_layer_heights_and_gcode_numbers_are_one_line_errors(tmp_path: Path) -> None:
    runner = CliRunner()
    out = tmp_path / "g.gcode"
    for args in (
        ["--set", "first_layer_height_mm=1e-5"],
        ["--layer-height-mm", "1e-6"],
    ):
        r = runner.invoke(app, ["slice", "gripper", "--quiet", "-o", str(out), *args])
        assert r.exit_code == 2 and len(r.stderr.strip().splitlines()) == 1, r.stderr
        assert "below 0.1 x the 0.4 mm nozzle" in r.stderr and not out.exists()
    for text in ("G1 X1e308 E1\n", "G1 Xnan E1\n"):
        out.write_text(text)
        r = runner.invoke(app, ["gcode-info", str(out), "--json"])
        assert r.exit_code == 2 and "line 1" in r.stderr and r.stdout == ""


def test_slicing_a_clean_stl_loads_neither_trimesh_nor_scipy(tmp_path: Path) -> None:
    """Their imports cost more than a small part's whole slice (scipy.spatial alone 0.25 s):
    a 60 mm plate (its infill groups big enough for the ordering's near lists) is sliced by
    the command, in a fresh interpreter, without either."""
    import subprocess
    import sys

    plate = tmp_path / "plate.stl"
    trimesh.creation.box([60.0, 60.0, 0.3]).export(plate)
    code = (
        "import sys\n"
        "from ipmcfab.cli import main\n"
        f"sys.argv = ['ipmcfab', 'slice', {str(plate)!r}, '-o', {str(tmp_path / 'p.gcode')!r},"
        " '--quiet']\n"
        "try:\n    main()\nexcept SystemExit as done:\n    assert not done.code, done.code\n"
        "print(sorted({m.split('.')[0] for m in sys.modules} & {'scipy', 'trimesh'}))\n"
    )
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert run.stdout.strip().splitlines()[-1] == "[]"
    assert (tmp_path / "p.gcode").stat().st_size > 0
