"""``ipmcfab slice --mask-material``: output, per-tool summary, and one-line refusals."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
import trimesh
from typer.testing import CliRunner

from ipmcfab.cli import app
from ipmcfab.geometry import load_input
from ipmcfab.process.masking import plan_mask
from ipmcfab.specs.chemistry import load_chemistry_recipe
from ipmcfab.specs.mask import load_mask_material
from ipmcfab.specs.printer import load_printer

runner = CliRunner()
SMALL = ["--set", "height_mm=1", "--set", "pocket_height_mm=0.5", "--quiet"]


def test_masked_slice_writes_two_tool_gcode(tmp_path: Path) -> None:
    out = tmp_path / "a.gcode"
    res = runner.invoke(
        app, ["slice", "linear-actuator", "--mask-material", "fep-mask", "-o", str(out), *SMALL]
    )
    assert res.exit_code == 0, res.output
    assert "tool changes        10 (1 per layer at most)" in res.output
    info = runner.invoke(app, ["gcode-info", str(out), "--json"])
    doc = json.loads(info.output)
    assert [t["tool"] for t in doc["tools"]] == [0, 1]
    assert doc["tools"][1]["standby_temp_c"] == 280


def test_bad_mask_input_is_one_line_exit_2(tmp_path: Path) -> None:
    stl = tmp_path / "box.stl"
    trimesh.creation.box((5, 5, 1)).export(stl)
    for args in (
        ["linear-actuator", "--mask-material", "nope"],
        ["linear-actuator", "--mask-material", "xr-resin"],
        ["linear-actuator", "--mask-material", "fep-mask", "--mask-mode", "both"],
        [str(stl), "--mask-material", "fep-mask"],
    ):
        res = runner.invoke(app, ["slice", *args, "-o", str(tmp_path / "x.gcode"), "--quiet"])
        assert res.exit_code == 2, (args, res.output)
        assert len(res.output.strip().splitlines()) == 1, res.output
        assert "Traceback" not in res.output
    assert not (tmp_path / "x.gcode").exists()


def test_mask_mode_without_a_mask_is_refused(tmp_path: Path) -> None:
    res = runner.invoke(
        app, ["slice", "linear-actuator", "--mask-mode", "skin", "-o", str(tmp_path / "x.gcode")]
    )
    assert res.exit_code == 2 and "--mask-mode" in res.output
    assert not (tmp_path / "x.gcode").exists()


def test_gcode_info_splits_a_foreign_two_tool_file_by_tool(tmp_path: Path) -> None:
    # Three 10 mm moves of 1 mm filament each: T0, T1, T0; no ipmcfab header (no heat rate).
    text = (
        "G21\nG90\nM83\nM104 T0 S210\nM109 T0 S210\nT0\nG1 X10 Y0 E1 F600\n"
        "T1\nM109 T1 S220\nG1 X10 Y10 E1 F600\nT0\nG1 X0 Y10 E1\n"
    )
    path = tmp_path / "two.gcode"
    path.write_text(text)
    doc = json.loads(runner.invoke(app, ["gcode-info", str(path), "--json"]).output)
    assert doc["tool_changes"] == 2
    tools = {t["tool"]: t for t in doc["tools"]}
    assert tools[0]["filament_mm"] == 2.0 and tools[1]["filament_mm"] == 1.0
    assert tools[0]["estimated_time_s"] == 2.0 and tools[1]["estimated_time_s"] == 1.0
    assert tools[1]["max_nozzle_temp_c"] == 220 and tools[1]["reheat_wait_s"] is None
    text_out = runner.invoke(app, ["gcode-info", str(path)]).output
    assert "reheat waits <= -" in text_out and "nan" not in text_out


def test_protocol_with_a_mask_cuts_no_printed_gap(tmp_path: Path) -> None:
    out = tmp_path / "p.md"
    args = ["protocol", "linear-actuator", *SMALL[:4], "-o", str(out)]
    res = runner.invoke(app, [*args, "--mask-material", "fep-mask"])
    assert res.exit_code == 0, res.output
    text = out.read_text()
    assert "No cut is needed (every gap is printed)" in text
    assert "Keep the printed mask strips" in text
    assert "printed in fep-mask, 1.00 mm strip" in text and "Scribe 8 cuts" not in text
    doc = json.loads(
        runner.invoke(app, [*args[:6], "--json", "--mask-material", "fep-mask"]).output
    )
    cuts = [c for part in doc["parts"] for c in part["segmentation"]["cuts"]]
    assert len(cuts) == 8 and all(c["printed"] for c in cuts)
    # skin mode: the strips are widened by twice the hydrolysis front
    skin = runner.invoke(
        app, [*args[:6], "--json", "--mask-material", "fep-mask", "--mask-mode", "skin"]
    )
    widths = {
        round(c["strip_width_mm"], 2)
        for part in json.loads(skin.output)["parts"]
        for c in part["segmentation"]["cuts"]
    }
    part = load_input("linear-actuator", tuple(SMALL[1:4:2]))
    recipe = load_chemistry_recipe("carrico2019")
    nozzle = load_printer("ipmc-printer").nozzle_diameter_mm
    plan = plan_mask(
        part, load_mask_material("fep-mask"), recipe, "skin", nozzle_diameter_mm=nozzle
    )
    expected = plan.gaps[0].gap_width_mm + 2 * plan.front_mm  # the part's designed gap
    assert len(widths) == 1 and widths.pop() == pytest.approx(expected, abs=0.005)
    plain = runner.invoke(app, [*args[:6], "--json"])
    assert not any(
        c.get("printed")
        for p in json.loads(plain.output)["parts"]
        for c in p["segmentation"]["cuts"]
    )


def test_protocol_refuses_bad_mask_input_in_one_line(tmp_path: Path) -> None:
    stl = tmp_path / "box.stl"
    trimesh.creation.box((5, 5, 1)).export(stl)
    out = tmp_path / "p.md"
    for args, flag in (
        (["linear-actuator", "--mask-material", "nope"], "nope"),
        (["linear-actuator", "--mask-material", "xr-resin"], "xr-resin"),
        (["linear-actuator", "--mask-material", "fep-mask", "--mask-mode", "both"], "--mask-mode"),
        (["linear-actuator", "--mask-mode", "skin"], "--mask-mode"),
        ([str(stl), "--mask-material", "fep-mask"], "no electrode gap to mask"),
    ):
        res = runner.invoke(app, ["protocol", *args, "-o", str(out)])
        assert res.exit_code == 2, (args, res.output)
        assert len(res.output.strip().splitlines()) == 1, res.output
        assert flag in res.output and "Traceback" not in res.output
    assert not out.exists()
