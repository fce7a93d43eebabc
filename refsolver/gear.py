"""Gear predictor-corrector of 5th order for second-order equations (docs/model.md "Integration";
paper A.6; Allen and Tildesley, Computer Simulation of Liquids, Sec. 3.2 and App. E).

The state of every degree of freedom is six scaled derivatives r_k = dt^k / k! d^k r / dt^k,
k = 0..5, stored as an array of shape (6, N, 3) for the N particles' (x, y, theta).
"""
from __future__ import annotations

import numpy as np
import polycontact.numba_setup  # noqa: F401  (threading layer, before any kernel)
from numba import njit, prange

# corrector coefficients for second-order equations with six values
GEAR_C = np.array([3.0 / 16.0, 251.0 / 360.0, 1.0, 11.0 / 18.0, 1.0 / 6.0, 1.0 / 60.0])


@njit(cache=True, parallel=True, error_model="numpy")
def predict(r, n, out):
    """Taylor (Pascal-triangle) predictor: out[k] = sum_{m >= k} C(m, k) r[m], for particles :n.

    r, out: (6, N, 3).
    """
    for i in prange(n):
        for d in range(3):
            r0, r1, r2, r3, r4, r5 = r[0, i, d], r[1, i, d], r[2, i, d], r[3, i, d], r[4, i, d], r[5, i, d]
            out[0, i, d] = r0 + r1 + r2 + r3 + r4 + r5
            out[1, i, d] = r1 + 2.0 * r2 + 3.0 * r3 + 4.0 * r4 + 5.0 * r5
            out[2, i, d] = r2 + 3.0 * r3 + 6.0 * r4 + 10.0 * r5
            out[3, i, d] = r3 + 4.0 * r4 + 10.0 * r5
            out[4, i, d] = r4 + 5.0 * r5
            out[5, i, d] = r5


@njit(cache=True, parallel=True, error_model="numpy")
def correct(pred, acc, dt, n, out):
    """out = pred + c_k * (dt^2 / 2 * acc - pred[2]), for particles :n.

    pred, out: (6, N, 3); acc: (N, 3) second derivatives (m/s^2, m/s^2, rad/s^2).
    """
    h = 0.5 * dt * dt
    for i in prange(n):
        for d in range(3):
            delta = h * acc[i, d] - pred[2, i, d]
            for k in range(6):
                out[k, i, d] = pred[k, i, d] + GEAR_C[k] * delta

