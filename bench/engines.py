"""Cross-engine benchmark: wall time per particle-step and per contact-step, and its growth with N.

Purpose  Issue 7. For each N the same heap in every engine, then a fixed number of steps timed:
         - polygons (refsolver, YADE): N heptagons of the shared generator (--spec, --seed) laid
           on the hexagonal lattice of bench/lattice.py and settled --settle s by refsolver; each
           polygon engine starts from those settled positions at rest, settles --resettle s
           more, then times its steps;
         - spheres (LIGGGHTS): one per heptagon, of its area and mass, on the same lattice
           (spacing 1.01 largest diameters) in the slab of heap.in, settled --settle s.
         YADE twice: with its polygon2d contact engine (refsolver's kernels in YADE's loop) and
         with the cgal one (YADE's polyhedra geometry).
         One thread and two: numba threads (refsolver, YADE's polygon2d), MPI ranks (LIGGGHTS),
         yade -j2 with cgal (refused by CGAL's SIGFPE on worker threads, docs/yade.md: reported,
         not run). Engines run one
         after the other, alternating within each repeat, so drift affects all alike; the best
         of --repeat is kept. A YADE point is skipped when its projected time exceeds --budget.
Run      .venv/bin/python bench/engines.py [--n 200 1000 4000] [--repeat 2] [--out docs]
         make bench
Writes   OUT/data/engines_bench.csv (every timing), OUT/img/engines_cost.png (log-log plot),
         the Markdown tables between the engines-bench markers of OUT/performance.md; prints them.
"""
from __future__ import annotations

import argparse
import csv
import json
import math
import os
import platform
import re
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "bench"))
from lattice import triangle_sites  # noqa: E402

TARGET_S = 3.0  # wall seconds a timed run should last
GUESS_US = {"refsolver-gear": 1.0, "refsolver-leapfrog": 0.5, "liggghts": 1.0, "yade": 8.0,
            "yade-cgal": 250.0}  # first guess, us per particle-step
LIGGGHTS_DT = 2e-5  # s, heap.in's time step
POLYGON_DT = 2.3e-5  # s, about the time-step rule for 4 x 4-5.5 mm heptagons (for projections only)
PAPER_HEAP = 2600  # particles of the paper's Table 3, first row


def paper_heap_particle_steps(dt: float) -> float:
    """Particle-steps of a complete wedge heap of PAPER_HEAP at the paper's defaults (RunConfig):
    the release at release_rate (the particles in play grow linearly), the fall of the last one
    from drop_height, all of settle_max_time and the averaging window, at time step dt (s)."""
    from heapcore.config import RunConfig
    c = RunConfig()
    fall = math.sqrt(2 * c.drop_height / c.g)
    return (0.5 * PAPER_HEAP / c.release_rate + fall + c.settle_max_time + c.average_time) / dt * PAPER_HEAP
MARK = ("<!-- engines-bench:start -->", "<!-- engines-bench:end -->")


# ---- one timing per engine ------------------------------------------------------------------
def _steps(engine, n, us):
    return max(10, int(TARGET_S / (n * us * 1e-6)))


def _polygon_heap(n, a, work: Path) -> Path:
    """Settled positions of the polygon heap (x, y, theta), built once by refsolver."""
    path = work / f"polygons-{n}.npz"
    if not path.exists():
        r = subprocess.run([sys.executable, __file__, "--worker", "settle", "--n", str(n), "--spec", a.spec,
                            "--seed", str(a.seed), "--settle", str(a.settle), "--heap", str(path)],
                           capture_output=True, text=True)
        if r.returncode != 0:
            raise RuntimeError(f"refsolver could not settle the heap of {n}: {r.stderr.strip()[-300:]}")
    return path


