"""Parametric parts (trimesh + manifold3d), electrode regions, mesh import, export.

Public API:
- :func:`build_part`, :func:`linear_actuator`, :func:`gripper` -- parts from validated specs;
- :func:`import_mesh` -- a user's STL/OBJ/PLY/3MF, repaired and checked;
- :func:`load_input` -- a preset name, a shape/robot ``.toml`` or a mesh file, to a
  :class:`Part` or an :class:`Assembly`;
- :func:`check_printability` / :func:`assess_printability` -- thinnest wall (from the mesh),
  build volume, overhangs;
- :func:`face_thickness_mm` -- the wall under every face;
- :func:`part_files`, :func:`assembly_file`, :func:`write_files` -- output files.
"""

from __future__ import annotations

import sys
import types
from importlib import import_module
from typing import TYPE_CHECKING, Any

from ipmcfab.lazy import lazy_names

if TYPE_CHECKING:
    from ipmcfab.geometry.actuator import ACTUATOR_POLARITY, linear_actuator
    from ipmcfab.geometry.assembly import Assembly, assemble_robot, check_fit
    from ipmcfab.geometry.export import assembly_file, part_files, regions_document, write_files
    from ipmcfab.geometry.gripper import GRIPPER_POLARITY, gripper
    from ipmcfab.geometry.importer import MESH_SUFFIXES, import_mesh
    from ipmcfab.geometry.inputs import build_part, load_input, load_robot, load_shape_spec
    from ipmcfab.geometry.part import UNPLATED, ElectrodeRegion, Part
    from ipmcfab.geometry.printability import (
        PrintabilityReport,
        assess_printability,
        check_printability,
    )
    from ipmcfab.geometry.thickness import face_thickness_mm

#: Where each public name lives. The modules are imported on first use, so a command that needs
#: one (the slicer needs ``Part``) does not import trimesh, scipy and every generator.
_HOME = {
    "ACTUATOR_POLARITY": "actuator",
    "linear_actuator": "actuator",
    "Assembly": "assembly",
    "assemble_robot": "assembly",
    "check_fit": "assembly",
    "assembly_file": "export",
    "part_files": "export",
    "regions_document": "export",
    "write_files": "export",
    "GRIPPER_POLARITY": "gripper",
    "gripper": "gripper",
    "MESH_SUFFIXES": "importer",
    "import_mesh": "importer",
    "build_part": "inputs",
    "load_input": "inputs",
    "load_robot": "inputs",
    "load_shape_spec": "inputs",
    "UNPLATED": "part",
    "ElectrodeRegion": "part",
    "Part": "part",
    "PrintabilityReport": "printability",
    "assess_printability": "printability",
    "check_printability": "printability",
    "face_thickness_mm": "thickness",
}


__getattr__ = lazy_names(__name__, _HOME)


class _Package(types.ModuleType):
    """This package; its ``gripper`` is the generator, never the submodule of that name."""

    @property
    def gripper(self) -> Any:
        return import_module("ipmcfab.geometry.gripper").gripper

    @gripper.setter
    def gripper(self, value: Any) -> None:
        pass  # the import system records the submodule ipmcfab.geometry.gripper here


sys.modules[__name__].__class__ = _Package


__all__ = [
    "Part",
    "ElectrodeRegion",
    "UNPLATED",
    "Assembly",
    "build_part",
    "linear_actuator",
    "gripper",
    "import_mesh",
    "load_input",
    "load_robot",
    "load_shape_spec",
    "assemble_robot",
    "check_fit",
    "check_printability",
    "assess_printability",
    "PrintabilityReport",
    "face_thickness_mm",
    "part_files",
    "assembly_file",
    "regions_document",
    "write_files",
    "MESH_SUFFIXES",
    "ACTUATOR_POLARITY",
    "GRIPPER_POLARITY",
]
