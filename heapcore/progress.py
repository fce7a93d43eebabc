"""The progress line of a heap build: what is done, what is left, the speed, an ETA.

numpy-free and engine-agnostic (YADE's scripts use it too): it reads the engine's ``time``,
``dt``, ``n_active``, ``step`` and ``particle_steps`` (the sum over steps of the particles in
play, the measure of work done). ``StatusLine`` writes it, and the sweep's line: overwritten in
place on a terminal, one line per update in a log.
"""
from __future__ import annotations

import math
import sys
import time

# s of wall time between two progress lines written to a stream that is not a terminal (a log
# file, a pipe): there each update is a line of its own, so a 5-hour sweep's log holds ~600 lines
# instead of thousands of \r-joined updates. The first and the last line are always written.
LOG_EVERY = 30.0


def on_terminal(stream) -> bool:
    """Whether ``stream`` is a terminal (False for None, a file, a pipe, an io.StringIO)."""
    try:
        return bool(stream.isatty())
    except (AttributeError, ValueError, OSError):  # no isatty, or a closed file
        return False


class StatusLine:
    """A status shown on ``stream``: on a terminal one line overwritten with \r, at most every
    ``every`` s; elsewhere one line per update ending in \n, at most every ``log_every`` s. The
    first update is always written, ``force`` writes at once, and ``end()`` writes the last text
    the throttle held back (a log ends on the final state) or, on a terminal, ends the line.
    ``stream`` None shows nothing."""

    def __init__(self, stream, every: float = 1.0, log_every: float = LOG_EVERY, clock=time.monotonic):
        self.stream, self.clock = stream, clock
        self.tty = on_terminal(stream)
        self.every = every if self.tty else max(every, log_every)
        self.last = -math.inf  # the first update is due whatever the clock reads
        self.held = None  # the text of the last update not written

    def due(self, force: bool = False) -> bool:
        """Whether an update now would be written."""
        return self.stream is not None and (force or self.clock() - self.last >= self.every)

    def show(self, text: str, force: bool = False):
        """Write ``text`` if due (or forced), else hold it for ``end()``."""
        if self.stream is None:
            return
        if not self.due(force):
            self.held = text
            return
        self.last, self.held = self.clock(), None
        # on a terminal the trailing spaces clear what a longer previous update left
        self.stream.write(f"\r{text}   " if self.tty else text.rstrip() + "\n")
        self.stream.flush()

    def end(self):
        """The last update if the throttle held it back; on a terminal, the end of the line."""
        if self.stream is None:
            return
        if self.held is not None:
            self.show(self.held, force=True)
        if self.tty:
            self.stream.write("\n")
            self.stream.flush()


def hms(seconds: float) -> str:
    """A duration as H:MM:SS, hours unbounded; "?" when unknown."""
    if not math.isfinite(seconds):
        return "?"
    s = int(round(max(seconds, 0.0)))
    return f"{s // 3600}:{s % 3600 // 60:02d}:{s % 60:02d}"


class Progress:
    """One status line on stderr, refreshed at most once a second on a terminal; in a log (not a
    terminal) one line per update, at most every ``log_every`` s (``StatusLine``).

    The cost of a step grows with the particles in play, so the ETA projects the work left in
    particle-steps (particles still to come enter at the release rate) at the cost per
    particle-step of the last ``window`` seconds of wall time (the cost per particle-step itself
    changes as the heap grows: YADE's falls with N, so the whole run's average overestimated a
    2600-prism wedge's rest by 70 %). It counts the whole settle_max_time; settling usually
    ends sooner.
    """

    def __init__(self, sim, total_particles: int, release_rate: float, after_release_time: float,
                 stream=sys.stderr, every: float = 1.0, window: float = 120.0, clock=time.perf_counter,
                 log_every: float = LOG_EVERY):
        self.sim, self.total, self.rate = sim, total_particles, release_rate
        self.after, self.window, self.clock = after_release_time, window, clock
        self.stream, self.t0 = stream, clock()
        self.line = StatusLine(stream, every, log_every, clock)
        self.samples = []  # (wall, particle_steps) at each refresh within the window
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

    def cost(self, now: float) -> float:
        """s per particle-step over the last ``window`` s (over the whole run until it spans that)."""
        sim = self.sim
        self.samples.append((now, sim.particle_steps))
        while len(self.samples) > 2 and now - self.samples[1][0] >= self.window:
            self.samples.pop(0)
        t_then, work_then = self.samples[0]
        if now - t_then < self.window:
            t_then, work_then = self.t0, self.work0
        work = sim.particle_steps - work_then
        return (now - t_then) / work if work else math.nan

    def eta(self, now: float) -> float:
        """Seconds of wall time still to go, at the recent cost per particle-step."""
        return self.particle_steps_left() * self.cost(now)

    def update(self, phase: str, force: bool = False, final: bool = False):
        if not self.enabled or not self.line.due(force):
            return
        now = self.clock()
        sim, wall = self.sim, now - self.t0
        eta_txt = "-" if final else hms(self.eta(now))
        self.line.show(f"{phase:<9} released {sim.n_active}/{self.total}  t = {sim.time:7.3f} s  "
                       f"{(sim.step - self.step0) / wall if wall else 0:8.0f} steps/s  ETA ~{eta_txt}", force=True)

    def release_done(self, t_end: float | None = None):
        """The release ended at simulated time t_end (s; default now)."""
        self.release_end = self.sim.time if t_end is None else t_end

    def close(self, status: str = "complete"):
        """The last line: "done", or "stopped" / "failed" when the run did not complete."""
        if self.enabled:
            self.update({"complete": "done", "interrupted": "stopped"}.get(status, status), force=True, final=True)
            self.line.end()