def _sphere_data(n, a, work: Path) -> tuple[Path, float, float]:
    """LIGGGHTS data file of the sphere heap; returns it, the slab depth and the largest diameter (m)."""
    from heapcore.particles import generate
    parts = generate(a.spec, n, a.seed)
    d = 2.0 * np.sqrt(parts.area / np.pi)
    rho3d = 3.0 * 5000.0 / (2.0 * d)  # mass rho2d A in a sphere of diameter d: 3 rho2d / (4 r)
    gap = 1.1 * d.max()
    sites = triangle_sites(n, 1.01 * d.max())
    half = float(np.abs(sites[:, 0]).max()) + d.max()
    path = work / f"spheres-{n}.data"
    with open(path, "w") as fh:
        fh.write(f"heapdip bench: {n} spheres of the heptagons' areas ({a.spec}, seed {a.seed})\n\n"
                 f"{n} atoms\n3 atom types\n\n{-half:.6g} {half:.6g} xlo xhi\n-0.001 {gap + 0.001:.6g} ylo yhi\n"
                 f"-0.005 {sites[:, 1].max() + 0.05:.6g} zlo zhi\n\nAtoms\n\n")
        for k, (x, z) in enumerate(sites):
            fh.write(f"{k + 1} 1 {d[k]:.9g} {rho3d[k]:.9g} {x:.9g} {0.5 * gap:.9g} {z:.9g}\n")
    return path, gap, float(d.max())


def time_refsolver(integrator):
    """The timer of refsolver with one of its integrators, each at its default time step."""
    def timer(n, threads, a, work, guess):
        steps = _steps("refsolver", n, guess)
        r = subprocess.run([sys.executable, __file__, "--worker", "refsolver", "--heap", str(_polygon_heap(n, a, work)),
                            "--threads", str(threads), "--steps", str(steps), "--resettle", str(a.resettle),
                            "--integrator", integrator], capture_output=True, text=True)
        return _record(r, f"refsolver-{integrator}")
    return timer


def time_yade(contact):
    """The timer of YADE with one of its contact engines (yade_scripts/yade_engine.CONTACTS)."""
    engine = "yade" if contact == "polygon2d" else f"yade-{contact}"

    def timer(n, threads, a, work, guess):
        steps = _steps(engine, n, guess)
        r = subprocess.run([str(ROOT / "tools" / "yade-repeatable"), f"-j{threads}", "-n", "-x",
                            "yade_scripts/bench_steps.py", "--heap", str(_polygon_heap(n, a, work)),
                            "--steps", str(steps), "--resettle", str(a.resettle), "--contact", contact],
                           cwd=ROOT, capture_output=True, text=True)
        return {**_record(r, engine), "engine": engine}  # the worker names YADE alone
    return timer


def time_liggghts(n, ranks, a, work, guess):
    data, gap, dmax = _sphere_data(n, a, work)
    steps = _steps("liggghts", n, guess)
    exe = shutil.which("liggghts") or shutil.which("lmp")
    cmd = [exe, "-in", str(ROOT / "liggghts_inputs" / "bench_lattice.in"), "-var", "data", str(data),
           "-var", "gap", f"{gap:.9g}", "-var", "dmax", f"{dmax:.9g}", "-var", "dt", str(LIGGGHTS_DT),
           "-var", "settle_steps", str(round(a.settle / LIGGGHTS_DT)), "-var", "steps", str(steps),
           "-log", str(work / f"liggghts-{n}-{ranks}.log")]
    if ranks > 1:
        cmd = ["mpirun", "--allow-run-as-root", "--oversubscribe", "-np", str(ranks), *cmd]
    r = subprocess.run(["stdbuf", "-o0", *cmd], cwd=work, capture_output=True, text=True)
    loops = re.findall(r"Loop time of ([0-9.eE+-]+) on (\d+) procs for (\d+) steps with (\d+) atoms", r.stdout)
    last = [ln for ln in r.stdout.splitlines() if ln.startswith("HEAPDIP-BENCH contacts")]
    if r.returncode != 0 or len(loops) < 2 or not last:
        raise RuntimeError(f"LIGGGHTS: {(r.stdout + r.stderr).strip()[-300:]}")
    wall, procs, done, atoms = loops[-1]
    if int(atoms) != n:
        raise RuntimeError(f"LIGGGHTS lost spheres: {atoms} of {n} left")
    pairs, based = (float(v) for v in last[-1].split()[2:4])
    return {"engine": "liggghts", "n": n, "threads": int(procs), "steps": int(done), "wall_s": float(wall),
            "dt_s": LIGGGHTS_DT, "contacts": int(round(pairs + based))}


