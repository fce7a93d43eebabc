"""Restitution against the normal damping gamma_n, for both of refsolver's integrators (issue 20).

Purpose  The central collision of two regular heptagons at 1 m/s each (mu = 0.6) of
         tests/test_refsolver.py, at each integrator's default time step (Gear at half the
         paper's rule, leapfrog at the rule) and at a tenth of it (converged): the same law
         integrated two ways must give the same e(gamma_n).
Run      .venv/bin/python bench/restitution.py [--out docs]
Writes   OUT/img/restitution.png and OUT/data/restitution.csv; prints the table (about a minute).
"""
from __future__ import annotations

import argparse
import csv
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
from tests.test_refsolver import INTEGRATORS, restitution  # noqa: E402  (the tested set-up itself)

GAMMAS = (0.0, 0.1, 0.25, 0.5, 1.0, 2.0, 4.0)
SCALES = (1.0, 0.1)  # of the integrator's default dt


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", type=Path, default=ROOT / "docs")
    a = ap.parse_args()
    from polycontact.numba_setup import set_threads
    set_threads(1)
    rows = [{"integrator": i, "dt_over_default": s, "gamma_n": g, "e": restitution(g, i, s)}
            for i in INTEGRATORS for s in SCALES for g in GAMMAS]
    (a.out / "data").mkdir(parents=True, exist_ok=True)
    with open(a.out / "data" / "restitution.csv", "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    print("| gamma_n | " + " | ".join(f"{i}, {s:g} x default dt" for i in INTEGRATORS for s in SCALES) + " |")
    print("|---" * (1 + len(INTEGRATORS) * len(SCALES)) + "|")
    for g in GAMMAS:
        es = [r["e"] for i in INTEGRATORS for s in SCALES for r in rows
              if (r["integrator"], r["dt_over_default"], r["gamma_n"]) == (i, s, g)]
        print(f"| {g:g} | " + " | ".join(f"{e:.4f}" for e in es) + " |")

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(6, 4))
    style = {("gear", 1.0): ("C0", "o-"), ("gear", 0.1): ("C0", "x:"),
             ("leapfrog", 1.0): ("C1", "s-"), ("leapfrog", 0.1): ("C1", "+:")}
    rule = {"gear": "half the paper's rule", "leapfrog": "the paper's rule"}
    for (i, s), (color, fmt) in style.items():
        sel = [r for r in rows if r["integrator"] == i and r["dt_over_default"] == s]
        label = f"{i}, dt = {rule[i]}" if s == 1.0 else f"{i}, dt / 10"
        ax.plot([r["gamma_n"] for r in sel], [r["e"] for r in sel], fmt, color=color, label=label, ms=5)
    ax.set_xlabel("normal damping gamma_n")
    ax.set_ylabel("coefficient of restitution e")
    ax.set_title("Central collision of two heptagons at 1 m/s each (mu = 0.6)")
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    (a.out / "img").mkdir(parents=True, exist_ok=True)
    fig.savefig(a.out / "img" / "restitution.png", dpi=130)
    print(f"wrote {a.out / 'img' / 'restitution.png'} and {a.out / 'data' / 'restitution.csv'}")


if __name__ == "__main__":
    main()
