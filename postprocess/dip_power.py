"""What dip an ensemble of heaps would have found, in true depth, at its own bins and scatter
(issue 43; docs/measurements.md, "The dip an ensemble could have seen").

``dip_bound`` says which dips an ensemble excludes; this says which it would have *found*. For
one configuration (its seeds' folded profiles, ``profiles.csv``), known-answer ensembles are
made from its own data:
- the truth is its mean profile m(s) (s = x/R, on the study's grid, linear between points),
  levelled from outside in so that it has no dip of its own (each point raised to the largest
  value beyond it: a mean that dips gets a flat top, one that rises to the centre is kept), times
  a gaussian dip, f(s) = m(s) (1 - A exp(-s^2 / 2 sigma^2)), with sigma = w / (2 sqrt(2
  ln 2)) for the dip's full width at half maximum w, and A set so that the truth's own depth
  1 - f(0) / max f is the depth asked (the *true* depth: a heap whose mean rises to the centre
  needs a larger A for the same depth);
- each synthetic seed takes the bins of one of the configuration's seeds, drawn at random (its
  bin edges, recovered from its bin centres: the first edge at 0, each centre half-way between
  its edges), and reads the truth as that seed's bins would: the bin's average of f over its
  average of m multiplies the profile at the bin's centre, interpolated on the grid as
  ``study.seed_curves`` does;
- its scatter is drawn from the configuration's own: gaussian, with the seeds' covariance over
  the grid points (each synthetic residual a random combination of the observed residual curves,
  z @ R / sqrt(n - 1), z standard normal), so the anti-correlation between centre and shoulder
  is kept;
- the ensemble has the configuration's own number of seeds, and it finds the dip when
  ``dip_bound.paired_bound`` says so (the centre below the shoulder at one-sided 95 %).
The power at a depth is the share of ``ensembles`` such ensembles that find it. Depth 0 gives the
test's false-alarm rate on this configuration (nominally 5 %; the shoulder is picked from the
data). Only the grid points that every seed reaches are used.
"""
from __future__ import annotations

import numpy as np
import pandas as pd

from postprocess.dip_bound import paired_bound

FWHM_PER_SIGMA = 2.0 * np.sqrt(2.0 * np.log(2.0))
WIDTHS = (0.1, 0.25, 0.5)  # the dip's full width at half maximum, in units of R
DEPTHS = tuple(np.round(np.arange(0.0, 0.901, 0.02), 2))
POWERS = (0.8, 0.95)


def bin_edges(centres: np.ndarray) -> np.ndarray:
    """(B+1,) edges of bins whose centres (B,) lie half-way between their edges, the first edge at 0."""
    edges = [0.0]
    for c in centres:
        edges.append(2.0 * c - edges[-1])
    return np.array(edges)


def dip_amplitude(mean: np.ndarray, fine: np.ndarray, sigma: float, depth: float) -> float:
    """The amplitude A of the gaussian dip that gives the truth m (1 - A g), m = ``mean`` on the
    points ``fine`` (s >= 0), the true depth 1 - f(0) / max f; bisection, A in [0, 1]."""
    g = np.exp(-fine ** 2 / (2.0 * sigma ** 2))

    def depth_of(a):
        f = mean * (1.0 - a * g)
        return 1.0 - f[0] / f.max()

    lo, hi = 0.0, 1.0
    for _ in range(50):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if depth_of(mid) < depth else (lo, mid)
    return 0.5 * (lo + hi)


