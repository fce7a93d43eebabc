"""Which part of the contact law lets a rolling heptagon keep its energy at the corners (issue 21)?

Purpose  A diagnostic, not the model: the lone heptagon of bench/lone_particle.py, rolling at
         0.3 m/s on the base and dropped from 0.40 m, under variants of the law compiled here
         beside refsolver's own kernels (nothing in refsolver changes):
         - the paper's law (the reference: the same numbers as bench/lone_particle.py);
         - tangential: its damping x10, no tangential spring, the spring x10, the spring's
           force dropped while the overlap shrinks;
         - rocking: the base contact's damping also as a torque, that of a dashpot spread
           evenly along the chord, -gamma_n sqrt(m Y) / l * omega * L^3 / 12 (L the chord's
           length), x1 and x10. The paper's damping, gamma_n sqrt(m Y) (dA/dt) / l at one
           point, cannot damp a rocking about that point: dA/dt is the integral of the normal
           velocity along the chord, which a rocking leaves at zero. Since refsolver 0.5.0 this
           is refsolver's own --rocking-damping (forces.rocking_couple, with its cut), kept here
           on the base's contacts alone; docs/data/law_variants*.md were measured before, with
           the uncut couple.
         With --wedge N: wedges of N 4 x 5 mm heptagons (the paper's release, leapfrog, gamma_n 4)
         under the paper's law and with the rocking damped x10, run directories in --out, and
         their S_0.2, angle and dip: does a damped rocking change how a wedge grows?
Run      .venv/bin/python bench/law_variants.py [--seeds 3]
         .venv/bin/python bench/law_variants.py --wedge 300 --seeds 2 --out runs/law-variants
Prints   a Markdown table (about ten minutes).
"""
from __future__ import annotations

import argparse
import inspect
import math
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
import lone_particle as lone  # noqa: E402
from numba import njit  # noqa: E402

import refsolver.dynamics as dynamics  # noqa: E402
import polycontact.forces as forces  # noqa: E402
import refsolver.leapfrog as leapfrog  # noqa: E402
from polycontact.contact_law import contact_law as contact_law_source  # noqa: E402
from polycontact.numba_setup import set_threads  # noqa: E402


def _law(t_damp=1.0, t_spring=1.0, drop_spring_unloading=False):
    """polycontact.contact_law with its tangential parts scaled: its own source, edited (the model
    is untouched)."""
    src = inspect.getsource(contact_law_source)
    for a, b in (("ft_el = ft_prev + Yt * vt * dt",
                  "ft_el = ft_prev + T_SPRING * Yt * vt * dt\n    if DROP and A < A_prev:\n        ft_el = 0.0"),
                 ("ft = ft_el + math.sqrt(m_t * Yt) * vt", "ft = ft_el + T_DAMP * math.sqrt(m_t * Yt) * vt")):
        assert a in src, a
        src = src.replace(a, b)
    ns = {"math": math, "T_SPRING": t_spring, "T_DAMP": t_damp, "DROP": drop_spring_unloading}
    exec(src, ns)
    return njit(error_model="numpy")(ns["contact_law"])


def _compiled(module, name, replace=(), **bind):
    """A kernel of ``module`` compiled again from its source, with some of its globals bound to
    variants and its text edited by ``replace`` (old, new) pairs."""
    src = inspect.getsource(getattr(module, name).py_func).split("\n", 1)[1]  # without the decorator
    for a, b in replace:
        assert a in src, a
        src = src.replace(a, b)
    ns = dict(vars(module))
    ns.update(bind)
    exec(src, ns)
    return njit(error_model="numpy")(ns[name])


def advance(law=None):
    """refsolver's leapfrog step with the law of a variant and the rocking damping
    (``forces.rocking_couple``, set by the material's ``rocking``) on the base's contacts alone."""
    law = law or forces.contact_law
    base = _compiled(forces, "_base_contact", contact_law=law)
    ev = _compiled(forces, "evaluate", replace=[(
        "            if rocking > 0.0 and n_cross == 2:\n                chord",
        "            if False:  # the base's rocking alone\n                chord")],
        contact_law=law, _base_contact=base)
    return _compiled(dynamics, "advance_leapfrog", evaluate=ev,
                     kick_drift=njit(leapfrog.kick_drift.py_func))


