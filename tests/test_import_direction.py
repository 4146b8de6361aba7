"""The design's import direction, read from the code itself.

A subpackage imports only from those to its left in the design's pipeline picture (plus
``specs``, ``errors`` and the small shared modules), nothing in the library imports ``cli``,
and ``dynamics`` never imports ``geometry`` (it takes numbers, not meshes).

The checker is exercised on forbidden sources in ``test_checker_catches_forbidden_imports``:
for example ``import ipmcfab.learning`` inside ``ipmcfab/slicer/`` is reported as a violation,
so adding such an import to the package makes ``test_package_respects_import_direction`` fail.

The source check sees direct imports only. ``test_importing_a_package_loads_only_its_own_side``
imports each package in a fresh interpreter and reads ``sys.modules``, which catches transitive
loads too (``dynamics`` once loaded trimesh through ``estimate/__init__``).
"""

from __future__ import annotations

import ast
import json
import subprocess
import sys
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "ipmcfab"

SHARED = {"errors", "specs", "io", "resources", "progress", "tables", "parameters", "lazy"}

#: For each subpackage, the ipmcfab subpackages it may import (besides itself and SHARED).
ALLOWED: dict[str, set[str]] = {
    "geometry": set(),
    "slicer": {"geometry"},
    "process": {"geometry", "slicer"},
    "estimate": {"geometry"},
    "dynamics": {"estimate"},
    "measure": set(),
    "learning": {"dynamics", "estimate", "measure"},
    "workflow": {"geometry", "slicer", "process", "estimate", "dynamics", "learning", "measure"},
    "cli": {
        "geometry",
        "slicer",
        "process",
        "estimate",
        "dynamics",
        "learning",
        "measure",
        "workflow",
    },
}


def imported_subpackages(source: str) -> set[str]:
    """Return the ipmcfab subpackages (first component after ``ipmcfab.``) ``source`` imports."""
    found: set[str] = set()
    for node in ast.walk(ast.parse(source)):
        names: list[str] = []
        if isinstance(node, ast.Import):
            names = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names = [node.module]
            if node.module == "ipmcfab":
                names = [f"ipmcfab.{alias.name}" for alias in node.names]
        for name in names:
            parts = name.split(".")
            if parts[0] == "ipmcfab" and len(parts) > 1:
                found.add(parts[1])
    return found


def violations(owner: str, source: str) -> set[str]:
    """Return the subpackages ``source`` (a module of ``owner``) must not import but does."""
    allowed = ALLOWED.get(owner, set()) | SHARED | {owner, "__version__"}
    return imported_subpackages(source) - allowed


def _modules() -> list[tuple[str, Path]]:
    result = []
    for path in sorted(PACKAGE.rglob("*.py")):
        rel = path.relative_to(PACKAGE)
        owner = rel.parts[0].removesuffix(".py") if len(rel.parts) > 1 else rel.stem
        result.append((owner, path))
    return result


@pytest.mark.parametrize(("owner", "path"), _modules(), ids=lambda v: str(v))
def test_package_respects_import_direction(owner: str, path: Path) -> None:
    bad = violations(owner, path.read_text(encoding="utf-8"))
    assert not bad, f"{path.relative_to(PACKAGE)} imports {sorted(bad)}, against the design"


@pytest.mark.parametrize(
    ("owner", "source", "forbidden"),
    [
        ("slicer", "import ipmcfab.learning\n", "learning"),
        ("slicer", "from ipmcfab.learning.gp import GaussianProcess\n", "learning"),
        ("dynamics", "from ipmcfab.geometry import Part\n", "geometry"),
        ("geometry", "from ipmcfab import cli\n", "cli"),
        ("learning", "from ipmcfab.cli.app import app\n", "cli"),
        ("errors", "import ipmcfab.slicer\n", "slicer"),
    ],
)
def test_checker_catches_forbidden_imports(owner: str, source: str, forbidden: str) -> None:
    assert forbidden in violations(owner, source)


def test_checker_allows_the_pipeline_direction() -> None:
    assert not violations("slicer", "from ipmcfab.geometry.part import Part\n")
    assert not violations("learning", "from ipmcfab.dynamics import simulate\n")


#: What importing a package must not load, transitively. The packages that take numbers, not
#: meshes, load neither trimesh nor geometry; nothing below the CLI loads typer.
MUST_NOT_LOAD: dict[str, set[str]] = {
    "ipmcfab.parameters": {"trimesh", "ipmcfab.geometry", "ipmcfab.estimate", "typer"},
    "ipmcfab.dynamics": {"trimesh", "ipmcfab.geometry", "ipmcfab.estimate", "typer"},
    "ipmcfab.learning": {"trimesh", "ipmcfab.geometry", "ipmcfab.estimate", "typer"},
    "ipmcfab.measure": {"trimesh", "ipmcfab.geometry", "ipmcfab.learning", "scipy", "typer"},
    "ipmcfab.specs": {"trimesh", "ipmcfab.geometry", "typer"},
    "ipmcfab.geometry": {"ipmcfab.slicer", "ipmcfab.dynamics", "ipmcfab.learning", "typer"},
    "ipmcfab.slicer": {"ipmcfab.dynamics", "ipmcfab.learning", "typer"},
}


def loaded_by(module: str) -> set[str]:
    """The names in ``sys.modules`` after importing ``module`` in a fresh interpreter."""
    code = f"import json, sys; import {module}; print(json.dumps(sorted(sys.modules)))"
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True, timeout=120
    )
    return set(json.loads(out.stdout))


@pytest.mark.parametrize("module", sorted(MUST_NOT_LOAD))
def test_importing_a_package_loads_only_its_own_side(module: str) -> None:
    loaded = loaded_by(module)
    assert module in loaded
    bad = {name for name in MUST_NOT_LOAD[module] if name in loaded}
    assert not bad, f"import {module} loads {sorted(bad)}"


def test_the_runtime_check_can_fail() -> None:
    """The same check on a module that does load trimesh reports it (geometry loads it lazily)."""
    assert "trimesh" in loaded_by("ipmcfab.geometry.actuator")
