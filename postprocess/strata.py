"""Where the particles of each stage of the pour ended up: the heap's strata (issue 21).

The paper (its Sec. 2, Figs. 1c/d and 8b) colours a wedge's particles by when they were
released and finds flank-parallel strata: each new layer runs down the flanks as a shell over
the last one, so the first particles stay a small heap in the middle and the heap grows
self-similarly. A heap that grows as a carpet first and a cap on top later has early particles
spread over the whole foot and late ones piled on the top.

Two numbers say which, from the final positions and the release order alone:

- the spread of a set of particles: the 95th percentile of |x - x_c| over the set, x_c the
  heap's centre (``HeapSurface.centre``);
- S_q: the spread of the first fraction q of the particles in release order over the spread of
  all of them. Self-similar growth at a fixed angle gives S_q = sqrt(q) (the released area grows
  as the square of the foot's half-width): 0.32, 0.45, 0.71 for q = 0.1, 0.2, 0.5. A carpet
  gives S_0.1 of about 1 or more.

Per decile of the release order the stratum's spread (over all particles') and its median
centre height over the heap's height h say where each stage lies: shells spread from small to
large at falling heights, a cap has late deciles narrow and high.

Particles released at the same instant (a layer) are taken in the order of their ids, the
generator's order, in which the engines create them.
"""
from __future__ import annotations

import numpy as np

from heapcore.contract import Run
from heapcore.errors import AnalysisError
from postprocess.surface import HeapSurface

S_Q_FRACTIONS = (0.1, 0.2, 0.5)


def spread(x: np.ndarray, centre: float, percentile: float = 95.0) -> float:
    """The given percentile of |x - centre| (m) over the positions x (m)."""
    return float(np.percentile(np.abs(np.asarray(x, float) - centre), percentile))


def release_order(t_release: np.ndarray, ids: np.ndarray) -> np.ndarray:
    """Indices of the particles in the order they were released (ties by id)."""
    return np.lexsort((ids, t_release))


class Strata:
    """The strata measures of one run (module docstring).

    Parameters: ``fractions`` q of S_q (each in (0, 1]), ``n_strata`` (10: deciles),
    ``percentile`` of |x - x_c| that defines a spread.

    After ``compute(run, surface)``: ``s_q`` ({q: S_q}), ``self_similar`` ({q: sqrt(q)}),
    ``stratum_spread`` (n_strata,) each stratum's spread over all particles',
    ``stratum_height`` (n_strata,) each stratum's median centre height over h, ``spread_all``
    (m). ``available`` is False, and the rest None, for a run without release times.
    """

    def __init__(self, fractions=S_Q_FRACTIONS, n_strata: int = 10, percentile: float = 95.0):
        if not all(0.0 < q <= 1.0 for q in fractions):
            raise AnalysisError(f"strata fractions must lie in (0, 1], got {list(fractions)}")
        if n_strata < 1 or not 0.0 < percentile <= 100.0:
            raise AnalysisError(f"strata need n_strata >= 1 and a percentile in (0, 100], got "
                                f"{n_strata} and {percentile}")
        self.fractions, self.n_strata, self.percentile = tuple(fractions), int(n_strata), float(percentile)

    def compute(self, run: Run, surface: HeapSurface | None = None) -> "Strata":
        s = surface or HeapSurface().compute(run)
        p = run.particles
        t = np.asarray(p.get("t_release", np.full(len(p["id"]), np.nan)), float)
        self.self_similar = {q: float(np.sqrt(q)) for q in self.fractions}
        self.available = bool(len(t) >= self.n_strata and np.isfinite(t).all())
        self.s_q = self.stratum_spread = self.stratum_height = self.spread_all = None
        if not self.available:
            return self
        order = release_order(t, np.asarray(p["id"]))
        x, y = np.asarray(p["x"], float)[order], np.asarray(p["y"], float)[order]
        n = len(order)
        self.spread_all = spread(x, s.centre, self.percentile)
        if not self.spread_all > 0.0:
            raise AnalysisError(f"{run.path}: all particles stand at the heap's centre; no strata")
        self.s_q = {q: spread(x[:max(1, int(round(q * n)))], s.centre, self.percentile) / self.spread_all
                    for q in self.fractions}
        bounds = np.linspace(0, n, self.n_strata + 1).round().astype(int)
        self.stratum_spread = np.array([spread(x[a:b], s.centre, self.percentile) / self.spread_all
                                        for a, b in zip(bounds[:-1], bounds[1:])])
        self.stratum_height = np.array([np.median(y[a:b]) / s.height for a, b in zip(bounds[:-1], bounds[1:])])
        return self
