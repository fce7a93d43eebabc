"""Which dips can heapdip's dip measures see? (issue 34, item 4)

Purpose  Known-answer heaps (postprocess.synthetic) with dips of other shapes than the quartic
         fit's own: gaussian dips 0.1-0.3 R wide and 5-30 % deep, centred or 0.1 R off the
         heap's centre (where a wedge's source or apex may sit), and the quartic for
         reference. Each is measured at the paper's bins (12 and 15 base particles a bin and
         half, 150 lattice sites along the base, about the base of the paper's 4000-particle
         heaps) by every measure: p(0)/max from the bins and from the fit, and the innermost
         bin over the next, each folded about the heap's mass centre x_c and about the dip's
         own axis (recorded as the source's). The synthetic base forces carry no noise: what a
         measure misses here it misses in any heap; the noise of real heaps is the business of
         postprocess.dip_bound.
Run      .venv/bin/python bench/dip_detection.py [--out docs/data/dip_detection.csv]
Prints   a Markdown table: per dip shape and measure, the depth it reads for each prescribed
         depth, and the smallest prescribed depth it reads as a dip of at least 2 %.
"""
from __future__ import annotations

import argparse
import csv
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
from heapcore.contract import read_run  # noqa: E402
from postprocess.summary import measure  # noqa: E402
from postprocess.synthetic import synthetic_heap  # noqa: E402

DEPTHS = (0.05, 0.1, 0.2, 0.3)
SHAPES = [("quartic", None, 0.0), ("gaussian", 0.1, 0.0), ("gaussian", 0.2, 0.0), ("gaussian", 0.3, 0.0),
          ("gaussian", 0.1, 0.1), ("gaussian", 0.2, 0.1), ("quartic", None, 0.1)]
FOUND = 0.02  # a measure reads a dip when it reads one at least this deep
FWHM_PER_SD = 2.3548  # a gaussian's full width at half maximum over its standard deviation (width_R is the latter)
MEASURES = [("bins", "p0_over_max_bins"), ("fit", "p0_over_max_fit"), ("centre over next", "centre_over_next")]


def measured(path: Path, min_per_bin: int) -> dict:
    """(measure, axis) -> the depth it reads, 1 - ratio."""
    m = measure(read_run(path), min_per_bin)
    return {(name, axis): 1.0 - m.axes.axes[axis][key] for name, key in MEASURES for axis in ("centre", "source")}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="docs/data/dip_detection.csv")
    ap.add_argument("--base-particles", type=int, default=150)
    args = ap.parse_args(argv)
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for shape, width, offset in SHAPES:
            for depth in DEPTHS:
                path = synthetic_heap(Path(tmp) / "heap", dip=depth, base_particles=args.base_particles,
                                      dip_shape=shape, dip_width=width or 0.2, dip_offset=offset, overwrite=True)
                for per_bin in (12, 15):
                    for (name, axis), got in measured(path, per_bin).items():
                        rows.append({"shape": shape, "width_R": width, "offset_R": offset, "depth": depth,
                                     "min_per_bin": per_bin, "measure": name, "folded_about": axis,
                                     "measured_depth": round(got, 4)})
                print(f"  {shape} width {width} offset {offset} depth {depth}: done", file=sys.stderr)
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    with open(out, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    print(table(rows))
    print(f"\nwrote {out}", file=sys.stderr)
    return 0


def table(rows: list[dict]) -> str:
    """Markdown: per shape, fold axis and measure (12 a bin; 15 in brackets where it differs),
    the depth read at each prescribed depth and the smallest prescribed depth read as a dip."""
    head = " | ".join(f"read at {d:g}" for d in DEPTHS)
    lines = [f"| dip | measure, folded about | {head} | smallest found |", "|---|---|" + "---|" * (len(DEPTHS) + 1)]
    key = lambda r: (r["shape"], r["width_R"], r["offset_R"])  # noqa: E731
    for shape in dict.fromkeys(key(r) for r in rows):
        for name, _ in MEASURES:
            for axis in ("centre", "source"):
                if shape[2] == 0.0 and axis == "source":  # the same axis as x_c
                    continue
                cells, found = [], {}
                for d in DEPTHS:
                    got = {r["min_per_bin"]: r["measured_depth"] for r in rows
                           if key(r) == shape and r["measure"] == name and r["folded_about"] == axis and r["depth"] == d}
                    cells.append(f"{got[12]:.3f}" + (f" ({got[15]:.3f})" if abs(got[15] - got[12]) >= 0.005 else ""))
                    for b in (12, 15):
                        if got[b] >= FOUND and b not in found:
                            found[b] = d
                smallest = f"{found[12]:g}" if 12 in found else f"> {DEPTHS[-1]:g}"
                if found.get(15) != found.get(12):
                    smallest += f" ({found[15]:g})" if 15 in found else f" (> {DEPTHS[-1]:g})"
                what = (f"{shape[0]}" + (f", sd {shape[1]:g} R (FWHM {FWHM_PER_SD * shape[1]:.2f} R)" if shape[1] else "")
                        + (f", {shape[2]:g} R off x_c" if shape[2] else ""))
                axis_name = "x_c" if axis == "centre" else "the dip's axis"
                lines.append(f"| {what} | {name}, about {axis_name} | " + " | ".join(cells) + f" | {smallest} |")
    return "\n".join(lines)


if __name__ == "__main__":
    sys.exit(main())
