"""The CLI root: version, help, and user errors as one line with exit status 2."""

from __future__ import annotations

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
