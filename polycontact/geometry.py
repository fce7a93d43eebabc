"""Contact geometry of convex polygons (docs/model.md "Contact between two polygons"; paper A.1-A.2).

Kernels on plain arrays, lengths in m. A polygon is given by its world vertices,
counter-clockwise; the kernels of the force loop take the whole (N, K, 2) array of them and the
particles' indices, so that no array view is made per pair (each view costs reference counting,
measured at about a quarter of a force evaluation).

The overlap of two convex polygons P and Q is P clipped by Q's half-planes (Sutherland-Hodgman),
starting with the edge of Q that faces P's centre: after that clip only the small cap of P
beyond Q's facing edge is left, and most of Q's other half-planes contain it whole. Every point
of the clipped polygon carries a label saying whether the boundary from it to the next point
lies on P or on one of Q's edges; the points where the label changes between P and Q are the
crossings of the two boundaries, the ends of the chord. Normally there are two; where a deep or
degenerate overlap gives more, the pair spanning the longest chord is taken and the event is
flagged (``n_cross != 2``); where there are none (one polygon inside the other) the chord is
undefined and the caller falls back to the line of centres. Area and centroid are the
clipped polygon's (the shoelace sums about its first point, free of cancellation).

The paper's "cheap rejection first" (A.2): before anything is clipped, the facing edge of each
polygon is tried as a separating line; that rejects nearly every pair whose boxes overlap but
which do not touch (966 of 976 on a settled lattice heap). Each candidate pair keeps a code in
``pair_sep`` saying what the last evaluation found (``SEP_*`` below): the edge that separated
the two, which is tried first and almost always still separates them a step later, or that they
were in contact, with the edge of Q the clip started from, which it starts from again. The code
is part of the simulation state (a checkpoint holds it), so a resumed run takes the same path.

The flat base is the half-plane y <= 0: P's edges clipped at y = 0 plus the piece of the line
y = 0 between the two crossings.
"""
from __future__ import annotations

import numpy as np
import polycontact.numba_setup  # noqa: F401  (threading layer, before any kernel)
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


SCRATCH_SHAPE = (8, 2 * MAX_VERT + 2)  # one thread's overlap scratch: rows _XA.._CR below
_XA, _XB = 0, 3  # two clipped polygons (x, y, label in rows r, r + 1, r + 2), used in turn
_D, _CR = 6, 7  # the signed distances of the points being clipped; the crossings (x in _D, y in _CR)

# pair_sep codes: what the last evaluation of a pair (i, j) found
SEP_UNKNOWN = -1  # nothing yet (a new pair, or a clip that came out empty)
SEP_EDGE_OF_J = 0  # + e: the line of j's edge e separates them
SEP_EDGE_OF_I = MAX_VERT  # + e: the line of i's edge e separates them
SEP_CONTACT = 2 * MAX_VERT  # + e: in contact, clipped starting from j's edge e


@njit(cache=True, error_model="numpy")
def new_scratch():
    """Scratch for one thread's overlaps."""
    return np.empty(SCRATCH_SHAPE)


@njit(cache=True, error_model="numpy", inline="always")
def _facing_edge(V, q, n_q, x, y):
    """The edge of polygon q beyond which the point (x, y) lies farthest (most negative side)."""
    best, e0 = np.inf, 0
    for e in range(n_q):
        f = e + 1 if e + 1 < n_q else 0
        d = (V[q, f, 0] - V[q, e, 0]) * (y - V[q, e, 1]) - (V[q, f, 1] - V[q, e, 1]) * (x - V[q, e, 0])
        nearer = d < best
        best = min(d, best)
        e0 = e if nearer else e0
    return e0


