"""The linear stability of refsolver's integrators on a damped oscillator (docs/refsolver.md,
"The time step"; issue 33).

A mode of a heap (a caged heptagon turning against the tangential springs and dampers of its
contacts) is, linearised, x'' = -w^2 x - 2 zeta w x', the damping from the velocity as the
model's dampers take it (Gear: r1 / dt of the state evaluated; leapfrog: v_{n-1/2}). One step of
either integrator is then a linear map of its state; the step is stable while that map's
spectral radius is at most 1. ``stability_limit`` is the largest w dt for which it is, found by
bisection on the very kernels refsolver runs (refsolver.gear, refsolver.leapfrog), with one or
two evaluations of the corrector for Gear (the paper's two; the author's later code, one).
"""
from __future__ import annotations

import numpy as np

from refsolver.gear import correct, predict
from refsolver.leapfrog import kick_drift


def _gear_step(r: np.ndarray, omega_dt: float, zeta: float, correctors: int) -> np.ndarray:
    """One Gear step of the oscillator at dt = 1 (so w = omega_dt) on the scaled state r (6,)."""
    state = np.zeros((6, 1, 3))
    state[:, 0, 0] = r
    pred, corr, acc = np.zeros_like(state), np.zeros_like(state), np.zeros((1, 3))
    predict(state, 1, pred)
    current = pred
    for _ in range(correctors):
        acc[0, 0] = -omega_dt ** 2 * current[0, 0, 0] - 2.0 * zeta * omega_dt * current[1, 0, 0]
        correct(pred, acc, 1.0, 1, corr)
        current = corr.copy()
    return current[:, 0, 0]


def _leapfrog_step(r: np.ndarray, omega_dt: float, zeta: float) -> np.ndarray:
    state = np.zeros((6, 1, 3))
    state[:2, 0, 0] = r[:2]
    acc = np.zeros((1, 3))
    acc[0, 0] = -omega_dt ** 2 * state[0, 0, 0] - 2.0 * zeta * omega_dt * state[1, 0, 0]
    kick_drift(state, acc, 1.0, 1)
    return state[:, 0, 0]


def amplification(omega_dt: float, zeta: float, integrator: str = "gear", correctors: int = 2) -> float:
    """The spectral radius of one step of ``integrator`` on x'' = -w^2 x - 2 zeta w x' at w dt =
    omega_dt: above 1, every perturbation of the mode grows by that factor each step."""
    size = 6 if integrator == "gear" else 2
    columns = []
    for k in range(size):
        e = np.zeros(6)
        e[k] = 1.0
        step = _gear_step(e, omega_dt, zeta, correctors) if integrator == "gear" else _leapfrog_step(e, omega_dt, zeta)
        columns.append(step[:size])
    return float(np.max(np.abs(np.linalg.eigvals(np.array(columns).T))))


def stability_limit(zeta: float, integrator: str = "gear", correctors: int = 2, hi: float = 4.0) -> float:
    """The largest w dt (to 1e-4) at which one step of the integrator does not amplify the mode of
    damping ratio zeta: the first w dt, scanned upwards from 0, where the amplification exceeds
    1, refined by bisection."""
    tol = 1e-9
    grid = np.arange(0.01, hi, 0.01)
    unstable = next((w for w in grid if amplification(w, zeta, integrator, correctors) > 1.0 + tol), None)
    if unstable is None:
        return hi
    lo, up = unstable - 0.01, unstable
    while up - lo > 1e-4:
        mid = 0.5 * (lo + up)
        if amplification(mid, zeta, integrator, correctors) > 1.0 + tol:
            up = mid
        else:
            lo = mid
    return lo
