"""The two ways of building a heap (docs/model.md "The two ways of building a heap"; paper Sec. 2.1, 3),
and the settling that follows them.

Each protocol is an iterator of release events over a running engine: it decides when and
where the next particles enter and advances the engine in between. The engine is anything that
implements ``Engine`` below (refsolver's ``Simulation``, YADE's ``YadeHeap`` in
``yade_scripts/``).

Resumable: every ``yield`` of the protocols, of ``settle_heap`` and of ``wait_until`` (the
averaging window) is a *safe point*, where all they need to go on is the engine's state (and the phase record of
``build_heap``): started afresh on an engine restored from a checkpoint taken there, they do
exactly what the uninterrupted run did next (issue 6, docs/refsolver.md).

numpy only: YADE's Python imports this module too.
"""
from __future__ import annotations

import contextlib
import math
import signal
from typing import Protocol, runtime_checkable

import numpy as np

from heapcore.config import RunConfig
from heapcore.errors import EngineError, ReleaseError  # noqa: F401  (raised by the protocols and the engines)


@runtime_checkable
class Engine(Protocol):
    """What the protocols need of an engine: its particles, its clock, its state, and four
    actions. tests/test_architecture.py checks that every polygon engine of heapdip has them."""

    particles: object  # heapcore.particles.Particles, released in their order
    dt: float  # s

    @property
    def time(self) -> float: ...  # simulated time, s

    @property
    def n_active(self) -> int: ...  # particles released so far

    @property
    def radius(self) -> np.ndarray: ...  # (N,) circumradius of every particle, m

    @property
    def t_release(self) -> np.ndarray: ...  # (N,) release times, s (NaN: not released)

    @property
    def averaging_samples(self) -> int: ...  # steps summed since start_averaging

    def positions(self) -> np.ndarray: ...  # (n_active, 3) x, y, theta (m, m, rad)

    def velocities(self) -> np.ndarray: ...  # (n_active, 3) vx, vy, omega (m/s, m/s, rad/s)

    def kinetic_energy(self) -> np.ndarray: ...  # (n_active,) J

    def activate(self, x: float, y: float, theta: float, vx: float, vy: float, omega: float,
                 t_release: float): ...  # bring the next particle in

    def run(self, n_steps: int) -> None: ...  # advance by n_steps steps of dt

    def start_averaging(self) -> None: ...  # from now on, sum the base forces every step


FALLING_SPEED = 1.0  # m/s: particles moving down faster than this are in the falling stream
HEAP_CLEARANCE = 4.0  # circumradii: a falling point is created this far above the heap's top
STREAM_MARGIN = 0.25  # circumradii beyond touching, to a slowed particle of the stream
HEAP_SPEED = 0.5  # m/s: a particle that has hit something and moves slower is part of the heap


def heap_top(sim, g: float) -> float:
    """Highest point (m) that any particle not falling down the stream can reach: centre y +
    circumradius, plus the ballistic rise vy^2 / 2g of a particle bouncing upwards."""
    return highest_reach(sim, g)[0]


def highest_reach(sim, g: float) -> tuple[float, int | None]:
    """heap_top and the particle that reaches it (None when there is none)."""
    n = sim.n_active
    if n == 0:
        return 0.0, None
    vy = sim.velocities()[:, 1]
    up = vy > -FALLING_SPEED
    if not up.any():
        return 0.0, None
    rise = np.maximum(vy, 0.0) ** 2 / (2.0 * g)
    reach = np.where(up, sim.positions()[:, 1] + sim.radius[:n] + rise, -np.inf)
    i = int(np.argmax(reach))
    return float(reach[i]), i


def heap_surface_top(sim, max_speed: float = HEAP_SPEED) -> float:
    """Highest point (m) of the particles that make the heap: those that have hit something
    and move slower than ``max_speed`` (centre y + circumradius); 0 before there are any. A
    particle still falling from the source has neither a sideways speed nor a spin (it was
    created with none), so it is left out however slowly it falls; so are the bouncing ones,
    whose passing rise would make a source that follows this top jump up and down."""
    if sim.n_active == 0:
        return 0.0
    v = sim.velocities()
    return _highest(sim, ~_falling_from_source(v) & (np.hypot(v[:, 0], v[:, 1]) < max_speed))


def _falling_from_source(v: np.ndarray) -> np.ndarray:
    """(n,) whether each particle still falls as it left the source: created without a sideways
    speed or a spin, it has neither until it hits something. v: (n, 3) velocities."""
    return (v[:, 0] == 0.0) & (v[:, 2] == 0.0)