@njit(cache=True, error_model="numpy", inline="always")
def _beyond_edge(V, a, n_a, q, n_q, e, S, row):
    """S[row, k]: the signed distance (times the edge's length, positive on q's side) of polygon
    a's vertex k from the line of q's edge e. Returns whether every vertex lies beyond it: then
    that line separates a from q and they do not overlap."""
    f = e + 1 if e + 1 < n_q else 0
    ex, ey = V[q, f, 0] - V[q, e, 0], V[q, f, 1] - V[q, e, 1]
    qx, qy = V[q, e, 0], V[q, e, 1]
    d_max = -np.inf
    for k in range(n_a):
        d = ex * (V[a, k, 1] - qy) - ey * (V[a, k, 0] - qx)
        S[row, k] = d
        d_max = max(d_max, d)
    return d_max < 0.0


@njit(cache=True, error_model="numpy", inline="always")
def _chord(n_cross, S):
    """The chord ends among n_cross crossing points: the two, or the farthest pair of more."""
    if n_cross < 2:
        return 0.0, 0.0, 0.0, 0.0
    x1, y1, x2, y2 = S[_D, 0], S[_CR, 0], S[_D, 1], S[_CR, 1]
    if n_cross > 2:  # rare: take the pair that spans the longest chord
        best = -1.0
        for k in range(n_cross):
            for m in range(k + 1, n_cross):
                dd = (S[_D, k] - S[_D, m]) ** 2 + (S[_CR, k] - S[_CR, m]) ** 2
                if dd > best:
                    best = dd
                    x1, y1, x2, y2 = S[_D, k], S[_CR, k], S[_D, m], S[_CR, m]
    return x1, y1, x2, y2


_NONE = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0)


@njit(cache=True, error_model="numpy", inline="always")
def _clip(V, i, n_i, j, n_j, e_q, S):
    """P = polygon i clipped by the half-planes of Q = polygon j, from Q's edge e_q (S[_D, :n_i]:
    P's vertices' distances from it, ``_beyond_edge``). Returns the tuple of ``pair_overlap``."""
    a, b = _XA, _XB
    m = 0  # the half-plane of e_q, from the distances at hand; label -1: the boundary is P's
    for k in range(n_i):
        f = k + 1 if k + 1 < n_i else 0
        dk, df = S[_D, k], S[_D, f]
        if dk >= 0.0:
            S[a, m], S[a + 1, m], S[a + 2, m] = V[i, k, 0], V[i, k, 1], -1.0
            m += 1
        if (dk >= 0.0) != (df >= 0.0):
            t = dk / (dk - df)
            S[a, m] = V[i, k, 0] + t * (V[i, f, 0] - V[i, k, 0])
            S[a + 1, m] = V[i, k, 1] + t * (V[i, f, 1] - V[i, k, 1])
            S[a + 2, m] = e_q if dk >= 0.0 else -1.0
            m += 1
    for r in range(1, n_j):  # Q's other half-planes, in turn round Q
        e = e_q + r
        if e >= n_j:
            e -= n_j
        f = e + 1 if e + 1 < n_j else 0
        ex, ey = V[j, f, 0] - V[j, e, 0], V[j, f, 1] - V[j, e, 1]
        qx, qy = V[j, e, 0], V[j, e, 1]
        d_min = np.inf
        for k in range(m):
            d = ex * (S[a + 1, k] - qy) - ey * (S[a, k] - qx)
            S[_D, k] = d
            d_min = min(d_min, d)
        if d_min >= 0.0:  # the half-plane holds it whole: nothing to clip
            continue
        mm = 0
        for k in range(m):
            g = k + 1 if k + 1 < m else 0
            dk, dg = S[_D, k], S[_D, g]
            if dk >= 0.0:
                S[b, mm], S[b + 1, mm], S[b + 2, mm] = S[a, k], S[a + 1, k], S[a + 2, k]
                mm += 1
            if (dk >= 0.0) != (dg >= 0.0):
                t = dk / (dk - dg)
                S[b, mm] = S[a, k] + t * (S[a, g] - S[a, k])
                S[b + 1, mm] = S[a + 1, k] + t * (S[a + 1, g] - S[a + 1, k])
                S[b + 2, mm] = e if dk >= 0.0 else S[a + 2, k]
                mm += 1
        if mm < 3:
            return _NONE
        a, b = b, a
        m = mm
    ox, oy = S[a, 0], S[a + 1, 0]  # the local origin: keeps the sums free of cancellation
    a2 = cx = cy = 0.0
    n_cross = 0
    for k in range(m):
        g = k + 1 if k + 1 < m else 0
        x0, y0, x1, y1 = S[a, k] - ox, S[a + 1, k] - oy, S[a, g] - ox, S[a + 1, g] - oy
        cr = x0 * y1 - x1 * y0
        a2 += cr
        cx += (x0 + x1) * cr
        cy += (y0 + y1) * cr
        before = k - 1 if k > 0 else m - 1
        if (S[a + 2, before] < 0.0) != (S[a + 2, k] < 0.0):  # P's boundary meets Q's here
            S[_D, n_cross], S[_CR, n_cross] = S[a, k], S[a + 1, k]
            n_cross += 1
    if a2 <= 0.0:
        return _NONE
    x1, y1, x2, y2 = _chord(n_cross, S)
    return 0.5 * a2, cx / (3.0 * a2) + ox, cy / (3.0 * a2) + oy, x1, y1, x2, y2, n_cross


