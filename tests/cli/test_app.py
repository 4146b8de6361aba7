"""The CLI root: version, help, and user errors as one line with exit status 2."""

from __future__ import annotations

from pathlib import Path

import pytest
from typer.testing import CliRunner

from ipmcfab import __version__
from ipmcfab.cli import app
from ipmcfab.errors import SpecError

runner = CliRunner()


def test_version() -> None:
    result = runner.invoke(app, ["--version"])
    assert result.exit_code == 0 and __version__ in result.stdout


def test_help_lists_commands() -> None:
    result = runner.invoke(app, ["--help"])
    assert result.exit_code == 0 and "Usage" in result.stdout


def test_user_error_is_one_line_and_status_2() -> None:
    @app.command("_raise-for-test", hidden=True)
    def _raise() -> None:
        raise SpecError("shape.toml: wall_mm: too thick\nsecond line")

    result = runner.invoke(app, ["_raise-for-test"])
    assert result.exit_code == 2
    assert result.stderr.strip() == "error: shape.toml: wall_mm: too thick second line"
    assert result.exception is None or isinstance(result.exception, SystemExit)


def test_usage_errors_are_one_line_and_status_2() -> None:
    # click prints usage, a hint, a blank line and the error: four lines, once.
    cases = [
        (["slice", "x.stl", "--layer-height-mm", "abc"], "'--layer-height-mm'"),
        (["simulate"], "Missing argument 'ROBOT'"),
        (["estimate", "x.stl", "--no-such-option"], "No such option"),
        (["no-such-command"], "No such command"),
        (["identify", "step", "x.csv"], "Missing option '--re-ohm'"),
        (["--no-such-option"], "No such option"),  # the root's own options parse earlier
    ]
    for args, fragment in cases:
        result = runner.invoke(app, args)
        assert result.exit_code == 2, args
        assert result.stderr.startswith("error: ") and result.stderr.count("\n") == 1, args
        assert fragment in result.stderr and "--help" in result.stderr


def test_bare_sub_group_still_prints_its_help() -> None:
    result = runner.invoke(app, ["campaign"])
    assert "Commands" in result.stdout + result.stderr and "error:" not in result.stderr


def test_a_library_field_is_reported_as_its_flag() -> None:
    import typer.main

    from ipmcfab.cli.app import in_terms_of_flags, option_flags
    from ipmcfab.errors import ProcessError

    flags = option_flags(typer.main.get_command(app))
    assert flags["bath_ml"] == "--bath-ml"
    exc = ProcessError(
        "bath_ml must be positive (got -1); bath_ml_extra is another", field="bath_ml"
    )
    assert (
        in_terms_of_flags(exc, flags)
        == "--bath-ml must be positive (got -1); bath_ml_extra is another"
    )
    # a spec-file field that no option carries keeps its name: the user wrote it in a file
    assert in_terms_of_flags(ProcessError("wall_mm: too thin", field="wall_mm"), flags) == (
        "wall_mm: too thin"
    )
    assert in_terms_of_flags(ProcessError("no field here"), flags) == "no field here"


def test_usage_error_is_clicks_through_typers_public_api() -> None:
    import typer

    from ipmcfab.cli.app import UsageError

    assert UsageError.__name__ == "UsageError" and issubclass(typer.BadParameter, UsageError)


def test_json_output_is_always_valid_json(capsys: pytest.CaptureFixture[str]) -> None:
    import json

    import numpy as np

    from ipmcfab.cli.app import print_json

    print_json({"a": float("nan"), "b": [float("inf"), 1.5], "c": np.float64("nan"), "d": 2})
    text = capsys.readouterr().out
    assert json.loads(text, parse_constant=lambda c: pytest.fail(f"bare {c}")) == {
        "a": None,
        "b": [None, 1.5],
        "c": None,
        "d": 2,
    }


def test_a_library_warning_is_one_line_on_stderr(tmp_path: Path) -> None:
    import trimesh

    a, b = trimesh.creation.box((10, 10, 10)), trimesh.creation.box((10, 10, 10))
    b.apply_translation((5.0, 5.0, 5.0))
    trimesh.util.concatenate([a, b]).export(tmp_path / "two.stl")
    result = CliRunner().invoke(
        app, ["shape", str(tmp_path / "two.stl"), "-o", str(tmp_path / "o")]
    )
    assert result.exit_code == 0, result.stderr
    assert result.stderr.count("\n") == 1 and result.stderr.startswith("warning: ")
    assert "united 2 overlapping bodies" in result.stderr and "1875 mm^3" in result.stderr


def test_every_command_names_the_module_that_registers_it() -> None:
    # main() imports only the module of the command it runs; a command missing from the table
    # would still run (everything is loaded then), but slowly, so the table must be complete.
    import typer.main

    from ipmcfab.cli import COMMAND_MODULES

    names = set(typer.main.get_command(app).commands)  # type: ignore[attr-defined]
    assert {name for name in names if not name.startswith("_")} == set(COMMAND_MODULES)


@pytest.mark.parametrize("command", ["gcode-info", "shape"])
def test_main_leaves_the_garbage_collector_as_it_found_it(
    command: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    # main() pauses the collector (for the whole run of a bounded command such as gcode-info);
    # a caller that runs it in process gets its collector back, even after an error.
    import gc

    from ipmcfab.cli import BOUNDED_COMMANDS, main

    assert ("gcode-info" in BOUNDED_COMMANDS) and ("shape" not in BOUNDED_COMMANDS)
    monkeypatch.setattr("sys.argv", ["ipmcfab", command, str(tmp_path / "missing")])
    for enabled in (True, False):
        (gc.enable if enabled else gc.disable)()
        try:
            with pytest.raises(SystemExit) as exit_:
                main()
            assert gc.isenabled() is enabled
        finally:
            gc.enable()
        assert exit_.value.code == 2  # a missing file: one user error, not a crash


def test_the_script_ends_a_bounded_command_with_its_output_whole(tmp_path: Path) -> None:
    # script() leaves a bounded command's process without freeing its objects one by one:
    # everything printed must still arrive, with the command's exit status.
    import json
    import subprocess
    import sys

    gcode = tmp_path / "part.gcode"
    lines = ["G21", "G90", "M83"] + [f"G1 X{i % 50}.5 Y{i % 7}.25 E0.01 F600" for i in range(20000)]
    gcode.write_text("\n".join(lines) + "\n")
    run = [sys.executable, "-c", "from ipmcfab.cli import script; script()", "gcode-info"]
    done = subprocess.run([*run, str(gcode), "--json"], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert json.loads(done.stdout)["filament_mm"] == pytest.approx(200.0)
    missing = subprocess.run([*run, str(tmp_path / "missing")], capture_output=True, text=True)
    assert missing.returncode == 2
    assert missing.stderr.count("\n") == 1 and "missing" in missing.stderr
