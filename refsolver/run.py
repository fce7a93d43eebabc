"""Build one heap and write its run directory (the Python API behind ``python -m refsolver run``).

Orchestration only: generate the particles, release them by the protocol, settle, average the
base forces, write the data contract. Ctrl-C or SIGTERM writes the run so far, marked
``interrupted``.
"""
from __future__ import annotations

import math
import signal
import sys
import time
from pathlib import Path

import numpy as np

from postprocess.contract import ContractError, write_run
from refsolver import __version__
from refsolver.config import ConfigError, RunConfig, validate
from refsolver.forces import FORCE_POINT_CENTROID, FORCE_POINT_CHORD, STAT_MULTI_CROSS, STAT_NESTED
from refsolver.numba_setup import set_threads
from refsolver.particles import generate
from refsolver.protocols import ReleaseError, advance_to, layer_widths, layered, wedge
from refsolver.simulation import Material, Simulation, stable_dt


class Progress:
    """One status line on stderr, refreshed at most once a second: what is done, what is
    left, the speed and an ETA in wall time. The ETA is an upper bound: it counts the whole
    settle_max_time, and settling usually ends sooner."""

    def __init__(self, sim: Simulation, total_particles: int, planned_time: float, stream=sys.stderr):
        self.sim, self.total, self.planned = sim, total_particles, planned_time
        self.stream, self.t0, self.last = stream, time.perf_counter(), 0.0
        self.enabled = stream is not None

    def update(self, phase: str, force: bool = False):
        now = time.perf_counter()
        if not self.enabled or (now - self.last < 1.0 and not force):
            return
        self.last = now
        s, wall = self.sim.state, now - self.t0
        rate = s.time / wall if wall > 0 else 0.0
        eta = (self.planned - s.time) / rate if rate > 0 else math.inf
        eta_txt = time.strftime("%H:%M:%S", time.gmtime(max(eta, 0))) if math.isfinite(eta) else "?"
        self.stream.write(f"\r{phase:<9} released {s.n_active}/{self.total}  t = {s.time:7.3f} s  "
                          f"{s.step / wall if wall else 0:8.0f} steps/s  ETA <= {eta_txt}   ")
        self.stream.flush()

    def close(self):
        if self.enabled:
            self.update("done", force=True)
            self.stream.write("\n")


class _Terminated(Exception):
    pass


def _sigterm(signum, frame):
    raise _Terminated()


