"""The contact half of a time step, compiled: what every engine does once its forces are known,
and the whole step of an engine that integrates by itself.

``commit`` keeps the step's contact history (the overlap area and the elastic tangential force
of every pair and base contact, from the step's last force evaluation) and sums the base forces
while averaging. ``contact_step`` is the force half of a leapfrog step alone, for an engine that
integrates by itself (YADE's NewtonIntegrator, ``yade_scripts/polygon2d.py``): the forces at
the state given, then the history committed, as refsolver's leapfrog step does before its kick
and drift.
"""
from __future__ import annotations

from collections import namedtuple

import polycontact.numba_setup  # noqa: F401  (threading layer, before any kernel)
from numba import njit

from polycontact.contact_frame import COL_A, COL_FN, COL_FT, COL_FT_EL, COL_SX
from polycontact.forces import evaluate
from polycontact.neighbours import max_displacement_sq

# the running sums of the base forces over the averaging window: (N,) F_n (N), F_t (N), F_n x (N m)
Averages = namedtuple("Averages", ["fn", "ft", "fnx"])


@njit(cache=True, error_model="numpy")
def commit(n, pairs, base, out, averaging, avg):
    """The step's contact history from its last evaluation (``out``, polycontact.forces.Outputs)
    into ``pairs`` and ``base``; with ``averaging``, each base contact's F_n, F_t and F_n x added
    to avg (``Averages``)."""
    pair_out, base_out = out.pair_out, out.base_out
    for p in range(pairs.pi.shape[0]):
        pairs.hist_area[p] = pair_out[p, COL_A]
        pairs.hist_ft[p] = pair_out[p, COL_FT_EL]
    for i in range(n):
        base.area[i] = base_out[i, COL_A]
        base.ft[i] = base_out[i, COL_FT_EL]
    if averaging:
        for i in range(n):
            avg.fn[i] += base_out[i, COL_FN]
            avg.ft[i] += base_out[i, COL_FT]
            avg.fnx[i] += base_out[i, COL_FN] * base_out[i, COL_SX]


@njit(cache=True, error_model="numpy")
def contact_step(pos, vel, n, bodies, pairs, base, ref_x, ref_y, half_skin_sq, law, out, stats,
                 averaging, avg):
    """The contact forces at x_n, v_{n-1/2} given by an outside integrator; the history committed.

    pos, vel (N, 3): x, y, theta (m, rad) and their rates (m/s, rad/s); ref_x, ref_y (N,): the
    positions at the last neighbour build (m); half_skin_sq: (skin / 2)^2 (m^2); the records as
    ``polycontact.forces.evaluate`` takes them, law with g = g_x = 0: out.acc is written with the
    contacts' force and torque over mass and moment of inertia alone (m/s^2, rad/s^2), for the
    outside integrator adds gravity itself. Returns False, having computed nothing, when a
    particle has moved more than half the skin since the neighbour list was built (rebuild it
    and call again), else True.
    """
    if max_displacement_sq(pos[:, 0], pos[:, 1], ref_x, ref_y, n) > half_skin_sq:
        return False
    evaluate(pos, vel, n, bodies, pairs, base, law, out, stats)
    commit(n, pairs, base, out, averaging, avg)
    return True
