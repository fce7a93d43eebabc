"""``heapdip-post check``: check run directories against the data contract."""
from __future__ import annotations

from heapcore.contract import check_run
from heapcore.flags import add_subcommand
from postprocess.commands.common import PROG, RUNS_HELP, W


def add(sub):
    p = add_subcommand(sub, "check", "check run directories against the data contract",
                       f"{PROG} check {W} runs/demo/lig-300", more="docs/data_contract.md: the contract.")
    p.add_argument("runs", nargs="+", metavar="RUN", help=RUNS_HELP)
    p.set_defaults(func=run)


def run(args):
    """The contract's whole reader (check_run: every table, their ids across files, the
    snapshots): what it passes, every command can read."""
    for path in args.runs:
        run = check_run(path)
        snaps = f", {len(run.snapshots)} snapshots" if run.snapshots else ""
        print(f"{path}: ok (contract {run.meta['contract_version']}, {run.meta['engine']}, "
              f"{len(run.particles['id'])} particles{snaps}, status {run.status})")
