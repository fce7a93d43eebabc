"""Walls of a 2D scene, compiled: fixed or moving half-planes of any orientation and convex
polygons of infinite mass (docs/model.md, "Walls: the base", generalised; docs/yade.md, "The
law in your own scene").

A wall touches a particle as the paper's base does (A.3-A.5, docs/model.md): the overlap is the
particle's part inside the wall, the chord the stretch of the wall's boundary inside the
particle (a half-plane) or the chord of the two outlines (a polygon, as between two particles),
S its middle or the overlap's centroid (``force_point``), n from the wall into the particle,
m_red the particle's mass, and the wall's terms drop out of m_t. l2 is infinite (the paper's
base) unless the wall asks for its distance from its origin (``finite_l2``: the later code's
polygon walls, docs/model.md item 5). A moving wall moves its origin at (vx, vy) and turns about
it at omega; v_t is the particle's velocity relative to the wall's at S. A half-plane with the
pose (0, 0, 0) is the built-in base y <= 0 of ``polycontact.forces`` to the last bit of its
geometry.

The history (overlap area, elastic F_t) is kept per particle and wall, (N, W), and committed
by ``wall_forces`` itself: call it once per step, after ``polycontact.step.contact_step``.
"""
from __future__ import annotations

from collections import namedtuple

import numpy as np
import polycontact.numba_setup  # noqa: F401  (threading layer, before any kernel)
from numba import njit, prange

from polycontact.numba_setup import INLINE_HELPERS

from polycontact.contact_frame import COL_A, COL_FT_EL, COLUMNS
from polycontact.forces import (force_point, half_plane_contact, outline_frame, respond, torque, wall_kinematics,
                                write_row)
from polycontact.geometry import MAX_VERT, SCRATCH_SHAPE, SEP_UNKNOWN, pair_overlap

WALL_HALF_PLANE = 0  # y' <= 0 in the wall's frame: the boundary through its origin, n = (-sin theta, cos theta)
WALL_POLYGON = 1  # a convex polygon, its vertices about the wall's origin
WALL_COLUMNS = len(COLUMNS)  # wall_out: each contact's row (polycontact.contact_frame.COLUMNS)

Walls = namedtuple("Walls", [
    "kind",       # (W,) WALL_HALF_PLANE or WALL_POLYGON
    "body",       # (W, K, 2) a polygon wall's vertices in its frame, m, counter-clockwise
    "n_vert",     # (W,) vertices used per row (0 for a half-plane)
    "pose",       # (W, 3) the frame's origin x, y (m) and turn theta (rad) now
    "vel",        # (W, 3) the origin's velocity vx, vy (m/s) and the spin omega (rad/s)
    "radius",     # (W,) a polygon wall's largest vertex distance from its origin, m
    "mu",         # (W,) friction coefficient between the wall and a particle
    "finite_l2",  # (W,) l2 = |S - origin| (the later code's walls); False: infinite (the paper's base)
])


@njit(cache=True, error_model="numpy", inline=INLINE_HELPERS)  # polycontact.numba_setup
def polygon_wall_contact(i, pos, vel, verts, nv, mass_i, inertia_i, walls, w, wv, a_prev, ft_prev, law, V, sc, sep,
                         out, r):
    """Particle i on the convex polygon wall w (world vertices wv (K, 2)): the overlap of the two
    outlines (``pair_overlap``), its frame (``outline_frame``: n into the particle, whose centre
    lies on n's side of the overlap: a long thin wall's own centre says nothing there), the wall
    as body i of infinite mass, the law at S. wv (W, K, 2): the walls' world vertices; V (2, K, 2),
    sc, sep: scratch. Writes row r of out (COLUMNS) when they touch. Returns (touching, Fx, Fy (N), the torque on the particle (N m))."""
    wx, wy = walls.pose[w, 0], walls.pose[w, 1]
    nw = walls.n_vert[w]
    for k in range(nw):
        V[0, k, 0], V[0, k, 1] = wv[w, k, 0], wv[w, k, 1]
    for k in range(nv):
        V[1, k, 0], V[1, k, 1] = verts[i, k, 0], verts[i, k, 1]
    sep[0] = SEP_UNKNOWN
    A, ox, oy, x1, y1, x2, y2, n_cross = pair_overlap(V, 0, nw, 1, nv, wx, wy, pos[i, 0], pos[i, 1], sc, sep, 0)
    if A <= 0.0:
        return False, 0.0, 0.0, 0.0
    ok, nx, ny, sx, sy = outline_frame(ox, oy, x1, y1, x2, y2, n_cross, pos[i, 0] - wx, pos[i, 1] - wy,
                                       pos[i, 0] - ox, pos[i, 1] - oy)
    if not ok:
        return False, 0.0, 0.0, 0.0
    sx, sy = force_point(sx, sy, ox, oy, law.force_point)
    l2 = np.inf
    if walls.finite_l2[w]:
        l2 = np.sqrt((sx - wx) * (sx - wx) + (sy - wy) * (sy - wy))
    rx, ry = sx - pos[i, 0], sy - pos[i, 1]
    ux = walls.vel[w, 0] - walls.vel[w, 2] * (sy - wy)  # the wall's velocity at S
    uy = walls.vel[w, 1] + walls.vel[w, 2] * (sx - wx)
    l1, vt, m_t = wall_kinematics(rx, ry, vel[i, 0], vel[i, 1], vel[i, 2], ux, uy, nx, ny, mass_i, inertia_i)
    chord = np.sqrt((x2 - x1) * (x2 - x1) + (y2 - y1) * (y2 - y1))
    fn, ft, ft_el, fx, fy, couple = respond(A, a_prev, ft_prev, l1, l2, mass_i, m_t, vt, nx, ny, walls.mu[w], law,
                                            n_cross == 2, chord, vel[i, 2] - walls.vel[w, 2], 1.0 / inertia_i)
    write_row(out, r, A, ft_el, fn, ft, sx, sy, nx, ny, fx, fy, couple)
    return True, fx, fy, torque(rx, ry, fx, fy) + couple