def _record(r, engine):
    line = [ln for ln in r.stdout.splitlines() if ln.startswith("HEAPDIP-BENCH ")]
    if r.returncode != 0 or not line:
        raise RuntimeError(f"{engine}: {(r.stdout + r.stderr).strip()[-300:]}")
    return json.loads(line[-1][len("HEAPDIP-BENCH "):])


TIMERS = {"refsolver-gear": time_refsolver("gear"), "refsolver-leapfrog": time_refsolver("leapfrog"),
          "liggghts": time_liggghts, "yade": time_yade("polygon2d"), "yade-cgal": time_yade("cgal")}


# ---- workers (run in their own process) -------------------------------------------------------
def worker_settle(a):
    """Lay the polygon heap on the lattice, settle it with refsolver, save x, y, theta."""
    from heapcore.particles import generate
    from refsolver.simulation import Material, Simulation, stable_dt
    n = a.n[0]
    parts = generate(a.spec, n, a.seed)
    sim = Simulation(parts, Material(force_point=1), stable_dt(parts.mass(5000.0).min(), 1e7),
                     skin=0.3 * parts.mean_diameter)
    for k, (x, y) in enumerate(triangle_sites(n, 2.05 * float(parts.circumradius.max()))):
        sim.activate(float(x), float(y), parts.theta0[k], 0.0, 0.0, 0.0, 0.0)
    sim.run(round(a.settle / sim.dt))
    pos = sim.positions()
    np.savez(a.heap, x=pos[:, 0], y=pos[:, 1], theta=pos[:, 2], n=n, spec=a.spec, seed=a.seed)


def polygon_sim_from(heap_file, integrator="gear"):
    """A refsolver Simulation holding the saved heap, at rest (the polygon engines' start), with
    the integrator at its default time step."""
    from heapcore.particles import generate
    from refsolver.simulation import Material, Simulation, stable_dt
    h = np.load(heap_file)
    parts = generate(str(h["spec"]), int(h["n"]), int(h["seed"]))
    sim = Simulation(parts, Material(force_point=1), stable_dt(parts.mass(5000.0).min(), 1e7, integrator),
                     skin=0.3 * parts.mean_diameter, integrator=integrator)
    for k in range(int(h["n"])):
        sim.activate(float(h["x"][k]), float(h["y"][k]), float(h["theta"][k]), 0.0, 0.0, 0.0, 0.0)
    return sim


def worker_refsolver(a):
    from polycontact.numba_setup import set_threads
    set_threads(a.threads)
    sim = polygon_sim_from(a.heap, a.integrator)
    sim.run(round(a.resettle / sim.dt))
    t = time.perf_counter()
    sim.run(a.steps)
    wall = time.perf_counter() - t
    contacts = len(sim.contacts()[0]) + len(sim.base_contacts()[0])
    print("HEAPDIP-BENCH " + json.dumps({"engine": f"refsolver-{a.integrator}", "n": sim.n_active, "steps": a.steps,
                                         "wall_s": wall, "dt_s": sim.dt, "contacts": contacts,
                                         "threads": a.threads}))


