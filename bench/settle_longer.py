"""Does a heap that did not settle within settle_max_time measure otherwise when settled longer?
(issue 33, item 5)

Purpose  Many committed heaps carry settled = False: their largest speed or mean kinetic energy
         was still above the criteria (0.01 m/s, 1e-8 J) when settle_max_time (5 s) ran out.
         This builds a few such heaps twice, with settle_max_time 5 s and 10 s: the two runs are
         the same heap step for step up to the end of the first one's settling (refsolver is
         deterministic), so any difference between their measures is what 5 s more of settling
         does. Default: 300-particle 4 x 5 wedges at the corner of
         docs/investigations/growth-and-dip.md (gamma_n 4, mu 1, 50/s from 0.20 m, leapfrog), the
         heap a new user found unsettled.
Run      .venv/bin/python bench/settle_longer.py [--n 300] [--seeds 1 2 3] [--out runs/settle-longer]
Prints   a Markdown table: per heap, the end state and the measures after 5 s and after 10 s.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
from heapcore.config import RunConfig  # noqa: E402
from heapcore.contract import Run, read_run  # noqa: E402
from postprocess.centre_shape import centre_over_next  # noqa: E402
from postprocess.summary import measure, summary  # noqa: E402
from refsolver import run as R  # noqa: E402

CORNER = dict(integrator="leapfrog", gamma_n=4.0, mu=1.0, release_rate=50.0, drop_height=0.20)


def _heap(out: Path, **cfg) -> Run:
    path = out / "run.json"
    if not path.is_file():
        R.run(RunConfig(out=str(out), threads=1, **cfg), progress_stream=None)
    return read_run(out)


def _row(run: Run) -> dict:
    m = measure(run, fewer_if_needed=True)
    s = summary(m)
    settle = run.meta["settle"]
    return {"settled": settle.get("reached"), "speed": settle.get("max_speed_m_s"), "ke": settle.get("mean_ke_J"),
            "angle": s["angle_of_repose_deg"]["mean"], "height": s["height_m"], "p0_over_max_bins": s["p0_over_max_bins"],
            "p0_over_max_fit": s["p0_over_max_fit"], "centre": centre_over_next(m.profile.s, m.profile.p_norm)}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--n", type=int, default=300)
    ap.add_argument("--particles", default="4x5")
    ap.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3])
    ap.add_argument("--out", type=Path, default=Path("runs/settle-longer"))
    a = ap.parse_args(argv)
    print("| heap | settle_max_time [s] | settled | largest speed [m/s] | mean KE [J] | angle [deg] | height [mm] "
          "| p(0)/max bins / fit | centre over next |")
    print("|---|---|---|---|---|---|---|---|---|")
    for seed in a.seeds:
        for t in (5.0, 10.0):
            run = _heap(a.out / f"{a.particles}-{a.n}-seed-{seed}-settle-{t:g}", protocol="wedge",
                        particles=a.particles, n=a.n, seed=seed, settle_max_time=t, **CORNER)
            r = _row(run)
            print(f"| {a.particles} x {a.n}, seed {seed} | {t:g} | {'yes' if r['settled'] else 'no'} | {r['speed']:.3g} "
                  f"| {r['ke']:.2g} | {r['angle']:.2f} | {1e3 * r['height']:.1f} | {r['p0_over_max_bins']:.3f} / "
                  f"{r['p0_over_max_fit']:.3f} | {r['centre']:.3f} |", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
