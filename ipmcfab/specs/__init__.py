"""Pydantic models of every input file (shapes, robots, materials, printers, recipes).

Each model lives in its own module; the loaders turn every failure into a one-line
:class:`~ipmcfab.errors.SpecError` naming the file and the field. The names below load on
first use: building a pydantic model costs milliseconds, and ``ipmcfab slice`` needs the
material and printer models, not the robot's or the shapes'.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from ipmcfab.lazy import lazy_names

if TYPE_CHECKING:
    from ipmcfab.specs.base import Provenanced, Spec, apply_overrides, load_spec, load_toml
    from ipmcfab.specs.materials import Material, load_material
    from ipmcfab.specs.robot import RobotSpec
    from ipmcfab.specs.shapes import GripperSpec, LinearActuatorSpec, ShapeSpec, parse_shape

#: Where each public name lives.
_HOME = {
    "Spec": "base",
    "Provenanced": "base",
    "load_toml": "base",
    "load_spec": "base",
    "apply_overrides": "base",
    "Material": "materials",
    "load_material": "materials",
    "RobotSpec": "robot",
    "ShapeSpec": "shapes",
    "LinearActuatorSpec": "shapes",
    "GripperSpec": "shapes",
    "parse_shape": "shapes",
}


__getattr__ = lazy_names(__name__, _HOME)


__all__ = [
    "Spec",
    "Provenanced",
    "load_toml",
    "load_spec",
    "apply_overrides",
    "Material",
    "load_material",
    "RobotSpec",
    "ShapeSpec",
    "LinearActuatorSpec",
    "GripperSpec",
    "parse_shape",
]
