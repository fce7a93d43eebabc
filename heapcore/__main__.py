"""``python -m heapcore sweep SWEEP.toml``: an ensemble of heaps of any engine (heapcore.ensemble)."""
import sys

from heapcore.ensemble import add_sweep_arguments, sweep_command
from heapcore.flags import Parser, add_subcommand, examples
from heapcore.provenance import add_version_flag, add_version_to_subcommands


SWEEP_EXAMPLES = ("python -m heapcore sweep sweeps/paper.toml --list      # the heaps and their states",
                  "python -m heapcore sweep sweeps/paper.toml --hours 2   # a chunk; call again to go on",
                  "python -m heapcore sweep sweeps/author-law.toml --workers 2 --only wedge-4x5")


def parser() -> Parser:
    ap = Parser(prog="heapcore", description="heapdip's engine-neutral core: the sweep of heaps of any engine.",
                epilog=examples(SWEEP_EXAMPLES[0]))
    add_version_flag(ap, "heapcore")
    sub = ap.add_subparsers(dest="command", required=True, metavar="COMMAND",
                            help="what to do (COMMAND --help: its flags and an example)")
    add_sweep_arguments(add_subcommand(sub, "sweep", "run a grid of configurations and seeds of refsolver, "
                                                     "YADE and LIGGGHTS heaps (resumable)", *SWEEP_EXAMPLES,
                                       more="Each heap is built by its engine's own command, its output in "
                                            "<run>.log; a stop (--hours, Ctrl-C) checkpoints, and the next "
                                            "call goes on (docs/refsolver.md, 'Sweeps')."))
    add_version_to_subcommands(sub, "heapcore")
    return ap


def main(argv=None) -> int:
    """Exit status and error lines: heapcore.shell."""
    from heapcore.shell import run_command
    return run_command("heapcore", lambda: sweep_command(parser().parse_args(argv)))


if __name__ == "__main__":
    sys.exit(main())
