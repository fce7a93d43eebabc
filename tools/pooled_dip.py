"""The pooled answer over every committed study (issue 43, item 4; postprocess.pooled).

Purpose  Every distinct heap of docs/data/*/ once (its configuration key and seed), its centre
         over the ring 0.2-0.5 R and over the next bin: pooled, by random effects over
         configurations, and by subgroup of refsolver's wedges with Holm's correction for the
         number of subgroups.
Run      .venv/bin/python tools/pooled_dip.py [--data docs/data] [--out docs/data/pooled]
Writes   OUT/heaps.csv (one row a heap), OUT/pooled.csv, OUT/subgroups.csv and OUT/pooled.md (the
         two tables in Markdown, the subgroups only where a mean lies below 1 by 2 standard
         errors); prints pooled.md.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
from heapcore.atomic import write_text  # noqa: E402
from postprocess.pooled import PooledCentre, format_pooled, format_subgroups  # noqa: E402
from postprocess.study import read_study  # noqa: E402

# the studies in the order a heap is taken from (the paper's first; the archived paper-rule-dt last: its
# heaps crept, and "settled" tells them apart)
ORDER = ("paper", "author-law", "author-law-parts", "paper-corner", "yade-paper", "paper-small", "integrators",
         "growth", "rocking", "low-source", "rising-source", "layer-angle", "lig-strata", "paper-rule-dt")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--data", default=str(ROOT / "docs/data"))
    ap.add_argument("--out", default=str(ROOT / "docs/data/pooled"))
    args = ap.parse_args(argv)
    data = Path(args.data)
    names = [n for n in ORDER if (data / n / "runs.csv").is_file()]
    names += sorted(p.parent.name for p in data.glob("*/runs.csv")
                    if p.parent.name not in names)
    pooled = PooledCentre().compute([read_study(data / n) for n in names])
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    write_text(out / "heaps.csv", pooled.heaps.to_csv(index=False, float_format="%.6g"))
    write_text(out / "pooled.csv", pooled.pooled.to_csv(index=False, float_format="%.6g"))
    write_text(out / "subgroups.csv", pooled.subgroups.to_csv(index=False, float_format="%.6g"))
    sub = pooled.subgroups
    text = "\n".join([
        f"# The pooled answer ({len(pooled.heaps)} distinct heaps of {len(names)} studies: {', '.join(names)})", "",
        "Written by `.venv/bin/python tools/pooled_dip.py` (postprocess/pooled.py). centre over ring: the innermost "
        "bin over the profile's mean at 0.2-0.5 R; centre over next: the innermost bin over the next. 1 is flat, "
        "below 1 a dip.", "",
        format_pooled(pooled.pooled), "",
        f"Subgroups of the {' '.join(pooled.focus)} heaps: {len(sub)} tested ({(sub['measure'] == 'centre_over_ring').sum()} per "
        f"measure), {int(sub['below_1_at_2se'].sum())} with the mean below 1 by more than 2 standard errors; the "
        f"smallest p after Holm's correction: centre over ring "
        f"{sub.loc[sub['measure'] == 'centre_over_ring', 'p_below_1_holm'].min():.3g}, centre over next "
        f"{sub.loc[sub['measure'] == 'centre_over_next', 'p_below_1_holm'].min():.3g}. Those below 1 by 2 "
        "standard errors (all of them in subgroups.csv):", "",
        format_subgroups(sub, only_below=True), ""])
    write_text(out / "pooled.md", text)
    print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
