"""Base pressure profile and pressure dip (docs/model.md "Measurements"; paper Sec. 3.2, Figs. 6-7).

Binning. The base contacts are folded about the heap centre (r = |x - x_c|) and sorted by r.
Consecutive folded contacts form the bins, ``2 * min_per_bin`` of them each (so on average
``min_per_bin`` from each half: the paper "averaged horizontally over at least 12 neighboring
particles ... and over the left and the right half"); the outermost remainder joins the last bin.
Bin edges lie half-way between the last contact of one bin and the first of the next, the first
edge at r = 0, so no particle straddles an edge.  Folding both halves onto one axis, the
pressure of a bin is

    p = (sum of F_n in the bin) / (2 * bin width)        [N/m]

which is the mean of the left and right halves' force per length of base; its integral over
the folded axis, times two, is the sum of all base forces.

Normalisation: p / (g rho h), with h the heap height and rho the bulk 2D density (heap mass over
heap area, :class:`~postprocess.surface.HeapSurface`); ``p_norm_rho2d`` uses the material's rho2D.

Dip: centre over maximum, 1.0 = no dip. ``p0_over_max_bins`` from the bins themselves;
``p0_over_max_fit`` from the 4th-order polynomial that the paper draws "to guide the eye". On the
folded axis the fit is even, p(s) = c0 + c2 s^2 + c4 s^4 with s = r/R (a general quartic fitted to
the mirrored data gives the same), fitted to the bins with r <= R.  The fit matches each bin's
*average* of the polynomial over the bin rather than its value at the bin centre, so bins of a
dozen particles do not smear the fitted dip.
"""
from __future__ import annotations

import numpy as np

from heapcore.contract import Run
from heapcore.errors import AnalysisError
from postprocess.repose import AngleOfRepose
from postprocess.surface import HeapSurface
from postprocess.defaults import MIN_PER_BIN

FIT_POWERS = (0, 2, 4)


def fold_and_bin(x: np.ndarray, fn: np.ndarray, centre: float, per_bin: int):
    """Folded bins of ``per_bin`` consecutive contacts.

    x, fn: (M,) contact positions (m) and normal forces (N). Returns edges (B+1,) in m, then
    per bin the force sums of the left and right halves (B,) in N and their contact counts (B,).
    """
    r = np.abs(x - centre)
    order = np.argsort(r, kind="stable")
    r, f, right = r[order], fn[order], (x - centre)[order] >= 0
    n_bins = len(r) // per_bin
    starts = np.arange(n_bins) * per_bin
    ends = np.r_[starts[1:], len(r)]
    inner = 0.5 * (r[starts[1:] - 1] + r[starts[1:]])
    tail = r[-1] - r[-2] if len(r) > 1 else r[-1]
    edges = np.r_[0.0, inner, r[-1] + 0.5 * tail]
    f_right = np.add.reduceat(np.where(right, f, 0.0), starts)
    n_right = np.add.reduceat(right.astype(np.int64), starts)
    return edges, np.add.reduceat(f, starts) - f_right, f_right, (ends - starts) - n_right, n_right


def _bin_standard_errors(x: np.ndarray, fn: np.ndarray, centre: float, per_bin: int,
                         width: np.ndarray) -> np.ndarray:
    """The standard error of each bin's pressure (N/m) from the scatter of the base forces in
    it: p = n mean(F_n) / (2 w), so se(p) = sqrt(n) sd(F_n) / (2 w) (ddof 1; 0 for a bin of one)."""
    f = fn[np.argsort(np.abs(x - centre), kind="stable")]
    n_bins = len(f) // per_bin
    starts = np.arange(n_bins) * per_bin
    n = np.diff(np.r_[starts, len(f)]).astype(float)
    total, squares = np.add.reduceat(f, starts), np.add.reduceat(f * f, starts)
    var = np.where(n > 1, (squares - total * total / n) / np.maximum(n - 1, 1), 0.0)
    return np.sqrt(n * np.clip(var, 0.0, None)) / (2.0 * width)


