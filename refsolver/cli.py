"""``python -m refsolver run ...``: build a heap with the reference solver. No numba at import
(the run is imported when it starts): YADE's scripts use the flag builder too.

Every field of RunConfig is a flag (``--release-rate 200``) and a TOML key (``release_rate =
200``, via ``--config FILE``); flags win over the file, the file over the defaults (the paper's).
Bad values end in one line and exit status 2, before anything is written.
"""
from __future__ import annotations

import argparse
import json
import os
import sys
from dataclasses import fields

from postprocess.provenance import add_version_flag
from refsolver.config import ConfigError, RunConfig

PROG = "refsolver"
HELP = {
    "protocol": "wedge or layered", "particles": "full ellipse axes in mm: 4x5, 4x4-5.5, 2-5.5x2-5.5",
    "n": "number of particles", "seed": "random seed of the particle generator",
    "rho2d": "2D density, kg/m^2", "Y": "2D modulus, N/m", "mu": "friction coefficient",
    "mu_base": "the base's friction coefficient (default: mu, as in the paper)",
    "snapshot_every": "s of simulated time between snapshots of the growing heap (snapshots/ of the run "
                      "directory; 0: none)",
    "gamma_n": "normal damping constant", "g": "gravity, m/s^2",
    "rocking_damping": "not the paper's law: the normal dashpot also spread along the chord, so that it "
                       "damps a rocking about the contact, times this (0: the paper's; docs/refsolver.md)",
    "dt": "time step, s (default: dt_fraction of the paper's rule)",
    "integrator": "gear (the paper's 5th-order Gear predictor-corrector, two force evaluations a step) "
                  "or leapfrog (YADE's and LIGGGHTS' velocity Verlet, one)",
    "dt_fraction": "time step as a fraction of the paper's rule 0.1 pi sqrt(m_min / Y) (default: the "
                   "integrator's limit, 0.5 for gear, 1 for leapfrog; docs/refsolver.md)",
    "force_dt": "accept a time step above the engine's stability limit",
    "force_point": "chord (paper) or centroid", "drop_height": "release height above the base, m",
    "release_speed": "initial downward speed, m/s", "release_rate": "wedge: particles per second",
    "source_x": "x of the source, m",
    "source_gap": "wedge, not the paper's: raise the source with the heap, this far above its top, m "
                  "(0: fixed at drop_height)", "ballistic": "create falling particles low (free-fall state)",
    "layer_angle_deg": "layered: angle of the stack of layer widths, degrees",
    "layer_gap": "layered: release height above the surface, mean diameters",
    "layer_settle_time": "layered: settling time per layer, s",
    "settle_speed": "settled when the largest speed is below this, m/s",
    "settle_ke": "... and the mean kinetic energy per particle below this, J",
    "settle_max_time": "give up settling after this, s", "average_time": "force-averaging window, s",
    "skin": "neighbour skin, mean diameters",
    "max_overlap": "blow-up: overlap deeper than this fraction of the smaller particle's area",
    "domain_half_width": "blow-up: a particle farther than this from x = 0, m",
    "max_energy_gain": "blow-up: energy above (1 + this) times what the particles brought in",
    "threads": "numba threads (0 = the cores that the tasks running now leave idle)",
    "out": "output run directory", "overwrite": "replace an existing run directory",
}


def _bool(text: str) -> bool:
    if text.lower() in ("1", "true", "yes", "on"):
        return True
    if text.lower() in ("0", "false", "no", "off"):
        return False
    raise argparse.ArgumentTypeError(f"{text!r} is not a boolean")


def add_config_flags(p: argparse.ArgumentParser, config_class=RunConfig, help_text=HELP):
    """One flag per field of the config dataclass, plus --config for a TOML file."""
    p.add_argument("--config", help="TOML file with any of the keys below")
    for f in fields(config_class):
        flag = "--" + f.name.replace("_", "-")
        type_name = f.type if isinstance(f.type, str) else getattr(f.type, "__name__", str(f.type))
        type_name = type_name.split("|")[0].strip()  # "float | None" -> "float"
        kind = {"int": int, "float": float, "str": str}.get(type_name, float)
        if type_name == "bool":
            p.add_argument(flag, nargs="?", const=True, type=_bool, default=None, help=help_text.get(f.name))
        else:
            p.add_argument(flag, type=kind, default=None,
                           help=f"{help_text.get(f.name, '')} (default {f.default})")


