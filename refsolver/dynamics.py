"""Time stepping, repeated inside numba: the paper's Gear step with its two force evaluations
(MODEL.md "Integration"; paper A.6), or a leapfrog step with one (docs/refsolver.md).

Gear, per step: predict; forces at the predicted state; correct; forces at the corrected state;
correct again from the predicted values; commit the contact history (previous area, elastic
tangential force) from the second evaluation, once.

Leapfrog, per step: forces at x_n with the velocities v_{n-1/2}; kick and drift; commit the
contact history from that evaluation. So dA/dt = (A_n - A_{n-1}) / dt is the rate over the
half step that v_{n-1/2} spans, and the tangential increment Y_t v_t dt is the tangential
displacement at S over that step.

Both kernels take the same arguments, so that the caller picks one by name (``ADVANCE``).

``contact_step`` is the force half of a leapfrog step alone, for an engine that integrates by
itself (YADE's NewtonIntegrator, ``yade_scripts/polygon2d.py``): the forces at the state given,
then the history committed, as a leapfrog step does before its kick and drift.
"""
from __future__ import annotations

from numba import njit

from refsolver.forces import evaluate
from refsolver.gear import correct, predict
from refsolver.leapfrog import kick_drift
from refsolver.neighbours import max_displacement_sq


@njit(cache=True, error_model="numpy")
def _velocities(r, dt, n, out):
    for i in range(n):
        for d in range(3):
            out[i, d] = r[1, i, d] / dt


@njit(cache=True, error_model="numpy")
def _commit(m_pairs, n, hist_area, hist_ft, base_area, base_ft, pair_out, base_out, averaging,
            avg_fn, avg_ft, avg_fnx):
    """The step's contact history from its last evaluation; the base forces summed when averaging."""
    for p in range(m_pairs):
        hist_area[p] = pair_out[p, 0]
        hist_ft[p] = pair_out[p, 1]
    for i in range(n):
        base_area[i] = base_out[i, 0]
        base_ft[i] = base_out[i, 1]
    if averaging:
        for i in range(n):
            avg_fn[i] += base_out[i, 2]
            avg_ft[i] += base_out[i, 3]
            avg_fnx[i] += base_out[i, 2] * base_out[i, 4]


@njit(cache=True, error_model="numpy")
def advance_gear(n_steps, motion, pred, corr, vel, body, n_vert, radius, mass, inertia, n,
                 pi, pj, m_pairs, first_of, second_of, of_second, hist_area, hist_ft, pair_sep, base_area,
                 base_ft, ref_x, ref_y, half_skin_sq,
                 Y, mu, mu_base, gamma_n, rocking, g, g_x, dt, force_point, verts, aabb, pair_out, base_out, acc, stats,
                 averaging, avg_fn, avg_ft, avg_fnx):
    """Advance the first n particles by up to n_steps Gear steps of dt (s).

    motion (6, N, 3): the Gear state, scaled derivatives r_k = dt^k / k! d^k x / dt^k; pred,
    corr: scratch of the same shape. Returns the number of steps done: fewer than n_steps when
    a particle has moved more than half the skin since the neighbour list was built (the
    caller rebuilds and goes on). With ``averaging``, each step adds the base contacts' F_n,
    F_t and F_n * x to avg_fn, avg_ft, avg_fnx (N,).
    """
    for s in range(n_steps):
        if max_displacement_sq(motion[0, :, 0], motion[0, :, 1], ref_x, ref_y, n) > half_skin_sq:
            return s
        predict(motion, n, pred)
        _velocities(pred, dt, n, vel)
        evaluate(pred[0], vel, body, n_vert, radius, mass, inertia, n, pi, pj, m_pairs,
                 first_of, second_of, of_second, hist_area, hist_ft, pair_sep, base_area, base_ft, Y, mu,
                 mu_base, gamma_n, rocking, g, g_x, dt, force_point, verts, aabb, pair_out, base_out, acc, stats)
        correct(pred, acc, dt, n, corr)
        _velocities(corr, dt, n, vel)
        evaluate(corr[0], vel, body, n_vert, radius, mass, inertia, n, pi, pj, m_pairs,
                 first_of, second_of, of_second, hist_area, hist_ft, pair_sep, base_area, base_ft, Y, mu,
                 mu_base, gamma_n, rocking, g, g_x, dt, force_point, verts, aabb, pair_out, base_out, acc, stats)
        correct(pred, acc, dt, n, motion)
        _commit(m_pairs, n, hist_area, hist_ft, base_area, base_ft, pair_out, base_out, averaging,
                avg_fn, avg_ft, avg_fnx)
    return n_steps


