"""Contact geometry of convex polygons (MODEL.md "Contact between two polygons"; paper A.1-A.2).

Kernels on plain arrays, lengths in m. A polygon is given by its world vertices, an (n, 2)
array, counter-clockwise.

The overlap of two convex polygons P and Q is bounded by the pieces of P's edges that lie
inside Q and the pieces of Q's edges that lie inside P, all still counter-clockwise. Its area
and centroid are boundary integrals (Green's theorem), so the pieces can be summed in any order
and the overlap polygon itself is never assembled. Each piece is found by clipping one edge
against the other polygon's half-planes (Cyrus-Beck), starting with the half-plane that faces
the other body, so that most edges are rejected after one test: the paper's "cheap rejection
first" (A.2) at the level of single edges. Before any clipping, the facing edge of each polygon
is tried as a separating line: it rejects nearly every pair whose boxes overlap but which do not
touch (966 of 976 on a settled lattice heap).

The points where the two boundaries cross, the ends of the chord, are the ends of P's pieces
that do not continue into the next or previous edge of P. Normally there are two; where a deep
or degenerate overlap gives more, the pair spanning the longest chord is taken and the event is
flagged (``n_cross != 2``); where there are none (one polygon inside the other) the chord is
undefined and the caller falls back to the line of centres.

The flat base is the half-plane y <= 0: P's edges clipped at y = 0 plus the piece of the line
y = 0 between the two crossings.
"""
from __future__ import annotations

import numpy as np
import refsolver.numba_setup  # noqa: F401  (threading layer, before any kernel)
from numba import njit

MAX_VERT = 16  # corners a polygon may have (heptagons here); crossings are at most 2 per edge


@njit(cache=True, error_model="numpy", inline="always")
def world_vertices_of(pos, body, n_vert, i, out):
    """world_vertices for particle i alone (out[i] written)."""
    c, s = np.cos(pos[i, 2]), np.sin(pos[i, 2])
    for k in range(n_vert[i]):
        bx, by = body[i, k, 0], body[i, k, 1]
        out[i, k, 0] = c * bx - s * by + pos[i, 0]
        out[i, k, 1] = s * bx + c * by + pos[i, 1]


@njit(cache=True, error_model="numpy")
def world_vertices(pos, body, n_vert, out):
    """Rotate and shift body-frame vertices into the lab frame.

    pos: (N, 3) x, y, theta (m, m, rad); body: (N, K, 2) m; n_vert: (N,) corners used;
    out: (N, K, 2) m, written.
    """
    for i in range(pos.shape[0]):
        world_vertices_of(pos, body, n_vert, i, out)


SCRATCH_SHAPE = (6, 2 * MAX_VERT)  # one thread's overlap scratch, as one block of doubles


@njit(cache=True, error_model="numpy", inline="always")
def scratch_view(block):
    """The scratch buffers of ``polygon_overlap`` in a block of SCRATCH_SHAPE: the crossing
    points of one overlap (x, y), the parameters of P's pieces (t_lo, t_hi) and the signed
    distances of each polygon's vertices from the other's facing edge."""
    return block[0], block[1], block[2], block[3], block[4], block[5]


@njit(cache=True, error_model="numpy")
def new_scratch():
    """Scratch buffers for one thread (``scratch_view`` of a new block)."""
    return scratch_view(np.empty(SCRATCH_SHAPE))


@njit(cache=True, error_model="numpy", inline="always")
def _vertex_mean(P, n):
    x = y = 0.0
    for k in range(n):
        x += P[k, 0]
        y += P[k, 1]
    return x / n, y / n


@njit(cache=True, error_model="numpy", inline="always")
def _facing_edge(Q, n_q, x, y):
    """The edge of Q beyond which the point (x, y) lies farthest (most negative side)."""
    best, e0 = np.inf, 0
    for e in range(n_q):
        f = e + 1 if e + 1 < n_q else 0
        d = (Q[f, 0] - Q[e, 0]) * (y - Q[e, 1]) - (Q[f, 1] - Q[e, 1]) * (x - Q[e, 0])
        if d < best:
            best, e0 = d, e
    return e0


