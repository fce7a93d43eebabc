"""The smallest centre dip an ensemble of heaps excludes (issue 33; docs/measurements.md, "The
dip an ensemble could have seen").

A dip is D = 1 - p(0) / p_max of a profile. For the ensemble-mean profile of a configuration
(``study.ensemble_profiles``: each seed's folded profile interpolated on a grid of x/R, then the
mean and its standard error over seeds), the centre p(0) is known to within its standard error
se(0). The one-sided 95 % lower bound of the true mean centre is p(0) - t se(0), with t Student's
95 % quantile for seeds - 1 degrees of freedom; any dip deeper than

    D_95 = 1 - (p(0) - t se(0)) / p_max

would have put the mean centre below that bound, so the ensemble excludes it at 95 %. p_max is
the largest point of the mean profile within |x/R| <= 1 (its own scatter is left out: it makes
D_95 a little optimistic where the mean profile's maximum is a noisy shoulder). A heap kind
whose D_95 is 0.05 could not have hidden a dip of 5 %; the paper's dips are 5-15 %.
"""
from __future__ import annotations

import numpy as np
import pandas as pd

# Student's t, one-sided 95 % quantile, for 1-10 degrees of freedom; 1.645 (the normal's) beyond 30
T95 = {1: 6.314, 2: 2.920, 3: 2.353, 4: 2.132, 5: 2.015, 6: 1.943, 7: 1.895, 8: 1.860, 9: 1.833, 10: 1.812}


def t95(dof: int) -> float:
    """Student's t one-sided 95 % quantile for ``dof`` degrees of freedom (to 0.01 above 10)."""
    if dof in T95:
        return T95[dof]
    return 1.645 + (1.812 - 1.645) * max(0.0, (30 - dof) / 20) if dof < 30 else 1.645


COLUMNS = ["configuration", "seeds", "p0_mean", "p0_se", "p_max", "dip_of_mean", "dip_excluded_95"]


class DipBound:
    """After ``compute(ensemble)`` (a study's ensemble.csv): ``table``, one row per configuration
    with the centre of its mean profile (p0_mean, p0_se), the mean profile's largest point p_max,
    its dip 1 - p0 / p_max, and dip_excluded_95, the smallest dip the ensemble excludes at 95 %
    (NaN for fewer than two seeds at the centre)."""

    def __init__(self, reach: float = 1.0):
        self.reach = reach  # x/R: how far out the mean profile's maximum is looked for

    def compute(self, ensemble: pd.DataFrame) -> "DipBound":
        rows = []
        for label, g in ensemble.groupby("configuration", sort=False):
            g = g.sort_values("x_over_R")
            centre = g.iloc[0]
            inside = g[g["x_over_R"] <= self.reach]
            p_max = float(inside["p_norm_mean"].max())
            n = int(centre["seeds"])
            p0, se = float(centre["p_norm_mean"]), float(centre["p_norm_se"])
            bound = np.nan
            if n >= 2 and np.isfinite(se):
                t = t95(n - 1)
                bound = max(0.0, 1.0 - (p0 - t * se) / p_max)
            rows.append({"configuration": label, "seeds": n, "p0_mean": p0, "p0_se": se, "p_max": p_max,
                         "dip_of_mean": 1.0 - p0 / p_max, "dip_excluded_95": bound})
        self.table = pd.DataFrame(rows, columns=COLUMNS)
        return self
