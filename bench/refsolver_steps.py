"""Cost of a refsolver step per particle (one Gear step, two force evaluations), by N and threads.

Purpose  Issue 3's benchmark. For each N a triangle of heptagons (4 x 4-5.5 mm) is laid on a
         hexagonal lattice on the base, settled for --settle seconds of simulated time, then
         --steps steps are timed on one thread and on two (alternating, best of --repeat).
Run      .venv/bin/python bench/refsolver_steps.py [--n 500 2000 8000] [--steps 300]
Prints   a Markdown table: N, contacts per particle, microseconds per particle-update.
"""
import argparse
import math
import time

from lattice import triangle_sites
from polycontact.numba_setup import set_threads
from heapcore.particles import generate
from refsolver.simulation import Material, Simulation, stable_dt


def triangle_heap(n, seed=1, spec="4x4-5.5", angle_deg=30.0):
    parts = generate(spec, n, seed)
    m = Material(force_point=1)
    sim = Simulation(parts, m, stable_dt(parts.mass(m.rho2d).min(), m.Y), skin=0.0014)
    for k, (x, y) in enumerate(triangle_sites(n, 2.05 * float(parts.circumradius.max()), angle_deg)):
        sim.activate(float(x), float(y), parts.theta0[k], 0.0, 0.0, 0.0, 0.0)
    return sim


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--n", type=int, nargs="+", default=[500, 2000, 8000])
    ap.add_argument("--steps", type=int, default=300)
    ap.add_argument("--settle", type=float, default=0.02)
    ap.add_argument("--repeat", type=int, default=2)
    a = ap.parse_args()
    print("| N | contacts / particle | threads | us per particle-update | steps/s |")
    print("|---|---|---|---|---|")
    for n in a.n:
        t0 = time.perf_counter()
        sim = triangle_heap(n)
        sim.run(round(a.settle / sim.dt))
        build = time.perf_counter() - t0
        best = {}
        for _ in range(a.repeat):
            for threads in (1, 2):
                set_threads(threads)
                t = time.perf_counter()
                sim.run(a.steps)
                el = time.perf_counter() - t
                best[threads] = min(best.get(threads, math.inf), el)
        ci, cj, co = sim.contacts()
        ids, bo = sim.base_contacts()
        per = (len(ci) + len(ids)) / n
        for threads in (1, 2):
            us = best[threads] / (a.steps * n) * 1e6
            print(f"| {n} | {per:.2f} | {threads} | {us:.3f} | {a.steps / best[threads]:.0f} |", flush=True)
        print(f"<!-- N={n}: set-up and settling {build:.1f} s, dt = {sim.dt:.3g} s -->", flush=True)


if __name__ == "__main__":
    main()
