# -*- coding: utf-8 -*-
"""heapdip: a 2D heap of extruded heptagon prisms in YADE, with the paper's area-overlap law.

Purpose   Builds one heap by the wedge or the layered sequence (docs/model.md) out of the very
          heptagons of heapcore's generator (same spec, same seed), extruded in z to prisms of
          thickness t, integrated by YADE's NewtonIntegrator; settles, averages the base forces
          and writes a run directory of the data contract (docs/data_contract.md), to be read
          by `python -m postprocess`. The contact forces (--contact):
            polygon2d  the paper's 2D geometry and law, compiled (polycontact's kernels), called
                       from YADE's loop: yade_scripts/polygon2d.py (default; -jN gives it N threads)
            cgal       YADE's polyhedra geometry (CGAL) with the paper's law in Python:
                       yade_scripts/area_law.py (the independent check; 50 times slower; -j1 only)
Reference Matuttis, Granular Matter 1998, Sec. 2-3 and App. A; docs/model.md;
          docs/yade.md for what differs from the reference solver.
Run       yade -n -x yade_scripts/heap.py [--protocol wedge --n 30 --seed 2 --out runs/yade-30]
          yade -n -x yade_scripts/heap.py --contact cgal ...
          tools/yade-repeatable -n -x yade_scripts/heap.py ...  (repeatable bit for bit, docs/yade.md)
          yade -n -x yade_scripts/heap.py --resume runs/yade-30  (an interrupted polygon2d run)
          make yade-heap N=30 OUT=runs/yade-30
          yade-batch table.txt yade_scripts/heap.py      (any parameter below as a column)
Exit      0 complete, 1 failed (one line says why; the run directory is marked failed),
          2 bad input (nothing written), 130 interrupted (Ctrl-C or SIGTERM; the run so far
          is written, polygon2d's with a checkpoint to --resume from; one is also written every
          --checkpoint-every seconds).
"""
import os
import sys

# YADE runs scripts with __file__ set to its own binary: find the repository from argv[0].
sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(sys.argv[0]))))

import json  # noqa: E402
import time  # noqa: E402
from dataclasses import fields  # noqa: E402
from pathlib import Path  # noqa: E402

from heapcore.flags import HELP, Parser, add_config_flags, config_from_args, examples, number  # noqa: E402
from heapcore.provenance import add_version_flag  # noqa: E402
from heapcore.config import (LAW_READINGS, ConfigError, law_label,  # noqa: E402
                             law_switches, resolve_law, time_step, unused_settings, validate)
from yade_scripts.heap_config import YadeHeapConfig, contact_force_point  # noqa: E402
from yade_scripts.yade_engine import CONTACTS  # noqa: E402


# --- parameters (flags, a TOML file via --config, or yade-batch table columns): yade_scripts/heap_config.py
YADE_HELP = dict(HELP, thickness="prism thickness t, m", threads="ignored: yade -jN sets the threads",
                 contact="the contact engine: polygon2d (the paper's 2D geometry, compiled; default) or "
                         "cgal (YADE's polyhedra geometry; -j1 only)",
                 force_point="chord (the paper's; polygon2d only) or centroid (YADE's contact point; "
                             "cgal's only); default: the contact engine's own",
                 integrator="leapfrog only (YADE's NewtonIntegrator)",
                 dt_fraction="time step as a fraction of the paper's rule 0.1 pi sqrt(m_min / Y) "
                             "(default 1: YADE's leapfrog is stable at the paper's rule)")


RESUME = "yade -n -x yade_scripts/heap.py --resume"
CHECKPOINT_EVERY = 300.0  # s of wall time between checkpoints, by default


def parser() -> Parser:
    """heap.py's command line: every field of YadeHeapConfig a flag, and the run's options."""
    ap = Parser(prog="heap.py", description=__doc__.strip().splitlines()[0],
                epilog=examples("yade -n -x yade_scripts/heap.py --protocol layered --n 30 --seed 2 --out runs/yade-30",
                                "yade -n -x yade_scripts/heap.py --resume runs/yade-30   # an interrupted polygon2d run"))
    add_version_flag(ap, "heap.py")
    add_config_flags(ap, YadeHeapConfig, YADE_HELP)
    ap.add_argument("--quiet", action="store_true", help="no progress line")
    ap.add_argument("--resume", metavar="DIR", default=None,
                    help="go on with the interrupted polygon2d run in DIR from its checkpoint, with its own "
                         "config (the other parameters are ignored)")
    ap.add_argument("--checkpoint-every", type=number, default=CHECKPOINT_EVERY, metavar="SECONDS",
                    help="wall time between checkpoints (default 300; also at Ctrl-C and SIGTERM; polygon2d only)")
    return ap


