"""The typer application, user-error handling, and the terminal side of progress.

Commands live in one module per family (``cli/shape.py``, ``cli/slice.py``, ...) and attach
themselves to :data:`app`. They import their library inside the command body, so a quick
command (``campaign record``, ``shape``) does not pay for every stage's imports. Every user
error -- an :class:`~ipmcfab.errors.IpmcfabError` or a pydantic ``ValidationError`` -- becomes
one line on stderr and exit status 2. Every command runs inside :func:`ipmcfab.io.run_scope`,
the output policy's scope (no output over an input of the run; SIGTERM and SIGHUP clean up as
Ctrl-C does), and the library's warnings (:class:`~ipmcfab.errors.IpmcfabWarning`, such as a
mesh repair) are printed as one ``warning:`` line each on stderr.
"""

from __future__ import annotations

import contextlib
import json
import math
import re
import sys
import warnings
from collections.abc import Iterator
from typing import Any

import typer
import typer.core
from pydantic import ValidationError

from ipmcfab import __version__
from ipmcfab.errors import IpmcfabError, IpmcfabWarning
from ipmcfab.io import Terminated, run_scope
from ipmcfab.progress import ProgressCallback
from ipmcfab.specs.base import format_validation_error

__all__ = ["app", "USER_ERROR", "fail", "print_json", "progress_bar"]

#: Exit status for anything the user can fix.
USER_ERROR = 2

#: click's UsageError (a bad option value, a missing argument), reached through typer's public
#: BadParameter, its subclass: typer vendors click and exports no UsageError of its own.
UsageError: type[Any] = next(
    base for base in typer.BadParameter.__mro__ if base.__name__ == "UsageError"
)


def _is_no_args_help(exc: BaseException) -> bool:
    # A bare group asks for its help this way; typer's own rich_utils tests the class name too
    # (the class is not public).
    return type(exc).__name__ == "NoArgsIsHelpError"


def _one_line(text: str) -> str:
    return " ".join(str(text).split())


def _usage_error(exc: Any) -> typer.Exit:  # a UsageError
    # A bad option value, unknown option or missing argument: click prints four lines
    # (usage, hint, blank, error); the house rule is one.
    where = f" (see '{exc.ctx.command_path} --help')" if exc.ctx is not None else ""
    typer.echo(f"error: {_one_line(exc.format_message())}{where}", err=True)
    return typer.Exit(USER_ERROR)


def option_flags(command: Any) -> dict[str, str]:
    """Return ``{parameter name: its long flag}`` over ``command`` and its sub-commands."""
    flags: dict[str, str] = {}
    for param in getattr(command, "params", ()):
        long_opts = [opt for opt in param.opts if opt.startswith("--")]
        if param.name and long_opts:
            flags.setdefault(param.name, long_opts[0])
    for sub in getattr(command, "commands", {}).values():
        for name, flag in option_flags(sub).items():
            flags.setdefault(name, flag)
    return flags


def in_terms_of_flags(exc: IpmcfabError, flags: dict[str, str]) -> str:
    """Return ``exc``'s message with its ``field`` written as the command-line flag, if any."""
    message = str(exc)
    flag = flags.get(exc.field or "")
    if flag is None:
        return message
    assert exc.field is not None
    return re.sub(rf"(?<![\w.-]){re.escape(exc.field)}(?![\w-])", flag, message)


class _UserErrorGroup(typer.core.TyperGroup):
    """Top-level group that turns library errors into one line and exit status 2."""

    def parse_args(self, ctx: Any, args: list[str]) -> list[str]:
        # The top level's own options (``ipmcfab --bogus``) are parsed here, before invoke.
        try:
            return super().parse_args(ctx, args)
        except UsageError as exc:
            if _is_no_args_help(exc):
                raise  # bare ``ipmcfab`` prints its help, as intended
            raise _usage_error(exc) from None

    def invoke(self, ctx: Any) -> Any:  # typer.Context; its base class is private
        with run_scope(), _warnings_on_stderr():
            return self._invoke(ctx)

    def _invoke(self, ctx: Any) -> Any:
        try:
            return super().invoke(ctx)
        except Terminated as exc:
            typer.echo(f"error: stopped by {exc.signal_name}: no partial output was kept", err=True)
            raise
        except IpmcfabError as exc:
            # The library names its fields; the user typed flags.
            name = ctx.invoked_subcommand
            command = self.get_command(ctx, name) if name else self
            typer.echo(
                f"error: {_one_line(in_terms_of_flags(exc, option_flags(command)))}", err=True
            )
            raise typer.Exit(USER_ERROR) from None
        except ValidationError as exc:
            typer.echo(f"error: {_one_line(format_validation_error(exc))}", err=True)
            raise typer.Exit(USER_ERROR) from None
        except UsageError as exc:
            if _is_no_args_help(exc):
                raise  # a bare sub-group prints its help, as intended
            raise _usage_error(exc) from None


