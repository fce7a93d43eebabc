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
whose D_95 is 0.05 could not have hidden a dip of 5 %. The paper gives its simulated dips in
words only; its experiments' (Table 1) are 13-40 %.
"""
from __future__ import annotations

import numpy as np
import pandas as pd

# Student's t quantiles for 1-10 degrees of freedom, and the normal's (from 30 on): 0.95 for a
# one-sided 95 % bound, 0.975 for a two-sided 95 % band
T_QUANTILES = {
    0.95: ((6.314, 2.920, 2.353, 2.132, 2.015, 1.943, 1.895, 1.860, 1.833, 1.812), 1.645),
    0.975: ((12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228), 1.960),
}


def t_quantile(q: float, dof: int) -> float:
    """Student's t quantile q (0.95 or 0.975) for ``dof`` >= 1 degrees of freedom; linear in dof
    from 10 to 30 (within 0.01 of the exact value), the normal's beyond."""
    table, normal = T_QUANTILES[q]
    if dof <= len(table):
        return table[dof - 1]
    return normal + (table[-1] - normal) * max(0.0, (30 - dof) / 20)


COLUMNS = ["configuration", "seeds", "p0_mean", "p0_se", "p_max", "dip_depth_of_mean", "dip_depth_excluded_95"]


class DipBound:
    """After ``compute(ensemble)`` (a study's ensemble.csv): ``table``, one row per configuration
    with the centre of its mean profile (p0_mean, p0_se), the mean profile's largest point p_max,
    its dip depth 1 - p0 / p_max, and dip_depth_excluded_95, the smallest dip depth the ensemble
    excludes at 95 %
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
                t = t_quantile(0.95, n - 1)
                bound = max(0.0, 1.0 - (p0 - t * se) / p_max)
            rows.append({"configuration": label, "seeds": n, "p0_mean": p0, "p0_se": se, "p_max": p_max,
                         "dip_depth_of_mean": 1.0 - p0 / p_max, "dip_depth_excluded_95": bound})
        self.table = pd.DataFrame(rows, columns=COLUMNS)
        return self


def format_dip_bound_table(table: pd.DataFrame) -> str:
    """Markdown: per configuration, the mean profile's centre and maximum, its dip, and the
    smallest dip the ensemble excludes at 95 %."""
    lines = ["| configuration | seeds | p(0) of the mean profile | its maximum | dip depth of the mean, 1 - p(0)/max "
             "| smallest dip depth excluded at 95 % |", "|---|---|---|---|---|---|"]
    for r in table.itertuples():
        p0 = f"{r.p0_mean:.3f}" + (f" ± {r.p0_se:.3f}" if np.isfinite(r.p0_se) else "")
        bound = f"{r.dip_depth_excluded_95:.3f}" if np.isfinite(r.dip_depth_excluded_95) else "- (one seed)"
        lines.append(f"| {r.configuration} | {r.seeds} | {p0} | {r.p_max:.3f} | {r.dip_depth_of_mean:.3f} | {bound} |")
    return "\n".join(lines)
