"""What the subcommands of ``heapdip-post`` share: the program's name, the measurement flags,
the run directories given, the --doc markers."""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from heapcore.atomic import write_text
from heapcore.contract import Run, read_meta, read_run
from heapcore.errors import ConfigError
from heapcore.flags import number, whole
from postprocess.defaults import FLANK_WINDOW, MIN_PER_BIN

PROG = "heapdip-post"
W = "runs/demo/wedge-250/seed-1"  # make demo's heap: the examples of the helps
RUNS_HELP = "run directories"


def _measure_args(p: argparse.ArgumentParser):
    p.add_argument("--min-per-bin", type=whole, default=None, metavar="N",
                   help=f"base particles per bin and half (default {MIN_PER_BIN}, docs/model.md, or fewer for a "
                        f"heap too small for {MIN_PER_BIN}: the largest that gives the fit three bins)")
    p.add_argument("--flank-window", type=number, nargs=2, default=FLANK_WINDOW, metavar=("LO", "HI"),
                   help=f"heights, as fractions of h, between which the flanks are fitted (default {FLANK_WINDOW[0]:g} {FLANK_WINDOW[1]:g})")


def _min_per_bin(args) -> int:
    """The --min-per-bin asked, or the paper's 12 when none was given."""
    return MIN_PER_BIN if args.min_per_bin is None else args.min_per_bin


def _check_measure_args(args):
    """--min-per-bin and --flank-window, refused in one line (exit 2) before any run is read."""
    if getattr(args, "min_per_bin", None) is not None and args.min_per_bin < 1:
        raise ConfigError(f"--min-per-bin {args.min_per_bin}: must be a positive number of particles")
    window = getattr(args, "flank_window", None)
    if window is not None and not 0 <= window[0] < window[1] <= 1:
        raise ConfigError(f"--flank-window {window[0]:g} {window[1]:g}: must be LO < HI within [0, 1] (fractions of h)")


def _refuse_out_file(out):
    """--out that names a file, refused in one line before any work."""
    if out and Path(out).exists() and not Path(out).is_dir():
        raise ConfigError(f"{out} is a file, not a directory; --out names a folder")


def _measure(path, args):
    from postprocess.summary import measure
    run = read_run(path)
    if run.status != "complete":
        print(f"{PROG}: note: {path} has status {run.status!r}: {run.meta['status_reason']}", file=sys.stderr)
    return measure(run, _min_per_bin(args), tuple(args.flank_window),
                   fewer_if_needed=args.min_per_bin is None)


def _read_if_complete(path) -> Run:
    """A complete run, read and checked whole; any other only by its run.json (one being built
    may not have all its files yet), to be named as left out."""
    meta = read_meta(path)
    if meta["status"] != "complete":
        return Run(path=Path(path), meta=meta, particles={}, base_contacts={})
    return read_run(path)


def _fill_doc(doc: Path, name: str, text: str, block: str = "study", required: bool = True):
    """Put text between the markers <!-- BLOCK:NAME:start --> and <!-- BLOCK:NAME:end --> of doc
    (a doc without them is an error, unless not ``required``). text None: only check that they are there."""
    start, end = f"<!-- {block}:{name}:start -->", f"<!-- {block}:{name}:end -->"
    try:
        body = doc.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as e:
        raise ConfigError(f"{doc}: cannot read it as text ({type(e).__name__})") from None
    if not required and start not in body:
        return
    if start not in body or end not in body:
        raise ConfigError(f"{doc}: no markers {start} ... {end} to fill")
    if text is None:
        return
    head, rest = body.split(start, 1)
    _, tail = rest.split(end, 1)
    write_text(doc, head + start + "\n" + text + "\n" + end + tail)


def _slug(label: str) -> str:
    return "".join(c if c.isalnum() or c in "-." else "-" for c in label).strip("-")


def _run_dirs(paths):
    """Run directories given, or found (run.json) below the directories given, sorted."""
    found = []
    for p in map(Path, paths):
        if (p / "run.json").is_file():
            found.append(p)
        elif p.is_dir():
            found += sorted(q.parent for q in p.rglob("run.json"))
        else:
            raise ConfigError(f"{p}: neither a run directory nor a directory holding runs")
    return found
