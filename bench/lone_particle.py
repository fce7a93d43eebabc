"""A lone heptagon on the bare base, and one released onto a settled heap (issue 21, item 2).

Purpose  Why refsolver's wedges grow as a carpet, then a cap: how far a particle runs before it
         stops, measured on one particle at a time with the model's own law, beside the
         rigid-body estimate.
         - drop: a 4 x 5 mm heptagon (one of the generator's, by seed) leaves height H at
           0.2 m/s downwards, as from the wedge's source, onto the bare base: its first
           restitution e (vertical speed after the first contact over before), how many times it
           leaves the base, its run-out |x| and its turns when it has come to rest;
         - roll: the same heptagon at rest on the base, set rolling at V (v_x = V,
           omega = -V / y_centre): its run-out, its turns, and the rolling energy (kinetic plus
           potential above the resting height) it keeps from one corner to the next (median
           over the corners it passes), against the rigid rimless wheel's (I + m R^2 cos a) /
           (I + m R^2), squared (a = 2 pi / 7; plastic corner strikes, no slip), which also
           gives how many corners it passes before it can no longer vault the next one;
         - flank: heptagons dropped one at a time from H above the apex of a settled lattice
           heap (30 degree flanks, bench/lattice.py), each until all is at rest: how far down
           the flank it stops, over the flank's length.
         - roll-Y (``--moduli``): the roll at 0.3 m/s against the modulus Y instead (with
           Y_t = 2/7 Y), to see whether stiffer contacts approach the rigid corner strike.
Run      .venv/bin/python bench/lone_particle.py [--seeds 5] [--out docs]
         .venv/bin/python bench/lone_particle.py --seeds 3 --moduli 1e6 1e7 1e8
Writes   OUT/data/lone_particle.csv (every case; with --moduli OUT/data/lone_particle_moduli.csv);
         prints Markdown tables (a few minutes).
"""
from __future__ import annotations

import argparse
import csv
import math
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(Path(__file__).resolve().parent))
sys.path.insert(0, str(ROOT))

from polycontact.numba_setup import set_threads  # noqa: E402
from heapcore.particles import generate  # noqa: E402
from refsolver.simulation import Material, Simulation, stable_dt  # noqa: E402

SPEC = "4x5"
INTEGRATOR = "leapfrog"
REST_SPEED = 1e-3  # m/s (and omega times the circumradius): at rest
CORNER_ANGLE = 2.0 * math.pi / 7.0


def _lone(seed: int, gamma_n: float, mu_base: float | None, Y: float = 1e7):
    parts = generate(SPEC, 1, seed)
    m = Material(gamma_n=gamma_n, mu_base=mu_base, Y=Y)
    dt = stable_dt(float(parts.mass(m.rho2d)[0]), m.Y, INTEGRATOR)
    return parts, Simulation(parts, m, dt, skin=0.3 * parts.mean_diameter, integrator=INTEGRATOR)


def _at_rest(sim, r) -> bool:
    v = sim.velocities()[0]
    return math.hypot(v[0], v[1]) < REST_SPEED and abs(v[2]) * r < REST_SPEED


def _run_until_rest(sim, r, t_max, every=10, on_sample=None):
    """Advance in pieces of ``every`` steps (a callable: of the samples so far) until at rest on
    the base for 0.02 s (or t_max)."""
    still_since = None
    while sim.time < t_max:
        sim.run(every() if callable(every) else every)
        touching = len(sim.base_contacts()[0]) > 0
        if on_sample is not None:
            on_sample(sim, touching)
        if touching and _at_rest(sim, r):
            still_since = sim.time if still_since is None else still_since
            if sim.time - still_since > 0.02:
                return True
        else:
            still_since = None
    return False


