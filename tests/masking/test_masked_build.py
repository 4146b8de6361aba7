"""``build --mask-material``: the protocol cuts no printed gap, and the 3MF holds both materials."""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pytest

from ipmcfab.errors import SliceError, SpecError
from ipmcfab.geometry.threemf import read_threemf
from ipmcfab.resources import find_preset
from ipmcfab.workflow import build


@pytest.fixture(scope="module")
def small_spec(tmp_path_factory: pytest.TempPathFactory) -> Path:
    text = find_preset("linear-actuator").read_text()
    for key, value in (("name", '"small-actuator"'), ("height_mm", "1.0")):
        text = re.sub(rf"(?m)^{key} = .*$", f"{key} = {value}", text)
    text = re.sub(r"(?m)^pocket_height_mm = .*$", "pocket_height_mm = 0.5", text)
    path = tmp_path_factory.mktemp("spec") / "small.toml"
    path.write_text(text)
    return path


@pytest.fixture(scope="module")
def masked_build(small_spec: Path, tmp_path_factory: pytest.TempPathFactory):
    out = tmp_path_factory.mktemp("build") / "out"
    return build(small_spec, out, mask_material="fep-mask"), out


@pytest.fixture(scope="module")
def masked_dir(masked_build) -> Path:
    return masked_build[1] / "parts" / "small-actuator"


def test_print_time_includes_the_reheat_waits(masked_build) -> None:
    from ipmcfab.specs.mask import load_mask_material
    from ipmcfab.specs.materials import load_material
    from ipmcfab.workflow.timeline import PRINT_SETUP_MIN

    result, out = masked_build
    info = result.parts[0].gcode_info
    row = next(r for r in result.timeline.rows if r.stage == "print")
    # Oracle: each change's tool climbs from standby to print temperature (T0 from the mask's
    # host standby, T1 from its own; the material files) at the mask's heat rate from its
    # preheat line; it waits for what the moves in between (length / feed, read here from the
    # file) did not cover.
    text = (out / "parts" / "small-actuator" / "small-actuator.gcode").read_text()
    precursor, mask = load_material("xr-resin"), load_mask_material("fep-mask")
    rise = {
        "0": precursor.printing.nozzle_temp_c - mask.masking.host_standby_temp_c,
        "1": mask.printing.nozzle_temp_c - mask.masking.standby_temp_c,
    }
    rate = mask.masking.heat_rate_c_per_s
    clock, pos, feed, started, reheat_s = 0.0, [0.0, 0.0, 0.0], 0.0, {}, 0.0
    without_preheat_s = 0.0  # the waits had no tool been preheated
    for line in text.splitlines():
        code = line.split(";")[0].split()
        if not code:
            continue
        if code[0] in ("G0", "G1"):
            words = {w[0]: float(w[1:]) for w in code[1:]}
            feed = words.get("F", feed * 60) / 60
            new = [words.get(k, v) for k, v in zip("XYZ", pos, strict=True)]
            step = float(np.linalg.norm(np.subtract(new, pos))) or abs(words.get("E", 0.0))
            clock += step / feed if feed else 0.0
            pos = new
        elif code[0] == "M104" and "preheat" in line:
            started[code[1][1]] = clock
        elif code[0] == "M109" and code[1][1] in started:
            tool = code[1][1]
            reheat_s += max(0.0, rise[tool] / rate - (clock - started.pop(tool)))
            without_preheat_s += rise[tool] / rate
    assert len(started) == 0 and info.tool_changes == 10
    assert sum(t.reheat_wait_s for t in info.tools) == pytest.approx(reheat_s, abs=0.5)
    assert reheat_s < without_preheat_s  # the preheat saves waiting
    expected = info.estimated_time_s / 60 + reheat_s / 60 + PRINT_SETUP_MIN
    assert row.duration_min == pytest.approx(expected)


def test_protocol_prints_the_gaps_instead_of_cutting_them(masked_dir: Path) -> None:
    doc = json.loads((masked_dir / "small-actuator.protocol.json").read_text())
    text = (masked_dir / "small-actuator.protocol.md").read_text()
    cuts = [c for part in doc["parts"] for c in part["segmentation"]["cuts"]]
    assert len(cuts) == 8 and all(c["printed"] for c in cuts)
    assert all(c["strip_width_mm"] == pytest.approx(c["width_mm"]) for c in cuts)
    titles = [s["title"] for s in doc["steps"]]
    assert "Keep the printed mask strips" in titles
    assert "No cut is needed (every gap is printed)" in text
    assert "Scribe 8 cuts" not in text and "printed in fep-mask, 1.00 mm strip" in text


def test_3mf_holds_the_part_and_the_mask(masked_dir: Path) -> None:
    import trimesh

    objects = dict(read_threemf(masked_dir / "small-actuator.materials.3mf"))
    assert set(objects) == {
        "small-actuator (xr-resin, T0)",
        "small-actuator mask (fep-mask, T1)",
    }
    whole = trimesh.load(masked_dir / "small-actuator.stl")
    body = objects["small-actuator (xr-resin, T0)"]
    mask = objects["small-actuator mask (fep-mask, T1)"]
    assert body.is_watertight and mask.is_watertight
    assert body.volume + mask.volume == pytest.approx(whole.volume, rel=1e-5)
    # four through-wall strips, each the 0.8 mm wall x the 1 mm gap x the 1 mm height
    assert mask.volume == pytest.approx(4 * 0.8 * 1.0 * 1.0, rel=0.03)


def test_gcode_info_of_the_build_is_per_tool(masked_dir: Path) -> None:
    info = json.loads((masked_dir / "small-actuator.gcode-info.json").read_text())
    assert [t["tool"] for t in info["tools"]] == [0, 1]
    assert info["max_tool_changes_per_layer"] == 1


def test_bad_mask_options_write_nothing(small_spec: Path, tmp_path: Path) -> None:
    with pytest.raises(SpecError, match="unknown mask material"):
        build(small_spec, tmp_path / "a", mask_material="pvdf")
    with pytest.raises(SliceError, match="mask_mode"):
        build(small_spec, tmp_path / "b", mask_material="fep-mask", mask_mode="half")
    assert not (tmp_path / "a").exists() and not (tmp_path / "b").exists()
