"""All contact forces at one state (MODEL.md "Contact between two polygons" and "Walls";
paper A.3-A.5): the geometry of every contact, the law of ``refsolver.contact_law`` on it, and
the particles' accelerations.

Sign conventions: the normal n points from body i to body j (from the base into the particle);
the tangent t is n turned by +90 degrees; v_t is the velocity of j relative to i at S along t.
The force on j is F_n n - F_t t, the force on i its opposite.
"""
from __future__ import annotations

import numpy as np
from numba import njit, prange

from refsolver.contact_law import contact_law as contact_law_py
from refsolver.geometry import SCRATCH_SHAPE, base_overlap, pair_overlap, world_vertices_of

# counters in the stats array
STAT_MULTI_CROSS = 0  # overlaps whose boundaries cross more than twice
STAT_NESTED = 1  # overlaps without a crossing (one polygon inside the other)
N_STATS = 2

PAIR_COLUMNS = 11  # pair_out: A, F_t,el, F_n, F_t, Sx, Sy, nx, ny, the force on j (Fx, Fy), the rocking couple on j

FORCE_POINT_CHORD = 0  # S = middle of the chord (the paper)
FORCE_POINT_CENTROID = 1  # S = centroid of the overlap polygon (the later book code)


# the law itself is plain Python (YADE's scripts use it as it is); here it is compiled
contact_law = njit(cache=True, error_model="numpy")(contact_law_py)


@njit(cache=True, error_model="numpy")
def rocking_couple(rocking, gamma_n, m_red, Y, inv_l, chord, d_omega, inv_inertia, dt):
    """The couple (N m) on body j of the normal dashpot spread evenly along the chord, against
    the relative rotation d_omega = omega_j - omega_i (rad/s); an extension of the paper's law
    (docs/refsolver.md, "Rocking damping"), off at rocking = 0.

    The paper damps the overlap's rate, gamma_n sqrt(m Y) (dA/dt) / l at one point. dA/dt is the
    normal relative velocity integrated along the chord, so a rocking about the force point
    (the relative velocity -d_omega s at a distance s along the chord) leaves it unchanged and
    is not damped. The same dashpot per unit length, gamma_n sqrt(m Y) / l, spread along the
    chord of length L (m) gives the couple -gamma_n sqrt(m Y) / l d_omega L^3 / 12; ``rocking``
    scales it (1: that dashpot).

    A dashpot only slows a motion: the couple is cut to the one that would take half the relative
    rotation away in one step dt (s), d_omega / (2 dt inv_inertia), with inv_inertia = 1/I_i +
    1/I_j (1/kg m^2; 1/I for the base). Uncut, an explicit step overshoots (reverses the
    rotation) once the damping rate exceeds 1 / dt and grows without bound past 2 / dt.
    """
    couple = -rocking * gamma_n * np.sqrt(m_red * Y) * inv_l * d_omega * chord * chord * chord / 12.0
    most = abs(d_omega) / (2.0 * dt * inv_inertia)
    return max(-most, min(most, couple))


@njit(cache=True, error_model="numpy")
def _base_contact(pos, vel, i, verts, n_vert, mass, inertia, base_area_prev, base_ft_prev,
                  Y, Yt, gamma_n, rocking, mu, dt, force_point, base_out):
    """Particle i on the base (the half-plane y <= 0): writes base_out[i] (A, F_t,el, F_n, F_t,
    Sx, Sy) and returns the force (N) and torque (N m) on the particle."""
    A, ox, oy, x1, y1, x2, y2, n_cross = base_overlap(verts[i], n_vert[i])
    if A <= 0.0:
        return 0.0, 0.0, 0.0
    sx = 0.5 * (x1 + x2) if n_cross == 2 else ox
    if force_point == FORCE_POINT_CENTROID:
        sx = ox
    sy = 0.0 if force_point == FORCE_POINT_CHORD else oy
    rx, ry = sx - pos[i, 0], sy - pos[i, 1]
    l1 = np.sqrt(rx * rx + ry * ry)
    vt = -(vel[i, 0] - vel[i, 2] * ry)  # t = (-1, 0): n = (0, 1) turned by +90 degrees
    m_t = 1.0 / (1.0 / mass[i] + l1 * l1 / inertia[i])
    fn, ft, ft_el = contact_law(A, base_area_prev[i], base_ft_prev[i], l1, np.inf, mass[i], m_t,
                                vt, Y, Yt, gamma_n, mu, dt)
    base_out[i, 0] = A
    base_out[i, 1] = ft_el
    base_out[i, 2] = fn
    base_out[i, 3] = ft
    base_out[i, 4] = sx
    base_out[i, 5] = sy
    fx, fy = ft, fn  # F_n n - F_t t with n = (0, 1), t = (-1, 0)
    couple = 0.0
    if rocking > 0.0 and n_cross == 2:
        couple = rocking_couple(rocking, gamma_n, mass[i], Y, 1.0 / l1, abs(x2 - x1), vel[i, 2],
                                1.0 / inertia[i], dt)
    return fx, fy, rx * fy - ry * fx + couple


