"""Build one heap and write its run directory (the Python API behind ``python -m refsolver run``).

Orchestration only: generate the particles, release them by the protocol, settle, average the
base forces, write the data contract. Ctrl-C or SIGTERM writes the run so far, marked
``interrupted``.
"""
from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

from refsolver import __version__
from refsolver.blowup import BlowUpGuard
from refsolver.config import RunConfig, validate
from refsolver.forces import FORCE_POINT_CENTROID, FORCE_POINT_CHORD, STAT_MULTI_CROSS, STAT_NESTED
from refsolver.numba_setup import set_threads
from refsolver.particles import generate
from refsolver.progress import Progress
from refsolver.record import heap_metadata, refuse_existing, write_heap
from refsolver.protocols import build_heap, plan_release
from refsolver.simulation import Material, Simulation, stable_dt


def run(cfg: RunConfig, progress_stream=sys.stderr) -> Path:
    """Build the heap described by cfg and write its run directory; return its path."""
    t_wall = time.perf_counter()
    validate(cfg)
    out = refuse_existing(cfg)
    parts = generate(cfg.particles, cfg.n, cfg.seed)
    m_min = float(parts.mass(cfg.rho2d).min())
    validate(cfg, m_min)
    dt = cfg.dt or stable_dt(m_min, cfg.Y)
    set_threads(cfg.threads or None)
    material = Material(cfg.rho2d, cfg.Y, cfg.mu, cfg.gamma_n, cfg.g,
                        FORCE_POINT_CHORD if cfg.force_point == "chord" else FORCE_POINT_CENTROID)
    sim = Simulation(parts, material, dt, skin=cfg.skin * parts.mean_diameter)
    sim.guard = BlowUpGuard(cfg.domain_half_width, 2.0 * cfg.drop_height + 1.0, cfg.max_overlap)

    events, layers, rate, after = plan_release(sim, cfg)
    bar = Progress(sim, cfg.n, rate, after, progress_stream)
    result = build_heap(sim, cfg, events, bar)

    meta = heap_metadata(cfg, parts, dt, m_min, layers, result, sim)
    meta.update({
        "engine": "refsolver", "engine_version": __version__,
        "integrator": "Gear predictor-corrector, 5th order, two corrector iterations",
        "events": {"multi_crossing_overlaps": int(sim.state.stats[STAT_MULTI_CROSS]),
                   "nested_overlaps": int(sim.state.stats[STAT_NESTED]),
                   "neighbour_rebuilds": sim.state.rebuilds},
    })
    return write_heap(out, cfg, sim, meta, _base_table(sim), _contact_table(sim), sim.state.t_release, t_wall)


def _base_table(sim: Simulation) -> dict:
    """base_contacts.csv: averaged over the window, or (stopped before it) the last evaluation."""
    s = sim.state
    n = s.n_active
    if s.avg_samples > 0:
        on = np.flatnonzero(s.avg_fn[:n] > 0.0)
        return {"particle_id": on, "x": s.avg_fnx[on] / s.avg_fn[on], "fn": s.avg_fn[on] / s.avg_samples,
                "ft": s.avg_ft[on] / s.avg_samples}
    on, out_b = sim.base_contacts()
    return {"particle_id": on, "x": out_b[:, 4], "fn": out_b[:, 2], "ft": out_b[:, 3]}


def _contact_table(sim: Simulation) -> dict:
    ci, cj, co = sim.contacts()
    return {"i": ci, "j": cj, "x": co[:, 4], "y": co[:, 5], "nx": co[:, 6], "ny": co[:, 7],
            "fn": co[:, 2], "ft": co[:, 3]}
