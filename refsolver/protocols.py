"""The two ways of building a heap (MODEL.md "The two ways of building a heap"; paper Sec. 2.1, 3).

Each protocol is an iterator of release events over a running Simulation: it decides when and
where the next particles enter and advances the simulation in between. ``run.py`` does the
rest (settling, averaging, writing).
"""
from __future__ import annotations

import math

import numpy as np

from refsolver.config import RunConfig
from refsolver.simulation import Simulation

FALLING_SPEED = 1.0  # m/s: particles moving down faster than this are in the falling stream


def heap_top(sim: Simulation, g: float) -> float:
    """Highest point (m) that any particle not falling down the stream can reach: centre y +
    circumradius, plus the ballistic rise vy^2 / 2g of a particle bouncing upwards."""
    s = sim.state
    n = s.n_active
    if n == 0:
        return 0.0
    vy = sim.velocities()[:, 1]
    up = vy > -FALLING_SPEED
    if not up.any():
        return 0.0
    rise = np.maximum(vy, 0.0) ** 2 / (2.0 * g)
    return float(np.max((s.gear[0, :n, 1] + s.radius[:n] + rise)[up]))


def clear_of_others(sim: Simulation, x: float, y: float, r: float) -> bool:
    """True when a particle of circumradius r at (x, y) cannot touch any active particle."""
    s = sim.state
    n = s.n_active
    if n == 0:
        return True
    d2 = (s.gear[0, :n, 0] - x) ** 2 + (s.gear[0, :n, 1] - y) ** 2
    return bool(np.all(d2 > (s.radius[:n] + r) ** 2))


class ReleaseError(RuntimeError):
    """A release that would put a particle into another one."""


def advance_to(sim: Simulation, t: float):
    """Advance by whole steps to the first step at or after time t (s)."""
    n = math.ceil((t - sim.state.time) / sim.dt - 1e-9)
    if n > 0:
        sim.run(n)


def wedge(sim: Simulation, cfg: RunConfig, check_every: float = 1e-3):
    """Point source above x = source_x: particle k leaves the height H = drop_height at
    t_k = k / release_rate with v_0 = release_speed downwards.

    Ballistic shortcut (MODEL.md): until it comes near the heap, particle k is a point in free
    fall, y_k(t) = H - v_0 tau - g tau^2 / 2 with tau = t - t_k; every ``check_every`` seconds of
    simulated time, each such particle whose path is within four circumradii (plus the distance
    it falls before the next check) of the highest point the heap can reach (bouncing particles
    included) is created there with its free-fall velocity. Without the shortcut it is created at
    H at t_k. Yields after each creation. A particle that would be created touching another
    raises ReleaseError: the release rate is too high for the stream not to collide in the air.
    """
    n_total = len(sim.particles)
    theta0 = sim.particles.theta0
    clearance = 4.0 * float(sim.state.radius.max())
    v0, g, H = cfg.release_speed, cfg.g, cfg.drop_height
    k_next = 0  # next particle to leave the source
    falling = []  # released, not yet created
    while k_next < n_total or falling:
        t_release = k_next / cfg.release_rate if k_next < n_total else math.inf
        if not cfg.ballistic:
            advance_to(sim, t_release)
            _create(sim, cfg, k_next, H, v0, t_release, theta0)
            k_next += 1
            yield sim.state.n_active
            continue
        t = sim.state.time
        while k_next < n_total and k_next / cfg.release_rate <= t:
            falling.append(k_next)
            k_next += 1
        top = heap_top(sim, g)
        while falling:
            k = falling[0]
            tau = t - k / cfg.release_rate
            y = H - v0 * tau - 0.5 * g * tau * tau
            v = v0 + g * tau
            if y - v * check_every > top + clearance and y > clearance:
                break
            falling.pop(0)
            _create(sim, cfg, k, y, v, k / cfg.release_rate, theta0)
            yield sim.state.n_active
        if not falling and k_next >= n_total:
            break
        next_t = t + check_every
        if not falling:
            next_t = max(next_t, k_next / cfg.release_rate)
        advance_to(sim, next_t)


def _create(sim, cfg, k, y, v, t_release, theta0):
    if not clear_of_others(sim, cfg.source_x, y, float(sim.state.radius[k])):
        raise ReleaseError(f"particle {k} would be created at y = {y:.4f} m touching another "
                           f"(t = {sim.state.time:.4f} s): release rate {cfg.release_rate:g}/s is "
                           f"too high for the stream not to collide in the air")
    sim.activate(cfg.source_x, y, theta0[k], 0.0, -v, 0.0, t_release)


def layer_widths(cfg: RunConfig, d_mean: float, mean_area: float, packing: float = 0.8):
    """The layered rule: layer k is W_k = W_0 - 2 k h / tan(layer_angle) wide, with
    h = 0.85 d_mean the thickness of a layer and W_0 the base of a triangle of that angle
    holding all n particles at the given packing fraction (m)."""
    tan_a = math.tan(math.radians(cfg.layer_angle_deg))
    w0 = 2.0 * math.sqrt(cfg.n * mean_area / (packing * tan_a))
    h = 0.85 * d_mean
    widths = []
    w = w0
    while w > d_mean:
        widths.append(w)
        w -= 2.0 * h / tan_a
    return widths, {"rule": "W_k = W_0 - 2 k h / tan(layer_angle)", "W_0_m": w0, "h_m": h,
                    "layer_angle_deg": cfg.layer_angle_deg, "packing_assumed": packing}


def surface_height(sim: Simulation, x: float, r: float) -> float:
    """Highest bounding-circle top of the active particles within reach of a particle of
    circumradius r at abscissa x (0 on the bare base), m."""
    s = sim.state
    n = s.n_active
    if n == 0:
        return 0.0
    px, py, pr = s.gear[0, :n, 0], s.gear[0, :n, 1], s.radius[:n]
    near = np.abs(px - x) < pr + r
    return float(np.max(py[near] + pr[near])) if near.any() else 0.0


def layered(sim: Simulation, cfg: RunConfig, widths: list[float]):
    """Horizontal layers, narrower upwards; each particle released at rest less than one
    particle diameter (``layer_gap`` mean diameters) above the surface already there; each
    layer settles for ``layer_settle_time`` before the next. Yields after each layer."""
    n_total = len(sim.particles)
    theta0 = sim.particles.theta0
    spacing = 2.3 * float(sim.state.radius.max())
    d_mean = float(np.mean(2.0 * np.sqrt(sim.particles.area / np.pi)))
    k = 0
    for w in widths:
        if k >= n_total:
            break
        count = min(max(1, int(w / spacing)), n_total - k)
        xs = cfg.source_x + (np.arange(count) - 0.5 * (count - 1)) * spacing
        for x in xs:
            r = float(sim.state.radius[k])
            y = surface_height(sim, x, r) + r + cfg.layer_gap * d_mean
            sim.activate(float(x), y, theta0[k], 0.0, 0.0, 0.0, sim.state.time)
            k += 1
        advance_to(sim, sim.state.time + cfg.layer_settle_time)
        yield sim.state.n_active
    while k < n_total:  # the rule ran out of layers: put the rest on the apex, one by one
        r = float(sim.state.radius[k])
        y = surface_height(sim, cfg.source_x, r) + r + cfg.layer_gap * d_mean
        sim.activate(cfg.source_x, y, theta0[k], 0.0, 0.0, 0.0, sim.state.time)
        k += 1
        advance_to(sim, sim.state.time + cfg.layer_settle_time)
        yield sim.state.n_active
