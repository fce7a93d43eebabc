"""Contact geometry of convex polygons (MODEL.md "Contact between two polygons"; paper A.1-A.2).

Kernels on plain arrays, lengths in m. A polygon is given by its world vertices, an (n, 2)
array, counter-clockwise. The overlap of two convex polygons is found by clipping P with each
edge of Q (Sutherland-Hodgman). Every edge of the clipped polygon is labelled by the body whose
boundary it runs along (0 = P, 1 = Q); the vertices where the label changes are the points where
the two boundaries cross: the ends of the chord. Normally there are two; where a deep or
degenerate overlap gives more, the pair spanning the longest chord is taken and the event is
flagged (``n_cross != 2``); where there are none (one polygon inside the other) the chord is
undefined and the caller falls back to the line of centres.

The flat base is the half-plane y <= 0, clipped the same way with its one edge.
"""
from __future__ import annotations

import numpy as np
import refsolver.numba_setup  # noqa: F401  (threading layer, before any kernel)
from numba import njit

MAX_CLIP = 32  # vertices a clipped polygon may have: n_P + n_Q <= 2 * 7 here


@njit(cache=True)
def world_vertices(pos, body, n_vert, out):
    """Rotate and shift body-frame vertices into the lab frame.

    pos: (N, 3) x, y, theta (m, m, rad); body: (N, K, 2) m; n_vert: (N,) corners used;
    out: (N, K, 2) m, written.
    """
    for i in range(pos.shape[0]):
        c, s = np.cos(pos[i, 2]), np.sin(pos[i, 2])
        for k in range(n_vert[i]):
            bx, by = body[i, k, 0], body[i, k, 1]
            out[i, k, 0] = c * bx - s * by + pos[i, 0]
            out[i, k, 1] = s * bx + c * by + pos[i, 1]


@njit(cache=True)
def new_scratch():
    """Scratch buffers for one thread: two (x, y, label) vertex lists and the edge distances."""
    return (np.empty(MAX_CLIP), np.empty(MAX_CLIP), np.empty(MAX_CLIP, np.int64),
            np.empty(MAX_CLIP), np.empty(MAX_CLIP), np.empty(MAX_CLIP, np.int64), np.empty(MAX_CLIP))


@njit(cache=True)
def _clip(ax, ay, ex, ey, n, xs, ys, lab, xo, yo, lo, d, clip_label):
    """Clip the polygon (xs, ys, lab)[:n] by the half-plane left of the line a + t e.

    lab[k] labels the edge arriving at vertex k. Writes the result to (xo, yo, lo); returns its
    vertex count, or -1 when every vertex is inside (nothing written, the input stands).
    """
    all_in = True
    for k in range(n):
        d[k] = ex * (ys[k] - ay) - ey * (xs[k] - ax)
        if d[k] < 0.0:
            all_in = False
    if all_in:
        return -1
    m = 0
    for k in range(n):
        u = k - 1 if k > 0 else n - 1
        du, dv = d[u], d[k]
        if dv >= 0.0:
            if du < 0.0:  # entering: crossing point reached along the clip line
                t = du / (du - dv)
                xo[m] = xs[u] + t * (xs[k] - xs[u])
                yo[m] = ys[u] + t * (ys[k] - ys[u])
                lo[m] = clip_label
                m += 1
            xo[m], yo[m], lo[m] = xs[k], ys[k], lab[k]
            m += 1
        elif du >= 0.0:  # leaving: crossing point reached along the edge u -> k
            t = du / (du - dv)
            xo[m] = xs[u] + t * (xs[k] - xs[u])
            yo[m] = ys[u] + t * (ys[k] - ys[u])
            lo[m] = lab[k]
            m += 1
    return m