@contextlib.contextmanager
def _warnings_on_stderr() -> Iterator[None]:
    """Print each distinct library warning once, as one ``warning:`` line on stderr."""
    seen: set[str] = set()

    def show(message: Any, category: Any, *args: Any, **kwargs: Any) -> None:
        text = _one_line(str(message))
        if text not in seen:
            seen.add(text)
            typer.echo(f"warning: {text}", err=True)

    with warnings.catch_warnings():
        warnings.simplefilter("always", IpmcfabWarning)
        previous, warnings.showwarning = warnings.showwarning, show
        try:
            yield
        finally:
            warnings.showwarning = previous


app = typer.Typer(
    cls=_UserErrorGroup,
    name="ipmcfab",
    help="From a parametric IPMC actuator design to a printed, plated, moving soft robot.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
    rich_markup_mode=None,
)


def _version(value: bool) -> None:
    if value:
        typer.echo(f"ipmcfab {__version__}")
        raise typer.Exit()


@app.callback()
def _root(
    version: bool = typer.Option(
        False, "--version", callback=_version, is_eager=True, help="Print the version and exit."
    ),
) -> None:
    """ipmcfab: geometry, slicing, chemistry, dynamics and gait learning for printed IPMCs."""


def fail(message: str) -> None:
    """Print ``message`` as a user error and exit with status 2 (for CLI-only checks)."""
    typer.echo(f"error: {_one_line(message)}", err=True)
    raise typer.Exit(USER_ERROR)


def _finite(obj: Any) -> Any:
    """``obj`` with every NaN or infinite float replaced by None (JSON has no NaN)."""
    if isinstance(obj, float):
        return obj if math.isfinite(obj) else None
    if isinstance(obj, dict):
        return {k: _finite(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_finite(v) for v in obj]
    return obj


def print_json(obj: Any) -> None:
    """Print ``obj`` as one valid JSON object on stdout (NaN and infinity become null)."""
    text = json.dumps(_finite(obj), sort_keys=False, default=float)
    if "NaN" in text or "Infinity" in text:  # from default=float on a numpy scalar
        text = json.dumps(_finite(json.loads(text)), sort_keys=False)
    sys.stdout.write(text + "\n")


@contextlib.contextmanager
def progress_bar(description: str, enabled: bool = True) -> Iterator[ProgressCallback]:
    """Yield a :data:`~ipmcfab.progress.ProgressCallback` that drives a rich bar on stderr.

    With ``enabled=False`` (for ``--json`` output) the callback does nothing.
    """
    if not enabled:
        yield lambda done, total, label: None
        return
    # rich's progress bar costs 30 ms to import: only a command that draws one pays for it.
    from rich.progress import BarColumn, Progress, TaskID, TextColumn, TimeElapsedColumn

    columns = (
        TextColumn("{task.description}"),
        BarColumn(),
        TextColumn("{task.completed}/{task.total}"),
        TimeElapsedColumn(),
    )
    console = _stderr_console()
    # A bar on a non-terminal stderr (a pipe, a test runner) would leave a blank line there
    # and break the one-line rule for errors; draw it only for a person at a terminal.
    with Progress(
        *columns, transient=True, console=console, disable=not console.is_terminal
    ) as bar:
        task: TaskID = bar.add_task(description, total=None)

        def update(done: int, total: int, label: str) -> None:
            bar.update(task, completed=done, total=total, description=label or description)

        yield update


def _stderr_console() -> Any:
    from rich.console import Console

    return Console(stderr=True)
