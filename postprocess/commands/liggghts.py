"""``heapdip-post liggghts``: the LIGGGHTS deck's output as a run directory (through the adapter)."""
from __future__ import annotations

import subprocess
import sys

from heapcore.flags import add_subcommand
from postprocess.commands.common import PROG


def add(sub):
    p = add_subcommand(sub, "liggghts", "the output of liggghts_inputs/heap.in as a run directory "
                                        "(python -m liggghts_adapter convert)",
                       f"{PROG} liggghts runs/lig-300.liggghts runs/lig-300")
    p.add_argument("raw", help="the deck's output directory (heap.dump, run.txt, log.lammps)")
    p.add_argument("out", help="the run directory to write")
    p.add_argument("--overwrite", action="store_true", help="replace an existing run directory")
    p.set_defaults(func=run)


def run(args):
    """Hand the conversion to the LIGGGHTS adapter: analysis never reads an engine's files."""
    cmd = [sys.executable, "-m", "liggghts_adapter", "convert", args.raw, args.out]
    r = subprocess.run(cmd + (["--overwrite"] if args.overwrite else []), stderr=subprocess.PIPE, text=True)
    print(r.stderr.replace("liggghts_adapter: error:", f"{PROG}: error:"), end="", file=sys.stderr)
    return r.returncode
