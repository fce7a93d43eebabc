"""What a heap run records: the run.json entries every engine shares and the writing of the
run directory (the data contract of ``heapcore.contract``). No numba: the YADE scripts use
it too; each engine adds its own entries (engine, integrator, conversions, events).
"""
from __future__ import annotations

import os
import time
from pathlib import Path

import numpy as np

from heapcore.contract import ContractError, foreign_entries, is_run_directory, real_directory, write_run
from heapcore.config import (ConfigError, RunConfig, base_friction, dt_rule, law_label, law_switches,
                             tangential_stiffness)
from heapcore.protocols import HEAP_CLEARANCE, STREAM_MARGIN

NAME_MAX, PATH_MAX = 255, 4096  # bytes: Linux's limits on one name and on a whole path


def refuse_existing(cfg: RunConfig, resume_command: str) -> Path:
    """The output directory, refused in one line when it cannot take a new run: missing, a
    file, in a place that cannot be written, or already holding files (without overwrite; with
    it, unless the files are a heapdip run directory, which alone --overwrite replaces).
    resume_command: the engine's, named when the directory holds an unfinished run."""
    if not cfg.out:
        raise ConfigError("out: no output directory given")
    out = Path(cfg.out)
    too_long = next((part for part in out.parts if len(os.fsencode(part)) > NAME_MAX), None)
    if too_long or len(os.fsencode(str(out.absolute()))) > PATH_MAX:
        what = f"the name {too_long[:20]}... is longer than {NAME_MAX} bytes" if too_long else \
            f"the path is longer than {PATH_MAX} bytes"
        raise ConfigError(f"out: {what}; choose a shorter --out")
    try:
        real = real_directory(out)  # a symlink's target is written; a loop or `.` refused here
    except ContractError as e:
        raise ConfigError(str(e)) from None
    if out.exists() and not out.is_dir():
        raise ConfigError(f"{out} is a file, not a directory; --out names the run directory to write")
    existing = out.exists() and any(out.iterdir())
    if existing and not cfg.overwrite:
        if (out / "checkpoint.npz").is_file():
            raise ConfigError(f"{out} holds an unfinished run; `{resume_command} {out}` goes on "
                              f"with it, --overwrite starts afresh")
        raise ConfigError(f"{out} already holds files; refusing to overwrite (use --overwrite)")
    if existing and not is_run_directory(out):
        names = sorted(q.name for q in out.iterdir())
        shown = ", ".join(names[:3]) + (f" and {len(names) - 3} more" if len(names) > 3 else "")
        raise ConfigError(f"{out} holds files that are not a heapdip run ({shown}); --overwrite replaces "
                          f"only a run directory: move them, or choose another --out")
    parent = next((q for q in (out, *out.parents) if q.exists()), Path("."))
    if not os.access(parent, os.W_OK | os.X_OK):
        raise ConfigError(f"{out}: cannot write in {parent}")
    return real


def kept_note(out: Path, prog: str) -> str | None:
    """The line that says which of the user's files an --overwrite of the run ``out`` keeps
    (``heapcore.contract.foreign_entries``); None when there are none."""
    kept = foreign_entries(out)
    if not kept:
        return None
    shown = ", ".join(kept[:5]) + (f" and {len(kept) - 5} more" if len(kept) > 5 else "")
    return f"{prog}: note: {out}: --overwrite replaces only what heapdip wrote there; kept: {shown}"


def contact_law_record(cfg: RunConfig) -> dict:
    """run.json's "contact_law": the reading, its label and every switch, resolved."""
    return {"reading": cfg.law, "label": law_label(cfg), **law_switches(cfg)}


