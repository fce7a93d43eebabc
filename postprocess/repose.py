"""Angle of repose from straight-line fits to the two flanks (docs/model.md "Measurements")."""
from __future__ import annotations

import math

import numpy as np

from heapcore.contract import Run
from heapcore.errors import AnalysisError
from postprocess.surface import HeapSurface
from postprocess.defaults import FLANK_WINDOW


class AngleOfRepose:
    """Fit y = m x + c to the surface columns of each flank whose height lies in
    ``window`` (fractions of the heap height h), which leaves out the rounded apex and the foot.

    After ``compute``: ``left_deg``, ``right_deg``, ``mean_deg``; ``foot_left``, ``foot_right``
    (m, where each fitted line meets the base y = 0); ``radius`` (m, the mean distance of the
    two feet from the heap centre: the R of x/R); ``fits`` ({side: (slope, intercept)}).
    """

    def __init__(self, window: tuple[float, float] = FLANK_WINDOW):
        lo, hi = window
        if not 0.0 <= lo < hi <= 1.0:
            raise AnalysisError(f"flank window must satisfy 0 <= lo < hi <= 1, got {window}")
        self.window = (lo, hi)

    def compute(self, run: Run, surface: HeapSurface | None = None) -> "AngleOfRepose":
        s = surface or HeapSurface().compute(run)
        lo, hi = self.window[0] * s.height, self.window[1] * s.height
        ok = np.isfinite(s.top) & (s.top >= lo) & (s.top <= hi)
        self.fits = {}
        for side, mask in (("left", ok & (s.x < s.centre)), ("right", ok & (s.x > s.centre))):
            if mask.sum() < 3:
                raise AnalysisError(f"{run.path}: the {side} flank has {mask.sum()} surface columns "
                                    f"between {lo:.3g} and {hi:.3g} m; at least 3 are needed")
            slope, intercept = np.polyfit(s.x[mask], s.top[mask], 1)
            self.fits[side] = (float(slope), float(intercept))
        (ml, cl), (mr, cr) = self.fits["left"], self.fits["right"]
        if not (ml > 0 and mr < 0):
            raise AnalysisError(f"{run.path}: the flanks do not slope down from the centre "
                                f"(slopes {ml:.3g} left, {mr:.3g} right): not a heap")
        self.left_deg = math.degrees(math.atan(ml))
        self.right_deg = math.degrees(math.atan(-mr))
        self.mean_deg = 0.5 * (self.left_deg + self.right_deg)
        self.foot_left = -cl / ml
        self.foot_right = -cr / mr
        self.radius = 0.5 * ((s.centre - self.foot_left) + (self.foot_right - s.centre))
        return self
