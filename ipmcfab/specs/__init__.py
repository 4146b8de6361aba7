"""Pydantic models of every input file (shapes, robots, materials, printers, recipes).

Each model lives in its own module; the loaders turn every failure into a one-line
:class:`~ipmcfab.errors.SpecError` naming the file and the field.
"""

from ipmcfab.specs.base import Provenanced, Spec, apply_overrides, load_spec, load_toml
from ipmcfab.specs.materials import Material, load_material
from ipmcfab.specs.robot import RobotSpec
from ipmcfab.specs.shapes import GripperSpec, LinearActuatorSpec, ShapeSpec, parse_shape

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
