"""Checkpoints of a YADE heap on the polygon2d contact engine (issue 22): resumed, it takes the
very steps of the uninterrupted run and writes the same files, bit for bit.

A checkpoint is the polygon engines' file (``heapcore.checkpoint``: the header, the kernel's whole
``State``, contact history included) with YADE's side added as ``extra`` arrays:
- ``scene``: the bytes of ``O.save`` (YADE's own serialisation, exact: bodies with their
  positions, orientations, velocities v_{n-1/2}, shapes and masses, the engines, time and
  iteration, which Python cannot set);
- ``ori0``, ``theta0``, ``last``, ``fresh``, ``v0``: what polygon2d keeps between steps (the
  orientation and turn at creation, the state read last, the prisms whose first velocity is
  their creation's);
- ``particle_steps``: the work done so far.
cgal runs have no checkpoints: their law keeps Python objects per YADE interaction.
Taken only at a safe point of ``heapcore.protocols`` (between two ``O.run`` calls).
"""
import os
import tempfile

import numpy as np

from heapcore import checkpoint
from heapcore.config import ConfigError

SCENE_SUFFIX = ".yade.gz"  # O.save's binary format, gzipped


def save(path, heap, phase: dict, wall_time_s: float):
    """Write the checkpoint of ``heap`` (a YadeHeap on polygon2d) to path."""
    law, n = heap.law, heap.n_active
    with tempfile.TemporaryDirectory() as d:
        scene = os.path.join(d, "scene" + SCENE_SUFFIX)
        heap.O.save(scene)
        with open(scene, "rb") as fh:
            scene_bytes = np.frombuffer(fh.read(), np.uint8)
    extra = {"scene": scene_bytes, "ori0": law.ori0[:n], "theta0": law.theta0[:n], "last": law.last[:n],
             "fresh": law.fresh[:n], "v0": law.v0[:n], "particle_steps": np.int64(heap.particle_steps)}
    checkpoint.save(path, law.sim, phase, wall_time_s, extra=extra)


def load(path, heap, protocol: str):
    """Restore ``heap`` (built afresh from the run's own config) from the checkpoint at path;
    return the phase record and the wall time spent before it (s). One-line ConfigErrors as
    ``heapcore.checkpoint.load``'s, and when the file is not a YADE checkpoint."""
    phase, wall = checkpoint.load(path, heap.law.sim, protocol)
    extra = checkpoint.read_extra(path)
    missing = sorted({"scene", "ori0", "theta0", "last", "fresh", "v0", "particle_steps"} - set(extra))
    if missing:
        raise ConfigError(f"{path}: not a checkpoint of a YADE polygon2d run (no {', '.join(missing)})")
    with tempfile.TemporaryDirectory() as d:
        scene = os.path.join(d, "scene" + SCENE_SUFFIX)
        with open(scene, "wb") as fh:
            fh.write(extra["scene"].tobytes())
        heap.O.load(scene)
    heap.restore(heap.law.sim.state.n_active, extra)
    return phase, wall
