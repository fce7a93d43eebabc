"""Build one heap and write its run directory (the Python API behind ``python -m refsolver run``
and ``python -m refsolver resume``).

Orchestration only: generate the particles, release them by the protocol, settle, average the
base forces, write the data contract. The run directory exists from the first step on, marked
``interrupted`` with a checkpoint (refsolver.checkpoint), renewed every ``checkpoint_every``
seconds of wall time and at Ctrl-C or SIGTERM, until the run ends: ``complete`` (the checkpoint
goes), ``failed`` (the last good checkpoint stays) or ``interrupted`` (resume it).
"""
from __future__ import annotations

import json
import sys
import time
from dataclasses import dataclass, fields
from pathlib import Path

import numba
import numpy as np

from postprocess.contract import clear_cut_short_writes
from refsolver import __version__, checkpoint
from refsolver.blowup import BlowUpGuard
from refsolver.config import ConfigError, RunConfig, validate, time_step
from refsolver.forces import FORCE_POINT_CENTROID, FORCE_POINT_CHORD, STAT_MULTI_CROSS, STAT_NESTED
from refsolver.numba_setup import busy_machine_note, set_threads
from refsolver.particles import Particles, generate
from refsolver.progress import Progress
from refsolver.record import heap_metadata, refuse_existing, write_heap
from refsolver.snapshots import SnapshotRecorder
from refsolver.run_lock import hold
from refsolver.protocols import build_heap, plan_release
from refsolver.simulation import Material, Simulation

CHECKPOINT_EVERY = 300.0  # s of wall time between checkpoints, by default
INTEGRATOR_NAMES = {  # run.json's "integrator"; config.integrator names it in a word
    "gear": "Gear predictor-corrector, 5th order, two corrector iterations",
    "leapfrog": "leapfrog (velocity Verlet), one force evaluation per step",
}


@dataclass
class _Setup:
    cfg: RunConfig
    parts: Particles
    m_min: float  # kg
    dt: float  # s
    sim: Simulation


def _setup(cfg: RunConfig) -> _Setup:
    """Particles, time step and engine of a validated config (the same for a resumed run)."""
    parts = generate(cfg.particles, cfg.n, cfg.seed)
    m_min = float(parts.mass(cfg.rho2d).min())
    validate(cfg, m_min)
    dt = time_step(cfg, m_min)
    set_threads(cfg.threads or None)
    material = Material(cfg.rho2d, cfg.Y, cfg.mu, cfg.gamma_n, cfg.g,
                        FORCE_POINT_CHORD if cfg.force_point == "chord" else FORCE_POINT_CENTROID,
                        mu_base=cfg.mu_base, rocking=cfg.rocking_damping)
    sim = Simulation(parts, material, dt, skin=cfg.skin * parts.mean_diameter, integrator=cfg.integrator)
    sim.guard = BlowUpGuard(cfg.domain_half_width, 2.0 * cfg.drop_height + 1.0, cfg.max_overlap,
                            cfg.max_energy_gain)
    return _Setup(cfg, parts, m_min, dt, sim)


def run(cfg: RunConfig, progress_stream=sys.stderr, checkpoint_every: float = CHECKPOINT_EVERY) -> Path:
    """Build the heap described by cfg and write its run directory; return its path."""
    t_wall = time.perf_counter()
    validate(cfg)
    out = refuse_existing(cfg)
    setup = _setup(cfg)
    with hold(out):  # held until the heap is built: no other process writes here meanwhile
        refuse_existing(cfg)  # again, now that no other process can start here
        return _build(setup, out, None, t_wall, progress_stream, checkpoint_every, first=True)


def resume(path, progress_stream=sys.stderr, checkpoint_every: float = CHECKPOINT_EVERY,
           threads: int | None = None) -> Path:
    """Go on with the interrupted run in ``path`` from its checkpoint; return its path."""
    t_wall = time.perf_counter()
    path = Path(path)
    if not path.is_dir():
        raise ConfigError(f"{path}: no such run directory")
    with hold(path):  # held until the heap is built: no other process resumes it meanwhile
        return _resume(path, t_wall, progress_stream, checkpoint_every, threads)