class DipPower:
    """Parameters: the dips' half-maximum ``widths`` (R) and true ``depths``, ``ensembles`` per
    point, the random ``seed``. After ``compute(curves, bins, s_grid)`` (a configuration's seed
    curves from ``study.seed_curves``, each seed's bin centres in x/R, the grid): ``power``, a
    table of width, depth and the share of ensembles that found the dip; ``false_alarm``, the
    share at depth 0; ``dip_free_p0_over_max``, the mean p(0)/max (centre over the largest point)
    of the single synthetic heaps at depth 0, the bias of that measure below 1 (NaN without depth
    0); ``smallest`` (width -> {power: the smallest depth found with it, NaN if none up to the
    largest depth})."""

    def __init__(self, widths=WIDTHS, depths=DEPTHS, ensembles: int = 1000, seed: int = 43):
        self.widths, self.depths, self.ensembles, self.seed = tuple(widths), tuple(depths), ensembles, seed

    def compute(self, curves: np.ndarray, bins: list[np.ndarray], s_grid) -> "DipPower":
        s_grid = np.asarray(s_grid, float)
        everyone = np.isfinite(curves).all(axis=0)
        k_max = int(np.argmin(everyone)) if not everyone.all() else len(s_grid)
        grid, curves = s_grid[:k_max], curves[:, :k_max]
        n = curves.shape[0]
        residuals = curves - curves.mean(axis=0)
        # the dip-free truth: the mean profile levelled from outside in (each point raised to the
        # largest value beyond it), so a mean that dips already has a flat top instead
        mean = np.maximum.accumulate(curves.mean(axis=0)[::-1])[::-1]
        fine = np.linspace(0.0, grid[-1], 1201)
        mean_fine = np.interp(fine, grid, mean)
        rng = np.random.default_rng(self.seed)
        rows, self.dip_free_p0_over_max = [], np.nan
        for width in self.widths:
            sigma = width / FWHM_PER_SIGMA
            for depth in self.depths:
                a = dip_amplitude(mean_fine, fine, sigma, depth) if depth > 0 else 0.0
                factors = np.array([self._factor(b, fine, mean_fine, a, sigma, grid) for b in bins])
                z = rng.standard_normal((self.ensembles, n, n))
                noise = z @ residuals / np.sqrt(n - 1)
                layout = rng.integers(0, len(bins), (self.ensembles, n))
                synthetic = (mean + noise) * factors[layout]
                found = paired_bound(synthetic, grid)["dip_found_95"]
                if depth == 0:  # what a dip-free heap's p(0)/max reads: the largest point of noise is high
                    self.dip_free_p0_over_max = float(np.mean(synthetic[..., 0] / synthetic.max(axis=-1)))
                rows.append({"width_R": width, "depth": depth, "amplitude": a, "power": float(found.mean())})
        self.power = pd.DataFrame(rows)
        at0 = self.power[self.power["depth"] == 0.0]["power"]
        self.false_alarm = float(at0.mean()) if len(at0) else np.nan
        self.smallest = {w: {p: self._smallest(g, p) for p in POWERS}
                         for w, g in self.power.groupby("width_R", sort=False)}
        return self

    @staticmethod
    def _factor(centres, fine, mean_fine, a, sigma, grid) -> np.ndarray:
        """(points,) what a seed with these bin centres (x/R) reads of the dip: per bin, the bin's
        average of m (1 - A g) over its average of m, interpolated on the grid as the seed's
        profile is (held at the innermost bin's value nearer the centre)."""
        edges = bin_edges(np.asarray(centres, float))
        dipped = mean_fine * (1.0 - a * np.exp(-fine ** 2 / (2.0 * sigma ** 2)))
        factor = np.ones(len(centres))
        for j in range(len(centres)):
            inside = (fine >= edges[j]) & (fine < edges[j + 1])
            if inside.any() and mean_fine[inside].sum() > 0:
                factor[j] = dipped[inside].sum() / mean_fine[inside].sum()
        return np.interp(grid, centres, factor)

    @staticmethod
    def _smallest(table: pd.DataFrame, power: float) -> float:
        """The smallest depth from which on every larger depth is found with at least ``power``."""
        t = table[table["depth"] > 0].sort_values("depth")
        below = t[t["power"] < power]
        above = t[t["depth"] > (below["depth"].max() if len(below) else -1.0)]
        return float(above["depth"].min()) if len(above) else np.nan
