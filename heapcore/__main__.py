"""``python -m heapcore sweep SWEEP.toml``: an ensemble of heaps of any engine (heapcore.ensemble)."""
import sys

from heapcore.ensemble import add_sweep_arguments, sweep_command
from heapcore.errors import ConfigError
from heapcore.flags import Parser
from heapcore.provenance import add_version_flag, add_version_to_subcommands


def main(argv=None) -> int:
    ap = Parser(prog="heapcore", description="heapdip's engine-neutral core")
    add_version_flag(ap, "heapcore")
    sub = ap.add_subparsers(dest="command", required=True)
    add_sweep_arguments(sub.add_parser("sweep", help="run a grid of configurations and seeds of refsolver, "
                                                     "YADE and LIGGGHTS heaps (resumable)"))
    add_version_to_subcommands(sub, "heapcore")
    try:
        return sweep_command(ap.parse_args(argv))
    except ConfigError as e:
        print(f"heapcore: error: {e}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
