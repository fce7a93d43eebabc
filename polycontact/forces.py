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

from polycontact.numba_setup import INLINE_HELPERS

import polycontact.contact_frame as frame_py
import polycontact.contact_law as law_py
from polycontact.contact_frame import (COL_A, COL_COUPLE, COL_FN, COL_FT, COL_FT_EL, COL_FX, COL_FY, COL_NX, COL_NY,
                                       COL_SX, COL_SY, COLUMNS, FORCE_POINT_CENTROID, FORCE_POINT_CHORD)  # noqa: F401 (theirs)
from polycontact.geometry import SCRATCH_SHAPE, base_overlap, pair_overlap, world_vertices_of

# counters in the stats array
STAT_MULTI_CROSS = 0  # overlaps whose boundaries cross more than twice
STAT_NESTED = 1  # overlaps without a crossing (one polygon inside the other)
N_STATS = 2

# every contact's output row (pair_out, base_out, polycontact.walls' wall_out) has the columns of
# polycontact.contact_frame.COLUMNS, by name: A, F_t,el, F_n, F_t, Sx, Sy, nx, ny, the force on
# the second body (Fx, Fy), the rocking couple on it
PAIR_COLUMNS = BASE_COLUMNS = len(COLUMNS)

# The kernels' arguments, as records (named tuples, which numba compiles as structs): the
# parameters of the law, the particles, the candidate pairs with their history, the base
# contacts' history, and the arrays a force evaluation writes. Fields are read by name, so a
# swapped mu and gamma_n cannot pass as positional arguments once did.
LawParameters = namedtuple("LawParameters", [
    "Y",            # N/m: normal stiffness of the 2D model
    "Yt",           # N/m: tangential stiffness, 2/7 Y (Material.law)
    "mu",           # friction between particles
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
Base = namedtuple("Base", [  # the built-in base, a half-plane like polycontact.walls' (y <= 0, at rest)
    "area", "ft",  # (N,) its contacts' committed history: A (m^2), F_t,el (N)
    "present",     # False: a scene without it (its walls are polycontact.walls', a YADE scene)
    "mu",          # friction between a particle and the base
    "l2_y",        # m: l2 from (0, l2_y), the centroid of a slab under y = 0 (the later code's
                   # reading, -thickness / 2); NaN: l2 infinite, the paper's half-plane
])
Outputs = namedtuple("Outputs", [
    "verts",     # (N, K, 2) world vertices, m (scratch)
    "aabb",      # (N, 4) xmin, xmax, ymin, ymax, m (scratch)
    "pair_out",  # (M, PAIR_COLUMNS) per pair, see evaluate
    "base_out",  # (N, BASE_COLUMNS) per particle: its base contact's row (COLUMNS)
    "acc",       # (N, 3) m/s^2, rad/s^2
])

# the law and its kinematics are plain Python (YADE's cgal engine calls them as they are); here compiled
_jit = njit(cache=True, error_model="numpy")
contact_law = _jit(law_py.contact_law)
pair_kinematics = _jit(law_py.pair_kinematics)
base_kinematics = _jit(law_py.base_kinematics)
force_on_j = _jit(law_py.force_on_j)
torque = _jit(law_py.torque)
wall_kinematics = _jit(law_py.wall_kinematics)
outline_frame = _jit(frame_py.outline_frame)
force_point = _jit(frame_py.force_point)
rocking_couple = _jit(frame_py.rocking_couple)


@njit(cache=True, error_model="numpy")
def respond(A, A_prev, ft_prev, l1, l2, m_red, m_t, vt, nx, ny, mu, law, rocks, chord, d_omega, inv_inertia):
    """The law's response in one contact's frame.

    A, A_prev (m^2), ft_prev (N): the overlap now and the committed history; l1, l2 (m; l2 = inf
    for a wall of the paper's kind), m_red, m_t (kg), vt (m/s): the kinematics at S; (nx, ny):
    the unit normal from i to j; mu: this contact's friction coefficient; law: the law's
    parameters (``LawParameters``: Y, Yt, gamma_n, dt, the reading's switches,
    rocking); rocks: whether the rocking couple applies (a contact of one chord); chord (m),
    d_omega (rad/s), inv_inertia (1/kg m^2): for the rocking couple (``rocking_couple``), whose
    1/l is 1/l1 + 1/l2 (1/l1 for an infinite l2).
    Returns (F_n, F_t, new elastic F_t (N), the force on j Fx, Fy (N), the couple on j (N m))."""
    fn, ft, ft_el = contact_law(A, A_prev, ft_prev, l1, l2, m_red, m_t, vt, law.Y, law.Yt, law.gamma_n, mu,
                                law.dt, law.damping_t, law.spring_cut, law.length_factor, law.approach_cap)
    fx, fy = force_on_j(fn, ft, nx, ny)
    couple = 0.0
    if law.rocking > 0.0 and rocks:
        inv_l = 1.0 / l1 if np.isinf(l2) else 1.0 / l1 + 1.0 / l2
        couple = rocking_couple(law.rocking, law.gamma_n, m_red, law.Y, inv_l, chord, d_omega, inv_inertia, law.dt)
    return fn, ft, ft_el, fx, fy, couple


@njit(cache=True, error_model="numpy", inline=INLINE_HELPERS)  # polycontact.numba_setup
def write_row(out, r, A, ft_el, fn, ft, sx, sy, nx, ny, fx, fy, couple):
    """Row r of the output table out (COLUMNS). (The table and an index, not a row's view: a view
    per contact costs its reference counting in the hot loop.)"""
    out[r, COL_A], out[r, COL_FT_EL], out[r, COL_FN], out[r, COL_FT] = A, ft_el, fn, ft
    out[r, COL_SX], out[r, COL_SY], out[r, COL_NX], out[r, COL_NY] = sx, sy, nx, ny
    out[r, COL_FX], out[r, COL_FY], out[r, COL_COUPLE] = fx, fy, couple


@njit(cache=True, error_model="numpy", inline=INLINE_HELPERS)  # polycontact.numba_setup
def half_plane_contact(verts, i, nv, pos, vel, mass_i, inertia_i, wx, wy, c, s, wvx, wvy, ww, mu, l2_x, l2_y,
                       a_prev, ft_prev, law, local, out, r):
    """A particle on a half-plane (the base, or a wall of any orientation, fixed or moving): the
    overlap is the particle's part inside it, S the middle of the stretch of its boundary inside
    the particle (or the overlap's centroid, ``law.force_point``), n = (-sin theta, cos theta)
    into the particle, and the particle is body j.

    verts (N, K, 2): the particles' world vertices (m), particle i's nv of them; pos, vel (N, 3):
    their poses and rates; wx, wy (m), c, s: the half-plane's origin and the cosine and sine of its turn;
    wvx, wvy (m/s), ww (rad/s): the origin's velocity and the spin about it; mu: friction;
    l2_x, l2_y (m): the point l2 is measured from (NaN: l2 = inf, the paper's base); a_prev,
    ft_prev: the committed history (m^2, N); local (K, 2): scratch.
    Writes row r of out (COLUMNS; untouched without an overlap). Returns (touching, Fx, Fy (N), the torque
    on the particle (N m)). The base y <= 0 is the pose (0, 0), cos 1, sin 0, at rest, and gives
    its arithmetic bit for bit."""
    for k in range(nv):
        dx, dy = verts[i, k, 0] - wx, verts[i, k, 1] - wy
        local[k, 0] = c * dx + s * dy
        local[k, 1] = -s * dx + c * dy
    A, ox, oy, x1, y1, x2, y2, n_cross = base_overlap(local, nv)
    if A <= 0.0:
        return False, 0.0, 0.0, 0.0
    sxl, syl = force_point(0.5 * (x1 + x2) if n_cross == 2 else ox, 0.0, ox, oy, law.force_point)
    sx, sy = c * sxl - s * syl + wx, s * sxl + c * syl + wy
    nx, ny = -s, c
    l2 = np.inf
    if not np.isnan(l2_x):
        l2 = np.sqrt((sx - l2_x) * (sx - l2_x) + (sy - l2_y) * (sy - l2_y))
    rx, ry = sx - pos[i, 0], sy - pos[i, 1]
    ux = wvx - ww * (sy - wy)  # the half-plane's velocity at S
    uy = wvy + ww * (sx - wx)
    l1, vt, m_t = wall_kinematics(rx, ry, vel[i, 0], vel[i, 1], vel[i, 2], ux, uy, nx, ny, mass_i, inertia_i)
    chord = np.sqrt((x2 - x1) * (x2 - x1) + (y2 - y1) * (y2 - y1))
    fn, ft, ft_el, fx, fy, couple = respond(A, a_prev, ft_prev, l1, l2, mass_i, m_t, vt, nx, ny, mu, law,
                                            n_cross == 2, chord, vel[i, 2] - ww, 1.0 / inertia_i)
    write_row(out, r, A, ft_el, fn, ft, sx, sy, nx, ny, fx, fy, couple)
    return True, fx, fy, torque(rx, ry, fx, fy) + couple


@njit(cache=True, error_model="numpy", inline=INLINE_HELPERS)  # polycontact.numba_setup
def _base_contact(pos, vel, i, verts, n_vert, mass, inertia, base, law, local, base_out):
    """Particle i on the base (``Base``), the half-plane y <= 0 at rest (``half_plane_contact``),
    or a fixed slab under y = 0, whose overlap with a particle is the same and whose centroid
    gives l2. Writes base_out[i] and returns the force (N) and torque (N m) on the particle."""
    touching, fx, fy, tq = half_plane_contact(verts, i, n_vert[i], pos, vel, mass[i], inertia[i],
                                              0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, base.mu,
                                              0.0 if np.isfinite(base.l2_y) else np.nan, base.l2_y,
                                              base.area[i], base.ft[i], law, local, base_out, i)
    return fx, fy, tq


@njit(cache=True, error_model="numpy", inline=INLINE_HELPERS)  # polycontact.numba_setup
def pair_contact(p, i, j, pos, vel, verts, n_vert, mass, inertia, hist_area, hist_ft, pair_sep, law, sc, pair_out):
    """The contact of particles i < j (pair p of the list): their overlap (``pair_overlap``, which
    updates pair_sep[p]), its frame (``outline_frame``: n from i to j), the law at S. Writes
    pair_out[p] (COLUMNS) when they overlap. Returns how the outlines cross: -1 without an overlap, else
    n_cross (below 2: one inside the other; more than 2: counted by the caller)."""
    A, ox, oy, x1, y1, x2, y2, n_cross = pair_overlap(verts, i, n_vert[i], j, n_vert[j], pos[i, 0], pos[i, 1],
                                                      pos[j, 0], pos[j, 1], sc, pair_sep, p)
    if A <= 0.0:
        return -1
    dxc, dyc = pos[j, 0] - pos[i, 0], pos[j, 1] - pos[i, 1]
    ok, nx, ny, sx, sy = outline_frame(ox, oy, x1, y1, x2, y2, n_cross, dxc, dyc, dxc, dyc)
    if not ok:  # a normal of zero length: no force, the crossing still counted
        return n_cross
    sx, sy = force_point(sx, sy, ox, oy, law.force_point)
    rix, riy = sx - pos[i, 0], sy - pos[i, 1]
    rjx, rjy = sx - pos[j, 0], sy - pos[j, 1]
    l1, l2, vt, m_red, m_t = pair_kinematics(rix, riy, rjx, rjy, vel[i, 0], vel[i, 1], vel[i, 2],
                                             vel[j, 0], vel[j, 1], vel[j, 2], nx, ny,
                                             mass[i], mass[j], inertia[i], inertia[j])
    chord = np.sqrt((x2 - x1) * (x2 - x1) + (y2 - y1) * (y2 - y1))
    fn, ft, ft_el, fx, fy, couple = respond(A, hist_area[p], hist_ft[p], l1, l2, m_red, m_t, vt, nx, ny, law.mu,
                                            law, n_cross == 2, chord, vel[j, 2] - vel[i, 2],
                                            1.0 / inertia[i] + 1.0 / inertia[j])
    write_row(pair_out, p, A, ft_el, fn, ft, sx, sy, nx, ny, fx, fy, couple)
    return n_cross


@njit(cache=True, error_model="numpy", inline=INLINE_HELPERS)  # polycontact.numba_setup
def _bounding_box(pos, body, n_vert, i, verts, aabb):
    """Particle i's world vertices (into verts[i]) and their box xmin, xmax, ymin, ymax (aabb[i])."""
    world_vertices_of(pos, body, n_vert, i, verts)
    xmin = xmax = verts[i, 0, 0]
    ymin = ymax = verts[i, 0, 1]
    for k in range(1, n_vert[i]):
        xmin = min(xmin, verts[i, k, 0]); xmax = max(xmax, verts[i, k, 0])
        ymin = min(ymin, verts[i, k, 1]); ymax = max(ymax, verts[i, k, 1])
    aabb[i, 0], aabb[i, 1], aabb[i, 2], aabb[i, 3] = xmin, xmax, ymin, ymax


@njit(cache=True, error_model="numpy", inline=INLINE_HELPERS)  # polycontact.numba_setup
def _gather(i, pos, mass, inertia, pair_out, first_of, second_of, of_second, fx_i, fy_i, tq_i):
    """Particle i's force and torque: (fx_i, fy_i, tq_i) so far (its base contact) plus its pairs,
    in the order of the list (those where it is second, then those where it is first), so that
    any thread count gives the same sums."""
    for q in range(second_of[i], second_of[i + 1]):
        p = of_second[q]
        if pair_out[p, COL_A] > 0.0:
            fx, fy = pair_out[p, COL_FX], pair_out[p, COL_FY]
            fx_i += fx
            fy_i += fy
            tq_i += torque(pair_out[p, COL_SX] - pos[i, 0], pair_out[p, COL_SY] - pos[i, 1], fx, fy) \
                + pair_out[p, COL_COUPLE]
    for p in range(first_of[i], first_of[i + 1]):
        if pair_out[p, COL_A] > 0.0:
            fx, fy = pair_out[p, COL_FX], pair_out[p, COL_FY]
            fx_i -= fx
            fy_i -= fy
            tq_i -= torque(pair_out[p, COL_SX] - pos[i, 0], pair_out[p, COL_SY] - pos[i, 1], fx, fy) \
                + pair_out[p, COL_COUPLE]
    return fx_i, fy_i, tq_i


@njit(cache=True, parallel=True, error_model="numpy")
def evaluate(pos, vel, n, bodies, pairs, base, law, out, stats):
    """All contact forces at one state; the particles' accelerations.

    pos, vel: (N, 3) x, y, theta and their rates (m, m/s, rad/s); n: active particles (the first
    n rows); bodies: ``Bodies``; pairs: ``Pairs``, the candidate pairs and their committed
    history (``pairs.sep`` updated); base: ``Base``; law: ``LawParameters``; stats
    (N_STATS,) counters, added to.
    Written, into out (``Outputs``): verts, aabb scratch; pair_out (M, PAIR_COLUMNS): per pair
    its row (COLUMNS; the force and couple on j, F_n n - F_t t with t = (-ny, nx)); base_out (N,
    BASE_COLUMNS): per particle its base contact's row (zero without one); acc (N, 3) m/s^2,
    rad/s^2 including gravity (g_x, -g).
    """
    body, n_vert, radius, mass, inertia = bodies
    pi, pj, first_of, second_of, of_second, hist_area, hist_ft, pair_sep = pairs
    verts, aabb, pair_out, base_out, acc = out
    m_pairs = pi.shape[0]
    for i in prange(n):
        _bounding_box(pos, body, n_vert, i, verts, aabb)

    n_chunks = 64
    chunk_stats = np.zeros((n_chunks, N_STATS), np.int64)
    scratch = np.empty((n_chunks, *SCRATCH_SHAPE))  # the chunks' overlap scratch, allocated once
    for c in prange(n_chunks):
        sc = scratch[c]
        for p in range(c * m_pairs // n_chunks, (c + 1) * m_pairs // n_chunks):
            i, j = pi[p], pj[p]
            pair_out[p, COL_A] = pair_out[p, COL_FT_EL] = pair_out[p, COL_FN] = pair_out[p, COL_FT] = 0.0
            if (aabb[i, 1] < aabb[j, 0] or aabb[j, 1] < aabb[i, 0]
                    or aabb[i, 3] < aabb[j, 2] or aabb[j, 3] < aabb[i, 2]):
                continue
            n_cross = pair_contact(p, i, j, pos, vel, verts, n_vert, mass, inertia, hist_area, hist_ft, pair_sep,
                                   law, sc, pair_out)
            if n_cross > 2:
                chunk_stats[c, STAT_MULTI_CROSS] += 1
            elif n_cross == 0 or n_cross == 1:
                chunk_stats[c, STAT_NESTED] += 1

    local = np.empty_like(verts)  # each particle's vertices in the base's frame
    for i in prange(n):
        fx_i, fy_i, tq_i = 0.0, 0.0, 0.0
        for k in range(BASE_COLUMNS):
            base_out[i, k] = 0.0
        if base.present and aabb[i, 2] < 0.0:
            fx_i, fy_i, tq_i = _base_contact(pos, vel, i, verts, n_vert, mass, inertia, base, law, local[i], base_out)
        fx_i, fy_i, tq_i = _gather(i, pos, mass, inertia, pair_out, first_of, second_of, of_second, fx_i, fy_i, tq_i)
        acc[i, 0] = fx_i / mass[i] + law.g_x
        acc[i, 1] = fy_i / mass[i] - law.g
        acc[i, 2] = tq_i / inertia[i]
    for c in range(n_chunks):
        for k in range(N_STATS):
            stats[k] += chunk_stats[c, k]