def heap_metadata(cfg: RunConfig, parts, dt: float, m_min: float, layers, result: dict, sim) -> dict:
    """run.json entries common to all engines: particles, material, time step, release,
    settling, averaging window, status, the whole configuration."""
    law = contact_law_record(cfg)
    return {
        "protocol": cfg.protocol,
        "particles": {"shape": "polygon", "spec": parts.spec.label, "n_corners": parts.spec.n_corners,
                      "a_range_m": list(parts.spec.a_range), "b_range_m": list(parts.spec.b_range),
                      "polydisperse": not parts.spec.monodisperse, "seed": cfg.seed,
                      "redrawn": parts.redrawn, "n_requested": cfg.n},
        "material": {"rho2d": cfg.rho2d, "Y": cfg.Y, "mu": cfg.mu, "gamma_n": cfg.gamma_n,
                     "Y_t": tangential_stiffness(cfg.Y), "force_point": law["force_point"],
                     # only when on (so the configurations of the runs before match)
                     **({"rocking_damping": cfg.rocking_damping} if cfg.rocking_damping else {}),
                     # the law's reading only when it is not the paper's as printed (so the
                     # configurations of the runs before match)
                     **({"law": law} if law["label"] != "paper1998" else {})},
        "contact_law": law,
        # the base's own friction only when it has one (so the configurations of the runs before match)
        **({"base_material": {"mu": base_friction(cfg)}} if cfg.mu_base is not None else {}),
        "g": cfg.g, "dt": dt,
        "dt_rule": dt_rule(cfg, m_min),
        "release": {"protocol": cfg.protocol, "drop_height_m": cfg.drop_height,
                    "release_speed_m_s": cfg.release_speed, "release_rate_per_s": cfg.release_rate,
                    "source_x_m": cfg.source_x, "ballistic_shortcut": cfg.ballistic,
                    # only when on (so the configurations of the runs before match)
                    **({"source_gap_m": cfg.source_gap} if cfg.source_gap else {}),
                    "layers": layers, "layer_gap_d": cfg.layer_gap,
                    "layer_settle_time_s": cfg.layer_settle_time},
        # how near the heap the shortcut creates a particle (heapcore.protocols.wedge); kept out
        # of "release", which names the configuration (postprocess.compare), since any such rule
        # gives the same physics
        "ballistic_shortcut_rule": (
            {"clearance_circumradii": {"heap_top": HEAP_CLEARANCE,
                                       "slowed_stream_beyond_touching": STREAM_MARGIN}}
            if cfg.ballistic and cfg.protocol == "wedge" else None),
        "settle": result["settle"], "averaging_window": result["averaging_window"], "counts": {},
        "steps": sim.step, "simulated_time_s": sim.time,
        "config": cfg.to_dict(),
        "status": result["status"], "status_reason": result["status_reason"],
    }


def write_heap(out: Path, cfg: RunConfig, sim, meta: dict, base: dict, contacts: dict,
               t_release, t_wall: float, overwrite: bool | None = None, **files) -> Path:
    """Write the run directory of the particles released so far (positions from the engine).
    ``overwrite`` defaults to the config's; ``files`` (extra_files, keep_files) go to write_run."""
    n = sim.n_active
    pos = sim.positions()
    parts = sim.particles
    particles = {"id": np.arange(n), "x": pos[:, 0], "y": pos[:, 1], "theta": pos[:, 2],
                 "area": parts.area[:n], "mass": parts.mass(cfg.rho2d)[:n], "a": parts.a[:n],
                 "b": parts.b[:n], "radius": np.full(n, np.nan), "t_release": np.asarray(t_release)[:n]}
    shapes = {i: parts.vertices[i] for i in range(n)}
    meta["wall_time_s"] = time.perf_counter() - t_wall
    perf = meta.setdefault("performance", {})
    perf["particle_steps"] = sim.particle_steps  # sum over steps of the particles in play
    if sim.particle_steps:
        perf["us_per_particle_step"] = 1e6 * meta["wall_time_s"] / sim.particle_steps
    try:
        return write_run(out, meta, particles, base, shapes=shapes, contacts=contacts,
                         overwrite=cfg.overwrite if overwrite is None else overwrite, **files)
    except ContractError as e:
        raise ConfigError(str(e)) from None