@njit(cache=True, error_model="numpy", inline="always")
def _beyond_edge(P, n_p, Q, n_q, e, out):
    """out[k]: the signed distance (times the edge's length, positive on Q's side) of P's vertex
    k from the line of Q's edge e. Returns whether every vertex lies beyond it: then that line
    separates P from Q and they do not overlap."""
    f = e + 1 if e + 1 < n_q else 0
    ex, ey = Q[f, 0] - Q[e, 0], Q[f, 1] - Q[e, 1]
    apart = True
    for k in range(n_p):
        d = ex * (P[k, 1] - Q[e, 1]) - ey * (P[k, 0] - Q[e, 0])
        out[k] = d
        apart = apart and d < 0.0
    return apart


@njit(cache=True, error_model="numpy", inline="always")
def _piece_inside(ax, ay, bx, by, da, db, Q, n_q, e0):
    """Parameters (t_lo, t_hi) of the piece of the segment a + t (b - a), 0 <= t <= 1, that lies
    inside the convex polygon Q (t_lo >= t_hi: none). da, db: the ends' distances from Q's edge
    e0, which is tried first; then Q's other half-planes in turn. t_lo and t_hi are a max and a
    min, so they do not depend on the order in which the half-planes are tried."""
    t_lo, t_hi = 0.0, 1.0
    if da < 0.0:
        if db < 0.0:
            return 1.0, 0.0
        t_lo = da / (da - db)
    elif db < 0.0:
        t_hi = da / (da - db)
    for r in range(1, n_q):
        e = e0 + r
        if e >= n_q:
            e -= n_q
        f = e + 1 if e + 1 < n_q else 0
        ex, ey = Q[f, 0] - Q[e, 0], Q[f, 1] - Q[e, 1]
        da = ex * (ay - Q[e, 1]) - ey * (ax - Q[e, 0])
        db = ex * (by - Q[e, 1]) - ey * (bx - Q[e, 0])
        if da < 0.0:
            if db < 0.0:
                return 1.0, 0.0
            t_lo = max(t_lo, da / (da - db))
        elif db < 0.0:
            t_hi = min(t_hi, da / (da - db))
        if t_lo >= t_hi:
            return 1.0, 0.0
    return t_lo, t_hi


@njit(cache=True, error_model="numpy", inline="always")
def _pieces_inside(P, n_p, Q, n_q, e0, d0, ox, oy, lo, hi):
    """Clip every edge of P to Q, the half-plane of Q's edge e0 first (d0: the distances of P's
    vertices from it, ``_beyond_edge``); writes each edge's piece (lo[k], hi[k]) and returns the
    pieces' boundary sums (2 A, 6 A c_x, 6 A c_y) about (ox, oy)."""
    a2 = cx = cy = 0.0
    for k in range(n_p):
        f = k + 1 if k + 1 < n_p else 0
        ax, ay, bx, by = P[k, 0], P[k, 1], P[f, 0], P[f, 1]
        t_lo, t_hi = _piece_inside(ax, ay, bx, by, d0[k], d0[f], Q, n_q, e0)
        lo[k], hi[k] = t_lo, t_hi
        if t_lo >= t_hi:
            continue
        ux, uy = bx - ax, by - ay
        x0, y0 = ax + t_lo * ux - ox, ay + t_lo * uy - oy
        x1, y1 = ax + t_hi * ux - ox, ay + t_hi * uy - oy
        cr = x0 * y1 - x1 * y0
        a2 += cr
        cx += (x0 + x1) * cr
        cy += (y0 + y1) * cr
    return a2, cx, cy


@njit(cache=True, error_model="numpy")
def _chord(n_cross, xs, ys):
    """The chord ends among n_cross crossing points: the two, or the farthest pair of more."""
    if n_cross < 2:
        return 0.0, 0.0, 0.0, 0.0
    x1, y1, x2, y2 = xs[0], ys[0], xs[1], ys[1]
    if n_cross > 2:  # rare: take the pair that spans the longest chord
        best = -1.0
        for k in range(n_cross):
            for m in range(k + 1, n_cross):
                dd = (xs[k] - xs[m]) ** 2 + (ys[k] - ys[m]) ** 2
                if dd > best:
                    best = dd
                    x1, y1, x2, y2 = xs[k], ys[k], xs[m], ys[m]
    return x1, y1, x2, y2


