"""The progress line of a heap build: what is done, what is left, the speed, an ETA.

numpy-free and engine-agnostic (YADE's scripts use it too): it reads the engine's ``time``,
``dt``, ``n_active``, ``step`` and ``particle_steps`` (the sum over steps of the particles in
play, the measure of work done).
"""
from __future__ import annotations

import math
import sys
import time


def hms(seconds: float) -> str:
    """A duration as H:MM:SS, hours unbounded; "?" when unknown."""
    if not math.isfinite(seconds):
        return "?"
    s = int(round(max(seconds, 0.0)))
    return f"{s // 3600}:{s % 3600 // 60:02d}:{s % 60:02d}"


class Progress:
    """One status line on stderr, refreshed at most once a second.

    The cost of a step grows with the particles in play, so the ETA projects the work left in
    particle-steps (particles still to come enter at the release rate) at the cost per
    particle-step measured so far. It counts the whole settle_max_time; settling usually ends
    sooner.
    """

    def __init__(self, sim, total_particles: int, release_rate: float, after_release_time: float,
                 stream=sys.stderr, every: float = 1.0):
        self.sim, self.total, self.rate = sim, total_particles, release_rate
        self.after, self.every = after_release_time, every
        self.stream, self.t0, self.last = stream, time.perf_counter(), 0.0
        self.enabled = stream is not None
        self.step0, self.work0 = sim.step, sim.particle_steps  # a resumed run starts from these
        self.release_end = None  # simulated time at the end of the release

    def particle_steps_left(self) -> float:
        """Particle-steps still to do: the release (particles entering at the release rate),
        then the time after it (the fall of the last one, all of settle_max_time, averaging)."""
        sim = self.sim
        if self.release_end is None:
            to_come = self.total - sim.n_active
            release = to_come / self.rate / sim.dt * 0.5 * (sim.n_active + self.total)
            return release + self.after / sim.dt * self.total
        return max(self.after - (sim.time - self.release_end), 0.0) / sim.dt * sim.n_active

    def update(self, phase: str, force: bool = False):
        now = time.perf_counter()
        if not self.enabled or (now - self.last < self.every and not force):
            return
        self.last = now
        sim, wall = self.sim, now - self.t0
        work = sim.particle_steps - self.work0
        cost = wall / work if work else math.nan  # s per particle-step
        eta = 0.0 if phase == "done" else self.particle_steps_left() * cost
        eta_txt = hms(eta)
        self.stream.write(f"\r{phase:<9} released {sim.n_active}/{self.total}  t = {sim.time:7.3f} s  "
                          f"{(sim.step - self.step0) / wall if wall else 0:8.0f} steps/s  ETA ~{eta_txt}   ")
        self.stream.flush()

    def release_done(self, t_end: float | None = None):
        """The release ended at simulated time t_end (s; default now)."""
        self.release_end = self.sim.time if t_end is None else t_end

    def close(self):
        if self.enabled:
            self.update("done", force=True)
            self.stream.write("\n")
