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

import polycontact.contact_law as law_py
from polycontact.forces import FORCE_POINT_CENTROID, contact_law, force_on_j, rocking_couple, torque
from polycontact.geometry import MAX_VERT, SCRATCH_SHAPE, SEP_UNKNOWN, base_overlap, pair_overlap

WALL_HALF_PLANE = 0  # y' <= 0 in the wall's frame: the boundary through its origin, n = (-sin theta, cos theta)
WALL_POLYGON = 1  # a convex polygon, its vertices about the wall's origin
WALL_COLUMNS = 10  # wall_out: A, F_t,el, F_n, F_t, Sx, Sy, nx, ny, the force on the particle (Fx, Fy)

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

wall_kinematics = njit(cache=True, error_model="numpy")(law_py.wall_kinematics)


@njit(cache=True, parallel=True, error_model="numpy")
def wall_forces(pos, vel, n, bodies, verts, walls, hist_area, hist_ft, law, acc, wall_out, force):
    """Every particle-wall force at one state, added to the contacts' forces; the history committed.

    pos, vel (N, 3): x, y, theta and their rates (m, m/s, rad/s); n: active particles; bodies:
    ``polycontact.forces.Bodies``; verts (N, K, 2): the particles' world vertices at pos (m; as
    ``evaluate`` leaves them in ``Outputs.verts``); walls: ``Walls``; hist_area, hist_ft (N, W):
    the committed history (m^2, N), read and committed; law: ``LawParameters`` (its mu and
    mu_base unused: each wall has its own mu); acc (N, 3): the contacts' accelerations without
    gravity (``Outputs.acc`` of ``contact_step``).
    Written: wall_out (N, W, WALL_COLUMNS), see WALL_COLUMNS (zero without a contact); force
    (N, 3): the total contact force Fx, Fy (N) and torque (N m) on each particle, acc times its
    mass and moment of inertia plus its walls' (in the order of the walls).
    """
    body, n_vert, radius, mass, inertia = bodies
    n_walls = walls.kind.shape[0]
    wv = np.zeros((n_walls, max(walls.body.shape[1], 1), 2))
    for w in range(n_walls):
        if walls.kind[w] == WALL_POLYGON:
            c, s = np.cos(walls.pose[w, 2]), np.sin(walls.pose[w, 2])
            for k in range(walls.n_vert[w]):
                bx, by = walls.body[w, k, 0], walls.body[w, k, 1]
                wv[w, k, 0] = c * bx - s * by + walls.pose[w, 0]
                wv[w, k, 1] = s * bx + c * by + walls.pose[w, 1]
    n_chunks = 64
    pair_v = np.empty((n_chunks, 2, MAX_VERT, 2))  # a chunk's (wall, particle) vertex scratch
    local = np.empty((n_chunks, MAX_VERT, 2))  # a particle in a half-plane's frame
    scratch = np.empty((n_chunks, *SCRATCH_SHAPE))
    seps = np.empty((n_chunks, 1), np.int64)
    for ch in prange(n_chunks):
        V, P, sc, sep = pair_v[ch], local[ch], scratch[ch], seps[ch]
        for i in range(ch * n // n_chunks, (ch + 1) * n // n_chunks):
            fx_i = acc[i, 0] * mass[i]
            fy_i = acc[i, 1] * mass[i]
            tq_i = acc[i, 2] * inertia[i]
            nv = n_vert[i]
            for w in range(n_walls):
                for q in range(WALL_COLUMNS):
                    wall_out[i, w, q] = 0.0
                wx, wy = walls.pose[w, 0], walls.pose[w, 1]
                if walls.kind[w] == WALL_HALF_PLANE:
                    c, s = np.cos(walls.pose[w, 2]), np.sin(walls.pose[w, 2])
                    if -s * (pos[i, 0] - wx) + c * (pos[i, 1] - wy) >= radius[i]:
                        continue
                    for k in range(nv):
                        dx, dy = verts[i, k, 0] - wx, verts[i, k, 1] - wy
                        P[k, 0] = c * dx + s * dy
                        P[k, 1] = -s * dx + c * dy
                    A, ox, oy, x1, y1, x2, y2, n_cross = base_overlap(P, nv)
                    if A <= 0.0:
                        continue
                    sxl = 0.5 * (x1 + x2) if n_cross == 2 else ox  # as polycontact.forces._base_contact
                    syl = 0.0
                    if law.force_point == FORCE_POINT_CENTROID:
                        sxl, syl = ox, oy
                    sx, sy = c * sxl - s * syl + wx, s * sxl + c * syl + wy
                    nx, ny = -s, c
                    l2 = np.inf
                else:
                    dxw, dyw = pos[i, 0] - wx, pos[i, 1] - wy
                    reach = radius[i] + walls.radius[w]
                    if dxw * dxw + dyw * dyw >= reach * reach:
                        continue
                    nw = walls.n_vert[w]
                    for k in range(nw):
                        V[0, k, 0], V[0, k, 1] = wv[w, k, 0], wv[w, k, 1]
                    for k in range(nv):
                        V[1, k, 0], V[1, k, 1] = verts[i, k, 0], verts[i, k, 1]
                    sep[0] = SEP_UNKNOWN
                    A, ox, oy, x1, y1, x2, y2, n_cross = pair_overlap(V, 0, nw, 1, nv, wx, wy, pos[i, 0], pos[i, 1],
                                                                      sc, sep, 0)
                    if A <= 0.0:
                        continue
                    if n_cross >= 2:
                        nx, ny = -(y2 - y1), x2 - x1
                        sx, sy = 0.5 * (x1 + x2), 0.5 * (y1 + y2)
                    else:
                        nx, ny = dxw, dyw
                        sx, sy = ox, oy
                    norm = np.sqrt(nx * nx + ny * ny)
                    if norm == 0.0:
                        continue
                    nx /= norm
                    ny /= norm
                    # into the particle: its centre lies on n's side of the overlap (a long thin
                    # wall's own centre says nothing there)
                    if nx * (pos[i, 0] - ox) + ny * (pos[i, 1] - oy) < 0.0:
                        nx, ny = -nx, -ny
                    if law.force_point == FORCE_POINT_CENTROID:
                        sx, sy = ox, oy
                    l2 = np.inf
                    if walls.finite_l2[w]:
                        l2 = np.sqrt((sx - wx) * (sx - wx) + (sy - wy) * (sy - wy))
                rx, ry = sx - pos[i, 0], sy - pos[i, 1]
                ux = walls.vel[w, 0] - walls.vel[w, 2] * (sy - wy)  # the wall's velocity at S
                uy = walls.vel[w, 1] + walls.vel[w, 2] * (sx - wx)
                l1, vt, m_t = wall_kinematics(rx, ry, vel[i, 0], vel[i, 1], vel[i, 2], ux, uy, nx, ny,
                                              mass[i], inertia[i])
                fn, ft, ft_el = contact_law(A, hist_area[i, w], hist_ft[i, w], l1, l2, mass[i], m_t, vt,
                                            law.Y, law.Yt, law.gamma_n, walls.mu[w], law.dt, law.damping_t,
                                            law.spring_cut, law.length_factor, law.approach_cap)
                fx, fy = force_on_j(fn, ft, nx, ny)
                couple = 0.0
                if law.rocking > 0.0 and n_cross == 2:
                    chord = np.sqrt((x2 - x1) * (x2 - x1) + (y2 - y1) * (y2 - y1))
                    inv_l = 1.0 / l1 if np.isinf(l2) else 1.0 / l1 + 1.0 / l2
                    couple = rocking_couple(law.rocking, law.gamma_n, mass[i], law.Y, inv_l, chord,
                                            vel[i, 2] - walls.vel[w, 2], 1.0 / inertia[i], law.dt)
                wall_out[i, w, 0] = A
                wall_out[i, w, 1] = ft_el
                wall_out[i, w, 2] = fn
                wall_out[i, w, 3] = ft
                wall_out[i, w, 4] = sx
                wall_out[i, w, 5] = sy
                wall_out[i, w, 6] = nx
                wall_out[i, w, 7] = ny
                wall_out[i, w, 8] = fx
                wall_out[i, w, 9] = fy
                fx_i += fx
                fy_i += fy
                tq_i += torque(rx, ry, fx, fy) + couple
            for w in range(n_walls):  # the step's history, committed
                hist_area[i, w] = wall_out[i, w, 0]
                hist_ft[i, w] = wall_out[i, w, 1]
            force[i, 0] = fx_i
            force[i, 1] = fy_i
            force[i, 2] = tq_i