@njit(cache=True, error_model="numpy")
def _polygon_world_vertices(walls):
    """(W, K, 2) every polygon wall's vertices in the world at its pose now (m)."""
    n_walls = walls.kind.shape[0]
    wv = np.zeros((n_walls, max(walls.body.shape[1], 1), 2))
    for w in range(n_walls):
        if walls.kind[w] == WALL_POLYGON:
            c, s = np.cos(walls.pose[w, 2]), np.sin(walls.pose[w, 2])
            for k in range(walls.n_vert[w]):
                bx, by = walls.body[w, k, 0], walls.body[w, k, 1]
                wv[w, k, 0] = c * bx - s * by + walls.pose[w, 0]
                wv[w, k, 1] = s * bx + c * by + walls.pose[w, 1]
    return wv


@njit(cache=True, parallel=True, error_model="numpy")
def wall_forces(pos, vel, n, bodies, verts, walls, hist_area, hist_ft, law, acc, wall_out, force):
    """Every particle-wall force at one state, added to the contacts' forces; the history committed.

    pos, vel (N, 3): x, y, theta and their rates (m, m/s, rad/s); n: active particles; bodies:
    ``polycontact.forces.Bodies``; verts (N, K, 2): the particles' world vertices at pos (m; as
    ``evaluate`` leaves them in ``Outputs.verts``); walls: ``Walls``; hist_area, hist_ft (N, W):
    the committed history (m^2, N), read and committed; law: ``LawParameters`` (its mu unused:
    each wall has its own); acc (N, 3): the contacts' accelerations without
    gravity (``Outputs.acc`` of ``contact_step``).
    Written: wall_out (N, W, WALL_COLUMNS), each contact's row (zero without a contact); force
    (N, 3): the total contact force Fx, Fy (N) and torque (N m) on each particle, acc times its
    mass and moment of inertia plus its walls' (in the order of the walls).
    """
    body, n_vert, radius, mass, inertia = bodies
    n_walls = walls.kind.shape[0]
    wv = _polygon_world_vertices(walls)
    n_chunks = 64
    pair_v = np.empty((n_chunks, 2, MAX_VERT, 2))  # a chunk's (wall, particle) vertex scratch
    local = np.empty((n_chunks, MAX_VERT, 2))  # a particle in a half-plane's frame
    scratch = np.empty((n_chunks, *SCRATCH_SHAPE))
    seps = np.empty((n_chunks, 1), np.int64)
    rows = wall_out.reshape(wall_out.shape[0] * n_walls, WALL_COLUMNS)  # particle i's wall w: row i W + w
    for ch in prange(n_chunks):
        V, P, sc, sep = pair_v[ch], local[ch], scratch[ch], seps[ch]
        for i in range(ch * n // n_chunks, (ch + 1) * n // n_chunks):
            fx_i, fy_i, tq_i = acc[i, 0] * mass[i], acc[i, 1] * mass[i], acc[i, 2] * inertia[i]
            for w in range(n_walls):
                r = i * n_walls + w
                for q in range(WALL_COLUMNS):
                    rows[r, q] = 0.0
                touching, fx, fy, tq = False, 0.0, 0.0, 0.0
                if walls.kind[w] == WALL_HALF_PLANE:
                    wx, wy = walls.pose[w, 0], walls.pose[w, 1]
                    c, s = np.cos(walls.pose[w, 2]), np.sin(walls.pose[w, 2])
                    if -s * (pos[i, 0] - wx) + c * (pos[i, 1] - wy) < radius[i]:
                        touching, fx, fy, tq = half_plane_contact(
                            verts, i, n_vert[i], pos, vel, mass[i], inertia[i], wx, wy, c, s,
                            walls.vel[w, 0], walls.vel[w, 1], walls.vel[w, 2], walls.mu[w],
                            wx if walls.finite_l2[w] else np.nan, wy, hist_area[i, w], hist_ft[i, w], law,
                            P, rows, r)
                else:
                    dxw, dyw = pos[i, 0] - walls.pose[w, 0], pos[i, 1] - walls.pose[w, 1]
                    reach = radius[i] + walls.radius[w]
                    if dxw * dxw + dyw * dyw < reach * reach:
                        touching, fx, fy, tq = polygon_wall_contact(
                            i, pos, vel, verts, n_vert[i], mass[i], inertia[i], walls, w, wv, hist_area[i, w],
                            hist_ft[i, w], law, V, sc, sep, rows, r)
                if touching:
                    fx_i += fx
                    fy_i += fy
                    tq_i += tq
            for w in range(n_walls):  # the step's history, committed
                hist_area[i, w] = rows[i * n_walls + w, COL_A]
                hist_ft[i, w] = rows[i * n_walls + w, COL_FT_EL]
            force[i, 0] = fx_i
            force[i, 1] = fy_i
            force[i, 2] = tq_i
