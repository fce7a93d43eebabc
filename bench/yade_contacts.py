"""YADE's two contact engines on the same small heaps: polygon2d (refsolver's kernels in YADE's
loop) against cgal (YADE's polyhedra geometry), the check of issue 22.

Purpose  For each N and seed, the layered heap of yade_scripts/heap.py (4 x 4-5.5 mm prisms,
         the script's small-heap defaults) built twice, with --contact polygon2d and with
         --contact cgal, both at the overlap's centroid (cgal's only force point). Reads each
         run directory: the base-force sum over the weight, the height, the angle of repose, the
         wall time and the cost per particle-step. Runs already complete are read, not rebuilt
         (resumable; Ctrl-C stops between heaps); the CSV's rows of heaps not at hand are kept.
Run      .venv/bin/python bench/yade_contacts.py [--n 30 60 150] [--seeds 1 2 3] [--out runs/yade-contacts]
         [--read-only]   (tabulate what is built)
Prints   a Markdown table per heap and one of the means, for docs/yade.md; writes
         docs/data/yade_contacts.csv.
"""
from __future__ import annotations

import argparse
import csv
import json
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
from heapcore.contract import read_run  # noqa: E402
from postprocess.summary import measure  # noqa: E402

CONTACTS = ("polygon2d", "cgal")


def build(out: Path, n: int, seed: int, contact: str) -> float | None:
    """Build one heap unless it is there complete; the wall time of the build (s) if built."""
    meta = out / "run.json"
    if meta.exists() and json.loads(meta.read_text()).get("status") == "complete":
        return None
    t = time.perf_counter()
    r = subprocess.run([str(ROOT / "tools" / "yade-repeatable"), "-n", "-x", "yade_scripts/heap.py",
                        "--n", str(n), "--seed", str(seed), "--contact", contact, "--force-point", "centroid",
                        "--quiet", "--overwrite", "--out", str(out)], cwd=ROOT, capture_output=True, text=True)
    if r.returncode != 0:
        print(f"yade_contacts: {out.name}: heap.py exited {r.returncode}: "
              f"{(r.stdout + r.stderr).strip().splitlines()[-1:]}", file=sys.stderr)
    return time.perf_counter() - t


def row(out: Path, n: int, seed: int, contact: str) -> dict:
    run = read_run(out)
    m = measure(run, fewer_if_needed=True)
    meta = run.meta
    perf = meta.get("performance", {})
    return {"contact": contact, "n": n, "seed": seed, "status": meta["status"],
            "balance": m.balance.ratio, "height_mm": 1e3 * m.surface.height,
            "angle_deg": m.repose.mean_deg, "wall_s": meta.get("wall_time_s", float("nan")),
            "steps": meta["steps"], "us_per_particle_step": perf.get("us_per_particle_step", float("nan"))}


def carried(path, rows) -> list[dict]:
    """The rows of the CSV at path (built on earlier machines, or before) whose heaps this call
    did not read: kept, so that the table grows heap by heap."""
    if not Path(path).is_file():
        return []
    have = {(r["contact"], r["n"], r["seed"]) for r in rows}
    out = []
    with open(path, newline="") as f:
        for r in csv.DictReader(f):
            r = {k: (v if k in ("contact", "status") else int(v) if k in ("n", "seed", "steps") else float(v))
                 for k, v in r.items()}
            if (r["contact"], r["n"], r["seed"]) not in have:
                out.append(r)
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, nargs="+", default=[30, 60, 150])
    ap.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3])
    ap.add_argument("--contacts", nargs="+", default=list(CONTACTS), choices=CONTACTS)
    ap.add_argument("--out", default=str(ROOT / "runs" / "yade-contacts"))
    ap.add_argument("--csv", default=str(ROOT / "docs" / "data" / "yade_contacts.csv"))
    ap.add_argument("--read-only", action="store_true", help="tabulate the heaps already built, build none")
    a = ap.parse_args()
    plan = [(n, s, c) for n in a.n for s in a.seeds for c in a.contacts]
    rows = []
    for k, (n, seed, contact) in enumerate(plan):
        out = Path(a.out) / f"{contact}-{n}-seed-{seed}"
        if not a.read_only:
            print(f"[{k + 1}/{len(plan)}] {out.name}", file=sys.stderr, flush=True)
            build(out, n, seed, contact)
        if (out / "run.json").exists():
            rows.append(row(out, n, seed, contact))
    rows = carried(a.csv, rows) + rows
    rows.sort(key=lambda r: (r["n"], CONTACTS.index(r["contact"]), r["seed"]))
    cols = list(rows[0]) if rows else []
    Path(a.csv).parent.mkdir(parents=True, exist_ok=True)
    with open(a.csv, "w", newline="") as f:
        w = csv.DictWriter(f, cols)
        w.writeheader()
        w.writerows(rows)
    print("| contact | N | seed | status | base force / weight | height (mm) | angle (deg) | wall (s) | us per particle-step |")
    print("|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        print(f"| {r['contact']} | {r['n']} | {r['seed']} | {r['status']} | {r['balance']:.5f} | "
              f"{r['height_mm']:.2f} | {r['angle_deg']:.1f} | {r['wall_s']:.0f} | {r['us_per_particle_step']:.3g} |")
    print()
    print("| contact | N | heaps | base force / weight, worst | height (mm), mean ± sd | angle (deg), mean ± sd | us per particle-step, mean |")
    print("|---|---|---|---|---|---|---|")
    for n in a.n:
        for c in a.contacts:
            rs = [r for r in rows if r["n"] == n and r["contact"] == c and r["status"] == "complete"]
            if not rs:
                continue
            h, ang = np.array([r["height_mm"] for r in rs]), np.array([r["angle_deg"] for r in rs])
            worst = max((r["balance"] for r in rs), key=lambda b: abs(b - 1.0))
            sd = (lambda v: float(np.std(v, ddof=1)) if len(v) > 1 else float("nan"))
            print(f"| {c} | {n} | {len(rs)} | {worst:.5f} | {h.mean():.2f} ± {sd(h):.2f} | "
                  f"{ang.mean():.1f} ± {sd(ang):.1f} | {np.mean([r['us_per_particle_step'] for r in rs]):.3g} |")


if __name__ == "__main__":
    main()