def drop(seed: int, height: float, gamma_n: float, mu_base: float | None, t_max: float = 4.0) -> dict:
    parts, sim = _lone(seed, gamma_n, mu_base)
    r = float(parts.circumradius[0])
    sim.activate(0.0, height, float(parts.theta0[0]), 0.0, -0.2, 0.0, 0.0)
    st = {"was": False, "vy_in": None, "e": np.nan, "leaves": 0}

    def sample(s, touching):
        vy = s.velocities()[0, 1]
        if touching and not st["was"] and st["vy_in"] is None:
            st["vy_in"] = st["vy_prev"]
        if st["was"] and not touching:
            st["leaves"] += 1
            if st["leaves"] == 1:
                st["e"] = -vy / st["vy_in"]
        st["was"], st["vy_prev"] = touching, vy

    st["vy_prev"] = -0.2
    rested = _run_until_rest(sim, r, t_max, every=lambda: 4 if st["leaves"] == 0 else 40, on_sample=sample)
    x, _, th = sim.positions()[0]
    return {"case": "drop", "seed": seed, "drop_height_m": height, "gamma_n": gamma_n,
            "mu_base": 0.6 if mu_base is None else mu_base, "e_first": st["e"], "times_off_the_base": st["leaves"],
            "run_out_m": abs(float(x)), "turns": abs(float(th) - float(parts.theta0[0])) / (2 * math.pi),
            "at_rest": rested, "time_s": sim.time}


def rigid_wheel(parts, rho2d: float, speed: float) -> dict:
    """The rimless-wheel estimate for a heptagon of this mass, inertia and circumradius, set
    rolling at ``speed``: energy kept per corner strike, corners passed, turns and run-out."""
    m, inertia, R = float(parts.mass(rho2d)[0]), float(parts.inertia(rho2d)[0]), float(parts.circumradius[0])
    keep = ((inertia + m * R * R * math.cos(CORNER_ANGLE)) / (inertia + m * R * R)) ** 2
    e0 = 0.5 * m * speed ** 2 + 0.5 * inertia * (speed / R) ** 2
    vault = m * 9.81 * R * (1.0 - math.cos(CORNER_ANGLE / 2.0))
    corners = max(0, math.ceil(math.log(vault / e0) / math.log(keep))) if e0 > vault else 0
    return {"rigid_energy_kept_per_corner": keep, "rigid_corners": corners, "rigid_turns": corners / 7.0,
            "rigid_run_out_m": corners * 2.0 * R * math.sin(CORNER_ANGLE / 2.0)}


