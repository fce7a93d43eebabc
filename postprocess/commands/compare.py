"""``heapdip-post compare``: one table and plot across runs and engines."""
from __future__ import annotations

import sys
from pathlib import Path

from heapcore.atomic import replacing, write_text
from heapcore.contract import read_run
from heapcore.errors import AnalysisError
from heapcore.flags import add_subcommand
from postprocess.commands.common import PROG, RUNS_HELP, W, _measure, _measure_args


def add(sub):
    p = add_subcommand(sub, "compare", "one table and plot across runs and engines",
                       f"{PROG} compare {W} runs/demo/lig-300 --min-per-bin 3 --out runs/demo/wedge-compare",
                       more="The seeds of a configuration averaged, beside the paper's values.")
    p.add_argument("runs", nargs="+", metavar="RUN", help=RUNS_HELP)
    p.add_argument("--out", default="runs/compare", help="output directory (default runs/compare)")
    p.add_argument("--include-incomplete", action="store_true",
                   help="keep runs whose status is not complete")
    _measure_args(p)
    p.set_defaults(func=run)


def run(args):
    from postprocess.compare import compare, format_table
    from postprocess.plot import plot_compare
    ms = []
    for path in args.runs:
        run = read_run(path)
        if run.status != "complete" and not args.include_incomplete:
            print(f"{PROG}: leaving out {path}: status {run.status!r} ({run.meta['status_reason']}); "
                  f"--include-incomplete keeps it", file=sys.stderr)
            continue
        m = _measure(path, args)
        if m.not_a_heap:
            print(f"{PROG}: leaving out {path}: not a heap ({m.not_a_heap})", file=sys.stderr)
            continue
        ms.append(m)
    if not ms:
        raise AnalysisError("no complete heap to compare")
    table, groups = compare(ms)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    md = format_table(table)
    with replacing(out / "compare.csv") as tmp:
        table.to_csv(tmp, index=False)
    write_text(out / "compare.md", md + "\n")
    png = plot_compare(groups, out / "compare.png")
    print(md)
    print(f"\nwrote {out / 'compare.csv'}, {out / 'compare.md'} and {png}")
