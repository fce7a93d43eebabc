"""``heapdip-post plot``: profile.png, heap.png, force_chains.png and stress.png of each run."""
from __future__ import annotations

from pathlib import Path

from heapcore.contract import read_run
from heapcore.errors import AnalysisError
from heapcore.flags import add_subcommand
from postprocess.commands.common import PROG, RUNS_HELP, W, _measure, _measure_args


def add(sub):
    p = add_subcommand(sub, "plot", "profile.png, heap.png, force_chains.png and, where the run has "
                                    "contacts.csv, stress.png of each run",
                       f"{PROG} plot {W} --min-per-bin 3")
    p.add_argument("runs", nargs="+", metavar="RUN", help=RUNS_HELP)
    p.add_argument("--out", help="directory for the PNGs (default: each run directory)")
    _measure_args(p)
    p.set_defaults(func=run)


def run(args):
    from postprocess.plot import plot_force_chains, plot_heap, plot_profile
    for path in args.runs:
        run = read_run(path)
        out = Path(args.out) if args.out else run.path
        out.mkdir(parents=True, exist_ok=True)
        stem = "" if not args.out else f"{run.path.name}-"
        # a figure with nothing to show is not written: no force chains without contacts.csv
        chains = [c for c in [plot_force_chains(run, out / f"{stem}force_chains.png")] if c is not None]
        try:
            m = _measure(path, args)
        except AnalysisError:  # still draw the particles: the picture shows what went wrong
            print("wrote " + ", ".join(map(str, [plot_heap(run, out / f'{stem}heap.png'), *chains])))
            raise
        figures = [plot_profile(m, out / f"{stem}profile.png"), plot_heap(run, out / f"{stem}heap.png", m), *chains]
        if run.contacts is not None:  # the stress field needs the particle contacts
            from postprocess.inside import measure_inside
            from postprocess.plot import plot_stress
            figures.append(plot_stress(measure_inside(run), out / f"{stem}stress.png"))
        print("wrote " + ", ".join(map(str, figures)))
