"""Which dips would each committed ensemble have found? (issue 43, item 2)

Purpose  For every configuration of every committed study in docs/data/ with two seeds or more
         (a heap kind measured twice is taken from the first study that holds it), known-answer
         ensembles made from its own data (postprocess.dip_power): its mean profile times a
         gaussian centre dip of true depth d and half-maximum width w (0.1, 0.25, 0.5 R), read
         through its own seeds' bins, with its own seeds' covariance as scatter and its own number
         of seeds; found when the paired test (postprocess.dip_bound) puts the centre below the
         shoulder at one-sided 95 %. Depths 0-0.9 in steps of 0.02, 1000 ensembles each.
Run      .venv/bin/python bench/dip_power.py [--ensembles 1000] [--out docs/data/dip_power.csv]
Prints   a Markdown table: per configuration, its seeds, the innermost bin's width (R), the
         false-alarm rate (depth 0), p(0)/max from the bins as a dip-free heap with its scatter
         reads it (on the grid) beside its own heaps' mean, and, per width, the smallest true depth found with 80 % and
         with 95 % power ("-" when none up to 0.9). Writes it as CSV and beside it as .md.
"""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
from heapcore.atomic import write_text  # noqa: E402
from postprocess.dip_power import POWERS, WIDTHS, DipPower  # noqa: E402
from postprocess.study import read_study_table, seed_curves  # noqa: E402

GRID = np.round(np.arange(0.0, 1.201, 0.05), 4)
ARCHIVED = {"paper-rule-dt"}  # superseded (docs/investigations/archive)


def kinds(data: Path):
    """(study, configuration, key, its runs, its profiles) for every configuration of two seeds or more,
    each configuration key once."""
    seen = set()
    for study in sorted(p.parent for p in data.glob("*/profiles.csv")):
        if study.name in ARCHIVED:
            continue
        runs, profiles = read_study_table(study / "runs.csv"), read_study_table(study / "profiles.csv")
        for label, g in runs.groupby("configuration", sort=False):
            key = g["key"].iloc[0]
            if len(g) < 2 or key in seen:
                continue
            seen.add(key)
            yield study.name, label, key, g, profiles[profiles["configuration"] == label]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--ensembles", type=int, default=1000)
    ap.add_argument("--out", default=str(ROOT / "docs/data/dip_power.csv"))
    ap.add_argument("--data", default=str(ROOT / "docs/data"))
    args = ap.parse_args(argv)
    rows, t0 = [], time.time()
    for study, label, key, runs, prof in kinds(Path(args.data)):
        curves = seed_curves(prof, GRID)[label]
        bins = [r.sort_values("x_over_R")["x_over_R"].to_numpy(float) for _, r in prof.groupby("seed", sort=False)]
        power = DipPower(ensembles=args.ensembles).compute(curves, bins, GRID)
        row = {"study": study, "configuration": label, "key": key, "seeds": len(bins),
               "first_bin_width_R": float(np.mean([2.0 * b[0] for b in bins])),
               "false_alarm": power.false_alarm, "p0_over_max_dip_free": power.dip_free_p0_over_max,
               "p0_over_max_bins": float(runs["p0_over_max_bins"].mean())}
        for w in WIDTHS:
            for p in POWERS:
                row[f"depth_w{w:g}_p{round(100 * p)}"] = power.smallest[w][p]
        rows.append(row)
        print(f"# {study}: {label} ({time.time() - t0:.0f} s)", file=sys.stderr)
    table = pd.DataFrame(rows)
    out = Path(args.out)
    write_text(out, table.to_csv(index=False, float_format="%.4g"))
    text = format_table(table)
    write_text(out.with_suffix(".md"), text + "\n")
    print(text)
    print(f"\n{len(table)} configurations, {args.ensembles} ensembles a point, {time.time() - t0:.0f} s", file=sys.stderr)
    return 0


def format_table(table: pd.DataFrame) -> str:
    head = ("| study | configuration | seeds | innermost bin [R] | false alarms | p(0)/max (bins), dip-free / its heaps | "
            + " | ".join(f"w {w:g} R: 80 % / 95 %" for w in WIDTHS) + " |")
    lines = [head, "|" + "---|" * (6 + len(WIDTHS))]
    depth = lambda v: "-" if not np.isfinite(v) else f"{100 * v:.0f} %"  # noqa: E731
    for r in table.to_dict("records"):
        cells = [f"{depth(r[f'depth_w{w:g}_p80'])} / {depth(r[f'depth_w{w:g}_p95'])}" for w in WIDTHS]
        lines.append(f"| {r['study']} | {r['configuration']} | {r['seeds']} | {r['first_bin_width_R']:.2f} "
                     f"| {100 * r['false_alarm']:.1f} % | {r['p0_over_max_dip_free']:.3f} / {r['p0_over_max_bins']:.3f} | "
                     + " | ".join(cells) + " |")
    return "\n".join(lines)


if __name__ == "__main__":
    sys.exit(main())