# ---- the whole benchmark ------------------------------------------------------------------------
def fit_slope(ns, costs):
    """Slope of log(cost) against log(N): 0 means a flat cost per particle-step."""
    if len(ns) < 2:
        return math.nan
    return float(np.polyfit(np.log(ns), np.log(costs), 1)[0])


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, nargs="+", default=[200, 1000, 4000])
    ap.add_argument("--engines", nargs="+", default=list(TIMERS), choices=list(TIMERS))
    ap.add_argument("--repeat", type=int, default=2)
    ap.add_argument("--spec", default="4x4-5.5")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--settle", type=float, default=0.1, help="s of settling on the lattice")
    ap.add_argument("--resettle", type=float, default=0.001, help="s of settling after loading, polygons")
    ap.add_argument("--budget", type=float, default=10.0, help="minutes a YADE point may take")
    ap.add_argument("--out", default=str(ROOT / "docs"))
    ap.add_argument("--from-csv", help="only redraw the tables and the plot from this CSV of an earlier run")
    ap.add_argument("--worker", choices=["settle", "refsolver"], help=argparse.SUPPRESS)
    ap.add_argument("--heap", help=argparse.SUPPRESS)
    ap.add_argument("--threads", type=int, default=1, help=argparse.SUPPRESS)
    ap.add_argument("--steps", type=int, default=100, help=argparse.SUPPRESS)
    ap.add_argument("--integrator", default="gear", help=argparse.SUPPRESS)
    a = ap.parse_args()
    if a.worker:
        {"settle": worker_settle, "refsolver": worker_refsolver}[a.worker](a)
        return 0

    out = Path(a.out)
    if a.from_csv:
        rows, skipped = read_csv(a.from_csv)
        print(write_results(rows, skipped, out, a))
        return 0
    work = Path(tempfile.mkdtemp(prefix="heapdip-bench-"))
    rows, skipped, guess = [], {}, dict(GUESS_US)
    t_start = time.perf_counter()
    plan = [(rep, n, e, th) for rep in range(a.repeat) for n in a.n for e in a.engines for th in (1, 2)]
    for done, (rep, n, engine, threads) in enumerate(plan):
        key = (engine, n, threads)
        if key in skipped:
            continue
        if engine == "yade-cgal" and threads > 1:
            skipped[key] = "yade -j2: CGAL dies with SIGFPE on OpenMP worker threads (docs/yade.md)"
            continue
        steps = _steps(engine, n, guess[engine]) + a.resettle / POLYGON_DT
        projected = n * steps * guess[engine] * 1e-6  # s
        if engine.startswith("yade") and projected > 60 * a.budget:
            skipped[key] = f"projected {projected / 60:.0f} min > budget {a.budget:g} min"
            continue
        elapsed = time.perf_counter() - t_start
        print(f"[{done + 1}/{len(plan)}] {engine} N={n} threads={threads} repeat {rep + 1} "
              f"({elapsed / 60:.1f} min so far)", file=sys.stderr, flush=True)
        try:
            rec = TIMERS[engine](n, threads, a, work, guess[engine])
        except RuntimeError as e:
            skipped[key] = " ".join(str(e).split())[:200]
            continue
        rec["us_per_particle_step"] = 1e6 * rec["wall_s"] / (rec["steps"] * rec["n"])
        rec["us_per_contact_step"] = 1e6 * rec["wall_s"] / (rec["steps"] * max(rec["contacts"], 1))
        rec["repeat"] = rep + 1
        guess[engine] = rec["us_per_particle_step"]  # roughly flat in N: the next point's steps
        rows.append(rec)
    shutil.rmtree(work, ignore_errors=True)
    tables = write_results(rows, skipped, out, a)
    print(tables)
    return 0


def best_rows(rows):
    """The fastest of the repeats for each (engine, N, threads)."""
    best = {}
    for r in rows:
        k = (r["engine"], r["n"], r["threads"])
        if k not in best or r["wall_s"] / r["steps"] < best[k]["wall_s"] / best[k]["steps"]:
            best[k] = r
    return best


COLUMNS = ["engine", "n", "threads", "repeat", "steps", "wall_s", "dt_s", "contacts",
           "us_per_particle_step", "us_per_contact_step", "not_run"]


def read_csv(path):
    """The rows and the points not run, as written by write_results."""
    rows, skipped = [], {}
    with open(path) as fh:
        for r in csv.DictReader(fh):
            if r["not_run"]:
                skipped[(r["engine"], int(r["n"]), int(r["threads"]))] = r["not_run"]
                continue
            rows.append({k: (r[k] if k == "engine" else int(r[k]) if k in ("n", "threads", "repeat", "steps",
                                                                              "contacts") else float(r[k]))
                         for k in COLUMNS if k != "not_run"})
    return rows, skipped


