"""Checkpoints of a heap run (issue 6): the engine's whole state (a dataclass of arrays and
scalars: ``polycontact.model.State`` for refsolver and YADE's polygon2d) plus where the protocol
stands.

A checkpoint is taken only at a *safe point* of ``heapcore.protocols`` (a yield of the release,
of the settling or of the averaging), where the engine state and the phase record are all the
protocols need to go on; so a run resumed from it takes exactly the steps the uninterrupted run
took and writes the same files, bit for bit (docs/refsolver.md, "Checkpoints"). It is written
into the run directory together with a snapshot of the run so far (``record.write_heap``, one
atomic directory exchange), every ``every_s`` seconds of wall time and when a signal asks the
run to stop.

File: ``checkpoint.npz`` (numpy, no pickles): ``header`` (JSON: format, heapdip version, N, dt,
integrator, phase, wall time so far) and one array ``state.<field>`` per field of State. (Before
0.3 the integrator's state was called ``gear`` and the integrator was always Gear.)
"""
from __future__ import annotations

import json
import os
import zipfile
from dataclasses import fields
from pathlib import Path

import numpy as np

from heapcore import __version__, resumable, same_heaps
from heapcore.config import ConfigError

NAME = resumable.NAME
FORMAT = 1
_SCALARS = {"int": int, "float": float, "bool": bool}


def save(path: Path, sim, phase: dict, wall_time_s: float, extra: dict | None = None):
    """Write the checkpoint of ``sim`` at a safe point of ``phase`` to path, fsynced. ``extra``:
    arrays of an engine that drives ``sim`` from outside (YADE's scene, yade_scripts/
    scene_checkpoint.py), stored as ``extra.<name>`` and read back by ``read_extra``."""
    header = {"format": FORMAT, "heapdip_version": __version__, "n": len(sim.particles),
              "dt": sim.dt, "integrator": sim.integrator, "phase": phase, "wall_time_s": wall_time_s}
    arrays = {f"state.{f.name}": np.asarray(getattr(sim.state, f.name)) for f in fields(sim.state)}
    arrays.update({f"extra.{k}": np.asarray(v) for k, v in (extra or {}).items()})
    with open(path, "wb") as fh:
        np.savez(fh, header=np.array(json.dumps(header)), **arrays)
        fh.flush()
        os.fsync(fh.fileno())


def load(path: Path, sim, protocol: str) -> tuple[dict, float]:
    """Restore ``sim`` (built from the run's own config, of this protocol) from the checkpoint
    at path; return the phase record and the wall time spent before it (s). Raises ConfigError
    in one line when the file is missing, broken, of another format, of a heapdip version that
    builds other heaps (``heapcore.same_heaps``), or of other particles."""
    path = Path(path)
    if not path.is_file():
        raise ConfigError(f"{path}: no checkpoint to resume from")
    try:
        with np.load(path, allow_pickle=False) as z:
            header = json.loads(str(z["header"]))
            data = {k[len("state."):]: z[k] for k in z.files if k.startswith("state.")}
    except (OSError, ValueError, KeyError, EOFError, zipfile.BadZipFile, json.JSONDecodeError) as e:
        raise ConfigError(f"{path}: truncated or corrupt checkpoint ({type(e).__name__}: {e})") from None
    if header.get("format") != FORMAT:
        raise ConfigError(f"{path}: checkpoint format {header.get('format')!r} is unknown to this heapdip "
                          f"(it reads format {FORMAT})")
    if not same_heaps(header.get("heapdip_version"), protocol):
        raise ConfigError(f"{path}: checkpoint of heapdip {header.get('heapdip_version')!r}, this is "
                          f"{__version__}; a resumed run would not repeat the old one")
    if header.get("integrator", "gear") != sim.integrator:
        raise ConfigError(f"{path}: checkpoint of the {header.get('integrator', 'gear')} integrator, the run's "
                          f"config gives {sim.integrator}")
    if "motion" not in data and "gear" in data:  # written before 0.3
        data["motion"] = data.pop("gear")
    if header["n"] != len(sim.particles) or header["dt"] != sim.dt:
        raise ConfigError(f"{path}: checkpoint of {header['n']} particles at dt = {header['dt']:g} s, "
                          f"the run's config gives {len(sim.particles)} at dt = {sim.dt:g} s")
    State = type(sim.state)  # the engine's state class, which the checkpoint must fill
    missing = [f.name for f in fields(State) if f.name not in data]
    if missing:
        raise ConfigError(f"{path}: checkpoint lacks state field(s) {', '.join(missing)}")
    values = {}
    for f in fields(State):
        v = data[f.name]
        values[f.name] = _SCALARS[f.type](v[()]) if f.type in _SCALARS else np.array(v)
    state = State(**values)
    if not np.array_equal(state.body, sim.state.body):
        raise ConfigError(f"{path}: the checkpoint's particles are not those the run's config generates")
    sim.restore(state)
    return header["phase"], float(header["wall_time_s"])


def read_extra(path: Path) -> dict:
    """The ``extra`` arrays of the checkpoint at path (after ``load`` has checked it)."""
    with np.load(path, allow_pickle=False) as z:
        return {k[len("extra."):]: z[k] for k in z.files if k.startswith("extra.")}
