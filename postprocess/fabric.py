"""The fabric of a heap's contact network by region (issue 34; docs/measurements.md, "Inside the
heap").

The fabric tensor of the contact normals n of a region (Oda 1982; Satake 1982),

    F = sum_c w_c n_c n_c^T / sum_c w_c         (trace 1)

weighted by count (w = 1) or by normal force (w = F_n). Its eigenvalues l1 >= l2 give the
anisotropy a = 2 (l1 - l2) (0 isotropic, 1 all normals along one line; with the normals'
distribution 1 + a cos 2(phi - phi_a), a is its amplitude) and its major direction the line
along which contacts (or forces) gather, given as a tilt from the vertical (positive when its
lower end leans towards +x, as ``CoarseGrainedStress.major_tilt``). A pour from a point source
is expected to leave contacts that lean outwards under the apex (Geng et al., PRE 64, 060301,
2001); a layered heap not.

Regions are bands of s = (x - x_c) / R over the heap's lower part, x_c and R from the
heap's surface and angle of repose; a contact belongs to the region of its force point.
"""
from __future__ import annotations

import numpy as np

from heapcore.contract import Run
from heapcore.errors import AnalysisError
from postprocess.repose import AngleOfRepose
from postprocess.stress import major_tilt
from postprocess.surface import HeapSurface

# name -> (s_lo, s_hi, height fraction lo, hi): the centre and each flank, over y < 0.6 h
REGIONS = {"left flank": (-0.7, -0.3, 0.0, 0.6), "centre": (-0.2, 0.2, 0.0, 0.6),
           "right flank": (0.3, 0.7, 0.0, 0.6)}


def fabric_tensor(nx: np.ndarray, ny: np.ndarray, w: np.ndarray | None = None) -> np.ndarray:
    """(2, 2) fabric tensor of unit normals (nx, ny) (M,), weights w (M,) (default 1)."""
    w = np.ones_like(nx) if w is None else w
    total = float(np.sum(w))
    if not total > 0:
        return np.full((2, 2), np.nan)
    return np.array([[np.sum(w * nx * nx), np.sum(w * nx * ny)],
                     [np.sum(w * nx * ny), np.sum(w * ny * ny)]]) / total


def anisotropy_and_tilt(F: np.ndarray) -> tuple[float, float]:
    """(a = 2 (l1 - l2), the major direction's tilt from the vertical, rad) of a fabric tensor."""
    if not np.all(np.isfinite(F)):
        return float("nan"), float("nan")
    half_diff = np.hypot(0.5 * (F[0, 0] - F[1, 1]), F[0, 1])
    return float(4.0 * half_diff / (F[0, 0] + F[1, 1])), float(major_tilt(F))


class ContactFabric:
    """Fabric tensors of a run's particle contacts in the regions of ``REGIONS`` (or one's own:
    name -> (s_lo, s_hi, height fraction lo, hi)).

    After ``compute(run)``: ``regions``: name -> dict with ``n_contacts``, ``by_count`` and
    ``by_force`` (2x2 tensors), ``anisotropy_count``, ``anisotropy_force``, ``tilt_count``,
    ``tilt_force`` (rad), ``angles`` (the normals' angles from +x folded into [0, pi), rad, for a
    rose) and ``fn`` (their normal forces, N); ``centre``, ``radius``, ``height`` (m).
    """

    def __init__(self, regions: dict | None = None):
        self.region_bounds = dict(REGIONS if regions is None else regions)
        for name, b in self.region_bounds.items():
            if len(b) != 4 or not (b[0] < b[1] and b[2] < b[3]):
                raise AnalysisError(f"region {name!r}: bounds (s_lo, s_hi, y_lo / h, y_hi / h) must "
                                    f"increase, got {b}")

    def compute(self, run: Run, surface: HeapSurface | None = None,
                repose: AngleOfRepose | None = None) -> "ContactFabric":
        c = run.contacts
        if c is None:
            raise AnalysisError(f"{run.path}: the run has no contacts.csv, so no fabric")
        surface = surface or HeapSurface().compute(run)
        repose = repose or AngleOfRepose().compute(run, surface)
        self.centre, self.radius, self.height = surface.centre, repose.radius, surface.height
        s = (c["x"] - self.centre) / self.radius
        f = c["y"] / self.height
        self.regions = {}
        for name, (s_lo, s_hi, f_lo, f_hi) in self.region_bounds.items():
            on = (s >= s_lo) & (s < s_hi) & (f >= f_lo) & (f < f_hi)
            nx, ny, fn = c["nx"][on], c["ny"][on], c["fn"][on]
            by_count, by_force = fabric_tensor(nx, ny), fabric_tensor(nx, ny, fn)
            a_c, t_c = anisotropy_and_tilt(by_count)
            a_f, t_f = anisotropy_and_tilt(by_force)
            self.regions[name] = {"n_contacts": int(on.sum()), "by_count": by_count, "by_force": by_force,
                                  "anisotropy_count": a_c, "anisotropy_force": a_f,
                                  "tilt_count": t_c, "tilt_force": t_f,
                                  "angles": np.arctan2(ny, nx) % np.pi, "fn": fn}
        return self