def run(cfg: RunConfig, progress_stream=sys.stderr) -> Path:
    """Build the heap described by cfg and write its run directory; return its path."""
    t_wall = time.perf_counter()
    validate(cfg)
    out = Path(cfg.out)
    if not cfg.out:
        raise ConfigError("out: no output directory given")
    if out.exists() and any(out.iterdir()) and not cfg.overwrite:
        raise ConfigError(f"{out} already holds files; refusing to overwrite (use --overwrite)")
    parts = generate(cfg.particles, cfg.n, cfg.seed)
    m_min = float(parts.mass(cfg.rho2d).min())
    validate(cfg, m_min)
    dt = cfg.dt or stable_dt(m_min, cfg.Y)
    set_threads(cfg.threads or None)
    material = Material(cfg.rho2d, cfg.Y, cfg.mu, cfg.gamma_n, cfg.g,
                        FORCE_POINT_CHORD if cfg.force_point == "chord" else FORCE_POINT_CENTROID)
    d_mean = float(np.mean(2.0 * np.sqrt(parts.area / np.pi)))
    sim = Simulation(parts, material, dt, skin=cfg.skin * d_mean)

    if cfg.protocol == "wedge":
        events = wedge(sim, cfg)
        fall = math.sqrt(2 * cfg.drop_height / cfg.g)
        planned = cfg.n / cfg.release_rate + fall + cfg.settle_max_time + cfg.average_time
        layers = None
    else:
        widths, layers = layer_widths(cfg, d_mean, float(parts.area.mean()))
        events = layered(sim, cfg, widths)
        planned = len(widths) * cfg.layer_settle_time + cfg.settle_max_time + cfg.average_time
    bar = Progress(sim, cfg.n, planned, progress_stream)
    status, reason = "complete", ""
    settle = {"speed_below_m_s": cfg.settle_speed, "mean_ke_below_J": cfg.settle_ke,
              "max_time_s": cfg.settle_max_time, "reached": False}
    window = None
    old_handler = signal.signal(signal.SIGTERM, _sigterm)
    try:
        for _ in events:
            bar.update("release")
        t_last = sim.state.time
        chunk = max(1, int(round(0.01 / dt)))
        while True:
            v = sim.velocities()
            speed = float(np.max(np.hypot(v[:, 0], v[:, 1])))
            ke = float(np.mean(sim.kinetic_energy()))
            if speed < cfg.settle_speed and ke < cfg.settle_ke:
                settle["reached"] = True
                break
            if sim.state.time - t_last >= cfg.settle_max_time:
                break
            sim.run(chunk)
            bar.update("settle")
        settle.update(time_after_last_release_s=sim.state.time - t_last, max_speed_m_s=speed,
                      mean_ke_J=ke)
        sim.start_averaging()
        t0 = sim.state.time
        advance_to(sim, t0 + cfg.average_time)
        bar.update("average")
        window = {"t_start_s": t0, "t_end_s": sim.state.time, "samples": sim.state.avg_samples}
    except ReleaseError as e:
        status, reason = "failed", str(e)
    except (KeyboardInterrupt, _Terminated) as e:
        status = "interrupted"
        reason = (f"{'SIGTERM' if isinstance(e, _Terminated) else 'SIGINT'} at step {sim.state.step}, "
                  f"t = {sim.state.time:.4f} s, {sim.state.n_active}/{cfg.n} particles released")
    finally:
        signal.signal(signal.SIGTERM, old_handler)
        bar.close()

    meta = {
        "engine": "refsolver", "engine_version": __version__, "protocol": cfg.protocol,
        "particles": {"shape": "polygon", "spec": parts.spec.label, "n_corners": parts.spec.n_corners,
                      "a_range_m": list(parts.spec.a_range), "b_range_m": list(parts.spec.b_range),
                      "polydisperse": not parts.spec.monodisperse, "seed": cfg.seed,
                      "redrawn": parts.redrawn, "n_requested": cfg.n},
        "material": {"rho2d": cfg.rho2d, "Y": cfg.Y, "mu": cfg.mu, "gamma_n": cfg.gamma_n,
                     "Y_t": 2.0 / 7.0 * cfg.Y, "force_point": cfg.force_point},
        "g": cfg.g, "dt": dt,
        "dt_rule": {"formula": "0.1 pi sqrt(m_min / Y)", "value_s": stable_dt(m_min, cfg.Y),
                    "forced": cfg.dt is not None and cfg.force_dt},
        "integrator": "Gear predictor-corrector, 5th order, two corrector iterations",
        "release": {"protocol": cfg.protocol, "drop_height_m": cfg.drop_height,
                    "release_speed_m_s": cfg.release_speed, "release_rate_per_s": cfg.release_rate,
                    "source_x_m": cfg.source_x, "ballistic_shortcut": cfg.ballistic,
                    "layers": layers, "layer_gap_d": cfg.layer_gap,
                    "layer_settle_time_s": cfg.layer_settle_time},
        "settle": settle, "averaging_window": window, "counts": {},
        "steps": sim.state.step, "simulated_time_s": sim.state.time,
        "events": {"multi_crossing_overlaps": int(sim.state.stats[STAT_MULTI_CROSS]),
                   "nested_overlaps": int(sim.state.stats[STAT_NESTED]),
                   "neighbour_rebuilds": sim.state.rebuilds},
        "config": cfg.to_dict(),
        "status": status, "status_reason": reason,
    }
    return _write(out, sim, meta, cfg.overwrite, t_wall)


def _write(out: Path, sim: Simulation, meta: dict, overwrite: bool, t_wall: float) -> Path:
    s = sim.state
    n = s.n_active
    pos = s.gear[0, :n]
    parts = sim.particles
    particles = {"id": np.arange(n), "x": pos[:, 0], "y": pos[:, 1], "theta": pos[:, 2],
                 "area": parts.area[:n], "mass": s.mass[:n], "a": parts.a[:n], "b": parts.b[:n],
                 "radius": np.full(n, np.nan), "t_release": s.t_release[:n]}
    if s.avg_samples > 0:
        on = np.flatnonzero(s.avg_fn[:n] > 0.0)
        fn = s.avg_fn[on] / s.avg_samples
        base = {"particle_id": on, "x": s.avg_fnx[on] / s.avg_fn[on], "fn": fn,
                "ft": s.avg_ft[on] / s.avg_samples}
    else:  # interrupted before the window: the last evaluation
        on, out_b = sim.base_contacts()
        base = {"particle_id": on, "x": out_b[:, 4], "fn": out_b[:, 2], "ft": out_b[:, 3]}
    ci, cj, co = sim.contacts()
    contacts = {"i": ci, "j": cj, "x": co[:, 4], "y": co[:, 5], "nx": co[:, 6], "ny": co[:, 7],
                "fn": co[:, 2], "ft": co[:, 3]}
    shapes = {i: parts.vertices[i] for i in range(n)}
    meta["wall_time_s"] = time.perf_counter() - t_wall
    try:
        return write_run(out, meta, particles, base, shapes=shapes, contacts=contacts, overwrite=overwrite)
    except ContractError as e:
        raise ConfigError(str(e)) from None
