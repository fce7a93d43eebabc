"""Time stepping, repeated inside numba: the paper's Gear step with its two force evaluations
(docs/model.md "Integration"; paper A.6), or a leapfrog step with one (docs/refsolver.md).

Gear, per step: predict; forces at the predicted state; correct; forces at the corrected state;
correct again from the predicted values; commit the contact history (previous area, elastic
tangential force) from the second evaluation, once.

Leapfrog, per step: forces at x_n with the velocities v_{n-1/2}; kick and drift; commit the
contact history from that evaluation. So dA/dt = (A_n - A_{n-1}) / dt is the rate over the
half step that v_{n-1/2} spans, and the tangential increment Y_t v_t dt is the tangential
displacement at S over that step.

Both kernels take the same arguments, so that the caller picks one by name (``ADVANCE``). The
records (bodies, pairs, base, law, out, avg) are those of ``polycontact.forces`` and
``polycontact.step``.
"""
from __future__ import annotations

from numba import njit

from polycontact.forces import evaluate
from polycontact.neighbours import max_displacement_sq
from polycontact.step import commit
from refsolver.gear import correct, predict
from refsolver.leapfrog import kick_drift


@njit(cache=True, error_model="numpy")
def _velocities(r, dt, n, out):
    for i in range(n):
        for d in range(3):
            out[i, d] = r[1, i, d] / dt


@njit(cache=True, error_model="numpy")
def advance_gear(n_steps, motion, pred, corr, vel, n, bodies, pairs, base, ref_x, ref_y, half_skin_sq,
                 law, out, stats, averaging, avg):
    """Advance the first n particles by up to n_steps Gear steps of law.dt (s).

    motion (6, N, 3): the Gear state, scaled derivatives r_k = dt^k / k! d^k x / dt^k; pred,
    corr: scratch of the same shape; vel (N, 3) scratch. Returns the number of steps done: fewer
    than n_steps when a particle has moved more than half the skin (half_skin_sq = (skin / 2)^2,
    m^2) from ref_x, ref_y (N,), where the neighbour list was built (the caller rebuilds and
    goes on). With ``averaging``, each step adds the base contacts' F_n, F_t and F_n * x to avg.
    """
    dt = law.dt
    for s in range(n_steps):
        if max_displacement_sq(motion[0, :, 0], motion[0, :, 1], ref_x, ref_y, n) > half_skin_sq:
            return s
        predict(motion, n, pred)
        _velocities(pred, dt, n, vel)
        evaluate(pred[0], vel, n, bodies, pairs, base, law, out, stats)
        correct(pred, out.acc, dt, n, corr)
        _velocities(corr, dt, n, vel)
        evaluate(corr[0], vel, n, bodies, pairs, base, law, out, stats)
        correct(pred, out.acc, dt, n, motion)
        commit(n, pairs, base, out, averaging, avg)
    return n_steps


@njit(cache=True, error_model="numpy")
def advance_leapfrog(n_steps, motion, pred, corr, vel, n, bodies, pairs, base, ref_x, ref_y, half_skin_sq,
                     law, out, stats, averaging, avg):
    """Advance the first n particles by up to n_steps leapfrog steps of law.dt (s); as
    ``advance_gear``, but motion's rows 0 and 1 are x_n and dt v_{n-1/2} (refsolver.leapfrog)
    and pred, corr are not used."""
    dt = law.dt
    for s in range(n_steps):
        if max_displacement_sq(motion[0, :, 0], motion[0, :, 1], ref_x, ref_y, n) > half_skin_sq:
            return s
        _velocities(motion, dt, n, vel)
        evaluate(motion[0], vel, n, bodies, pairs, base, law, out, stats)
        kick_drift(motion, out.acc, dt, n)
        commit(n, pairs, base, out, averaging, avg)
    return n_steps


ADVANCE = {"gear": advance_gear, "leapfrog": advance_leapfrog}
