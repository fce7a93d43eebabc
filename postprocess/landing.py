"""How the particles of a pour got sideways from the source: in flight or along the surface (issue 21).

Every particle of a wedge falls on the source's vertical line (x = x_source, no sideways
velocity, no spin) until its first collision, with the base, the heap or another particle. So
whatever spreads the first particles into a carpet happens after that collision: either they
fly off it (bounces: ballistic flights, touching nothing) or they roll and slide along the
surface (touching something). The snapshots of a run written with a fine ``--snapshot-every``
(at most ``max_interval``, 0.02 s: a rebound's flight lasts about 0.1 s) say which.

For each particle, its strike is the first snapshot in which it no longer falls freely (it has
a sideways velocity or a spin, or touches something). From then on each interval between two
snapshots is
- flight when the particle touches nothing at either end,
- contact when it touches something at both ends,
- mixed otherwise (it lands or takes off in it),
and its sideways path |x_next - x| goes to that class. The flight share of a set of particles is
their flight path over their whole path.

At the strike snapshot, within one interval of the collision: x_strike. (Whether the collision
was with the base cannot be told from there: an impact lasts about a millisecond, and by the
next snapshot the particle has mostly flown off.) The strike spread of the first
fraction q in release order is the 95th percentile of |x_strike - x_c| over that of all final
positions, the analogue of ``postprocess.strata``'s S_q (``final_spread``).
"""
from __future__ import annotations

import numpy as np

from heapcore.contract import Run, read_snapshots
from heapcore.errors import AnalysisError
from postprocess.strata import S_Q_FRACTIONS, release_order, spread
from postprocess.surface import HeapSurface

COLUMNS = ("id", "t_release", "t_strike", "x_strike", "path_flight", "path_contact", "path_mixed",
           "x_final")
FREE_FALL = 1e-9  # m/s and rad/s: a sideways speed or spin above this is no free fall


class Landing:
    """Strikes and sideways paths of one run's particles (module docstring).

    Parameters: ``max_interval`` (s), the coarsest snapshot interval accepted; ``fractions`` q of
    the spreads; ``n_strata`` (10: deciles of the release order).

    After ``compute(run)``: ``table`` (COLUMNS -> arrays, one row per particle that struck, in
    release order; m, s),
    ``strike_spread`` and ``final_spread`` ({q: spread over the final spread of all}),
    ``stratum_flight_share`` (n_strata,) each decile's flight path over its whole path,
    ``stratum_final`` (n_strata,) each decile's median |x_final - x_c| (m), ``centre``
    (m), ``interval`` (s, the largest between snapshots).
    """

    def __init__(self, max_interval: float = 0.02, fractions=S_Q_FRACTIONS, n_strata: int = 10):
        if not max_interval > 0:
            raise AnalysisError(f"max_interval must be a positive time in s, got {max_interval}")
        self.max_interval = float(max_interval)
        self.fractions, self.n_strata = tuple(fractions), int(n_strata)

    def compute(self, run: Run, surface: HeapSurface | None = None) -> "Landing":
        snaps = read_snapshots(run.path, set(run.particles["id"].tolist()))
        if len(snaps) < 2:
            raise AnalysisError(f"{run.path}: no snapshots to follow the particles in (run with --snapshot-every)")
        self.interval = float(np.max(np.diff([t for t, _ in snaps])))
        if self.interval > self.max_interval * (1 + 1e-9):
            raise AnalysisError(f"{run.path}: snapshots {self.interval:g} s apart; following the particles "
                                f"needs at most {self.max_interval:g} s")
        p = run.particles
        ids = np.asarray(p["id"], np.int64)
        row = {int(i): k for k, i in enumerate(ids)}
        n = len(ids)
        t_strike, x_strike = np.full(n, np.nan), np.full(n, np.nan)
        path = {c: np.zeros(n) for c in ("flight", "contact", "mixed")}
        last_x, last_touch = np.full(n, np.nan), np.zeros(n, bool)
        for t, tab in snaps:
            k = np.array([row[int(i)] for i in tab["id"]], np.int64)
            touch = np.asarray(tab["n_contacts"]) > 0
            moved = touch | (np.abs(tab["vx"]) > FREE_FALL) | (np.abs(tab["omega"]) > FREE_FALL)
            struck = ~np.isnan(t_strike[k])  # before this snapshot
            first = moved & ~struck
            t_strike[k[first]], x_strike[k[first]] = t, tab["x"][first]
            go = struck & np.isfinite(last_x[k])
            kk = k[go]
            dx = np.abs(tab["x"][go] - last_x[kk])
            both, neither = last_touch[kk] & touch[go], ~last_touch[kk] & ~touch[go]
            path["flight"][kk[neither]] += dx[neither]
            path["contact"][kk[both]] += dx[both]
            path["mixed"][kk[~both & ~neither]] += dx[~both & ~neither]
            last_x[k], last_touch[k] = tab["x"], touch
        surface = surface or HeapSurface().compute(run)
        self.centre = surface.centre
        order = release_order(np.asarray(p["t_release"], float), ids)
        order = order[np.isfinite(t_strike[order])]
        x_final = np.asarray(p["x"], float)
        self.table = {"id": ids[order], "t_release": np.asarray(p["t_release"], float)[order],
                      "t_strike": t_strike[order], "x_strike": x_strike[order],
                      **{f"path_{c}": v[order] for c, v in path.items()}, "x_final": x_final[order]}
        whole = spread(x_final, self.centre)
        m = len(order)
        first = {q: slice(0, max(1, int(round(q * m)))) for q in self.fractions}
        self.strike_spread = {q: spread(self.table["x_strike"][s], self.centre) / whole for q, s in first.items()}
        self.final_spread = {q: spread(self.table["x_final"][s], self.centre) / whole for q, s in first.items()}
        t = self.table
        total = t["path_flight"] + t["path_contact"] + t["path_mixed"]
        parts = np.array_split(np.arange(m), self.n_strata)
        self.stratum_flight_share = np.array([t["path_flight"][s].sum() / max(total[s].sum(), 1e-300)
                                              for s in parts])
        self.stratum_final = np.array([np.median(np.abs(t["x_final"][s] - self.centre)) for s in parts])
        return self
