"""The smallest centre dip an ensemble of heaps excludes, and whether it finds one (issues 33,
43; docs/measurements.md, "The dip an ensemble could have seen").

A dip is D = 1 - p(0) / p_max of a profile. An ensemble is the seeds' folded profiles on a
common grid of x/R (``study.seed_curves``: one row per seed, paired across the points). Across
seeds the centre and its neighbours are anti-correlated (load moves between neighbouring bins),
so the ratio of the centre to the shoulder scatters more than the centre alone. The bound is
therefore taken on the ratio itself, paired by seed. For each point k off the centre, with c_i
the seed's centre and s_i its value at k (n seeds reaching k), the ratio of the means

    r_k = mean(c) / mean(s),   se(r_k) = sqrt( sum_i (c_i - r_k s_i)^2 / (n (n - 1)) ) / mean(s)

(the delta method, paired by seed), and its one-sided 95 % lower bound r_k - t se(r_k), t
Student's 95 % quantile for n - 1 degrees of freedom. Where the true profile's maximum lies is
not known, so the bound is the largest over the points where it may lie: within |x/R| <= reach,
off the centre, and at least half the mean profile's top (SHOULDER_FLOOR; lower points are no
maximum, and there the delta method fails as mean(s) nears zero):

    D_95 = max(0, max_k [1 - (r_k - t se(r_k))])

A dip deeper than D_95 is excluded at (at least) 95 %: at the true maximum's point k the true
ratio 1 - D lies below r_k - t se(r_k) with probability 5 %, and the largest over k only widens
the bound. ``dip_depth_excluded_95_fixed_max`` keeps the earlier bound, 1 - (p(0) - t se(0)) /
p_max with the mean profile's p_max taken as exact, which ignored the shoulder's scatter and the
anti-correlation and was up to 2.5 times too tight (issue 43).

The ensemble *finds* a dip when the centre lies below its shoulder (the mean profile's largest
point off the centre) at one-sided 95 %: centre_over_shoulder + t se < 1. Its false-alarm rate
on dip-free ensembles and its power against dips of given depth and width, at each kind's own
bins and scatter, are in ``postprocess.dip_power`` (docs/measurements.md).
"""
from __future__ import annotations

import numpy as np
import pandas as pd

from postprocess.stats import T_QUANTILES, t_quantile, t_quantiles  # noqa: F401 (their home was here)


