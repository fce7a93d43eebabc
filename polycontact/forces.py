"""All contact forces at one state (docs/model.md "Contact between two polygons" and "Walls";
paper A.3-A.5): the geometry of every contact, the law of ``polycontact.contact_law`` on it, and
the particles' accelerations.

Sign conventions: the normal n points from body i to body j (from the base into the particle);
the tangent t is n turned by +90 degrees; v_t is the velocity of j relative to i at S along t.
The force on j is F_n n - F_t t, the force on i its opposite.
"""
from __future__ import annotations

from collections import namedtuple

import numpy as np
from numba import njit, prange

import polycontact.contact_law as law_py
from polycontact.geometry import SCRATCH_SHAPE, base_overlap, pair_overlap, world_vertices_of

# counters in the stats array
STAT_MULTI_CROSS = 0  # overlaps whose boundaries cross more than twice
STAT_NESTED = 1  # overlaps without a crossing (one polygon inside the other)
N_STATS = 2

PAIR_COLUMNS = 11  # pair_out: A, F_t,el, F_n, F_t, Sx, Sy, nx, ny, the force on j (Fx, Fy), the rocking couple on j

FORCE_POINT_CHORD = 0  # S = middle of the chord (the paper)
FORCE_POINT_CENTROID = 1  # S = centroid of the overlap polygon (the later book code)

NO_BASE = -1.0  # LawParameters.floor_thickness of a scene without the built-in base: its walls
                # are polycontact.walls' (a YADE scene of yade_scripts/plugin.py)


# The kernels' arguments, as records (named tuples, which numba compiles as structs): the
# parameters of the law, the particles, the candidate pairs with their history, the base
# contacts' history, and the arrays a force evaluation writes. Fields are read by name, so a
# swapped mu and gamma_n cannot pass as positional arguments once did.
LawParameters = namedtuple("LawParameters", [
    "Y",            # N/m: normal stiffness of the 2D model
    "Yt",           # N/m: tangential stiffness, 2/7 Y (Material.law)
    "mu",           # friction between particles
    "mu_base",      # friction between a particle and the base
    "gamma_n",      # normal damping constant
    "rocking",      # the rocking damping of rocking_couple; 0 in the paper's law
    "g", "g_x",     # m/s^2: gravity in -y and along x (0, 0 for an engine that adds gravity itself)
    "dt",           # s
    "force_point",  # FORCE_POINT_CHORD or FORCE_POINT_CENTROID
    # the reading of the law (contact_law; heapcore.config.LAW_READINGS), the paper's: 1, False, 1, 0, 0
    "damping_t",       # the prefactor of the tangential damping
    "spring_cut",      # the spring cut at mu F_n on its own and kept through a slip
    "length_factor",   # l = length_factor l1 l2 / (l1 + l2)
    "approach_cap",    # the largest normal damping force on approach, in units of F_el; 0: none
    "floor_thickness", # m: 0, the base is the half-plane y <= 0 (l2 infinite); > 0, a slab of this
                       # thickness under y = 0, whose centroid (0, -thickness / 2) gives l2; NO_BASE: none
])
# (Debian's numba 0.56 cannot pass a record of more than 15 fields into a parallel loop: keep it so)
Bodies = namedtuple("Bodies", [
    "body",     # (N, K, 2) body-frame vertices, m, counter-clockwise
    "n_vert",   # (N,) vertices used per row
    "radius",   # (N,) circumradius, m
    "mass",     # (N,) kg
    "inertia",  # (N,) kg m^2
])
Pairs = namedtuple("Pairs", [
    "pi", "pj",                             # (M,) candidate pairs i < j, sorted by (i, j)
    "first_of", "second_of", "of_second",   # where each particle's pairs are (neighbours.pair_index)
    "hist_area", "hist_ft",                 # (M,) committed history: A (m^2) and elastic F_t (N)
    "sep",                                  # (M,) what the last evaluation found (geometry.SEP_*)
])
BaseHistory = namedtuple("BaseHistory", ["area", "ft"])  # (N,) the base contacts' A (m^2), F_t,el (N)
Outputs = namedtuple("Outputs", [
    "verts",     # (N, K, 2) world vertices, m (scratch)
    "aabb",      # (N, 4) xmin, xmax, ymin, ymax, m (scratch)
    "pair_out",  # (M, PAIR_COLUMNS) per pair, see evaluate
    "base_out",  # (N, 6) per particle: A, F_t,el, F_n, F_t, Sx, Sy of its base contact
    "acc",       # (N, 3) m/s^2, rad/s^2
])

