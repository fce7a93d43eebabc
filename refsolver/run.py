"""Build one heap and write its run directory (the Python API behind ``python -m refsolver run``
and ``python -m refsolver resume``).

Orchestration only: generate the particles, release them by the protocol, settle, average the
base forces, write the data contract. The run directory exists from the first step on, marked
``interrupted`` with a checkpoint (heapcore.checkpoint), renewed every ``checkpoint_every``
seconds of wall time and at Ctrl-C or SIGTERM, until the run ends: ``complete`` (the checkpoint
goes), ``failed`` (the last good checkpoint stays) or ``interrupted`` (resume it).
"""
from __future__ import annotations

import sys
import time
from dataclasses import dataclass, replace
from pathlib import Path

import numba

from heapcore.contract import clear_cut_short_writes
from heapcore import __version__, checkpoint
from polycontact.blowup import BlowUpGuard
from heapcore.config import ConfigError, RunConfig, resolve_law, validate, time_step
from polycontact.forces import STAT_MULTI_CROSS, STAT_NESTED
from polycontact.numba_setup import busy_machine_note, set_threads
from heapcore.particles import Particles, generate
from heapcore.record import heap_metadata, kept_note, refuse_existing
from heapcore.run_lock import hold, lock_file
from heapcore.resumable import build_resumable, interrupted_config
from refsolver.simulation import Material, Simulation

CHECKPOINT_EVERY = 300.0  # s of wall time between checkpoints, by default
INTEGRATOR_NAMES = {  # run.json's "integrator"; config.integrator names it in a word
    "gear": "Gear predictor-corrector, 5th order, two corrector iterations",
    "leapfrog": "leapfrog (velocity Verlet), one force evaluation per step",
}

RESUME = "python -m refsolver resume"  # how an unfinished run goes on (named in the refusals)


@dataclass
class _Setup:
    cfg: RunConfig
    parts: Particles
    m_min: float  # kg
    dt: float  # s
    sim: Simulation


def _setup(cfg: RunConfig, threads: int | None = None) -> _Setup:
    """Particles, time step and engine of a validated config (the same for a resumed run, which
    may run on other ``threads`` than cfg's, the run's own)."""
    parts = generate(cfg.particles, cfg.n, cfg.seed)
    m_min = float(parts.mass(cfg.rho2d).min())
    validate(cfg, m_min)
    resolve_law(cfg)  # run.json records every switch of the law
    dt = time_step(cfg, m_min)
    set_threads((cfg.threads if threads is None else threads) or None)
    sim = Simulation(parts, Material.from_config(cfg), dt, skin=cfg.skin * parts.mean_diameter, integrator=cfg.integrator)
    sim.guard = BlowUpGuard(cfg.domain_half_width, 2.0 * cfg.drop_height + 1.0, cfg.max_overlap,
                            cfg.max_energy_gain)
    return _Setup(cfg, parts, m_min, dt, sim)


def run(cfg: RunConfig, progress_stream=sys.stderr, checkpoint_every: float = CHECKPOINT_EVERY) -> Path:
    """Build the heap described by cfg and write its run directory; return its path."""
    t_wall = time.perf_counter()
    validate(cfg)
    setup = _setup(cfg)  # every value checked (the time step needs the particles) before the out check
    out = refuse_existing(cfg, RESUME)
    with hold(out):  # held until the heap is built: no other process writes here meanwhile
        refuse_existing(cfg, RESUME)  # again, now that no other process can start here
        if cfg.overwrite and kept_note(out, "refsolver"):
            print(kept_note(out, "refsolver"), file=sys.stderr)
        return _build(setup, out, None, t_wall, progress_stream, checkpoint_every, first=True)


def resume(path, progress_stream=sys.stderr, checkpoint_every: float = CHECKPOINT_EVERY,
           threads: int | None = None) -> Path:
    """Go on with the interrupted run in ``path`` from its checkpoint; return its path."""
    t_wall = time.perf_counter()
    path = Path(path)
    if not path.is_dir():
        raise ConfigError(f"{path}: no such run directory")
    if not lock_file(path).exists():
        _resumable_config(path, threads)  # refused here, before a lock file is made beside it
    with hold(path):  # held until the heap is built: no other process resumes it meanwhile
        return _resume(path, t_wall, progress_stream, checkpoint_every, threads)


def _resumable_config(path: Path, threads: int | None) -> RunConfig:
    """The checked config of the interrupted run in path (``threads``, if given, checked with it:
    the session's, not the run's, which run.json keeps)."""
    cfg = interrupted_config(path, "refsolver", RunConfig)
    validate(cfg if threads is None else replace(cfg, threads=threads))
    return cfg


def _resume(path: Path, t_wall: float, progress_stream, checkpoint_every: float, threads) -> Path:
    cfg = _resumable_config(path, threads)  # again, now that no other process can change it
    setup = _setup(cfg, threads)
    phase, wall_before = checkpoint.load(path / checkpoint.NAME, setup.sim, cfg.protocol)
    clear_cut_short_writes(path)
    return _build(setup, path, phase, t_wall - wall_before, progress_stream, checkpoint_every)


def _build(setup: _Setup, out: Path, phase, t_wall: float, progress_stream, checkpoint_every: float,
           first: bool = False) -> Path:
    """Run the protocol from ``phase`` (None: from the start) with checkpoints; write the end."""
    sim = setup.sim
    return build_resumable(sim, setup.cfg, out, phase, t_wall, progress_stream, checkpoint_every,
                           metadata=lambda layers, result: _metadata(setup, layers, result),
                           save=lambda p, phase_now, wall: checkpoint.save(p, sim, phase_now, wall),
                           resume_hint=f"`python -m refsolver resume {out}` goes on from its checkpoint",
                           first=first, note=busy_machine_note())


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
