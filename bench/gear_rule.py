"""Gear at the paper's own time step under each reading of the contact law (issue 33).

Purpose  The paper integrates with Gear (5th order, two correctors) at dt = 0.1 pi sqrt(m_min / Y)
         and its heaps stood; under the law as printed refsolver's Gear is unstable there. For
         each reading (heapcore.config.LAW_READINGS and the switches between them) this prints:
         - the linear limit: the caged rotation of a heptagon, a mode of w dt about 0.6 at the
           rule with a damping ratio of about 0.75 times the tangential damping's prefactor
           (docs/refsolver.md, "The time step"), against refsolver.stability's limit of the
           corrector at that damping ratio, as a fraction of the rule;
         - the caged heap: the 60-particle layered heap of tests/test_time_step.py, built at
           half the rule, then run on for 0.5 s at each fraction: the median rotation (degrees);
           the largest fraction where it stays below 0.02 degrees is the measured limit;
         - a 600-particle wedge of 4 x 5 mm heptagons at the paper's point, Gear at the rule,
           followed for 2 s after its last release: the median particle displacement and
           rotation over those 2 s and over the last 0.5 s, the largest speed and the mean
           kinetic energy at the end (at rest: the settling criteria, 0.01 m/s and 1e-8 J).
Run      .venv/bin/python bench/gear_rule.py [--wedge 600] [--seed 1] [--skip-wedge]
Prints   two Markdown tables (about 10 minutes on one core).
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
from heapcore.config import RunConfig, law_switches, paper_dt  # noqa: E402
from heapcore.progress import Progress  # noqa: E402
from heapcore.protocols import build_heap, plan_release  # noqa: E402
from refsolver import run as R  # noqa: E402
from refsolver.stability import stability_limit  # noqa: E402

CAGED_OMEGA_DT = 0.6  # w dt of the caged rotation at the paper's rule (docs/refsolver.md)
CAGED_ZETA = 0.75  # its damping ratio under the paper's tangential damping
FRACTIONS = (0.5, 0.75, 1.0, 1.25, 1.5, 2.0)
AT_REST_DEG = 0.02  # median rotation over 0.5 s below which the caged heap is at rest
READINGS = {  # name -> the switches of RunConfig
    "paper1998 (as printed)": {},
    "paper1998 + the later tangential part (item 2)": {"tangential_damping": 0.25, "tangential_cut": "spring"},
    "item 2 + centroid": {"tangential_damping": 0.25, "tangential_cut": "spring", "force_point": "centroid"},
    "hgm2014, items 1-4 (half-plane base)": {"law": "hgm2014", "floor_thickness": 0.0},
    "hgm2014 (items 1-5)": {"law": "hgm2014"},
}


def _built(cfg: RunConfig):
    """The setup of cfg with its heap released (the protocol's release, no settling)."""
    s = R._setup(cfg)
    s.sim.guard = None
    events, _, rate, after = plan_release(s.sim, cfg)
    build_heap(s.sim, cfg, events, Progress(s.sim, cfg.n, rate, after, None))
    return s


def caged_turns(law: dict) -> dict:
    """fraction -> median rotation (degrees) over 0.5 s of the caged heap at that fraction."""
    setup = _built(RunConfig(protocol="layered", particles="4x5", n=60, seed=1, drop_height=0.1,
                             settle_max_time=0.3, threads=1, dt_fraction=0.5, **law))
    turns = {}
    for f in FRACTIONS:
        moved = setup.sim.at_time_step(f * paper_dt(setup.m_min, setup.cfg.Y))
        before = moved.positions()[:, 2].copy()
        moved.run(round(0.5 / moved.dt))
        turns[f] = float(np.degrees(np.median(np.abs(moved.positions()[:, 2] - before))))
    return turns


def wedge_at_rule(law: dict, n: int, seed: int) -> dict:
    """The wedge of n 4 x 5 heptagons, Gear at the rule, 2 s after its last release."""
    cfg = RunConfig(protocol="wedge", particles="4x5", n=n, seed=seed, threads=1, dt_fraction=1.0,
                    force_dt=True, **law)
    s = _built(cfg)
    sim = s.sim
    p0 = sim.positions().copy()
    sim.run(round(1.5 / sim.dt))
    p1 = sim.positions().copy()
    sim.run(round(0.5 / sim.dt))
    p2 = sim.positions()
    v = sim.velocities()

    def moved(a, b):
        return 1e6 * float(np.median(np.hypot(*(b[:, :2] - a[:, :2]).T))), float(np.degrees(np.median(np.abs(b[:, 2] - a[:, 2]))))
    return {"over_2s": moved(p0, p2), "last_05s": moved(p1, p2), "max_speed": float(np.hypot(v[:, 0], v[:, 1]).max()),
            "mean_ke": float(sim.kinetic_energy().mean())}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--wedge", type=int, default=600, help="particles of the wedge")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--skip-wedge", action="store_true")
    a = ap.parse_args(argv)
    print("| reading | tangential damping | linear limit (fraction of the rule) | caged heap: median rotation over 0.5 s [deg] at "
          + ", ".join(f"{f:g}" for f in FRACTIONS) + " | measured limit |")
    print("|---|---|---|---|---|")
    for name, law in READINGS.items():
        c_t = law_switches(RunConfig(**law))["tangential_damping"]
        linear = stability_limit(CAGED_ZETA * c_t) / CAGED_OMEGA_DT
        turns = caged_turns(law)
        rest = [f for f in FRACTIONS if turns[f] < AT_REST_DEG]
        limit = max((f for f in rest if all(turns[g] < AT_REST_DEG for g in FRACTIONS if g <= f)), default=None)
        print(f"| {name} | {c_t:g} | {linear:.2f} | " + ", ".join(f"{turns[f]:.3g}" for f in FRACTIONS)
              + f" | {limit if limit is not None else '< 0.5'} |", flush=True)
    if a.skip_wedge:
        return 0
    print(f"\nWedge of {a.wedge} 4 x 5 heptagons, seed {a.seed}, Gear at the rule, 2 s after the last release:\n")
    print("| reading | median move over 2 s [um, deg] | over the last 0.5 s [um, deg] | largest speed [m/s] | mean KE [J] | at rest |")
    print("|---|---|---|---|---|---|")
    for name, law in READINGS.items():
        w = wedge_at_rule(law, a.wedge, a.seed)
        rest = w["max_speed"] < 0.01 and w["mean_ke"] < 1e-8
        print(f"| {name} | {w['over_2s'][0]:.1f}, {w['over_2s'][1]:.3f} | {w['last_05s'][0]:.1f}, {w['last_05s'][1]:.3f} "
              f"| {w['max_speed']:.3g} | {w['mean_ke']:.2g} | {'yes' if rest else 'no'} |", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
