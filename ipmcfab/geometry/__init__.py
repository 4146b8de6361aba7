"""Parametric parts (trimesh + manifold3d), electrode regions, mesh import, export."""

from ipmcfab.geometry.part import UNPLATED, ElectrodeRegion, Part

__all__ = ["Part", "ElectrodeRegion", "UNPLATED"]
