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
