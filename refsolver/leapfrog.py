"""Leapfrog (velocity Verlet) for second-order equations: the integrator of YADE's
NewtonIntegrator and LIGGGHTS' fix nve, one force evaluation per step (docs/refsolver.md,
"Two integrators").

The state is refsolver's motion array (6, N, 3) of x, y, theta, of which leapfrog uses two rows:
r0 = x_n, the positions at step n, and r1 = dt v_{n-1/2}, the time step times the velocities
half a step earlier. The forces at step n are evaluated at x_n with v_{n-1/2}; then

    v_{n+1/2} = v_{n-1/2} + dt a_n,        x_{n+1} = x_n + dt v_{n+1/2}.
"""
from __future__ import annotations

import polycontact.numba_setup  # noqa: F401  (threading layer, before any kernel)
from numba import njit, prange


@njit(cache=True, parallel=True, error_model="numpy")
def kick_drift(motion, acc, dt, n):
    """One leapfrog step for particles :n, in place: r1 += dt^2 a, then r0 += r1.

    motion: (6, N, 3), rows 0 and 1 used (m, rad; m, rad); acc: (N, 3) m/s^2, rad/s^2; dt: s.
    """
    h = dt * dt
    for i in prange(n):
        for d in range(3):
            motion[1, i, d] += h * acc[i, d]
            motion[0, i, d] += motion[1, i, d]

