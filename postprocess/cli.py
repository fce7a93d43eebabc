"""Command line: ``python -m postprocess`` or ``heapdip-post``.

    profile RUN           base pressure profile, dip, angle of repose, mass balance
    plot RUN...           profile.png, heap.png, force_chains.png (and stress.png) of each run
    vtk RUN               the run as VTK files for ParaView and OVITO
    stress RUN...         the coarse-grained stress field, principal directions and fabric inside
    compare RUN...        one table and one plot across runs, beside the paper's values
    contrast STUDY...     the same heap kinds built by two or more engines, side by side
    liggghts RAW OUT      the LIGGGHTS deck's output -> a run directory
    check RUN...          check run directories against the data contract
    synthetic OUT         write a synthetic run with a prescribed dip, flank angle and balance

Errors in the input (a broken run directory, a run that cannot be measured) end in one line on
stderr and exit status 1; a wrong command line in exit status 2.
"""
from __future__ import annotations

import argparse
import importlib

from heapcore.flags import Parser, examples
from heapcore.provenance import add_version_flag, add_version_to_subcommands
from postprocess import __version__
from postprocess.commands import COMMANDS
from postprocess.commands.common import PROG, W, _check_measure_args, _refuse_out_file


def parser() -> argparse.ArgumentParser:
    """The parser of every subcommand, from the table of commands (postprocess.commands)."""
    ap = Parser(prog=PROG, description="heapdip post-processing of run directories: the base's pressure "
                                       "profile and its dip, the angles of repose, figures, VTK files and "
                                       "tables across runs and engines (docs/measurements.md).",
                epilog=examples(f"{PROG} profile {W}", f"{PROG} plot {W}",
                                f"{PROG} study runs/paper --out docs/data/paper --img docs/img/paper"))
    add_version_flag(ap, PROG, postprocess=__version__)
    sub = ap.add_subparsers(dest="command", required=True, metavar="COMMAND",
                            help="what to do (COMMAND --help: its arguments and an example)")
    for name in COMMANDS:
        importlib.import_module(f"postprocess.commands.{name}").add(sub)
    add_version_to_subcommands(sub, PROG)
    return ap


def main(argv=None) -> int:
    """Exit status and error lines: heapcore.shell (2 input, 1 data or a failed write, 130 Ctrl-C)."""
    from heapcore.shell import run_command

    def body():
        args = parser().parse_args(argv)
        _check_measure_args(args)
        for name in ("out", "img", "ensemble"):
            if args.command not in ("synthetic", "vtk", "liggghts"):  # their own: a run directory, a folder
                _refuse_out_file(getattr(args, name, None))
        return args.func(args)
    return run_command(PROG, body)