@njit(cache=True, error_model="numpy")
def polygon_overlap(P, n_p, Q, n_q, scratch):
    """Overlap of convex counter-clockwise polygons P (n_p, 2) and Q (n_q, 2), m; scratch from
    ``new_scratch``.

    Returns (area m^2, centroid x, y, chord end 1 x, y, chord end 2 x, y, n_cross); all zero
    when they do not overlap. The cheap rejection first: the edge of each polygon that faces
    the other's vertex mean is tried as a separating line before anything is clipped.
    """
    xs, ys, lo, hi, dp, dq = scratch
    ox, oy = _vertex_mean(P, n_p)  # the local origin: keeps the sums free of cancellation
    e_q = _facing_edge(Q, n_q, ox, oy)
    if _beyond_edge(P, n_p, Q, n_q, e_q, dp):
        return 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0
    qx, qy = _vertex_mean(Q, n_q)
    e_p = _facing_edge(P, n_p, qx, qy)
    if _beyond_edge(Q, n_q, P, n_p, e_p, dq):
        return 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0
    # P's pieces inside Q, then their ends that are crossings: an end is one unless P's
    # boundary runs on inside Q through the vertex there
    a2, cx, cy = _pieces_inside(P, n_p, Q, n_q, e_q, dp, ox, oy, lo, hi)
    n_cross = 0
    for k in range(n_p):
        if lo[k] >= hi[k]:
            continue
        b = k - 1 if k > 0 else n_p - 1
        f = k + 1 if k + 1 < n_p else 0
        ux, uy = P[f, 0] - P[k, 0], P[f, 1] - P[k, 1]
        if lo[k] > 0.0 or not (lo[b] < hi[b] and hi[b] == 1.0):
            xs[n_cross], ys[n_cross] = P[k, 0] + lo[k] * ux, P[k, 1] + lo[k] * uy
            n_cross += 1
        if hi[k] < 1.0 or not (lo[f] < hi[f] and lo[f] == 0.0):
            xs[n_cross], ys[n_cross] = P[k, 0] + hi[k] * ux, P[k, 1] + hi[k] * uy
            n_cross += 1
    # Q's pieces inside P (lo, hi are free again)
    b2, bx, by = _pieces_inside(Q, n_q, P, n_p, e_p, dq, ox, oy, lo, hi)
    a2 += b2
    cx += bx
    cy += by
    if a2 <= 0.0:
        return 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0
    x1, y1, x2, y2 = _chord(n_cross, xs, ys)
    return 0.5 * a2, cx / (3.0 * a2) + ox, cy / (3.0 * a2) + oy, x1, y1, x2, y2, n_cross


@njit(cache=True, error_model="numpy")
def base_overlap(P, n_p):
    """Overlap of a convex polygon P (n_p, 2) with the base, the half-plane y <= 0.

    Returns the same tuple as :func:`polygon_overlap`; the chord lies on y = 0.
    """
    ox = 0.0
    for k in range(n_p):
        ox += P[k, 0]
    ox /= n_p  # a local origin on the base line
    a2 = cx = cy = 0.0
    n_cross = 0
    x_in = x_out = 0.0  # where P's boundary goes below y = 0, and where it comes back up
    for k in range(n_p):
        f = k + 1 if k + 1 < n_p else 0
        ax, ay, bx, by = P[k, 0] - ox, P[k, 1], P[f, 0] - ox, P[f, 1]
        if ay > 0.0 and by > 0.0:
            continue
        if ay > 0.0:  # entering the base
            ax, ay = ax + ay / (ay - by) * (bx - ax), 0.0
            x_in = ax
            n_cross += 1
        elif by > 0.0:  # leaving it
            bx, by = ax + ay / (ay - by) * (bx - ax), 0.0
            x_out = bx
            n_cross += 1
        cr = ax * by - bx * ay
        a2 += cr
        cx += (ax + bx) * cr
        cy += (ay + by) * cr
    # the base line from x_out back to x_in contributes nothing: both ends have y = 0
    if a2 <= 0.0:
        return 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0
    if n_cross != 2:
        x_in = x_out = 0.0
    return (0.5 * a2, cx / (3.0 * a2) + ox, cy / (3.0 * a2), x_out + ox, 0.0, x_in + ox, 0.0,
            n_cross)
