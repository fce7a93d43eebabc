"""Where a refsolver force evaluation spends its time, kernel by kernel (issue 20).

Purpose  On a settled lattice heap (bench/refsolver_steps.py's triangle of 4 x 4-5.5 mm
         heptagons) time, on one numba thread:
         - the overlap of a contacting pair (``geometry.polygon_overlap``, A > 0);
         - the overlap call on a pair whose boxes overlap but which do not touch (the rejection);
         - one whole force evaluation (``forces.evaluate``), per particle;
         - one step of each integrator, per particle.
         The heap's state is saved to --state on the first call and loaded on every later one,
         so two checkouts can be profiled on the very same contacts, side by side:
             PYTHONPATH=/path/to/old .venv/bin/python bench/kernel_profile.py --state s.npz
             PYTHONPATH=.            .venv/bin/python bench/kernel_profile.py --state s.npz
Run      .venv/bin/python bench/kernel_profile.py [--n 1000] [--state runs/bench/profile-1000.npz]
Prints   one Markdown table row per kernel: ns per call (best of --repeat).
"""
from __future__ import annotations

import argparse
import copy
import os
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from refsolver_steps import triangle_heap  # noqa: E402

from numba import njit  # noqa: E402
from polycontact import geometry  # noqa: E402
from polycontact.numba_setup import set_threads  # noqa: E402
from refsolver.simulation import Simulation  # noqa: E402


if hasattr(geometry, "pair_overlap"):  # 0.4: the whole vertex array, the pair's code kept
    _pair_overlap, _new_scratch = geometry.pair_overlap, geometry.new_scratch

    @njit(cache=False)
    def _time_overlaps(verts, n_vert, pos, pi, pj, reps):
        sc = _new_scratch()
        sep = np.full(len(pi), -1, np.int64)
        total = 0.0
        for _ in range(reps):
            for p in range(len(pi)):
                i, j = pi[p], pj[p]
                r = _pair_overlap(verts, i, n_vert[i], j, n_vert[j], pos[i, 0], pos[i, 1], pos[j, 0], pos[j, 1],
                                  sc, sep, p)
                total += r[0]
        return total
else:  # 0.3 and before: one polygon view each
    _polygon_overlap, _new_scratch = geometry.polygon_overlap, geometry.new_scratch

    @njit(cache=False)
    def _time_overlaps(verts, n_vert, pos, pi, pj, reps):
        sc = _new_scratch()
        total = 0.0
        for _ in range(reps):
            for p in range(len(pi)):
                r = _polygon_overlap(verts[pi[p]], n_vert[pi[p]], verts[pj[p]], n_vert[pj[p]], sc)
                total += r[0]
        return total


def _best(fn, repeat):
    best = np.inf
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t)
    return best


def _load_or_build(path: Path | None, n: int, settle: float):
    sim = triangle_heap(n)
    if path is not None and path.is_file():
        z = np.load(path)
        pos = z["pos"]
        _state_positions(sim)[:, :] = pos
        sim.rebuild()
        return sim
    sim.run(round(settle / sim.dt))
    if path is not None:
        path.parent.mkdir(parents=True, exist_ok=True)
        np.savez(path, pos=_state_positions(sim).copy())
    return sim


def _state_positions(sim):
    """The (N, 3) positions row of the integrator state, whatever the version calls it."""
    s = sim.state
    return (s.motion if hasattr(s, "motion") else s.gear)[0]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--n", type=int, default=1000)
    ap.add_argument("--settle", type=float, default=0.1, help="s of settling before the state is saved")
    ap.add_argument("--state", type=Path, default=None)
    ap.add_argument("--repeat", type=int, default=5)
    a = ap.parse_args()
    set_threads(1)
    sim = _load_or_build(a.state, a.n, a.settle)
    s = sim.state
    n = s.n_active
    sim.run(1)  # one step: fills the scratch (world vertices, boxes, per-pair results)
    verts, aabb, out = sim._out.verts, sim._out.aabb, sim._out.pair_out[:len(s.pi)]
    pos = _state_positions(sim)
    box = ~((aabb[s.pi, 1] < aabb[s.pj, 0]) | (aabb[s.pj, 1] < aabb[s.pi, 0])
            | (aabb[s.pi, 3] < aabb[s.pj, 2]) | (aabb[s.pj, 3] < aabb[s.pi, 2]))
    touch = box & (out[:, 0] > 0.0)
    miss = box & ~(out[:, 0] > 0.0)
    rows = []
    for name, sel in (("overlap, contacting pair", touch), ("overlap call, box-overlapping non-contact", miss)):
        pi, pj = s.pi[sel].copy(), s.pj[sel].copy()
        reps = max(1, 200000 // max(len(pi), 1))
        _time_overlaps(verts, s.n_vert, pos, pi, pj, 1)
        t = _best(lambda: _time_overlaps(verts, s.n_vert, pos, pi, pj, reps), a.repeat)
        rows.append((name, len(pi) / n, 1e9 * t / (reps * len(pi))))
    # a whole step, per particle, of each integrator this version has, from the same state
    steps = max(20, int(2e6 // n))
    for integrator in ("gear", "leapfrog"):
        try:
            other = Simulation(sim.particles, sim.material, sim.dt, sim.skin, integrator=integrator)
        except TypeError:  # before refsolver 0.3: Gear only
            if integrator != "gear":
                continue
            other = Simulation(sim.particles, sim.material, sim.dt, sim.skin)
        other.restore(copy.deepcopy(sim.state))
        other.guard = None
        other.run(steps)
        t = _best(lambda: other.run(steps), a.repeat)
        rows.append((f"one {integrator} step, per particle", 1, 1e9 * t / (steps * n)))
    print(f"<!-- {os.environ.get('PYTHONPATH', '.')}: N = {n}, {len(s.pi) / n:.2f} candidate pairs per particle -->")
    print("| kernel | calls per particle | ns per call |")
    print("|---|---|---|")
    for name, per, ns in rows:
        print(f"| {name} | {per:.2f} | {ns:.0f} |")


if __name__ == "__main__":
    main()