def config_from_args(args, config_class=RunConfig, base=None):
    """Defaults (or ``base``), then the TOML file of --config, then the flags given."""
    cfg = base if base is not None else config_class()
    if args.config:
        cfg = config_class.from_toml(args.config, base=cfg)
    for f in fields(config_class):
        v = getattr(args, f.name)
        if v is not None:
            setattr(cfg, f.name, v)
    return cfg


def parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog=PROG, description="heapdip's reference polygon solver")
    add_version_flag(ap, PROG)
    sub = ap.add_subparsers(dest="command", required=True)
    p = sub.add_parser("run", help="build one heap and write its run directory")
    add_config_flags(p)
    _add_run_flags(p)
    r = sub.add_parser("resume", help="go on with an interrupted run from its last checkpoint")
    r.add_argument("dir", help="the run directory")
    r.add_argument("--threads", type=int, default=None, help="numba threads (default: the run's own)")
    _add_run_flags(r)
    w = sub.add_parser("sweep", help="run a grid of configurations and seeds (resumable)")
    w.add_argument("file", help="the sweep's TOML file (refsolver/sweep.py)")
    w.add_argument("--workers", type=int, default=None, help="heaps at a time on this machine (default: cores)")
    w.add_argument("--threads", type=int, default=1, help="numba threads per heap (default 1)")
    w.add_argument("--hours", type=float, default=None, help="stop (checkpointed) after this wall time")
    w.add_argument("--scheduler", default=None, help="address of a Dask distributed scheduler")
    w.add_argument("--only", action="append", metavar="NAME", default=None,
                   help="only the [[config]] of this name (repeatable)")
    w.add_argument("--list", action="store_true", help="list the heaps and their states, run nothing")
    w.add_argument("--quiet", action="store_true", help="no progress line")
    return ap


def _sweep(args) -> int:
    from refsolver.sweep import expand, run_sweep
    if args.list:
        for job in expand(args.file, args.only):
            print(f"{job.state():<12} {job.out}")
        return 0
    for name in ("workers", "threads"):
        v = getattr(args, name)
        if v is not None and v < 1:
            raise ConfigError(f"{name} = {v} must be a positive integer")
    if args.threads is not None and args.threads > (os.cpu_count() or 1):
        raise ConfigError(f"threads = {args.threads} exceeds this machine's {os.cpu_count()} cores")
    if args.hours is not None and not args.hours > 0:
        raise ConfigError(f"hours = {args.hours!r} must be a positive number")
    counts = run_sweep(args.file, args.workers, args.threads, args.hours, args.scheduler,
                       None if args.quiet else sys.stderr, only=args.only)
    print("sweep: " + ", ".join(f"{k} {v}" for k, v in counts.items()))
    if "stopped_by" in counts:
        return 130
    undone = ("failed", "foreign", "other-version")
    return 1 if any(counts.get(k) for k in undone) else 0  # heaps left undone


def _add_run_flags(p):
    p.add_argument("--checkpoint-every", type=float, default=300.0, metavar="SECONDS",
                   help="wall time between checkpoints (default 300; also at Ctrl-C and SIGTERM)")
    p.add_argument("--quiet", action="store_true", help="no progress line")


EXIT = {"complete": 0, "failed": 1, "interrupted": 130}


def main(argv=None) -> int:
    """Exit status: 0 complete, 1 failed (run.json says why), 2 bad input (nothing written),
    130 interrupted (resume it)."""
    args = parser().parse_args(argv)
    if args.command == "sweep":
        try:
            return _sweep(args)
        except ConfigError as e:
            print(f"{PROG}: error: {e}", file=sys.stderr)
            return 2
    from refsolver.run import resume, run
    stream = None if args.quiet else sys.stderr
    try:
        if not args.checkpoint_every > 0:
            raise ConfigError(f"checkpoint_every = {args.checkpoint_every!r} must be a positive number of seconds")
        if args.command == "resume":
            path = resume(args.dir, stream, args.checkpoint_every, args.threads)
        else:
            path = run(config_from_args(args), stream, args.checkpoint_every)
    except ConfigError as e:
        print(f"{PROG}: error: {e}", file=sys.stderr)
        return 2
    except OSError as e:  # the run directory could not be written (a full disk, say)
        print(f"{PROG}: error: {e}", file=sys.stderr)
        return 1
    status = json.loads((path / "run.json").read_text())
    print(f"wrote {path} ({status['status']}{': ' + status['status_reason'] if status['status_reason'] else ''})")
    return EXIT[status["status"]]