def roll(seed: int, speed: float, gamma_n: float, mu_base: float | None, t_max: float = 4.0,
         Y: float = 1e7) -> dict:
    parts, sim = _lone(seed, gamma_n, mu_base, Y)
    r = float(parts.circumradius[0])
    low = float((parts.vertices[0] @ np.array([math.sin(parts.theta0[0]), math.cos(parts.theta0[0])])).min())
    sim.activate(0.0, -low + 1e-5, float(parts.theta0[0]), 0.0, 0.0, 0.0, 0.0)
    _run_until_rest(sim, r, 1.0)
    s = sim.state
    y_c = float(sim.positions()[0, 1])
    x0, th0 = float(sim.positions()[0, 0]), float(sim.positions()[0, 2])
    s.motion[1, 0] = (speed * sim.dt, 0.0, -speed / y_c * sim.dt)  # dt v: rolling to +x
    m, inertia = float(s.mass[0]), float(s.inertia[0])
    e0 = 0.5 * m * speed ** 2 + 0.5 * inertia * (speed / y_c) ** 2
    s.energy_in += e0  # the push, for the blow-up guard
    g = sim.material.g
    track = {"k": 0, "e": [], "t_last": sim.time, "t0": sim.time}

    def sample(sim_, touching):  # the rolling energy E - E_rest at each corner passed
        k = int(abs(float(sim_.positions()[0, 2]) - th0) // CORNER_ANGLE)
        if k > track["k"]:
            track["e"].append(float(sim_.kinetic_energy()[0]) + m * g * (float(sim_.positions()[0, 1]) - y_c))
            track["k"], track["t_last"] = k, sim_.time

    rested = _run_until_rest(sim, r, t_max, every=20, on_sample=sample)
    x, _, th = sim.positions()[0]
    e = np.array(track["e"])
    ok = e > 0.0
    # geometric mean over the corners passed while it had energy to vault them
    kept = float((e[ok][-1] / e[ok][0]) ** (1.0 / (ok.sum() - 1))) if ok.sum() >= 3 else np.nan
    return {"case": "roll", "seed": seed, "speed_m_s": speed, "gamma_n": gamma_n, "Y_N_m": Y,
            "mu_base": 0.6 if mu_base is None else mu_base, "run_out_m": float(x) - x0,
            "turns": abs(float(th) - th0) / (2 * math.pi), "corners": track["k"],
            "energy_kept_per_corner": kept, "at_rest": rested, "rolling_time_s": track["t_last"] - track["t0"],
            "landings_that_lost_energy": int(np.sum(e[1:] < 0.99 * e[:-1])) if len(e) > 1 else 0,
            **rigid_wheel(parts, sim.material.rho2d, speed)}


def flank(n_heap: int, drops: int, height: float, gamma_n: float, seed: int = 1) -> list[dict]:
    """Heptagons dropped one at a time onto the apex of a settled lattice heap of 4 x 5 mm."""
    from lattice import triangle_sites
    parts = generate(SPEC, n_heap + drops, seed)
    m = Material(gamma_n=gamma_n)
    dt = stable_dt(float(parts.mass(m.rho2d).min()), m.Y, INTEGRATOR)
    sim = Simulation(parts, m, dt, skin=0.3 * parts.mean_diameter, integrator=INTEGRATOR)
    sites = triangle_sites(n_heap, 2.05 * float(parts.circumradius.max()), 30.0)
    for k, (x, y) in enumerate(sites):
        sim.activate(float(x), float(y), float(parts.theta0[k]), 0.0, 0.0, 0.0, 0.0)
    sim.run(round(0.3 / dt))
    pos = sim.positions()
    foot = float(np.max(np.abs(pos[:, 0])))
    top = float(pos[:, 1].max())
    rows = []
    for d in range(drops):
        k = sim.n_active
        sim.activate(0.0, top + height, float(parts.theta0[k]), 0.0, -0.2, 0.0, 0.0)
        t_end = sim.time + 3.0
        while sim.time < t_end:
            sim.run(round(0.01 / dt))
            v = sim.velocities()
            if np.max(np.hypot(v[:, 0], v[:, 1])) < 5 * REST_SPEED:
                break
        x, y, _ = sim.positions()[k]
        rows.append({"case": "flank", "seed": seed, "drop_height_m": height, "gamma_n": gamma_n, "drop": d,
                     "run_out_m": abs(float(x)), "run_out_over_flank": abs(float(x)) / foot,
                     "height_over_apex": float(y) / top, "time_s": sim.time})
    return rows


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--seeds", type=int, default=5)
    ap.add_argument("--out", type=Path, default=ROOT / "docs")
    ap.add_argument("--flank-n", type=int, default=300)
    ap.add_argument("--flank-drops", type=int, default=8)
    ap.add_argument("--moduli", type=float, nargs="+", help="only the roll at 0.3 m/s against Y (N/m)")
    a = ap.parse_args()
    set_threads(1)
    seeds = range(1, a.seeds + 1)
    if a.moduli:
        return _moduli(a, seeds)
    rows = []
    for h in (0.05, 0.10, 0.20, 0.40):
        for g in (0.5, 2.0, 4.0):
            for mb in (None, 1.0):
                rows += [drop(s, h, g, mb) for s in seeds]
                print(f"drop H {h} gamma_n {g} mu_base {mb}: done", file=sys.stderr, flush=True)
    for v in (0.3, 1.0):
        for g in (0.5, 2.0, 4.0):
            for mb in (None, 0.3, 1.0):
                rows += [roll(s, v, g, mb) for s in seeds]
                print(f"roll V {v} gamma_n {g} mu_base {mb}: done", file=sys.stderr, flush=True)
    for h in (0.05, 0.40):
        for g in (0.5, 4.0):
            rows += flank(a.flank_n, a.flank_drops, h, g)
            print(f"flank H {h} gamma_n {g}: done", file=sys.stderr, flush=True)
    (a.out / "data").mkdir(parents=True, exist_ok=True)
    cols = sorted({c for r in rows for c in r}, key=lambda c: (c not in ("case", "seed"), c))
    with open(a.out / "data" / "lone_particle.csv", "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=cols)
        w.writeheader()
        w.writerows(rows)
    print(tables(rows))


def _moduli(a, seeds):
    rows = [roll(s, 0.3, g, None, t_max=2.0, Y=Y) for Y in a.moduli for g in (0.5, 4.0) for s in seeds]
    (a.out / "data").mkdir(parents=True, exist_ok=True)
    with open(a.out / "data" / "lone_particle_moduli.csv", "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    print("| Y [N/m] | gamma_n | run-out [cm] | turns | energy kept per corner | rigid: kept |")
    print("|---|---|---|---|---|---|")
    for Y in a.moduli:
        for g in (0.5, 4.0):
            part = [r for r in rows if r["Y_N_m"] == Y and r["gamma_n"] == g]
            print(f"| {Y:g} | {g:g} | {_ms(100 * r['run_out_m'] for r in part)} | {_ms(r['turns'] for r in part)} | "
                  f"{_ms((r['energy_kept_per_corner'] for r in part), '%.3f')} | "
                  f"{part[0]['rigid_energy_kept_per_corner']:.3f} |")


def _ms(values, fmt="%.2f"):
    v = np.asarray([x for x in values if np.isfinite(x)], float)
    if len(v) == 0:
        return "-"
    se = v.std(ddof=1) / math.sqrt(len(v)) if len(v) > 1 else float("nan")
    return (fmt % v.mean()) + ("" if not np.isfinite(se) else f" ± {fmt % se}")


def tables(rows) -> str:
    out = ["| drop H [m] | gamma_n | base mu | e (first) | times off the base | run-out [cm] | turns | at rest |",
           "|---|---|---|---|---|---|---|---|"]
    key = lambda r: (r["drop_height_m"], r["gamma_n"], r["mu_base"])  # noqa: E731
    for k in sorted({key(r) for r in rows if r["case"] == "drop"}):
        g = [r for r in rows if r["case"] == "drop" and key(r) == k]
        out.append(f"| {k[0]:g} | {k[1]:g} | {k[2]:g} | {_ms(r['e_first'] for r in g)} | "
                   f"{_ms((r['times_off_the_base'] for r in g), '%.1f')} | {_ms(100 * r['run_out_m'] for r in g)} | "
                   f"{_ms(r['turns'] for r in g)} | {sum(r['at_rest'] for r in g)}/{len(g)} |")
    out += ["", "| V [m/s] | gamma_n | base mu | run-out [cm] | turns | corners with a loss | energy kept per corner "
            "| rigid: kept | rigid: turns | rigid: run-out [cm] |", "|---|---|---|---|---|---|---|---|---|---|"]
    key = lambda r: (r["speed_m_s"], r["gamma_n"], r["mu_base"])  # noqa: E731
    for k in sorted({key(r) for r in rows if r["case"] == "roll"}):
        g = [r for r in rows if r["case"] == "roll" and key(r) == k]
        out.append(f"| {k[0]:g} | {k[1]:g} | {k[2]:g} | {_ms(100 * r['run_out_m'] for r in g)} | "
                   f"{_ms(r['turns'] for r in g)} | {_ms((r['landings_that_lost_energy'] for r in g), '%.1f')} | "
                   f"{_ms((r['energy_kept_per_corner'] for r in g), '%.3f')} | "
                   f"{_ms((r['rigid_energy_kept_per_corner'] for r in g), '%.3f')} | "
                   f"{_ms(r['rigid_turns'] for r in g)} | {_ms(100 * r['rigid_run_out_m'] for r in g)} |")
    out += ["", "| drop H above the apex [m] | gamma_n | drops | run-out over the flank's length | "
            "final height over the apex's |", "|---|---|---|---|---|"]
    key = lambda r: (r["drop_height_m"], r["gamma_n"])  # noqa: E731
    for k in sorted({key(r) for r in rows if r["case"] == "flank"}):
        g = [r for r in rows if r["case"] == "flank" and key(r) == k]
        out.append(f"| {k[0]:g} | {k[1]:g} | {len(g)} | {_ms(r['run_out_over_flank'] for r in g)} | "
                   f"{_ms(r['height_over_apex'] for r in g)} |")
    return "\n".join(out)


if __name__ == "__main__":
    main()