def _highest(sim, which: np.ndarray) -> float:
    """Highest point (m) of the particles ``which`` (centre y + circumradius); 0 for none."""
    if not which.any():
        return 0.0
    return float(np.max((sim.positions()[:, 1] + sim.radius[:sim.n_active])[which]))


def stream_top(sim, x: float, y: float, v: float, reach: float) -> float:
    """Highest point (m) below y of the particles falling down the stream (vy <= -FALLING_SPEED)
    but slower than v, whose centres lie within ``reach`` of the column x: centre y +
    circumradius; 0 when there is none.

    heap_top leaves the stream's particles out: released earlier, a particle still in free fall
    is faster than the one behind it, which never comes nearer in the air. But one that has hit
    the pile at the apex can still be moving down at more than FALLING_SPEED, slower than the
    one behind it, which must be created before it gets there.
    """
    n = sim.n_active
    if n == 0:
        return 0.0
    pos, vy = sim.positions(), sim.velocities()[:, 1]
    slowed = ((vy <= -FALLING_SPEED) & (-vy < v) & (np.abs(pos[:, 0] - x) < reach)
              & (pos[:, 1] < y))
    if not slowed.any():
        return 0.0
    return float(np.max((pos[:, 1] + sim.radius[:n])[slowed]))


def blocker(sim, x: float, y: float, r: float) -> int | None:
    """Index of an active particle that a particle of circumradius r at (x, y) could touch, or
    None when there is none."""
    n = sim.n_active
    if n == 0:
        return None
    pos = sim.positions()
    d2 = (pos[:, 0] - x) ** 2 + (pos[:, 1] - y) ** 2
    hit = np.flatnonzero(d2 <= (sim.radius[:n] + r) ** 2)
    return int(hit[0]) if len(hit) else None


def steps_to(sim, t: float) -> int:
    """Whole steps from now to the first step at or after time t (s); 0 when already there."""
    return max(math.ceil((t - sim.time) / sim.dt - 1e-9), 0)


def advance_to(sim, t: float):
    """Advance by whole steps to the first step at or after time t (s)."""
    n = steps_to(sim, t)
    if n > 0:
        sim.run(n)


def wait_until(sim, t: float, chunk: float):
    """Advance to time t (s) in pieces of at most ``chunk`` seconds, yielding after each: a safe
    point, since a restarted wait_until(sim, t, chunk) goes on the same way."""
    while steps_to(sim, t) > 0:
        advance_to(sim, min(sim.time + chunk, t))
        yield


def wedge(sim, cfg: RunConfig, check_every: float = 1e-3):
    """Point source above x = source_x: particle k leaves the height H = drop_height at
    t_k = k / release_rate with v_0 = release_speed downwards.

    Ballistic shortcut (docs/model.md): until it comes near the heap, particle k is a point in free
    fall, y_k(t) = H - v_0 tau - g tau^2 / 2 with tau = t - t_k; every ``check_every`` seconds of
    simulated time, each such particle whose path is within four circumradii (plus the distance
    it falls before the next check) of the highest point the heap can reach (bouncing particles
    included) is created there with its free-fall velocity. Without the shortcut it is created at
    H at t_k. Yields after each advance (a safe point: the particles in the air are those
    released by now and not yet created, n_active.. in order). A particle of the stream that
    is still falling fast but slower than the next one (a pile-up at the apex; stream_top) is
    left out of that highest point, but the next one is created before its path comes within a
    quarter circumradius of touching it. Creating a particle earlier on its path is always
    exact; one that would be created touching another raises ReleaseError naming the one in the
    way.
    """
    if cfg.source_gap > 0.0:
        yield from rising_source(sim, cfg)
        return
    n_total = len(sim.particles)
    theta0 = sim.particles.theta0
    clearance = HEAP_CLEARANCE * float(sim.radius.max())
    margin = STREAM_MARGIN * float(sim.radius.max())
    v0, g, H = cfg.release_speed, cfg.g, cfg.drop_height
    k_next = sim.n_active  # next particle to leave the source (or, resumed, to be created)
    falling = []  # released, not yet created
    while k_next < n_total or falling:
        t_release = k_next / cfg.release_rate if k_next < n_total else math.inf
        if not cfg.ballistic:
            advance_to(sim, t_release)
            _create(sim, cfg, k_next, H, v0, t_release, theta0)
            k_next += 1
            yield sim.n_active
            continue
        t = sim.time
        while k_next < n_total and k_next / cfg.release_rate <= t:
            falling.append(k_next)
            k_next += 1
        top = heap_top(sim, g)
        while falling:
            k = falling[0]
            tau = t - k / cfg.release_rate
            y = H - v0 * tau - 0.5 * g * tau * tau
            v = v0 + g * tau
            y_next = y - v * check_every  # lowest point of its path before the next check
            below = stream_top(sim, cfg.source_x, y, v, clearance) + float(sim.radius[k])
            if y_next > top + clearance and y_next > below + margin and y > clearance:
                break
            falling.pop(0)
            _create(sim, cfg, k, y, v, k / cfg.release_rate, theta0)
        if not falling and k_next >= n_total:
            break
        next_t = t + check_every
        if not falling:
            next_t = max(next_t, k_next / cfg.release_rate)
        advance_to(sim, next_t)
        yield sim.n_active


