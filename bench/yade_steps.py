"""Cost of a YADE heap per particle-step, by N and threads, and where the time goes.

Purpose  Issue 4's speed figures. For each N and thread count, builds the default small heap
         of yade_scripts/heap.py (layered, 4 x 4-5.5 mm prisms, seed 1) and reads from its
         run.json the wall time, the particle-steps (sum over steps of the prisms in play) and
         the share of each YADE engine (yade.timing): the collider, the CGAL geometry
         (InteractionLoop), heapdip's Python law (PyRunner), the integrator.
Run      .venv/bin/python bench/yade_steps.py [--n 10 30] [ARGS for heap.py...]
Prints   a Markdown table.
"""
import argparse
import json
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--n", type=int, nargs="+", default=[10, 30])
    ap.add_argument("--threads", type=int, nargs="+", default=[1],
                    help="yade -jN; heap.py refuses N > 1 (CGAL dies with SIGFPE on worker threads)")
    a, extra = ap.parse_known_args()
    print("| N | threads | steps | wall s | contacts / prism at the end | us per particle-step | "
          "geometry (CGAL) | Python law | collider | integrator |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for n in a.n:
        for j in a.threads:
            with tempfile.TemporaryDirectory() as tmp:
                out = Path(tmp) / "run"
                r = subprocess.run(["tools/yade-repeatable", f"-j{j}", "-n", "-x", "yade_scripts/heap.py", "--n", str(n),
                                    "--quiet", "--out", str(out), *extra], cwd=ROOT,
                                   capture_output=True, text=True)
                if r.returncode != 0:
                    print(f"| {n} | {j} | failed: {r.stdout.strip().splitlines()[-1:]} |")
                    continue
                meta = json.loads((out / "run.json").read_text())
                c = meta["counts"]
                perf, share = meta["performance"], meta["performance"]["engine_share_percent"]
                print(f"| {n} | {j} | {meta['steps']} | {meta['wall_time_s']:.0f} | "
                      f"{(c['contacts'] + c['base_contacts']) / n:.2f} | {perf['us_per_particle_step']:.0f} | "
                      f"{share['InteractionLoop']:.0f} % | {share['PyRunner']:.0f} % | "
                      f"{share['InsertionSortCollider']:.0f} % | {share['NewtonIntegrator']:.0f} % |", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
