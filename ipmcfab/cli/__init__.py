"""Command line: ``ipmcfab`` and its commands. The only package that knows the terminal.

Each command module registers its commands on :data:`~ipmcfab.cli.app.app` when imported.
``main`` imports only the module of the command it runs (``ipmcfab slice`` does not pay for
the build's or the learning's imports); ``ipmcfab.cli.app`` read from this package is the
application with every command registered, for ``--help`` and for tests.
"""

from __future__ import annotations

import contextlib
import gc
import os
import sys
import types
from importlib import import_module
from typing import Any

__all__ = ["app", "main", "script", "COMMAND_MODULES", "BOUNDED_COMMANDS"]

#: The module under ``ipmcfab.cli`` that registers each top-level command.
COMMAND_MODULES = {
    "build": "build",
    "calibrate": "calibrate",
    "campaign": "campaign",
    "track": "campaign",
    "simulate": "dynamics",
    "identify": "dynamics",
    "estimate": "estimate",
    "optimize": "learning",
    "experiment": "learning",
    "protocol": "protocol",
    "shape": "shape",
    "slice": "slice",
    "gcode-info": "slice",
}


#: Commands that do one bounded job and exit: Python's cyclic garbage collector stays off for
#: their whole run. Nearly everything they allocate (the libraries' modules, the meshes, the
#: G-code) lives until the process ends, and the collector's passes over it were 6 % of
#: ``ipmcfab slice``'s CPU on the spike and 14 % on the 20 mm sphere, for no memory back: the
#: peak resident size was the same within 0.5 % (spike, sphere, actuator, a crawler robot;
#: measured). Every other command (optimisers, campaigns: minutes to hours) gets the
#: collector back once its modules are loaded.
BOUNDED_COMMANDS = frozenset({"slice", "gcode-info"})


def _load(modules: set[str]) -> Any:
    for module in sorted(modules):
        import_module(f"ipmcfab.cli.{module}")
    return sys.modules["ipmcfab.cli.app"].app


def _command() -> str | None:
    """The command named on the command line (its first word that is not an option)."""
    return next((a for a in sys.argv[1:] if not a.startswith("-")), None)


def main() -> None:
    """Entry point of the ``ipmcfab`` console script."""
    # ipmcfab uses no pydantic plugin, and looking for one scans the metadata of every
    # installed package when the first model is built (16 ms of each command's start-up,
    # measured). A user's own setting stands.
    os.environ.setdefault("PYDANTIC_DISABLE_PLUGINS", "__all__")
    command = _command()
    needed = {COMMAND_MODULES[command]} if command in COMMAND_MODULES else None
    collecting = gc.isenabled()
    gc.disable()  # loading the modules allocates what lives for the whole run anyway
    try:
        app = _load(needed or set(COMMAND_MODULES.values()))
        if command not in BOUNDED_COMMANDS and collecting:
            gc.enable()
        app()
    finally:
        if collecting:
            gc.enable()


def script() -> None:
    """The ``ipmcfab`` console script: :func:`main`, after which the process of a bounded
    command ends at once (:func:`_leave`); in process, call :func:`main`."""
    try:
        main()
    except SystemExit as done:
        if _command() in BOUNDED_COMMANDS:
            _leave(done.code)
        raise


def _leave(code: object) -> None:
    """End a bounded command's process now, with ``code`` as ``sys.exit`` would.

    Its output is flushed and its files are closed by then (written whole, by
    ``ipmcfab.io``), and nothing it loaded needs an exit handler; what is left is freeing,
    one by one, the objects of the run: the meshes, the layers and their paths, the G-code.
    That took 0.1 s of the 20 mm sphere's ``slice`` (measured): the kernel frees the memory
    at once instead.
    """
    status = code if isinstance(code, int) else 0 if code is None else 1
    if not isinstance(code, int | None):
        print(code, file=sys.stderr)  # as sys.exit prints a message
    for stream in (sys.stdout, sys.stderr):
        with contextlib.suppress(OSError, ValueError):  # a closed pipe: nothing to flush into
            stream.flush()
    os._exit(status)


class _Package(types.ModuleType):
    """This package, whose ``app`` is the application with every command registered."""

    @property
    def app(self) -> Any:
        return _load(set(COMMAND_MODULES.values()))

    @app.setter
    def app(self, value: Any) -> None:
        pass  # the import system records the submodule ipmcfab.cli.app here: keep the property


sys.modules[__name__].__class__ = _Package