@njit(cache=True, error_model="numpy", inline="always")
def pair_overlap(V, i, n_i, j, n_j, cix, ciy, cjx, cjy, S, pair_sep, p):
    """Overlap of the convex counter-clockwise polygons V[i, :n_i] and V[j, :n_j] (V: (N, K, 2)
    world vertices, m), whose centres are (cix, ciy) and (cjx, cjy); S: scratch
    (``new_scratch``); pair_sep[p]: the pair's code (``SEP_*``), read and updated.

    Returns (area m^2, centroid x, y, chord end 1 x, y, chord end 2 x, y, n_cross); all zero
    when they do not overlap.
    """
    c = pair_sep[p]
    if c >= SEP_CONTACT:  # in contact at the last evaluation: clip from the same edge again
        e_q = c - SEP_CONTACT
        if _beyond_edge(V, i, n_i, j, n_j, e_q, S, _D):
            pair_sep[p] = SEP_EDGE_OF_J + e_q
            return _NONE
    else:
        if c >= SEP_EDGE_OF_I:  # the line that separated them last time, first
            if _beyond_edge(V, j, n_j, i, n_i, c - SEP_EDGE_OF_I, S, _D):
                return _NONE
        elif c >= SEP_EDGE_OF_J:
            if _beyond_edge(V, i, n_i, j, n_j, c - SEP_EDGE_OF_J, S, _D):
                return _NONE
        e_p = _facing_edge(V, i, n_i, cjx, cjy)
        if _beyond_edge(V, j, n_j, i, n_i, e_p, S, _D):
            pair_sep[p] = SEP_EDGE_OF_I + e_p
            return _NONE
        e_q = _facing_edge(V, j, n_j, cix, ciy)
        if _beyond_edge(V, i, n_i, j, n_j, e_q, S, _D):
            pair_sep[p] = SEP_EDGE_OF_J + e_q
            return _NONE
    result = _clip(V, i, n_i, j, n_j, e_q, S)
    pair_sep[p] = SEP_CONTACT + e_q if result[0] > 0.0 else SEP_UNKNOWN
    return result


@njit(cache=True, error_model="numpy")
def polygon_overlap(P, n_p, Q, n_q):
    """``pair_overlap`` of two polygons given alone, P (n_p, 2) and Q (n_q, 2), with their vertex
    means as centres and no history (for tests and the blow-up guard)."""
    V = np.zeros((2, max(n_p, n_q), 2))
    V[0, :n_p] = P[:n_p]
    V[1, :n_q] = Q[:n_q]
    ci = (V[0, :n_p, 0].mean(), V[0, :n_p, 1].mean())
    cj = (V[1, :n_q, 0].mean(), V[1, :n_q, 1].mean())
    return pair_overlap(V, 0, n_p, 1, n_q, ci[0], ci[1], cj[0], cj[1], new_scratch(),
                        np.full(1, SEP_UNKNOWN, np.int64), 0)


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
