"""`ipmcfab estimate`: tables, JSON, and one-line errors with exit status 2."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
import trimesh
from typer.testing import CliRunner

import ipmcfab.cli.estimate  # noqa: F401  (registers the command)
from ipmcfab.cli import app
from ipmcfab.parameters import load_table1


def run(*args: str):
    return CliRunner().invoke(app, ["estimate", *args])


def test_part_table_lists_the_body_and_the_leg_it_carries() -> None:
    r = run("linear-actuator")
    assert r.exit_code == 0, r.stderr
    lines = r.stdout.splitlines()
    assert lines[0].split()[:2] == ["actuator", "source"]
    assert lines[1].startswith("linear-actuator") and lines[3].startswith("gripper")
    assert lines[2].startswith("  5-95 %") and lines[4].startswith("  5-95 %")


def test_json_figures_agree_with_each_other() -> None:
    r = run("linear-actuator", "--json")
    assert r.exit_code == 0, r.stderr
    data = json.loads(r.stdout)
    body = data["parts"][0]
    assert body["time_constant_s"] == pytest.approx(body["resistance_ohm"] * body["capacitance_f"])
    assert body["resistance_ohm"] == pytest.approx(
        body["series_resistance_ohm"]
        + body["electrode_resistance_ohm"]
        + body["ionic_resistance_ohm"]
    )
    row = data["rows"][0]
    assert row["k_n_per_cm"] == pytest.approx(body["stiffness_n_per_m"] / 100)
    assert row["capacitance_mf"] == pytest.approx(body["capacitance_f"] * 1e3)


def test_set_overrides_reach_the_geometry() -> None:
    thin = json.loads(run("linear-actuator", "--json", "--set", "wall_mm=0.4").stdout)
    base = json.loads(run("linear-actuator", "--json").stdout)
    ratio = base["parts"][0]["stiffness_n_per_m"] / thin["parts"][0]["stiffness_n_per_m"]
    # Half the wall: I falls by 8; the centreline moves out by 0.2 mm and the end blocks
    # shrink with the wall, both softening the thin ring a little more.
    assert 8.0 < ratio < 11.0


def test_bare_body_without_a_leg() -> None:
    data = json.loads(run("linear-actuator", "--json", "--leg", "none").stdout)
    (row,) = data["rows"]
    assert row["c_dyn_s_per_cm"] is None
    assert row["m1_g"] == pytest.approx(row["m2_g"])


def test_robot_prints_estimates_beside_table1() -> None:
    r = run("crawler-lbbl", "--json")
    assert r.exit_code == 0, r.stderr
    rows = json.loads(r.stdout)["rows"]
    measured = {row["label"]: row for row in rows if row["source"].startswith("measured")}
    assert set(measured) == {"body-one", "body-two", "leg-one", "leg-three"}
    table1 = load_table1()
    assert measured["body-two"]["resistance_ohm"] == table1["body-two"].electrical.resistance_ohm
    text = run("crawler-lblbl").stdout
    assert "leg 3" in text and "leg-two" in text


def test_robot_part_overrides() -> None:
    base = json.loads(run("crawler-lbbl", "--json").stdout)["rows"][0]
    tall = json.loads(run("crawler-lbbl", "--json", "--set", "body.height_mm=12").stdout)["rows"][0]
    assert tall["k_n_per_cm"] > 1.9 * base["k_n_per_cm"]


def _mesh_file(tmp_path: Path) -> Path:
    path = tmp_path / "slab.stl"
    trimesh.creation.box(extents=(10, 10, 2)).export(path)
    return path


@pytest.mark.parametrize(
    ("args", "fragment"),
    [
        (("no-such-shape",), "unknown shape"),
        (("linear-actuator", "--set", "wall_mm=-1"), "wall_mm"),
        (("linear-actuator", "--set", "wall_mm=4"), "radius of curvature"),
        (("linear-actuator", "--material", "no-such-material"), "unknown material"),
        (
            ("linear-actuator", "--material", "xr-resin", "--set", "nonsense=1"),
            "nonsense",
        ),
        (("linear-actuator", "--leg", "linear-actuator"), "not a gripper"),
    ],
)
def test_bad_inputs_are_one_line_errors(args: tuple[str, ...], fragment: str) -> None:
    r = run(*args)
    assert r.exit_code == 2, r.stdout
    assert fragment in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1
    assert "Traceback" not in r.stderr


def test_mesh_without_electrode_pairs_is_a_one_line_error(tmp_path: Path) -> None:
    r = run(str(_mesh_file(tmp_path)))
    assert r.exit_code == 2
    assert "face groups" in r.stderr and len(r.stderr.strip().splitlines()) == 1


def test_non_positive_material_constant_is_a_one_line_error(tmp_path: Path) -> None:
    from ipmcfab.resources import find_recipe

    text = find_recipe("materials", "xr-resin").read_text()
    bad = tmp_path / "bad-resin.toml"
    bad.write_text(text.replace("youngs_modulus_mpa = 20.78", "youngs_modulus_mpa = 0"))
    r = run("linear-actuator", "--material", str(bad))
    assert r.exit_code == 2
    assert "youngs_modulus_mpa" in r.stderr and len(r.stderr.strip().splitlines()) == 1


def test_cli_default_leg_is_the_library_default() -> None:
    from ipmcfab.cli.estimate import DEFAULT_LEG as cli_default
    from ipmcfab.estimate.report import DEFAULT_LEG as library_default

    assert cli_default == library_default


def test_cli_dynamics_alpha_is_the_dynamics_calibrated_alpha() -> None:
    from ipmcfab.cli.estimate import DYNAMICS_ALPHA_N_PER_C
    from ipmcfab.dynamics import CALIBRATED_ALPHA

    assert DYNAMICS_ALPHA_N_PER_C == CALIBRATED_ALPHA
    r = run("crawler-lbbl")
    lines = r.stdout.splitlines()
    verdict = next(i for i, line in enumerate(lines) if line.startswith("grip: "))
    assert "alpha beside the dynamics' 8.35 N/C" in lines[verdict - 1]