def fit_even_quartic(s_lo: np.ndarray, s_hi: np.ndarray, p: np.ndarray) -> np.ndarray:
    """Least-squares coefficients (c0, c2, c4) such that the bin average of
    c0 + c2 s^2 + c4 s^4 over [s_lo, s_hi] matches p in each bin."""
    cols = [(s_hi ** (k + 1) - s_lo ** (k + 1)) / ((k + 1) * (s_hi - s_lo)) for k in FIT_POWERS]
    coef, *_ = np.linalg.lstsq(np.stack(cols, axis=1), p, rcond=None)
    return coef


def even_quartic(coef: np.ndarray, s: np.ndarray) -> np.ndarray:
    return sum(c * s ** k for c, k in zip(coef, FIT_POWERS))


def centre_over_next(x_over_R, p_norm) -> float:
    """Innermost bin over the next of one folded profile (x/R, p / (g rho h)); nan if it has
    fewer than two bins."""
    order = np.argsort(np.asarray(x_over_R, dtype=float))
    p = np.asarray(p_norm, dtype=float)[order]
    return float(p[0] / p[1]) if len(p) > 1 else float("nan")



def _binning_problem(x: np.ndarray, centre: float, radius: float, min_per_bin: int) -> str:
    """Why base contacts at x (m) cannot be binned ``min_per_bin`` per half for a heap of that
    centre and radius (m): fewer than two bins, or fewer bins inside R than the quartic fit
    needs; "" when they can."""
    per_bin = 2 * min_per_bin
    if len(x) < 2 * per_bin:
        return f"{len(x)} base contacts are too few for two bins of {min_per_bin} per half"
    edges = fold_and_bin(x, np.zeros(len(x)), centre, per_bin)[0]
    n_inside = int(np.sum(0.5 * (edges[:-1] + edges[1:]) <= radius))
    if n_inside < len(FIT_POWERS):
        return (f"only {n_inside} bins lie inside the heap radius; the quartic fit needs "
                f"{len(FIT_POWERS)}")
    return ""