def _resume(path: Path, t_wall: float, progress_stream, checkpoint_every: float, threads) -> Path:
    try:
        meta = json.loads((path / "run.json").read_text())
    except (OSError, ValueError) as e:
        raise ConfigError(f"{path / 'run.json'}: cannot read it ({type(e).__name__}: {e})") from None
    if meta.get("engine") != "refsolver":
        raise ConfigError(f"{path}: a run of {meta.get('engine')!r}, not of refsolver")
    if meta.get("status") != "interrupted":
        kept = " (its last good checkpoint is kept)" if (path / checkpoint.NAME).is_file() else ""
        raise ConfigError(f"{path}: status {meta.get('status')!r}{kept}; only an interrupted run resumes")
    names = {f.name for f in fields(RunConfig)}
    unknown = sorted(set(meta.get("config", {})) - names)
    if unknown or "config" not in meta:
        raise ConfigError(f"{path / 'run.json'}: config from an unknown version of heapdip "
                          f"(unknown key(s) {', '.join(unknown) or 'config missing'})")
    cfg = RunConfig(**meta["config"])
    cfg.out, cfg.overwrite = str(path), True
    if threads is not None:
        cfg.threads = threads
    validate(cfg)
    setup = _setup(cfg)
    phase, wall_before = checkpoint.load(path / checkpoint.NAME, setup.sim, cfg.protocol)
    clear_cut_short_writes(path)
    return _build(setup, path, phase, t_wall - wall_before, progress_stream, checkpoint_every)


def _build(setup: _Setup, out: Path, phase, t_wall: float, progress_stream, checkpoint_every: float,
           first: bool = False) -> Path:
    """Run the protocol from ``phase`` (None: from the start) with checkpoints; write the end."""
    cfg, sim = setup.cfg, setup.sim
    events, layers, rate, after = plan_release(sim, cfg)
    snapshots = SnapshotRecorder(cfg.snapshot_every)
    if phase is not None:  # resumed: the snapshots taken before the checkpoint
        snapshots.reload(out, sim.time)
    resume_hint = f"`python -m refsolver resume {out}` goes on from its checkpoint"

    def write(result: dict, phase_now: dict | None = None, keep=(), overwrite=True) -> Path:
        meta = _metadata(setup, layers, result)
        files = {"keep_files": keep, "extra_files": snapshots.files()}
        if phase_now is not None:
            wall = time.perf_counter() - t_wall
            files["extra_files"][checkpoint.NAME] = lambda p: checkpoint.save(p, sim, phase_now, wall)
        return write_heap(out, cfg, sim, meta, sim.base_table(), sim.contact_table(), sim.t_release,
                          t_wall, overwrite=overwrite, **files)

    def write_so_far(phase_now: dict, overwrite=True):
        write({"status": "interrupted", "settle": phase_now.get("settle", {"reached": False}),
               "averaging_window": None,
               "status_reason": f"running, or stopped without a word, at step {sim.step}, t = "
                                f"{sim.time:.4f} s, {sim.n_active}/{cfg.n} particles released; "
                                f"{resume_hint}"}, phase_now, overwrite=overwrite)

    if first:  # the run directory exists, resumable, from the first step on
        write_so_far({"name": "release"}, overwrite=cfg.overwrite)
    note = busy_machine_note()
    if note and progress_stream is not None:
        print(note, file=progress_stream)
    bar = Progress(sim, cfg.n, rate, after, progress_stream)
    checkpointer = checkpoint.Checkpointer(write_so_far, checkpoint_every)

    def safe_point(phase_now: dict, stop: bool):
        snapshots(sim)
        checkpointer(phase_now, stop)

    result = build_heap(sim, cfg, events, bar, phase, safe_point)
    if result["status"] == "interrupted":
        result["status_reason"] += f"; {resume_hint}"
    return write(result, keep=() if result["status"] == "complete" else (checkpoint.NAME,))


def _metadata(setup: _Setup, layers, result: dict) -> dict:
    cfg, sim = setup.cfg, setup.sim
    meta = heap_metadata(cfg, setup.parts, setup.dt, setup.m_min, layers, result, sim)
    meta.update({
        "engine": "refsolver", "engine_version": __version__,
        "integrator": INTEGRATOR_NAMES[cfg.integrator],
        "events": {"multi_crossing_overlaps": int(sim.state.stats[STAT_MULTI_CROSS]),
                   "nested_overlaps": int(sim.state.stats[STAT_NESTED]),
                   "neighbour_rebuilds": sim.state.rebuilds},
        # the numba threads of the session that wrote this (a resumed run may have used others)
        "performance": {"threads": numba.get_num_threads()},
    })
    return meta