@njit(cache=True, parallel=True, error_model="numpy")
def evaluate(pos, vel, body, n_vert, radius, mass, inertia, n, pi, pj, m_pairs, first_of,
             second_of, of_second, hist_area, hist_ft, pair_sep, base_area_prev, base_ft_prev, Y, mu, mu_base, gamma_n,
             rocking, g, g_x, dt, force_point, verts, aabb, pair_out, base_out, acc, stats):
    """All contact forces at one state; the particles' accelerations.

    pos, vel: (N, 3) x, y, theta and their rates (m, m/s, rad/s); body (N, K, 2), n_vert (N,),
    radius (N,) circumradius (m), mass (N,) kg, inertia (N,) kg m^2; n: active particles;
    pi, pj (M,): candidate pairs i < j sorted by (i, j), the first m_pairs used; first_of,
    second_of, of_second: where each particle's pairs are (``neighbours.pair_index``);
    hist_area, hist_ft (M,): the pairs' committed history; pair_sep (M,): what the last
    evaluation found for each pair (``geometry.SEP_*``), updated; base_area_prev, base_ft_prev
    (N,): the base contacts' history.
    Y (N/m), mu between particles, mu_base between a particle and the base, gamma_n, rocking
    (``rocking_couple``; 0 in the paper's law), g and g_x (m/s^2), dt (s): the model's parameters.
    Written: verts (N, K, 2), aabb (N, 4) scratch; pair_out (M, PAIR_COLUMNS): per pair A,
    F_t,el, F_n, F_t, Sx, Sy, nx, ny, the force on j, F_n n - F_t t with t = (-ny, nx), as
    Fx, Fy, and the rocking couple on j (N m); base_out (N, 6): A, F_t,el, F_n, F_t, Sx, Sy; acc (N, 3) m/s^2, rad/s^2 including
    gravity (g_x, -g); stats (N_STATS,) counters.
    """
    Yt = 2.0 / 7.0 * Y
    for i in prange(n):
        world_vertices_of(pos, body, n_vert, i, verts)
        xmin = xmax = verts[i, 0, 0]
        ymin = ymax = verts[i, 0, 1]
        for k in range(1, n_vert[i]):
            xmin = min(xmin, verts[i, k, 0]); xmax = max(xmax, verts[i, k, 0])
            ymin = min(ymin, verts[i, k, 1]); ymax = max(ymax, verts[i, k, 1])
        aabb[i, 0], aabb[i, 1], aabb[i, 2], aabb[i, 3] = xmin, xmax, ymin, ymax

    n_chunks = 64
    chunk_stats = np.zeros((n_chunks, N_STATS), np.int64)
    scratch = np.empty((n_chunks, *SCRATCH_SHAPE))  # the chunks' overlap scratch, allocated once
    for c in prange(n_chunks):
        sc = scratch[c]
        lo = c * m_pairs // n_chunks
        hi = (c + 1) * m_pairs // n_chunks
        for p in range(lo, hi):
            i, j = pi[p], pj[p]
            pair_out[p, 0] = 0.0
            pair_out[p, 1] = 0.0
            pair_out[p, 2] = 0.0
            pair_out[p, 3] = 0.0
            if (aabb[i, 1] < aabb[j, 0] or aabb[j, 1] < aabb[i, 0]
                    or aabb[i, 3] < aabb[j, 2] or aabb[j, 3] < aabb[i, 2]):
                continue
            A, ox, oy, x1, y1, x2, y2, n_cross = pair_overlap(verts, i, n_vert[i], j, n_vert[j], pos[i, 0], pos[i, 1],
                                                              pos[j, 0], pos[j, 1], sc, pair_sep, p)
            if A <= 0.0:
                continue
            dxc, dyc = pos[j, 0] - pos[i, 0], pos[j, 1] - pos[i, 1]
            if n_cross >= 2:
                nx, ny = -(y2 - y1), x2 - x1
                sx, sy = 0.5 * (x1 + x2), 0.5 * (y1 + y2)
                if n_cross > 2:
                    chunk_stats[c, STAT_MULTI_CROSS] += 1
            else:
                nx, ny = dxc, dyc
                sx, sy = ox, oy
                chunk_stats[c, STAT_NESTED] += 1
            norm = np.sqrt(nx * nx + ny * ny)
            if norm == 0.0:
                continue
            nx /= norm
            ny /= norm
            if nx * dxc + ny * dyc < 0.0:
                nx, ny = -nx, -ny
            if force_point == FORCE_POINT_CENTROID:
                sx, sy = ox, oy
            rix, riy = sx - pos[i, 0], sy - pos[i, 1]
            rjx, rjy = sx - pos[j, 0], sy - pos[j, 1]
            l1 = np.sqrt(rix * rix + riy * riy)
            l2 = np.sqrt(rjx * rjx + rjy * rjy)
            tx, ty = -ny, nx
            vrx = (vel[j, 0] - vel[j, 2] * rjy) - (vel[i, 0] - vel[i, 2] * riy)
            vry = (vel[j, 1] + vel[j, 2] * rjx) - (vel[i, 1] + vel[i, 2] * rix)
            vt = vrx * tx + vry * ty
            mi, mj = mass[i], mass[j]
            m_red = mi * mj / (mi + mj)
            m_t = 1.0 / (1.0 / mi + 1.0 / mj + l1 * l1 / inertia[i] + l2 * l2 / inertia[j])
            fn, ft, ft_el = contact_law(A, hist_area[p], hist_ft[p], l1, l2, m_red, m_t, vt,
                                        Y, Yt, gamma_n, mu, dt)
            pair_out[p, 0] = A
            pair_out[p, 1] = ft_el
            pair_out[p, 2] = fn
            pair_out[p, 3] = ft
            pair_out[p, 4] = sx
            pair_out[p, 5] = sy
            pair_out[p, 6] = nx
            pair_out[p, 7] = ny
            pair_out[p, 8] = fn * nx + ft * ny
            pair_out[p, 9] = fn * ny - ft * nx
            couple = 0.0
            if rocking > 0.0 and n_cross == 2:
                chord = np.sqrt((x2 - x1) * (x2 - x1) + (y2 - y1) * (y2 - y1))
                couple = rocking_couple(rocking, gamma_n, m_red, Y, 1.0 / l1 + 1.0 / l2, chord,
                                        vel[j, 2] - vel[i, 2], 1.0 / inertia[i] + 1.0 / inertia[j], dt)
            pair_out[p, 10] = couple

    # each particle gathers its own forces: the base contact, then its pairs in the order of the
    # list (those where it is second, then those where it is first), so that any thread count
    # gives the same sums
    for i in prange(n):
        fx_i, fy_i, tq_i = 0.0, 0.0, 0.0
        for k in range(6):
            base_out[i, k] = 0.0
        if aabb[i, 2] < 0.0:
            fx_i, fy_i, tq_i = _base_contact(pos, vel, i, verts, n_vert, mass, inertia,
                                             base_area_prev, base_ft_prev, Y, Yt, gamma_n, rocking,
                                             mu_base, dt, force_point, base_out)
        for q in range(second_of[i], second_of[i + 1]):
            p = of_second[q]
            if pair_out[p, 0] > 0.0:
                fx, fy = pair_out[p, 8], pair_out[p, 9]
                fx_i += fx
                fy_i += fy
                tq_i += (pair_out[p, 4] - pos[i, 0]) * fy - (pair_out[p, 5] - pos[i, 1]) * fx + pair_out[p, 10]
        for p in range(first_of[i], first_of[i + 1]):
            if pair_out[p, 0] > 0.0:
                fx, fy = pair_out[p, 8], pair_out[p, 9]
                fx_i -= fx
                fy_i -= fy
                tq_i -= (pair_out[p, 4] - pos[i, 0]) * fy - (pair_out[p, 5] - pos[i, 1]) * fx + pair_out[p, 10]
        acc[i, 0] = fx_i / mass[i] + g_x
        acc[i, 1] = fy_i / mass[i] - g
        acc[i, 2] = tq_i / inertia[i]
    for c in range(n_chunks):
        for k in range(N_STATS):
            stats[k] += chunk_stats[c, k]