@njit(cache=True, error_model="numpy")
def advance_leapfrog(n_steps, motion, pred, corr, vel, body, n_vert, radius, mass, inertia, n,
                     pi, pj, m_pairs, first_of, second_of, of_second, hist_area, hist_ft, pair_sep, base_area,
                     base_ft, ref_x, ref_y, half_skin_sq,
                     Y, mu, mu_base, gamma_n, rocking, g, g_x, dt, force_point, verts, aabb, pair_out, base_out, acc,
                     stats, averaging, avg_fn, avg_ft, avg_fnx):
    """Advance the first n particles by up to n_steps leapfrog steps of dt (s); as
    ``advance_gear``, but motion's rows 0 and 1 are x_n and dt v_{n-1/2} (refsolver.leapfrog)
    and pred, corr are not used."""
    for s in range(n_steps):
        if max_displacement_sq(motion[0, :, 0], motion[0, :, 1], ref_x, ref_y, n) > half_skin_sq:
            return s
        _velocities(motion, dt, n, vel)
        evaluate(motion[0], vel, body, n_vert, radius, mass, inertia, n, pi, pj, m_pairs,
                 first_of, second_of, of_second, hist_area, hist_ft, pair_sep, base_area, base_ft, Y, mu,
                 mu_base, gamma_n, rocking, g, g_x, dt, force_point, verts, aabb, pair_out, base_out, acc, stats)
        kick_drift(motion, acc, dt, n)
        _commit(m_pairs, n, hist_area, hist_ft, base_area, base_ft, pair_out, base_out, averaging,
                avg_fn, avg_ft, avg_fnx)
    return n_steps


@njit(cache=True, error_model="numpy")
def contact_step(pos, vel, body, n_vert, radius, mass, inertia, n, pi, pj, m_pairs, first_of,
                 second_of, of_second, hist_area, hist_ft, pair_sep, base_area, base_ft, ref_x,
                 ref_y, half_skin_sq, Y, mu, mu_base, gamma_n, rocking, dt, force_point, verts,
                 aabb, pair_out, base_out, acc, stats, averaging, avg_fn, avg_ft, avg_fnx):
    """The contact forces at x_n, v_{n-1/2} given by an outside integrator; the history committed.

    pos, vel (N, 3): x, y, theta (m, rad) and their rates (m/s, rad/s); the other arguments as
    ``advance_leapfrog``'s, without gravity: acc (N, 3) is written with the contacts' force and
    torque over mass and moment of inertia alone (m/s^2, rad/s^2), for the outside integrator
    adds gravity itself. Returns False, having computed nothing, when a particle has moved more
    than half the skin since the neighbour list was built (rebuild it and call again), else True.
    """
    if max_displacement_sq(pos[:, 0], pos[:, 1], ref_x, ref_y, n) > half_skin_sq:
        return False
    evaluate(pos, vel, body, n_vert, radius, mass, inertia, n, pi, pj, m_pairs, first_of, second_of,
             of_second, hist_area, hist_ft, pair_sep, base_area, base_ft, Y, mu, mu_base, gamma_n,
             rocking, 0.0, 0.0, dt, force_point, verts, aabb, pair_out, base_out, acc, stats)
    _commit(m_pairs, n, hist_area, hist_ft, base_area, base_ft, pair_out, base_out, averaging,
            avg_fn, avg_ft, avg_fnx)
    return True


ADVANCE = {"gear": advance_gear, "leapfrog": advance_leapfrog}