def parse_config(argv):
    """(config, options): the config from flags, a TOML file or a yade-batch table; options
    quiet, resume (a run directory or None) and checkpoint_every (s)."""
    args = parser().parse_args(argv)
    if not args.checkpoint_every > 0:
        raise ConfigError(f"checkpoint_every = {args.checkpoint_every!r} must be a positive number of seconds")
    if args.resume is not None:
        return resumed_config(Path(args.resume)), args
    cfg = config_from_args(args, YadeHeapConfig)
    from yade import utils
    utils.readParamsFromTable(noTableOk=True, **{f.name: getattr(cfg, f.name) for f in fields(cfg)})
    from yade.params import table
    for f in fields(cfg):  # a yade-batch table overrides; without one these are cfg's own values
        setattr(cfg, f.name, getattr(table, f.name))
    contact_force_point(cfg)
    validate(cfg)
    unused = [unused_settings(cfg)] if unused_settings(cfg) else []
    if cfg.contact == "cgal" and args.checkpoint_every != CHECKPOINT_EVERY:
        unused.append(f"--contact cgal has no checkpoints: --checkpoint-every {args.checkpoint_every:g} has no effect")
    if unused:
        print(f"heap.py: warning: {'; '.join(unused)}", file=sys.stderr)
    return cfg, args


def resumed_config(path: Path) -> YadeHeapConfig:
    """The config of the interrupted YADE run in path; one-line ConfigErrors when it is not one."""
    from heapcore.resumable import interrupted_config
    if not path.is_dir():
        raise ConfigError(f"{path}: no such run directory")
    cfg = interrupted_config(path, "yade", YadeHeapConfig)
    if cfg.contact != "polygon2d":
        raise ConfigError(f"{path}: a --contact {cfg.contact} run; only polygon2d runs have checkpoints")
    return cfg


def check(cfg, m_min, threads):
    validate(cfg, m_min)
    resolve_law(cfg)  # run.json records every switch of the law
    if cfg.contact not in CONTACTS:
        raise ConfigError(f"contact {cfg.contact!r} is not one of {', '.join(CONTACTS)}")
    if cfg.contact == "cgal":
        if cfg.force_point != "centroid":
            raise ConfigError(f"force_point {cfg.force_point!r}: the cgal contact point is the overlap "
                              f"centroid; only 'centroid' can run with --contact cgal")
        paper = LAW_READINGS["paper1998"]
        other = [k for k, v in law_switches(cfg).items() if k != "force_point" and v != paper[k]]
        if other:
            raise ConfigError(f"law {law_label(cfg)}: the cgal contact runs the paper's law as printed; "
                              f"{', '.join(other)} need --contact polygon2d")
        if cfg.rocking_damping:
            raise ConfigError(f"rocking_damping = {cfg.rocking_damping!r}: the cgal contact runs the "
                              f"paper's law (0); the rocking damping needs --contact polygon2d")
        if threads > 1:
            raise ConfigError(f"yade -j{threads}: CGAL in Debian's YADE 2023.02a dies with SIGFPE on "
                              f"OpenMP worker threads (docs/yade.md); run --contact cgal with -j1")
    else:
        try:
            import numba  # noqa: F401
        except ImportError as e:
            raise ConfigError(f"--contact polygon2d compiles polycontact's kernels with numba, which YADE's "
                              f"python3 cannot import ({e}): apt-get install python3-numba (make setup), "
                              f"or run --contact cgal") from None
    if not (isinstance(cfg.thickness, (int, float)) and cfg.thickness > 0):
        raise ConfigError(f"thickness = {cfg.thickness!r} must be a positive number (m)")


