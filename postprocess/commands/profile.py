"""``heapdip-post profile``: pressure profile, dip, angle of repose, mass balance of one run."""
from __future__ import annotations

from heapcore.flags import add_subcommand
from postprocess.commands.common import PROG, W, _measure, _measure_args


def add(sub):
    p = add_subcommand(sub, "profile", "pressure profile, dip, angle of repose, mass balance of one run",
                       f"{PROG} profile {W} --min-per-bin 3",
                       more="Writes profile.csv and summary.json into the run directory and prints the summary.")
    p.add_argument("run", help="the run directory (a LIGGGHTS output folder: convert it with heapdip-post "
                               "liggghts first)")
    p.add_argument("--verbose", action="store_true",
                   help="also the strata by tenth of the release order and the profile folded about the "
                        "source's axis and the apex")
    _measure_args(p)
    p.set_defaults(func=run)


def run(args):
    from postprocess.summary import format_summary, write_results
    m = _measure(args.run, args)
    prof, summ = write_results(m)
    print(format_summary(m, verbose=args.verbose))
    print(f"\nwrote {prof} and {summ}")
