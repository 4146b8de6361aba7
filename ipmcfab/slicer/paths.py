"""Extrusion paths: the value every path stage produces and consumes.

A path is a polyline with one bead width per segment (gap fill varies its width along the
path) and a role that the writer, the preview and the statistics use.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from typing import Literal

import numpy as np
from numpy.typing import NDArray

__all__ = ["Role", "ROLES", "ExtrusionPath", "LayerPaths"]

Role = Literal["external_perimeter", "perimeter", "gap_fill", "solid_infill", "infill"]

#: Every role, in the order a layer prints them within an island.
ROLES: tuple[Role, ...] = ("perimeter", "external_perimeter", "gap_fill", "solid_infill", "infill")


@dataclass(frozen=True)
class ExtrusionPath:
    """One continuous extrusion.

    points : (n, 2) float, XY (mm); a closed loop repeats its first point last.
    widths : (n - 1,) float, bead width of each segment (mm).
    """

    points: NDArray[np.float64]
    widths: NDArray[np.float64]
    role: Role
    closed: bool = False

    def __post_init__(self) -> None:
        if self.points.ndim != 2 or self.points.shape[1] != 2 or len(self.points) < 2:
            raise ValueError(f"points must be (n >= 2, 2), got {self.points.shape}")
        if self.widths.shape != (len(self.points) - 1,):
            raise ValueError(f"widths must be ({len(self.points) - 1},), got {self.widths.shape}")

    @classmethod
    def from_valid(
        cls, points: NDArray[np.float64], widths: NDArray[np.float64], role: Role, closed: bool
    ) -> ExtrusionPath:
        """A path from arrays already known to have the shapes above (a path derived from
        another, or lines made (2, 2) by construction): the checks are skipped, since they
        cost twice as long as the rest (a slice makes a hundred thousand paths and more)."""
        path = object.__new__(cls)
        path.__dict__.update(points=points, widths=widths, role=role, closed=closed)
        return path

    @property
    def start(self) -> NDArray[np.float64]:
        """(2,) first point."""
        return self.points[0]

    @property
    def end(self) -> NDArray[np.float64]:
        """(2,) last point."""
        return self.points[-1]

    @cached_property
    def lengths_mm(self) -> NDArray[np.float64]:
        """(n - 1,) segment lengths (mm)."""
        return np.asarray(np.hypot(*np.diff(self.points, axis=0).T), dtype=float)

    def reversed(self) -> ExtrusionPath:
        """The same path run backwards."""
        return ExtrusionPath.from_valid(
            self.points[::-1].copy(), self.widths[::-1].copy(), self.role, self.closed
        )

    def without_short_segments(self, min_length_mm: float) -> ExtrusionPath:
        """The path with interior vertices dropped so no segment is shorter than ``min_length_mm``.

        The first and last points stay; a dropped vertex's segment width is averaged into the
        kept segment, weighted by length. Rounding the file's coordinates then changes no
        segment's length by more than about 1.5 % at 0.1 mm.
        """
        if len(self.points) < 3:  # one segment: nothing to drop
            return self
        lengths = self.lengths_mm
        if lengths.min() >= min_length_mm:
            return self
        keep = [0]
        run = 0.0
        for i in range(1, len(self.points) - 1):
            run += lengths[i - 1]
            if run >= min_length_mm:
                keep.append(i)
                run = 0.0
        if len(keep) > 1 and run + lengths[-1] < min_length_mm:
            keep.pop()
        keep.append(len(self.points) - 1)
        idx = np.asarray(keep)
        cum = np.concatenate([[0.0], np.cumsum(lengths * self.widths)])
        seg = np.concatenate([[0.0], np.cumsum(lengths)])
        span = np.maximum(np.diff(seg[idx]), 1e-12)
        widths = np.diff(cum[idx]) / span
        return ExtrusionPath.from_valid(self.points[idx].copy(), widths, self.role, self.closed)

    def starting_at(self, vertex: int) -> ExtrusionPath:
        """A closed loop rotated to start (its seam) at ``vertex``; an open path as it is."""
        if not self.closed or vertex == 0:
            return self
        pts = np.concatenate([self.points[vertex:-1], self.points[: vertex + 1]])
        widths = np.concatenate([self.widths[vertex:], self.widths[:vertex]])
        return ExtrusionPath.from_valid(pts, widths, self.role, True)


@dataclass(frozen=True)
class LayerPaths:
    """The ordered extrusions of one layer and the travel between them.

    paths : extrusions in print order.
    travels : for each path, the (k, 2) XY route (mm) the nozzle takes to reach its start;
        ``hops[i]`` is True when that travel is made lifted instead.
    """

    index: int
    top_z_mm: float
    height_mm: float
    paths: tuple[ExtrusionPath, ...]
    travels: tuple[NDArray[np.float64], ...]
    hops: tuple[bool, ...]
