"""``python -m refsolver run ...``: build a heap with the reference solver. No numba at import
(the run is imported when it starts): YADE's scripts use the flag builder too.

Every field of RunConfig is a flag (``--release-rate 200``) and a TOML key (``release_rate =
200``, via ``--config FILE``); flags win over the file, the file over the defaults (the paper's).
Bad values end in one line and exit status 2, before anything is written.
"""
from __future__ import annotations

import argparse
import json

import sys

from heapcore.provenance import add_version_flag, add_version_to_subcommands
from heapcore import __version__
from heapcore.config import ConfigError, unused_settings, validate
from heapcore.ensemble import add_sweep_arguments, sweep_command
from heapcore.flags import Parser, add_config_flags, add_subcommand, config_from_args, examples, number, whole

PROG = "refsolver"
CMD = "python -m refsolver"  # how the examples of the helps call it
def parser() -> argparse.ArgumentParser:
    ap = Parser(prog=PROG, description="heapdip's reference polygon solver: a heap of polygons built "
                                       "by the paper's contact law (docs/refsolver.md).",
                epilog=examples(f"{CMD} run --protocol wedge --n 300 --seed 2 --out runs/w300",
                                f"{CMD} resume runs/w300", f"{CMD} sweep sweeps/paper.toml --list"))
    add_version_flag(ap, PROG, refsolver=__version__)
    sub = ap.add_subparsers(dest="command", required=True, metavar="COMMAND",
                            help="what to do (COMMAND --help: its flags and an example)")
    p = add_subcommand(sub, "run", "build one heap and write its run directory",
                       f"{CMD} run --protocol wedge --particles 4x5 --n 300 --seed 2 --out runs/w300",
                       f"{CMD} run --config my.toml --release-rate 100 --out runs/x   # flags win over the file",
                       more="Every parameter is a flag and a key of the --config TOML file; flags win over the "
                            "file, the file over the defaults (the paper's). Exit status: 0 complete, 1 failed, "
                            "2 bad input (nothing written), 130 interrupted (resume it).")
    add_config_flags(p)
    _add_run_flags(p)
    r = add_subcommand(sub, "resume", "go on with an interrupted run from its last checkpoint",
                       f"{CMD} resume runs/w300 --threads 2",
                       more="The run goes on with its own config; the files are the same as without the stop.")
    r.add_argument("dir", help="the run directory of the interrupted run")
    r.add_argument("--threads", type=whole, default=None, help="numba threads (default: the run's own)")
    _add_run_flags(r)
    w = add_subcommand(sub, "sweep", "run a grid of configurations and seeds of any engine (resumable; "
                       "the same as python -m heapcore sweep)",
                       f"{CMD} sweep sweeps/paper.toml --list      # the heaps and their states",
                       f"{CMD} sweep sweeps/paper.toml --hours 2   # a chunk; call again to go on")
    add_sweep_arguments(w)
    add_version_to_subcommands(sub, PROG)
    return ap


def _add_run_flags(p):
    p.add_argument("--checkpoint-every", type=number, default=300.0, metavar="SECONDS",
                   help="wall time between checkpoints (default 300; also at Ctrl-C and SIGTERM)")
    p.add_argument("--quiet", action="store_true", help="no progress line")


EXIT = {"complete": 0, "failed": 1, "interrupted": 130}


def main(argv=None) -> int:
    """Exit status: 0 complete, 1 failed (run.json says why) or a write that failed, 2 bad input
    (nothing written), 130 interrupted (resume it); the error lines of heapcore.shell."""
    from heapcore.shell import run_command
    return run_command(PROG, lambda: _command(parser().parse_args(argv)))


def _command(args) -> int:
    if args.command == "sweep":
        return sweep_command(args)
    from refsolver.run import resume, run
    stream = None if args.quiet else sys.stderr
    if not args.checkpoint_every > 0:
        raise ConfigError(f"checkpoint_every = {args.checkpoint_every!r} must be a positive number of seconds")
    if args.command == "resume":
        path = resume(args.dir, stream, args.checkpoint_every, args.threads)
    else:
        cfg = config_from_args(args)
        validate(cfg)
        if unused_settings(cfg):
            print(f"{PROG}: warning: {unused_settings(cfg)}", file=sys.stderr)
        path = run(cfg, stream, args.checkpoint_every)
    status = json.loads((path / "run.json").read_text())
    print(f"wrote {path} ({status['status']}{': ' + status['status_reason'] if status['status_reason'] else ''})")
    return EXIT[status["status"]]
