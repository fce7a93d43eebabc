"""The upper surface of a heap, its height, centre and bulk density (docs/model.md "Measurements")."""
from __future__ import annotations

import numpy as np

from heapcore.contract import Run
from heapcore.errors import AnalysisError


def boundary_points(outlines: list[np.ndarray], per_edge: int = 4) -> np.ndarray:
    """Points along every outline: each edge sampled at ``per_edge`` evenly spaced points.

    outlines: list of (k, 2) arrays, m. Returns (M, 2), m.
    """
    f = np.arange(per_edge) / per_edge
    pts = []
    for v in outlines:
        w = np.roll(v, -1, axis=0)
        pts.append((v[:, None, :] + f[None, :, None] * (w - v)[:, None, :]).reshape(-1, 2))
    return np.concatenate(pts)


class HeapSurface:
    """Upper surface of a heap as column maxima of the particles' boundaries.

    Parameters: ``column_width`` in m (default: the mean equivalent diameter
    2 sqrt(area / pi) of the particles).

    After ``compute(run)``: ``x`` (column centres, m), ``top`` (highest boundary point per
    column, m, NaN where empty), ``height`` (h = the highest point, m), ``centre`` (mass-weighted
    mean x of the particles, m), ``area`` (area under the surface, m^2), ``bulk_density``
    (heap mass over that area, kg/m^2), ``column_width`` (m).
    """

    def __init__(self, column_width: float | None = None):
        if column_width is not None and not column_width > 0:
            raise AnalysisError(f"column width must be positive, got {column_width}")
        self._column_width = column_width

    def compute(self, run: Run) -> "HeapSurface":
        p = run.particles
        d = self._column_width or float(np.mean(2.0 * np.sqrt(p["area"] / np.pi)))
        pts = boundary_points(run.world_outlines())
        x0 = pts[:, 0].min()
        idx = np.floor((pts[:, 0] - x0) / d).astype(np.int64)
        top = np.full(idx.max() + 1, -np.inf)
        np.maximum.at(top, idx, pts[:, 1])
        top[np.isinf(top)] = np.nan
        self.column_width = d
        self.x = x0 + (np.arange(len(top)) + 0.5) * d
        self.top = top
        self.height = float(np.nanmax(top))
        if not self.height > 0:
            raise AnalysisError(f"{run.path}: no particle lies above the base (height {self.height:g} m)")
        self.centre = float(np.sum(p["mass"] * p["x"]) / np.sum(p["mass"]))
        self.area = float(np.nansum(np.clip(top, 0.0, None)) * d)
        self.bulk_density = run.total_mass / self.area
        return self