class BasePressureProfile:
    """Folded, binned base pressure under a heap.

    Parameters: ``min_per_bin`` base particles per bin and half (default 12, docs/model.md);
    ``fewer_if_needed``: a heap with too few base contacts for that is binned with the largest
    number that still gives the quartic fit its three bins inside R (``min_per_bin`` then says
    what was used, ``min_per_bin_asked`` what was asked), instead of raising AnalysisError.

    After ``compute(run)``: ``edges`` (m), ``r`` (bin centres, m), ``s`` (r/R), ``p`` (N/m, the
    mean of ``p_left`` and ``p_right``, each half's force per length of base in the bin),
    ``norm`` (g rho_bulk h, N/m), ``p_norm`` (p / norm), ``p_norm_rho2d`` (p / (g rho2D h)), ``n_left``,
    ``n_right`` (contacts per bin and half), ``particles_per_bin`` (mean contacts per bin and
    half), ``p_se`` (each bin's standard error from the scatter of its base forces, N/m),
    ``fit_coef`` ((c0, c2, c4) of p_norm in s), ``p0_over_max_bins`` and ``p0_over_max_bins_se`` (its
    uncertainty: the innermost and the highest bin's standard errors, in quadrature; 0 when
    the innermost is the highest), ``p0_over_max_fit``,
    ``centre``, ``radius``, ``height``, ``rho_bulk``.
    """

    def __init__(self, min_per_bin: int = MIN_PER_BIN, fewer_if_needed: bool = False):
        if int(min_per_bin) != min_per_bin or min_per_bin < 1:
            raise AnalysisError(f"min_per_bin must be a positive integer, got {min_per_bin}")
        self.min_per_bin = self.min_per_bin_asked = int(min_per_bin)
        self.fewer_if_needed = fewer_if_needed

    def compute(self, run: Run, surface: HeapSurface | None = None,
                repose: AngleOfRepose | None = None, centre: float | None = None) -> "BasePressureProfile":
        """``centre``: the x (m) to fold about; default the heap's mass centre x_c
        (``HeapSurface.centre``). postprocess.fold_axes folds about the source and the apex too."""
        surface = surface or HeapSurface().compute(run)
        repose = repose or AngleOfRepose().compute(run, surface)
        bc = run.base_contacts
        centre = surface.centre if centre is None else float(centre)
        radius = repose.radius
        self.min_per_bin = self.min_per_bin_asked
        problem = _binning_problem(bc["x"], centre, radius, self.min_per_bin)
        if problem:
            largest = next((m for m in range(self.min_per_bin - 1, 0, -1)
                            if not _binning_problem(bc["x"], centre, radius, m)), None)
            if not (self.fewer_if_needed and largest):
                hint = (f"min_per_bin {largest} or less would do" if largest else
                        "too few base contacts inside the heap radius for any binning")
                raise AnalysisError(f"{run.path}: {problem} ({hint})")
            self.min_per_bin = largest
        per_bin = 2 * self.min_per_bin
        self.centre, self.radius, self.height = centre, repose.radius, surface.height
        self.rho_bulk = surface.bulk_density
        edges, f_left, f_right, n_left, n_right = fold_and_bin(bc["x"], bc["fn"], self.centre, per_bin)
        width = np.diff(edges)
        if not np.all(width > 0):  # base contacts at one x: a bin of no width has no pressure
            raise AnalysisError(f"{run.path}: base contacts at coinciding x make a bin of zero width "
                                f"(bin {int(np.argmin(width)) + 1}); the base pressure cannot be binned")
        self.edges, self.n_left, self.n_right = edges, n_left, n_right
        self.r = 0.5 * (edges[:-1] + edges[1:])
        self.s = self.r / self.radius
        self.p_left, self.p_right = f_left / width, f_right / width
        self.p = 0.5 * (self.p_left + self.p_right)
        self.norm = run.g * self.rho_bulk * self.height
        self.p_norm = self.p / self.norm
        self.p_norm_rho2d = self.p / (run.g * float(run.meta["material"]["rho2d"]) * self.height)
        self.particles_per_bin = float(np.mean((n_left + n_right) / 2.0))
        self.p0_over_max_bins = float(self.p[0] / self.p.max())
        self.p_se = _bin_standard_errors(bc["x"], bc["fn"], self.centre, per_bin, width)
        k = int(np.argmax(self.p))
        rel = np.hypot(self.p_se[0] / self.p[0], self.p_se[k] / self.p[k]) if k else self.p_se[0] / self.p[0]
        self.p0_over_max_bins_se = float(self.p0_over_max_bins * rel) if k else 0.0

        s_edges = edges / self.radius
        inside = self.s <= 1.0
        self.fit_coef = fit_even_quartic(s_edges[:-1][inside], s_edges[1:][inside], self.p_norm[inside])
        self.fit_extent = float(min(1.0, s_edges[1:][inside][-1]))  # the fitted bins reach this s
        grid = np.linspace(0.0, self.fit_extent, 1001)
        fit = even_quartic(self.fit_coef, grid)
        self.p0_over_max_fit = float(fit[0] / fit.max())
        return self

    # the names before issue 38, still read by the scripts that used them
    dip_ratio_bins = property(lambda self: self.p0_over_max_bins)
    dip_ratio_bins_se = property(lambda self: self.p0_over_max_bins_se)
    dip_ratio_fit = property(lambda self: self.p0_over_max_fit)

    def fit(self, s: np.ndarray) -> np.ndarray:
        """The fitted p / (g rho_bulk h) at s = r / R; NaN beyond the fitted bins (|s| >
        fit_extent <= 1), where a quartic says nothing (the paper warns against high-order fits
        at the foot)."""
        s = np.abs(np.asarray(s, dtype=float))
        return np.where(s <= self.fit_extent, even_quartic(self.fit_coef, s), np.nan)
