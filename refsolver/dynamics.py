"""Time stepping: one Gear step with its two force evaluations, repeated inside numba
(MODEL.md "Integration"; paper A.6).

Per step: predict; forces at the predicted state; correct; forces at the corrected state;
correct again from the predicted values; commit the contact history (previous area, elastic
tangential force) from the second evaluation, once.
"""
from __future__ import annotations

from numba import njit

from refsolver.forces import evaluate
from refsolver.gear import correct, predict
from refsolver.neighbours import max_displacement_sq


@njit(cache=True, error_model="numpy")
def _velocities(r, dt, n, out):
    for i in range(n):
        for d in range(3):
            out[i, d] = r[1, i, d] / dt


@njit(cache=True, error_model="numpy")
def advance(n_steps, gear, pred, corr, vel, body, n_vert, radius, mass, inertia, n,
            pi, pj, m_pairs, first_of, second_of, of_second, hist_area, hist_ft, base_area,
            base_ft, ref_x, ref_y, half_skin_sq,
            Y, mu, gamma_n, g, g_x, dt, force_point, verts, aabb, pair_out, base_out, acc, stats,
            averaging, avg_fn, avg_ft, avg_fnx):
    """Advance the first n particles by up to n_steps steps of dt (s).

    Returns the number of steps done: fewer than n_steps when a particle has moved more than
    half the skin since the neighbour list was built (the caller rebuilds and goes on).
    With ``averaging``, each step adds the base contacts' F_n, F_t and F_n * x to
    avg_fn, avg_ft, avg_fnx (N,).
    """
    for s in range(n_steps):
        if max_displacement_sq(gear[0, :, 0], gear[0, :, 1], ref_x, ref_y, n) > half_skin_sq:
            return s
        predict(gear, n, pred)
        _velocities(pred, dt, n, vel)
        evaluate(pred[0], vel, body, n_vert, radius, mass, inertia, n, pi, pj, m_pairs,
                 first_of, second_of, of_second, hist_area, hist_ft, base_area, base_ft, Y, mu,
                 gamma_n, g, g_x, dt, force_point, verts, aabb, pair_out, base_out, acc, stats)
        correct(pred, acc, dt, n, corr)
        _velocities(corr, dt, n, vel)
        evaluate(corr[0], vel, body, n_vert, radius, mass, inertia, n, pi, pj, m_pairs,
                 first_of, second_of, of_second, hist_area, hist_ft, base_area, base_ft, Y, mu,
                 gamma_n, g, g_x, dt, force_point, verts, aabb, pair_out, base_out, acc, stats)
        correct(pred, acc, dt, n, gear)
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
    return n_steps
