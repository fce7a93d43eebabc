"""The centroid test of issue 33, read by the rule fixed before its heaps were in.

Rule (docs/investigations/author-law.md, "How it is read", written 2026-12-23): only seeds 4-8
test the lead, since seeds 1-3 made it. Per heap, the innermost bin of the base pressure over the
next (``centre_next_centre`` in a study's runs.csv), pooled over the two centroid kinds (the
2-5.5 x 2-5.5 and 4 x 4-5.5 wedges), is set against the chord's middle on the same two kinds
(docs/data/author-law, five seeds each). The lead stands if the new mean lies more than two
standard errors of the difference below the chord's and below 1; it falls if it lies within two
standard errors. Items 1-4 (law hgm2014) on the 4 x 4-5.5 wedge are "read the same way against
their own seeds 1-3"; that sentence admits two readings, and both are printed: its seeds 4-8
against its seeds 1-3 (do they agree), and against the chord's 4 x 4-5.5 wedge by the rule.

Usage:  .venv/bin/python tools/centroid_test.py [--parts DIR] [--chord DIR]
Prints the figures and the verdict; reads only committed tables.
"""
from __future__ import annotations

import argparse
import csv
import json
import math
import sys
from pathlib import Path

from postprocess.compare import standard_error

KINDS = ("2-5.5x2-5.5", "4x4-5.5")
CHORD_LAW = "paper1998 + tangential_damping 0.25, tangential_cut spring"
CENTROID_LAW = "paper1998 + force_point centroid, tangential_damping 0.25, tangential_cut spring"
HGM_LAW = "hgm2014 + floor_thickness 0"
TEST_SEEDS = range(4, 9)
LEAD_SEEDS = range(1, 4)
REPLACEMENT_SEEDS = range(9, 10)  # for the failed release of the 2-5.5 x 2-5.5 wedge's seed 8


def mean_se(values: list[float]) -> tuple[float, float]:
    """Mean and its standard error (postprocess.compare.standard_error: ddof 1, nan for one)."""
    return sum(values) / len(values), standard_error(values)


def centre_over_next(runs_csv: Path, law: str, kinds=KINDS, seeds=None) -> list[float]:
    """centre_next_centre of the wedges of ``law`` and ``kinds`` in a study's runs.csv."""
    values = []
    with open(runs_csv, newline="") as f:
        for row in csv.DictReader(f):
            if row["protocol"] != "wedge" or row["law"] != law or row["spec"] not in kinds:
                continue
            if seeds is not None and int(row["seed"]) not in seeds:
                continue
            values.append(float(row["centre_next_centre"]))
    return values


def failed_heaps(study_json: Path, name: str, seeds) -> list[tuple[str, str]]:
    """(run, reason) of the failed heaps of [[config]] ``name`` among ``seeds`` in a study.json."""
    if not study_json.is_file():
        return []
    failed = json.loads(study_json.read_text()).get("failed", [])
    return [(run, why) for run, _, why in failed
            if f"/{name}" in run and int(run.rsplit("seed-", 1)[1]) in seeds]


def verdict(new: list[float], reference: list[float]) -> dict:
    """The rule: the difference of the means in standard errors and what it says."""
    m_new, se_new = mean_se(new)
    m_ref, se_ref = mean_se(reference)
    diff, se = m_new - m_ref, math.hypot(se_new, se_ref)
    z = diff / se
    if z < -2 and m_new < 1:
        word = "stands"
    elif abs(z) <= 2:
        word = "falls"
    else:
        word = "outside the rule"
    return dict(n_new=len(new), mean_new=m_new, se_new=se_new, n_ref=len(reference),
                mean_ref=m_ref, se_ref=se_ref, diff=diff, se_diff=se, z=z, verdict=word)


def line(name: str, v: dict, with_verdict: bool = True) -> str:
    text = (f"{name}: {v['mean_new']:.3f} ± {v['se_new']:.3f} ({v['n_new']} heaps) against "
            f"{v['mean_ref']:.3f} ± {v['se_ref']:.3f} ({v['n_ref']}): difference "
            f"{v['diff']:+.3f} ± {v['se_diff']:.3f}, {v['z']:+.1f} se")
    return text + (f"; the lead {v['verdict']}" if with_verdict else "")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--parts", type=Path, default=Path("docs/data/author-law-parts"))
    ap.add_argument("--chord", type=Path, default=Path("docs/data/author-law"))
    args = ap.parse_args(argv)
    for d in (args.parts, args.chord):
        if not (d / "runs.csv").is_file():
            print(f"centroid_test: no runs.csv in {d}", file=sys.stderr)
            return 2
    chord = centre_over_next(args.chord / "runs.csv", CHORD_LAW)
    centroid = centre_over_next(args.parts / "runs.csv", CENTROID_LAW, seeds=TEST_SEEDS)
    print(line("centroid, seeds 4-8, both kinds", verdict(centroid, chord)))
    planned = len(KINDS) * len(TEST_SEEDS)
    failed = failed_heaps(args.parts / "study.json", "tangential-centroid", TEST_SEEDS)
    print(f"  {len(centroid)} of the {planned} heaps the rule counts are measured"
          + "".join(f"; {run}: {why}" for run, why in failed))
    extra = centre_over_next(args.parts / "runs.csv", CENTROID_LAW, seeds=REPLACEMENT_SEEDS)
    if extra:  # beside the verdict, never instead of it
        print("  with the replacement seed 9 (sweeps/author-law-centroid-seed9.toml), beside the "
              "rule: " + line("seeds 4-9", verdict(centroid + extra, chord), with_verdict=False))
    for kind in KINDS:
        new = centre_over_next(args.parts / "runs.csv", CENTROID_LAW, (kind,), TEST_SEEDS)
        ref = centre_over_next(args.chord / "runs.csv", CHORD_LAW, (kind,))
        print("  by kind (not fixed in advance, no verdict): "
              + line(kind, verdict(new, ref), with_verdict=False))
    hgm_new = centre_over_next(args.parts / "runs.csv", HGM_LAW, ("4x4-5.5",), TEST_SEEDS)
    hgm_lead = centre_over_next(args.parts / "runs.csv", HGM_LAW, ("4x4-5.5",), LEAD_SEEDS)
    if len(hgm_new) >= 2:
        v = verdict(hgm_new, hgm_lead)
        agree = "agree with" if abs(v["z"]) <= 2 else "differ from"
        print(f"items 1-4, 4x4-5.5: seeds 4-8 {v['mean_new']:.3f} ± {v['se_new']:.3f} "
              f"({v['n_new']}) against seeds 1-3 {v['mean_ref']:.3f} ± {v['se_ref']:.3f}: "
              f"{v['z']:+.1f} se, the new seeds {agree} the first; "
              f"{sum(x < 1 for x in hgm_new + hgm_lead)} of {len(hgm_new + hgm_lead)} below 1")
        chord_44 = centre_over_next(args.chord / "runs.csv", CHORD_LAW, ("4x4-5.5",))
        print("  " + line("items 1-4, 4x4-5.5, seeds 4-8 against the chord's 4x4-5.5",
                          verdict(hgm_new, chord_44)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
