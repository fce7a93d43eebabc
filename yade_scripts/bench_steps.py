# -*- coding: utf-8 -*-
"""heapdip: the cost of YADE steps on a settled heap of N prisms (bench/engines.py's YADE worker).

Purpose   The same heap as refsolver's in bench/engines.py: the heptagons of the shared generator
          (spec, seed and settled positions from the --heap file that bench/engines.py wrote),
          extruded to prisms, put there at rest, settled --resettle seconds of simulated time
          more, then --steps steps timed by the wall clock. Forces from the contact engine named
          by --contact (polygon2d or cgal, as in heap.py; yade_scripts/yade_engine.py).
Reference Matuttis, Granular Matter 1998, App. A; docs/performance.md.
Run       tools/yade-repeatable -n -x yade_scripts/bench_steps.py --heap H.npz --steps 20 [--resettle 0.001]
          [--contact cgal]
Prints    one line "HEAPDIP-BENCH {json}": n, steps, wall_s, dt_s, contacts (particle-particle
          and particle-base, at the end), threads.
"""
import os
import sys

# YADE runs scripts with __file__ set to its own binary: find the repository from argv[0].
ROOT = os.path.dirname(os.path.dirname(os.path.abspath(sys.argv[0])))
sys.path.insert(0, ROOT)

import argparse  # noqa: E402
import json  # noqa: E402
import time  # noqa: E402

# ---- parameters -------------------------------------------------------------------------------
DEFAULTS = dict(heap="", steps=20, resettle=0.001, rho2d=5000.0, Y=1e7, mu=0.6, gamma_n=0.5, g=9.81,
                thickness=0.005, skin=0.3, contact="polygon2d", force_point="centroid")


def main(argv, G):
    import numpy as np
    from heapcore.config import stable_dt
    from heapcore.particles import generate
    from yade_scripts.heap_config import YadeHeapConfig
    from yade_scripts.yade_engine import YadeHeap

    ap = argparse.ArgumentParser(prog="bench_steps.py")
    for k, v in DEFAULTS.items():
        ap.add_argument("--" + k, type=type(v), default=v)
    a = ap.parse_args(argv)
    h = np.load(a.heap)
    parts = generate(str(h["spec"]), int(h["n"]), int(h["seed"]))
    dt = stable_dt(float(parts.mass(a.rho2d).min()), a.Y, "leapfrog")  # heap.py's: the paper's rule
    cfg = YadeHeapConfig(rho2d=a.rho2d, Y=a.Y, mu=a.mu, gamma_n=a.gamma_n, g=a.g, thickness=a.thickness,
                         contact=a.contact, force_point=a.force_point)
    heap = YadeHeap(parts, cfg, dt, a.skin * parts.mean_diameter, G)
    for k in range(len(parts)):
        heap.activate(float(h["x"][k]), float(h["y"][k]), float(h["theta"][k]), 0.0, 0.0, 0.0, 0.0)
    heap.run(round(a.resettle / dt))
    t = time.perf_counter()
    heap.run(a.steps)
    wall = time.perf_counter() - t
    contacts = int(heap.contact_counts().sum() + (heap.base_forces()[0] > 0.0).sum()) // 2
    print("HEAPDIP-BENCH " + json.dumps({"engine": "yade", "contact": a.contact, "n": len(parts), "steps": a.steps, "wall_s": wall,
                                         "dt_s": dt, "contacts": contacts, "threads": G["O"].numThreads}))


if __name__ == "__main__":
    code = 0
    try:
        main(sys.argv[1:], globals())
    except Exception as e:  # one line, whatever YADE or CGAL raised
        print(f"bench_steps.py: error: {type(e).__name__}: {' '.join(str(e).split())[:300]}", file=sys.stderr)
        code = 1
    sys.stdout.flush()
    os._exit(code)