@njit(cache=True)
def _finish(n, xs, ys, lab):
    """Area, centroid and chord of a clipped polygon.

    Returns (area m^2, cx, cy, x1, y1, x2, y2, n_cross): the chord ends are the vertices where the
    edge label changes; with more than two such vertices the farthest pair is taken.
    """
    if n < 3:
        return 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0
    a2 = 0.0
    cx = 0.0
    cy = 0.0
    for k in range(n):
        j = k + 1 if k + 1 < n else 0
        cr = xs[k] * ys[j] - xs[j] * ys[k]
        a2 += cr
        cx += (xs[k] + xs[j]) * cr
        cy += (ys[k] + ys[j]) * cr
    if a2 <= 0.0:
        return 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0
    cx /= 3.0 * a2
    cy /= 3.0 * a2
    n_cross = 0
    x1 = y1 = x2 = y2 = 0.0
    best = -1.0
    for k in range(n):
        j = k + 1 if k + 1 < n else 0
        if lab[k] != lab[j]:
            n_cross += 1
            if n_cross == 1:
                x1, y1 = xs[k], ys[k]
            elif n_cross == 2:
                x2, y2 = xs[k], ys[k]
                best = (x2 - x1) ** 2 + (y2 - y1) ** 2
    if n_cross > 2:  # rare: take the pair that spans the longest chord
        best = -1.0
        for k in range(n):
            kn = k + 1 if k + 1 < n else 0
            if lab[k] == lab[kn]:
                continue
            for m in range(k + 1, n):
                mn = m + 1 if m + 1 < n else 0
                if lab[m] == lab[mn]:
                    continue
                dd = (xs[k] - xs[m]) ** 2 + (ys[k] - ys[m]) ** 2
                if dd > best:
                    best = dd
                    x1, y1, x2, y2 = xs[k], ys[k], xs[m], ys[m]
    return 0.5 * a2, cx, cy, x1, y1, x2, y2, n_cross


@njit(cache=True)
def polygon_overlap(P, n_p, Q, n_q, scratch):
    """Overlap of convex counter-clockwise polygons P (n_p, 2) and Q (n_q, 2), m.

    Returns (area m^2, centroid x, y, chord end 1 x, y, chord end 2 x, y, n_cross).
    """
    xa, ya, la, xb, yb, lb, d = scratch
    for k in range(n_p):
        xa[k], ya[k], la[k] = P[k, 0], P[k, 1], 0
    n = n_p
    cur_is_a = True
    for e in range(n_q):
        f = e + 1 if e + 1 < n_q else 0
        ax, ay = Q[e, 0], Q[e, 1]
        ex, ey = Q[f, 0] - ax, Q[f, 1] - ay
        if cur_is_a:
            m = _clip(ax, ay, ex, ey, n, xa, ya, la, xb, yb, lb, d, 1)
        else:
            m = _clip(ax, ay, ex, ey, n, xb, yb, lb, xa, ya, la, d, 1)
        if m == -1:
            continue
        n = m
        cur_is_a = not cur_is_a
        if n == 0:
            return 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0
    if cur_is_a:
        return _finish(n, xa, ya, la)
    return _finish(n, xb, yb, lb)


@njit(cache=True)
def base_overlap(P, n_p, scratch):
    """Overlap of a convex polygon P (n_p, 2) with the base, the half-plane y <= 0.

    Returns the same tuple as :func:`polygon_overlap`; the chord lies on y = 0.
    """
    xa, ya, la, xb, yb, lb, d = scratch
    lowest = P[0, 1]
    for k in range(n_p):
        xa[k], ya[k], la[k] = P[k, 0], P[k, 1], 0
        lowest = min(lowest, P[k, 1])
    if lowest >= 0.0:
        return 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0
    # the base's boundary runs along -x so that its inside (y <= 0) lies to the left
    m = _clip(0.0, 0.0, -1.0, 0.0, n_p, xa, ya, la, xb, yb, lb, d, 1)
    if m == -1:  # wholly below the base
        return _finish(n_p, xa, ya, la)
    return _finish(m, xb, yb, lb)