VARIANTS = {
    "the paper's law": {},
    "tangential damping x10": {"law": lambda: _law(t_damp=10.0)},
    "no tangential spring": {"law": lambda: _law(t_spring=0.0)},
    "tangential spring x10": {"law": lambda: _law(t_spring=10.0)},
    "tangential spring's force dropped while unloading": {"law": lambda: _law(drop_spring_unloading=True)},
    "rocking damped (a dashpot along the chord)": {"rock": 1.0},
    "rocking damped x10": {"rock": 10.0},
}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--wedge", type=int, default=0, help="build wedges of this many particles instead")
    ap.add_argument("--out", type=Path, default=Path("runs/law-variants"))
    a = ap.parse_args()
    set_threads(1)
    seeds = range(1, a.seeds + 1)
    if a.wedge:
        return wedges(a.wedge, seeds, a.out)
    own = lone._lone
    print("| variant | gamma_n | roll at 0.3 m/s: run-out [cm] | turns | energy kept per corner | "
          "drop from 0.40 m: run-out [cm] | turns | at rest after 3 s |")
    print("|---|---|---|---|---|---|---|---|")
    for name, v in VARIANTS.items():
        step = advance(v["law"]() if "law" in v else None)

        def variant(*args, **kw):
            parts, sim = own(*args, **kw)
            sim._advance, sim.material.rocking = step, v.get("rock", 0.0)
            return parts, sim

        lone._lone = variant
        for g in (0.5, 4.0):
            rolls = [lone.roll(s, 0.3, g, None, t_max=2.0) for s in seeds]
            drops = [lone.drop(s, 0.4, g, None, t_max=3.0) for s in seeds]
            print(f"| {name} | {g:g} | {100 * np.mean([r['run_out_m'] for r in rolls]):.2f} | "
                  f"{np.mean([r['turns'] for r in rolls]):.2f} | "
                  f"{np.nanmean([r['energy_kept_per_corner'] for r in rolls]):.3f} | "
                  f"{100 * np.mean([d['run_out_m'] for d in drops]):.1f} | {np.mean([d['turns'] for d in drops]):.1f} | "
                  f"{sum(d['at_rest'] for d in drops)}/{len(drops)} |", flush=True)
    lone._lone = own
    r = lone.rigid_wheel(lone.generate(lone.SPEC, 1, 1), 5000.0, 0.3)
    print(f"\nrigid heptagon, plastic corner strikes (seed 1): keeps {r['rigid_energy_kept_per_corner']:.3f} a corner, "
          f"{100 * r['rigid_run_out_m']:.2f} cm, {r['rigid_turns']:.2f} turns")


def wedges(n: int, seeds, out: Path):
    """Wedges under the paper's law and with the rocking damped x10 (gamma_n 4), measured."""
    import time
    from heapcore.contract import read_run
    from postprocess.summary import measure
    from refsolver import run as R
    from heapcore.config import RunConfig
    print("| variant | seed | S_0.1 | S_0.2 | S_0.5 | angle [deg] | height [m] | p(0)/max (fit) | settled |")
    print("|---|---|---|---|---|---|---|---|---|")
    step = advance()
    for name, rock in (("the paper's law", 0.0), ("rocking damped x10", 10.0)):
        for seed in seeds:
            cfg = RunConfig(protocol="wedge", particles="4x5", n=n, seed=seed, gamma_n=4.0, integrator="leapfrog",
                            threads=1, out=str(out / f"{'paper' if rock == 0 else 'rocking-x10'}-gamma-4" / f"seed-{seed}"),
                            overwrite=True)
            R.validate(cfg)
            setup = R._setup(cfg)
            setup.sim._advance, setup.sim.material.rocking = step, rock
            path = R._build(setup, Path(cfg.out), None, time.perf_counter(), None, 1e9, first=True)
            m = measure(read_run(path), 8, fewer_if_needed=True)
            st = m.strata
            print(f"| {name} | {seed} | {st.s_q[0.1]:.2f} | {st.s_q[0.2]:.2f} | {st.s_q[0.5]:.2f} | "
                  f"{m.repose.mean_deg:.1f} | {m.surface.height:.4f} | {m.profile.p0_over_max_fit:.3f} | "
                  f"{m.run.meta['settle']['reached']} |", flush=True)


if __name__ == "__main__":
    main()