def repeatable(contact: str) -> dict:
    """What decides whether the same input gives the same files again (docs/yade.md): YADE's
    CGAL geometry depends on memory addresses, which move with address-space randomisation (off
    under ``setarch -R``) and with IPython's history thread racing the main thread (off under
    ``tools/yade-repeatable``). With --contact cgal both must be off; polygon2d's kernels do not
    look at addresses."""
    import threading
    try:
        randomized = not int(open("/proc/self/personality").read(), 16) & 0x0040000
    except (OSError, ValueError):
        randomized = True
    history = any(t.name == "IPythonHistorySavingThread" for t in threading.enumerate())
    return {"address_randomization": randomized, "ipython_history_thread": history,
            "repeatable": contact == "polygon2d" or not (randomized or history)}


# --- setup and run -----------------------------------------------------------------------------
def main(argv, yade_globals):
    t_wall = time.perf_counter()
    from heapcore.particles import generate
    from heapcore.record import heap_metadata, kept_note, refuse_existing
    from heapcore.resumable import NAME, build_resumable
    from heapcore.run_lock import hold
    from yade_scripts.yade_engine import YadeHeap
    O = yade_globals["O"]

    cfg, opts = parse_config(argv)
    check(cfg, None, O.numThreads)
    parts = generate(cfg.particles, cfg.n, cfg.seed)
    m_min = float(parts.mass(cfg.rho2d).min())
    check(cfg, m_min, O.numThreads)  # every value checked (the time step needs the masses) before --out
    dt = time_step(cfg, m_min)
    out = Path(opts.resume) if opts.resume else refuse_existing(cfg, RESUME)
    with hold(out):  # held until the heap is built: no other process writes here meanwhile
        heap = YadeHeap(parts, cfg, dt, cfg.skin * parts.mean_diameter, yade_globals)  # the material whole
        phase, save = None, None  # cgal: no checkpoints (its law keeps Python objects per interaction)
        if cfg.contact == "polygon2d":
            from yade_scripts import scene_checkpoint
            save = lambda path, phase_now, wall: scene_checkpoint.save(path, heap, phase_now, wall)  # noqa: E731
        if opts.resume:  # a polygon2d run (resumed_config)
            from heapcore.contract import clear_cut_short_writes
            phase, wall_before = scene_checkpoint.load(out / NAME, heap, cfg.protocol)
            clear_cut_short_writes(out)
            t_wall -= wall_before
        else:
            refuse_existing(cfg, RESUME)  # again, now that no other process can start here
            if cfg.overwrite and kept_note(out, "heap.py"):
                print(kept_note(out, "heap.py"), file=sys.stderr)
        repeat = repeatable(cfg.contact)
        if not repeat["repeatable"] and not opts.quiet:
            print("heap.py: note: this run will not repeat bit for bit (YADE's CGAL geometry depends on memory "
                  "addresses); run it under tools/yade-repeatable to repeat it", file=sys.stderr)

        def metadata(layers, result):
            meta = heap_metadata(cfg, parts, dt, m_min, layers, result, heap)
            meta.update({
                "engine": "yade", "engine_version": yade_globals["version"],
                "integrator": "YADE NewtonIntegrator (leapfrog), damping 0",
                "yade": {"prism_thickness_m": cfg.thickness, "rho3d_kg_m3": cfg.rho2d / cfg.thickness,
                         **heap.law.describe(), "threads": O.numThreads, **repeat},
                "performance": {"engine_share_percent": heap.engine_shares(), "threads": O.numThreads},
            })
            return meta

        path = build_resumable(heap, cfg, out, phase, t_wall, None if opts.quiet else sys.stderr,
                               opts.checkpoint_every, metadata, save,
                               resume_hint=f"`{RESUME} {out}` goes on from its checkpoint",
                               first=not opts.resume, stop_on_failed_checkpoint=True)
    result = json.loads((path / "run.json").read_text())
    reason = result.get("status_reason") or ""
    print(f"wrote {path} ({result['status']}{': ' + reason if reason else ''})")
    return {"complete": 0, "failed": 1, "interrupted": 130}[result["status"]]


if __name__ == "__main__":
    from heapcore.shell import run_command  # the exit status and error lines of every heapdip command
    code = run_command("heap.py", lambda: main(sys.argv[1:], globals()))
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(code)  # yade's -x would exit 0 whatever happened; the exit status must tell
