"""How do the first particles of a wedge get out to the carpet: in flight or along the surface (issue 21)?

Purpose  For runs written with --snapshot-every 0.01 (postprocess.landing): where each particle
         was just after its first collision, against where it ended, and how much of its sideways
         path it flew, per decile of the release order.
Run      .venv/bin/python -m refsolver run --protocol wedge --particles 4x5 --n 1000 \
             --integrator leapfrog --snapshot-every 0.01 --threads 1 --out runs/landing/paper-seed-1
         .venv/bin/python bench/landing.py runs/landing/*/
Prints   per run: the strike and final spreads of the first 10, 20, 50 % (S_q for the final
         positions), then per decile the median |x - x_c| at the strike and at the end, the share
         of the sideways path flown (Markdown).
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
from heapcore.contract import read_run  # noqa: E402
from postprocess.landing import Landing  # noqa: E402


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("runs", nargs="+", type=Path)
    a = ap.parse_args()
    for path in a.runs:
        run = read_run(path)
        lg = Landing().compute(run)
        mat = run.meta["material"]
        print(f"\n### {path} (gamma_n {mat['gamma_n']}, mu {mat['mu']}, rocking damping "
              f"{mat.get('rocking_damping', 0)}, drop {run.meta['release']['drop_height_m']} m; "
              f"snapshots {lg.interval:g} s apart)\n")
        print("| q | strike spread | final spread (S_q) |\n|---|---|---|")
        for q in lg.fractions:
            print(f"| {q:g} | {lg.strike_spread[q]:.2f} | {lg.final_spread[q]:.2f} |")
        print("\n| decile | median abs(x - x_c) at the strike [mm] | at the end [mm] | sideways path flown "
              "|\n|---|---|---|---|")
        t = lg.table
        for k, s in enumerate(np.array_split(np.arange(len(t["id"])), lg.n_strata)):
            print(f"| {k + 1} | {1e3 * np.median(np.abs(t['x_strike'][s] - lg.centre)):.1f} | "
                  f"{1e3 * lg.stratum_final[k]:.1f} | {lg.stratum_flight_share[k]:.2f} |")


if __name__ == "__main__":
    main()
