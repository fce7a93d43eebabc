"""Snapshots of a heap while it is built (issue 21; the growth history of postprocess.growth).

Every ``every_s`` seconds of simulated time, at the first safe point of the protocol at or after
k * every_s (k = 1, 2, ...), the positions and velocities of the
particles in play are kept. They go into the
run directory's ``snapshots/`` folder with every write of it (the checkpoints' included), so a
resumed run reads back the ones taken before its checkpoint and goes on taking the same ones
the uninterrupted run took. Layout: ``heapcore.contract.write_snapshots``.

numpy only: the YADE scripts use it too (any engine of heapcore.protocols' interface with
``contact_counts()``, the (n_active,) number of contacts of each particle, the base's included;
an engine with ``base_forces()``, the (n_active,) normal force of the base on each particle (N)
and the x of its force point (m, NaN without a contact), has them kept too).
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from heapcore.contract import SNAPSHOT_DIR, read_snapshots, write_snapshots


class SnapshotRecorder:
    """Call it at every safe point with the engine; ``write(path)`` writes the folder (an
    ``extra_files`` writer of ``heapcore.contract.write_run``). ``every_s`` None or 0: off."""

    def __init__(self, every_s: float | None):
        self.every_s = float(every_s) if every_s else 0.0
        self.snapshots: list[tuple[float, dict]] = []

    @property
    def on(self) -> bool:
        return self.every_s > 0.0

    def _next_time(self) -> float:
        if not self.snapshots:
            return self.every_s
        return (math.floor(self.snapshots[-1][0] / self.every_s + 1e-9) + 1) * self.every_s

    def __call__(self, sim):
        if not self.on or sim.time < self._next_time() * (1.0 - 1e-12):
            return
        pos, vel = np.array(sim.positions(), dtype=float), np.array(sim.velocities(), dtype=float)
        table = {"id": np.arange(len(pos)), "x": pos[:, 0], "y": pos[:, 1], "theta": pos[:, 2],
                 "vx": vel[:, 0], "vy": vel[:, 1], "omega": vel[:, 2], "n_contacts": sim.contact_counts()}
        if hasattr(sim, "base_forces"):
            table["base_fn"], table["base_x"] = sim.base_forces()
        self.snapshots.append((float(sim.time), table))

    def write(self, folder: Path):
        write_snapshots(folder, self.snapshots)

    def files(self) -> dict:
        """The ``extra_files`` entry of a run directory's write (none when off)."""
        return {SNAPSHOT_DIR: self.write} if self.on else {}

    def reload(self, run_dir: Path, up_to_time: float):
        """The snapshots a run directory holds that were taken by ``up_to_time`` (s): those of the
        checkpoint a run resumes from."""
        if self.on and (Path(run_dir) / SNAPSHOT_DIR).is_dir():
            self.snapshots = [(t, tab) for t, tab in read_snapshots(run_dir) if t <= up_to_time]