# the law and its kinematics are plain Python (YADE's cgal engine calls them as they are); here compiled
_jit = njit(cache=True, error_model="numpy")
contact_law = _jit(law_py.contact_law)
pair_kinematics = _jit(law_py.pair_kinematics)
base_kinematics = _jit(law_py.base_kinematics)
force_on_j = _jit(law_py.force_on_j)
torque = _jit(law_py.torque)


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
def _base_contact(pos, vel, i, verts, n_vert, mass, inertia, base, law, base_out):
    """Particle i on the base (the half-plane y <= 0; or a fixed slab under y = 0, whose overlap
    with a particle is the same and whose centroid gives l2): writes base_out[i] (A, F_t,el,
    F_n, F_t, Sx, Sy) and returns the force (N) and torque (N m) on the particle."""
    A, ox, oy, x1, y1, x2, y2, n_cross = base_overlap(verts[i], n_vert[i])
    if A <= 0.0:
        return 0.0, 0.0, 0.0
    sx = 0.5 * (x1 + x2) if n_cross == 2 else ox
    if law.force_point == FORCE_POINT_CENTROID:
        sx = ox
    sy = 0.0 if law.force_point == FORCE_POINT_CHORD else oy
    rx, ry = sx - pos[i, 0], sy - pos[i, 1]
    l1, vt, m_t = base_kinematics(rx, ry, vel[i, 0], vel[i, 2], mass[i], inertia[i])
    l2 = np.inf
    if law.floor_thickness > 0.0:
        l2 = np.sqrt(sx * sx + (sy + 0.5 * law.floor_thickness) ** 2)
    fn, ft, ft_el = contact_law(A, base.area[i], base.ft[i], l1, l2, mass[i], m_t,
                                vt, law.Y, law.Yt, law.gamma_n, law.mu_base, law.dt,
                                law.damping_t, law.spring_cut, law.length_factor, law.approach_cap)
    base_out[i, 0] = A
    base_out[i, 1] = ft_el
    base_out[i, 2] = fn
    base_out[i, 3] = ft
    base_out[i, 4] = sx
    base_out[i, 5] = sy
    fx, fy = ft, fn  # F_n n - F_t t with n = (0, 1), t = (-1, 0)
    couple = 0.0
    if law.rocking > 0.0 and n_cross == 2:
        couple = rocking_couple(law.rocking, law.gamma_n, mass[i], law.Y, 1.0 / l1, abs(x2 - x1), vel[i, 2],
                                1.0 / inertia[i], law.dt)
    return fx, fy, torque(rx, ry, fx, fy) + couple


@njit(cache=True, parallel=True, error_model="numpy")
def evaluate(pos, vel, n, bodies, pairs, base, law, out, stats):
    """All contact forces at one state; the particles' accelerations.

    pos, vel: (N, 3) x, y, theta and their rates (m, m/s, rad/s); n: active particles (the first
    n rows); bodies: ``Bodies``; pairs: ``Pairs``, the candidate pairs and their committed
    history (``pairs.sep`` updated); base: ``BaseHistory``; law: ``LawParameters``; stats
    (N_STATS,) counters, added to.
    Written, into out (``Outputs``): verts, aabb scratch; pair_out (M, PAIR_COLUMNS): per pair A,
    F_t,el, F_n, F_t, Sx, Sy, nx, ny, the force on j, F_n n - F_t t with t = (-ny, nx), as
    Fx, Fy, and the rocking couple on j (N m); base_out (N, 6): A, F_t,el, F_n, F_t, Sx, Sy;
    acc (N, 3) m/s^2, rad/s^2 including gravity (g_x, -g).
    """
    body, n_vert, radius, mass, inertia = bodies
    pi, pj, first_of, second_of, of_second, hist_area, hist_ft, pair_sep = pairs
    verts, aabb, pair_out, base_out, acc = out
    m_pairs = pi.shape[0]
    Y, Yt, gamma_n, mu, rocking, dt = law.Y, law.Yt, law.gamma_n, law.mu, law.rocking, law.dt
    g, g_x, force_point = law.g, law.g_x, law.force_point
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
            l1, l2, vt, m_red, m_t = pair_kinematics(rix, riy, rjx, rjy, vel[i, 0], vel[i, 1], vel[i, 2],
                                                     vel[j, 0], vel[j, 1], vel[j, 2], nx, ny,
                                                     mass[i], mass[j], inertia[i], inertia[j])
            fn, ft, ft_el = contact_law(A, hist_area[p], hist_ft[p], l1, l2, m_red, m_t, vt,
                                        Y, Yt, gamma_n, mu, dt, law.damping_t, law.spring_cut, law.length_factor,
                                        law.approach_cap)
            pair_out[p, 0] = A
            pair_out[p, 1] = ft_el
            pair_out[p, 2] = fn
            pair_out[p, 3] = ft
            pair_out[p, 4] = sx
            pair_out[p, 5] = sy
            pair_out[p, 6] = nx
            pair_out[p, 7] = ny
            pair_out[p, 8], pair_out[p, 9] = force_on_j(fn, ft, nx, ny)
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
        if aabb[i, 2] < 0.0 and law.floor_thickness >= 0.0:
            fx_i, fy_i, tq_i = _base_contact(pos, vel, i, verts, n_vert, mass, inertia, base, law, base_out)
        for q in range(second_of[i], second_of[i + 1]):
            p = of_second[q]
            if pair_out[p, 0] > 0.0:
                fx, fy = pair_out[p, 8], pair_out[p, 9]
                fx_i += fx
                fy_i += fy
                tq_i += torque(pair_out[p, 4] - pos[i, 0], pair_out[p, 5] - pos[i, 1], fx, fy) + pair_out[p, 10]
        for p in range(first_of[i], first_of[i + 1]):
            if pair_out[p, 0] > 0.0:
                fx, fy = pair_out[p, 8], pair_out[p, 9]
                fx_i -= fx
                fy_i -= fy
                tq_i -= torque(pair_out[p, 4] - pos[i, 0], pair_out[p, 5] - pos[i, 1], fx, fy) + pair_out[p, 10]
        acc[i, 0] = fx_i / mass[i] + g_x
        acc[i, 1] = fy_i / mass[i] - g
        acc[i, 2] = tq_i / inertia[i]
    for c in range(n_chunks):
        for k in range(N_STATS):
            stats[k] += chunk_stats[c, k]