def rising_source(sim, cfg: RunConfig):
    """The wedge's point source, raised with the heap (``source_gap`` > 0; not the paper's,
    whose source stays at drop_height): particle k is created at t_k = k / release_rate at
    x = source_x, ``source_gap`` above the heap's highest point (``heap_surface_top``; above the
    base before there is a heap), falling at release_speed. Every particle then falls about
    source_gap before it strikes the heap, whatever the heap's size. The heap's top drops by a
    particle or more when one that sat on the apex rolls off, and the source must not come down
    onto the particle it let go last: it is never lower than a quarter circumradius above the
    reach of the particles still falling from it (those without a sideways speed or a spin).
    Yields after each creation (a safe point: the next is n_active, at its own release time)."""
    theta0 = sim.particles.theta0
    margin = STREAM_MARGIN * float(sim.radius.max())
    while sim.n_active < len(sim.particles):
        k = sim.n_active
        advance_to(sim, k / cfg.release_rate)
        y = max(heap_surface_top(sim) + cfg.source_gap, _stream_reach(sim) + float(sim.radius[k]) + margin)
        _create(sim, cfg, k, y, cfg.release_speed, k / cfg.release_rate, theta0)
        yield sim.n_active


def _stream_reach(sim) -> float:
    """Highest point (m) of the particles still falling from the source; 0 when there is none."""
    return _highest(sim, _falling_from_source(sim.velocities())) if sim.n_active else 0.0


def _reach_note(sim, g: float) -> str:
    """Why the stream was created this high: the particle whose reach sets the creation height
    (heap_top), when one rises; '' otherwise."""
    top, i = highest_reach(sim, g)
    if i is None or sim.velocities()[i, 1] <= 0.0:
        return ""
    (x, y), (vx, vy) = sim.positions()[i, :2], sim.velocities()[i, :2]
    return (f"; particle {i}, at x = {x:.4f} m, y = {y:.4f} m and rising at {vy:.2f} m/s, will "
            f"reach {top:.4f} m, and the stream is created above that")


def _create(sim, cfg, k, y, v, t_release, theta0):
    j = blocker(sim, cfg.source_x, y, float(sim.radius[k]))
    if j is not None:
        xj, yj = sim.positions()[j, :2]
        vxj, vyj = sim.velocities()[j, :2]
        raise ReleaseError(f"particle {k} would be created at y = {y:.4f} m touching particle {j} "
                           f"(at x = {xj:.4f} m, y = {yj:.4f} m, moving {vxj:.2f}, {vyj:.2f} m/s; "
                           f"t = {sim.time:.4f} s): the release rate {cfg.release_rate:g}/s puts "
                           f"the stream's particles closer than they can be created"
                           f"{_reach_note(sim, cfg.g)}")
    sim.activate(cfg.source_x, y, theta0[k], 0.0, -v, 0.0, t_release)


