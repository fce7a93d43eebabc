"""The base profile folded about each of three axes, so that an off-centre dip cannot hide
(issue 34, item 4; docs/measurements.md, "Folding axes").

BasePressureProfile folds the base forces about the heap's mass centre x_c. A heap whose apex or
whose source sits a few mm off x_c smears a narrow dip under it over both halves. This folds the
same base contacts, with the same bins and R, about
- ``centre``: x_c, the particles' mass-weighted mean x (``HeapSurface.centre``), as before;
- ``source``: the point source's axis, ``release.source_x_m`` of run.json (the layered
  sequence's axis is the same key); absent when the run does not record it;
- ``apex``: where the two flank fits meet (``AngleOfRepose.fits``), the top of the heap as the
  flanks make it, which a rounded or flat top does not move;
and gives under each p(0)/max from the bins and from the quartic fit and the innermost bin over
the next (``pressure.centre_over_next``).
"""
from __future__ import annotations

import numpy as np

from heapcore.contract import Run
from heapcore.errors import AnalysisError
from postprocess.pressure import BasePressureProfile, centre_over_next
from postprocess.repose import AngleOfRepose
from postprocess.surface import HeapSurface
from postprocess.defaults import MIN_PER_BIN

AXES = ("centre", "source", "apex")


def apex_x(repose: AngleOfRepose) -> float:
    """x (m) where the flank fits y = m x + c of the left and right flanks meet."""
    (ml, cl), (mr, cr) = repose.fits["left"], repose.fits["right"]
    return float((cr - cl) / (ml - mr))


def source_x(run: Run) -> float | None:
    """The release axis of run.json (m), or None when the run does not record one."""
    v = run.meta.get("release", {}).get("source_x_m")
    return None if v is None else float(v)


class FoldAxes:
    """Parameters: ``min_per_bin`` and ``fewer_if_needed`` as BasePressureProfile's.

    After ``compute(run, surface, repose, profile)``: ``axes``: name -> dict with ``x_m``,
    ``offset_m`` (from x_c), ``p0_over_max_bins``, ``p0_over_max_fit``, ``centre_over_next``, for
    each axis of ``AXES`` the run has (``source`` needs run.json's release.source_x_m). An axis
    whose folding cannot be binned (too few contacts on one side) has NaNs and ``problem``."""

    def __init__(self, min_per_bin: int = MIN_PER_BIN, fewer_if_needed: bool = False):
        self.min_per_bin, self.fewer_if_needed = min_per_bin, fewer_if_needed

    def compute(self, run: Run, surface: HeapSurface, repose: AngleOfRepose,
                profile: BasePressureProfile | None = None) -> "FoldAxes":
        where = {"centre": surface.centre, "source": source_x(run), "apex": apex_x(repose)}
        self.axes = {}
        for name in AXES:
            x = where[name]
            if x is None:
                continue
            row = {"x_m": float(x), "offset_m": float(x - surface.centre)}
            try:
                pr = (profile if name == "centre" and profile is not None else
                      BasePressureProfile(profile.min_per_bin if profile is not None else self.min_per_bin,
                                          self.fewer_if_needed).compute(run, surface, repose, centre=x))
                row.update(p0_over_max_bins=pr.p0_over_max_bins, p0_over_max_fit=pr.p0_over_max_fit,
                           centre_over_next=centre_over_next(pr.s, pr.p_norm))
            except AnalysisError as e:
                row.update(p0_over_max_bins=np.nan, p0_over_max_fit=np.nan, centre_over_next=np.nan, problem=str(e))
            self.axes[name] = row
        return self