def paired_ratios(curves: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The centre over each point of the seeds' profiles, paired by seed.

    curves: (..., seeds, points) p_norm, NaN where a seed does not reach a point; point 0 is the
    centre. Returns r (..., points), the mean centre over the mean at each point among the seeds
    that reach both; se (..., points), its delta-method standard error (NaN for fewer than two
    seeds); n (..., points), the number of such seeds. Dimensionless."""
    curves = np.asarray(curves, float)
    centre = curves[..., :, :1]
    both = np.isfinite(curves) & np.isfinite(centre)
    n = both.sum(axis=-2)
    c = np.where(both, centre, 0.0)
    s = np.where(both, curves, 0.0)
    with np.errstate(invalid="ignore", divide="ignore"):
        mean_s = s.sum(axis=-2) / n
        r = c.sum(axis=-2) / s.sum(axis=-2)
        d = np.where(both, c - r[..., None, :] * s, 0.0)  # sums to zero over the seeds by construction
        se = np.sqrt((d ** 2).sum(axis=-2) / (n * (n - 1))) / mean_s
    se = np.where(n >= 2, se, np.nan)
    return r, se, n


def off_centre(curves: np.ndarray) -> np.ndarray:
    """(..., points) True where some seed's value differs from its centre: the points beyond the
    innermost bin, where every seed is held at its centre value (``study.seed_curves``)."""
    curves = np.asarray(curves, float)
    differs = np.isfinite(curves) & (curves != curves[..., :, :1])
    return differs.any(axis=-2)


SHOULDER_FLOOR = 0.5  # a point whose mean is below half the mean profile's top is no candidate maximum


def _mean_over_seeds(curves: np.ndarray) -> np.ndarray:
    """(..., points) the mean over the seeds that reach each point; NaN where none does."""
    reach = np.isfinite(curves)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(reach, curves, 0.0).sum(axis=-2) / reach.sum(axis=-2)


def paired_bound(curves: np.ndarray, x_over_r: np.ndarray, reach: float = 1.0, q: float = 0.95) -> dict:
    """The paired dip measures of one ensemble (or a batch of them), arrays over the leading
    dimensions of ``curves`` (..., seeds, points) on the grid ``x_over_r`` (points):
    ``dip_depth_excluded_95`` (D_95 above; NaN for fewer than two seeds), ``centre_over_shoulder``
    and its ``_se`` at the mean profile's largest point off the centre within reach, that point's
    ``shoulder_x_over_R``, and ``dip_found_95`` (the centre below the shoulder at one-sided q)."""
    curves = np.asarray(curves, float)
    r, se, n = paired_ratios(curves)
    t = t_quantiles(q, n - 1)
    mean = _mean_over_seeds(curves)
    inside = np.asarray(x_over_r) <= reach
    top = np.where(inside & np.isfinite(mean), mean, -np.inf).max(axis=-1, keepdims=True)
    # where the true maximum may lie: off the centre, within reach, at least SHOULDER_FLOOR of the
    # mean profile's top (lower points are no maximum, and their ratio's delta method fails)
    usable = off_centre(curves) & inside & (n >= 2) & (mean >= SHOULDER_FLOOR * top)
    with np.errstate(invalid="ignore"):
        excluded = np.where(usable, 1.0 - (r - t * se), -np.inf).max(axis=-1)
    excluded = np.where(np.isfinite(excluded), np.clip(excluded, 0.0, 1.0), np.nan)  # 1: excludes nothing
    k = np.where(usable, mean, -np.inf).argmax(axis=-1)[..., None]
    has = np.take_along_axis(usable, k, -1)[..., 0]
    pick = lambda a: np.where(has, np.take_along_axis(a, k, -1)[..., 0], np.nan)  # noqa: E731
    ratio, ratio_se, t_k = pick(r), pick(se), pick(t)
    return {"dip_depth_excluded_95": excluded, "centre_over_shoulder": ratio, "centre_over_shoulder_se": ratio_se,
            "shoulder_x_over_R": np.where(has, np.asarray(x_over_r, float)[k[..., 0]], np.nan),
            "dip_found_95": has & (ratio + t_k * ratio_se < 1.0)}


COLUMNS = ["configuration", "seeds", "p0_mean", "p0_se", "p_max", "dip_depth_of_mean",
           "shoulder_x_over_R", "centre_over_shoulder", "centre_over_shoulder_se", "dip_found_95",
           "dip_depth_excluded_95", "dip_depth_excluded_95_fixed_max"]
PAIRED = ("dip_depth_excluded_95", "centre_over_shoulder", "centre_over_shoulder_se", "shoulder_x_over_R",
          "dip_found_95")


class DipBound:
    """After ``compute(ensemble, curves, s_grid)`` (a study's ensemble.csv and its seeds'
    curves, ``study.seed_curves``): ``table``, one row per configuration with the centre of its
    mean profile (p0_mean, p0_se), the mean profile's largest point p_max, its dip depth
    1 - p0 / p_max, the paired measures of ``paired_bound`` (dip_depth_excluded_95, the smallest
    dip depth the ensemble excludes at 95 %; the centre over the shoulder and whether the
    ensemble finds a dip) and the earlier dip_depth_excluded_95_fixed_max. NaN for fewer than
    two seeds at the centre; without curves the paired columns are NaN."""

    def __init__(self, reach: float = 1.0):
        self.reach = reach  # x/R: how far out the mean profile's maximum is looked for

    def compute(self, ensemble: pd.DataFrame, curves: dict | None = None, s_grid=None) -> "DipBound":
        rows = []
        for label, g in ensemble.groupby("configuration", sort=False):
            g = g.sort_values("x_over_R")
            centre = g.iloc[0]
            inside = g[g["x_over_R"] <= self.reach]
            p_max = float(inside["p_norm_mean"].max())
            n = int(centre["seeds"])
            p0, se = float(centre["p_norm_mean"]), float(centre["p_norm_se"])
            fixed_max = np.nan
            if n >= 2 and np.isfinite(se):
                t = t_quantile(0.95, n - 1)
                fixed_max = max(0.0, 1.0 - (p0 - t * se) / p_max)
            paired = {c: np.nan for c in PAIRED}
            if curves is not None and label in curves and n >= 2:
                paired = {c: v.item() for c, v in paired_bound(curves[label], s_grid, self.reach).items()}
            rows.append({"configuration": label, "seeds": n, "p0_mean": p0, "p0_se": se, "p_max": p_max,
                         "dip_depth_of_mean": 1.0 - p0 / p_max, **paired,
                         "dip_depth_excluded_95_fixed_max": fixed_max})
        self.table = pd.DataFrame(rows, columns=COLUMNS)
        return self


def format_dip_bound_table(table: pd.DataFrame) -> str:
    """Markdown: per configuration, the mean profile's centre and maximum, its dip, the centre
    over the shoulder paired by seed, and the smallest dip the ensemble excludes at 95 % (paired;
    the earlier bound with a fixed maximum beside it)."""
    lines = ["| configuration | seeds | p(0) of the mean profile | its maximum | dip depth of the mean, 1 - p(0)/max "
             "| centre over shoulder (at x/R) | dip found at 95 % | smallest dip depth excluded at 95 % "
             "| the same, maximum taken as exact (earlier) |", "|---|---|---|---|---|---|---|---|---|"]
    for r in table.itertuples():
        p0 = f"{r.p0_mean:.3f}" + (f" ± {r.p0_se:.3f}" if np.isfinite(r.p0_se) else "")
        one = "- (one seed)"
        bound = f"{r.dip_depth_excluded_95:.3f}" if np.isfinite(r.dip_depth_excluded_95) else one
        fixed = f"{r.dip_depth_excluded_95_fixed_max:.3f}" if np.isfinite(r.dip_depth_excluded_95_fixed_max) else one
        shoulder = (f"{r.centre_over_shoulder:.3f} ± {r.centre_over_shoulder_se:.3f} ({r.shoulder_x_over_R:.2f})"
                    if np.isfinite(r.centre_over_shoulder_se) else one)
        found = one if not np.isfinite(r.centre_over_shoulder_se) else ("yes" if r.dip_found_95 else "no")
        lines.append(f"| {r.configuration} | {r.seeds} | {p0} | {r.p_max:.3f} | {r.dip_depth_of_mean:.3f} "
                     f"| {shoulder} | {found} | {bound} | {fixed} |")
    return "\n".join(lines)