def layer_widths(cfg: RunConfig, d_mean: float, spacing: float):
    """The layered rule: layer k is W_k = W_0 - 2 k h / tan(layer_angle) wide and holds
    int(W_k / spacing) particles (at least one), with h = 0.85 d_mean the thickness of a layer.
    W_0 is the narrowest base whose layers hold all n particles: about sqrt(4 n h spacing /
    tan(layer_angle)), the same rule as the LIGGGHTS deck's (docs/liggghts.md). The top layer
    takes what is left. Returns the widths (m), one per layer, and the record for run.json."""
    tan_a = math.tan(math.radians(cfg.layer_angle_deg))
    h = 0.85 * d_mean
    step = 2.0 * h / tan_a  # how much narrower each layer is than the one below, m
    w0 = math.sqrt(4.0 * cfg.n * h * spacing / tan_a)
    while True:
        widths = []
        held = 0
        w = w0
        while held < cfg.n and w > 0.0:
            widths.append(w)
            held += layer_count(w, spacing)
            w -= step
        if held >= cfg.n:
            break
        w0 += 0.1 * spacing
    return widths, {"rule": "W_k = W_0 - 2 k h / tan(layer_angle), int(W_k / spacing) particles "
                            "each, W_0 the narrowest that holds all",
                    "W_0_m": w0, "h_m": h, "spacing_m": spacing, "n_layers": len(widths),
                    "layer_angle_deg": cfg.layer_angle_deg}


def layer_count(width: float, spacing: float) -> int:
    """How many particles a layer of this width (m) holds at this spacing (m): at least one."""
    return max(1, int(width / spacing))


def surface_height(sim, x: float, r: float) -> float:
    """Highest bounding-circle top of the active particles within reach of a particle of
    circumradius r at abscissa x (0 on the bare base), m."""
    n = sim.n_active
    if n == 0:
        return 0.0
    pos = sim.positions()
    px, py, pr = pos[:, 0], pos[:, 1], sim.radius[:n]
    near = np.abs(px - x) < pr + r
    return float(np.max(py[near] + pr[near])) if near.any() else 0.0


def plan_release(sim, cfg: RunConfig):
    """The protocol's release events (an iterator, see wedge and layered), its layers record
    for run.json (None for the wedge), and what the progress line needs: the mean release rate
    (particles per second) and the simulated time after the release (s)."""
    if cfg.protocol == "wedge":
        fall = cfg.source_gap or cfg.drop_height
        after = math.sqrt(2 * fall / cfg.g) + cfg.settle_max_time + cfg.average_time
        return wedge(sim, cfg), None, cfg.release_rate, after
    widths, layers = layer_widths(cfg, sim.particles.mean_diameter, layer_spacing(sim))
    rate = cfg.n / (len(widths) * cfg.layer_settle_time)  # particles per second, on average
    return layered(sim, cfg, widths), layers, rate, cfg.settle_max_time + cfg.average_time


def layer_spacing(sim) -> float:
    """Centre-to-centre distance of the particles within a layer: 2.3 of the largest
    circumradii, so that neighbours of a layer never touch when they are released (m)."""
    return 2.3 * float(sim.radius.max())


def layered(sim, cfg: RunConfig, widths: list[float], check_every: float = 0.01):
    """Horizontal layers, narrower upwards (``layer_widths``); each particle released at rest
    less than one particle diameter (``layer_gap`` mean diameters) above the surface already
    there; each layer settles for ``layer_settle_time`` before the next (yielding every
    ``check_every`` s, safe points: on a resumed engine the layers already placed are skipped,
    and the wait of the last one ends ``layer_settle_time`` after its release)."""
    n_total = len(sim.particles)
    theta0 = sim.particles.theta0
    spacing = layer_spacing(sim)
    d_mean = sim.particles.mean_diameter
    k = 0
    for w in widths:
        count = min(layer_count(w, spacing), n_total - k)
        if k >= sim.n_active:  # not placed yet
            xs = cfg.source_x + (np.arange(count) - 0.5 * (count - 1)) * spacing
            for x in xs:
                _place_on_surface(sim, cfg, k, float(x), d_mean, theta0)
                k += 1
        else:
            k += count
        yield from wait_until(sim, sim.t_release[k - 1] + cfg.layer_settle_time, check_every)


def _place_on_surface(sim, cfg, k, x, d_mean, theta0):
    r = float(sim.radius[k])
    y = surface_height(sim, x, r) + r + cfg.layer_gap * d_mean
    sim.activate(x, y, theta0[k], 0.0, 0.0, 0.0, sim.time)