def write_results(rows, skipped, out: Path, a) -> str:
    (out / "data").mkdir(parents=True, exist_ok=True)
    (out / "img").mkdir(parents=True, exist_ok=True)
    with open(out / "data" / "engines_bench.csv", "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=COLUMNS, extrasaction="ignore")
        w.writeheader()
        w.writerows(rows)
        w.writerows({"engine": e, "n": n, "threads": th, "not_run": why} for (e, n, th), why in sorted(skipped.items()))
    best = best_rows(rows)
    lines = [f"Machine: {_cpu()}, {os.cpu_count()} cores, {platform.platform()}, "
             f"{time.strftime('%Y-%m-%d')}; `bench/engines.py --n {' '.join(map(str, a.n))} --repeat {a.repeat}` "
             f"(best of {a.repeat}).", "",
             "| engine | N | threads | contacts / particle | dt (s) | us per particle-step | "
             "us per contact-step | simulated s per wall s |", "|---|---|---|---|---|---|---|---|"]
    for (e, n, th), r in sorted(best.items()):
        lines.append(f"| {e} | {n} | {th} | {r['contacts'] / n:.2f} | {r['dt_s']:.3g} | "
                     f"{r['us_per_particle_step']:.3g} | {r['us_per_contact_step']:.3g} | "
                     f"{r['dt_s'] * r['steps'] / r['wall_s']:.3g} |")
    for (e, n, th), why in sorted(skipped.items()):
        lines.append(f"| {e} | {n} | {th} | not run: {why} | | | | |")
    lines += ["", "| engine | threads | slope of log(cost per particle-step) on log(N) | "
              f"cost at N = {PAPER_HEAP} (us per particle-step) | simulated s per wall s, {PAPER_HEAP} particles | "
              f"a complete wedge heap of {PAPER_HEAP} (projected wall time) |",
              "|---|---|---|---|---|---|"]
    for e in sorted({k[0] for k in best}, key=list(TIMERS).index):
        for th in (1, 2):
            pts = sorted((n, r) for (ee, n, t), r in best.items() if ee == e and t == th)
            if not pts:
                continue
            ns = [n for n, _ in pts]
            cost = [r["us_per_particle_step"] for _, r in pts]
            slope = fit_slope(ns, cost)
            at = float(np.exp(np.interp(math.log(PAPER_HEAP), np.log(ns), np.log(cost))))
            sim_rate = pts[0][1]["dt_s"] / (at * 1e-6 * PAPER_HEAP)
            heap_s = paper_heap_particle_steps(pts[0][1]["dt_s"]) * at * 1e-6
            lines.append(f"| {e} | {th} | {slope:.3f} | {at:.3g} | {sim_rate:.3g} | {_duration(heap_s)} |")
    plot(best, out / "img" / "engines_cost.png")
    text = "\n".join(lines) + "\n"
    perf = out / "performance.md"
    if perf.exists():
        doc = perf.read_text()
        if MARK[0] in doc and MARK[1] in doc:
            head, rest = doc.split(MARK[0], 1)
            _, tail = rest.split(MARK[1], 1)
            perf.write_text(head + MARK[0] + "\n" + text + "\n![cost per particle-step against N]"
                            "(img/engines_cost.png)\n" + MARK[1] + tail)
    return text


def _cpu() -> str:
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown CPU"


def _duration(seconds: float) -> str:
    if seconds < 3600:
        return f"{seconds / 60:.1f} min"
    if seconds < 2 * 86400:
        return f"{seconds / 3600:.1f} h"
    return f"{seconds / 86400:.1f} days"


def plot(best, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.ticker import NullFormatter, ScalarFormatter
    fig, ax = plt.subplots(figsize=(6, 4.2))
    style = {"refsolver-gear": ("o", "C0"), "refsolver-leapfrog": ("D", "C3"), "liggghts": ("s", "C1"),
             "yade": ("^", "C2"), "yade-cgal": ("v", "C4")}
    for e in sorted({k[0] for k in best}, key=list(TIMERS).index):
        marker, colour = style[e]
        for th in (1, 2):
            pts = sorted((n, r["us_per_particle_step"]) for (ee, n, t), r in best.items() if ee == e and t == th)
            if pts:
                ax.plot(*zip(*pts), marker=marker, color=colour, linestyle="-" if th == 1 else "--",
                        fillstyle="full" if th == 1 else "none",
                        label=f"{e}, {th} {'rank' if e == 'liggghts' else 'thread'}{'s' if th > 1 else ''}")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ns = sorted({k[1] for k in best})
    ax.set_xticks(ns)
    ax.xaxis.set_major_formatter(ScalarFormatter())
    ax.xaxis.set_minor_formatter(NullFormatter())
    ax.set_xlabel("N (particles)")
    ax.set_ylabel("wall time per particle-step (us)")
    ax.set_title("Cost per particle-step on a settled heap")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


if __name__ == "__main__":
    sys.exit(main())