def settle_heap(sim, cfg: RunConfig, t_start: float | None = None, check_every: float = 0.01):
    """Run until the heap is at rest (largest speed below settle_speed and mean kinetic energy
    below settle_ke), at most settle_max_time after ``t_start`` (default now); checked every
    ``check_every`` s of simulated time. Yields after each interval (a safe point, for a
    progress line and checkpoints) the record that run.json keeps under ``settle``; the last
    one yielded is complete."""
    t_last = sim.time if t_start is None else t_start
    chunk = max(1, int(round(check_every / sim.dt)))
    record = {"speed_below_m_s": cfg.settle_speed, "mean_ke_below_J": cfg.settle_ke,
              "max_time_s": cfg.settle_max_time, "reached": False}
    while True:
        v = sim.velocities()
        speed = float(np.max(np.hypot(v[:, 0], v[:, 1]))) if len(v) else 0.0
        ke = float(np.mean(sim.kinetic_energy())) if len(v) else 0.0
        if speed < cfg.settle_speed and ke < cfg.settle_ke:
            record["reached"] = True
            break
        if sim.time - t_last >= cfg.settle_max_time:
            break
        sim.run(chunk)
        yield record
    record.update(time_after_last_release_s=sim.time - t_last, max_speed_m_s=speed, mean_ke_J=ke)
    yield record


class Interrupted(Exception):
    """Ctrl-C or SIGTERM, taken at a safe point (the engine state is a consistent one)."""


class StopSignals:
    """SIGINT and SIGTERM while a heap is built. With safe points (``deferred``) the first
    signal only asks to stop, and the run stops at the next safe point, after its checkpoint; a
    second one, or any signal without safe points, stops at once. An engine's run enters it
    before it writes its first checkpoint (``heapcore.resumable``), so that a signal in between
    is kept for the first safe point instead of killing the process."""

    def __init__(self, deferred: bool):
        self.deferred, self.requested = deferred, None

    def __enter__(self):
        self.old = {sig: signal.signal(sig, self._handle) for sig in (signal.SIGINT, signal.SIGTERM)}
        return self

    def __exit__(self, *exc):
        for sig, handler in self.old.items():
            signal.signal(sig, handler)

    def _handle(self, signum, frame):
        first = self.requested is None
        self.requested = signal.Signals(signum).name
        if not (self.deferred and first):
            raise Interrupted(self.requested)


def build_heap(sim: Engine, cfg: RunConfig, events, progress, phase: dict | None = None,
               safe_point=None, signals: StopSignals | None = None) -> dict:
    """Release the particles (the protocol's ``events``), settle, average the base forces over
    average_time. Ctrl-C or SIGTERM stops it as ``interrupted``, a ReleaseError or EngineError
    as ``failed``; either way the engine keeps the state reached, to be written.

    ``phase`` says where a resumed run stands: {"name": "release"} (the default, from the
    engine's state), {"name": "settle", "t_start": s} or {"name": "average", "t_start": s,
    "settle": record}. ``safe_point(phase, stop)``, when given, is called at every safe point
    with the phase record (a checkpoint is the engine state plus it) and whether a signal asks
    to stop; the run then stops there. ``signals``: a StopSignals the caller has entered already
    (default: one of its own, for the build alone).

    Returns the run.json entries status, status_reason, settle and averaging_window.
    """
    out = {"status": "complete", "status_reason": "", "settle": {"reached": False},
           "averaging_window": None}
    phase = dict(phase or {"name": "release"})
    own = signals is None
    with (StopSignals(deferred=safe_point is not None) if own else contextlib.nullcontext(signals)) as signals:
        def safe(label):
            progress.update(label)
            if safe_point is not None:
                safe_point(phase, signals.requested is not None)
                if signals.requested is not None:
                    raise Interrupted(signals.requested)
        try:
            if phase["name"] == "release":
                for _ in events:
                    safe("release")
                phase = {"name": "settle", "t_start": sim.time}
            progress.release_done(phase["t_start"])
            if phase["name"] == "settle":
                for out["settle"] in settle_heap(sim, cfg, phase["t_start"]):
                    safe("settle")
                sim.start_averaging()
                phase = {"name": "average", "t_start": sim.time, "settle": out["settle"]}
            out["settle"] = phase["settle"]
            t0 = phase["t_start"]
            for _ in wait_until(sim, t0 + cfg.average_time, 0.01):
                safe("average")
            out["averaging_window"] = {"t_start_s": t0, "t_end_s": sim.time,
                                       "samples": sim.averaging_samples}
        except (ReleaseError, EngineError) as e:
            out.update(status="failed", status_reason=str(e))
        except (KeyboardInterrupt, Interrupted) as e:
            name = str(e) if isinstance(e, Interrupted) else "SIGINT"
            out.update(status="interrupted",
                       status_reason=f"{name} at step {sim.step}, t = {sim.time:.4f} s, "
                                     f"{sim.n_active}/{cfg.n} particles released")
        finally:
            progress.close(out.get("status", "complete"))
    out["phase"] = phase
    return out
