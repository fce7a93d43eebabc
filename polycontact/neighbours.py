"""Neighbour search: a Verlet list of candidate pairs built on a cell grid (O(N)).

Each particle is bounded by the circle of its circumradius about its centre of mass, which
does not change as it rotates. A pair (i < j) is a candidate when the centres are closer than
r_i + r_j + skin; the list stays valid until some particle has moved more than skin / 2 from
where it was at the last build. The per-contact history lives beside the pairs and is carried
over to the new list on every rebuild (pairs are kept sorted by (i, j), so this is a merge).
"""
from __future__ import annotations

import numpy as np
import polycontact.numba_setup  # noqa: F401  (threading layer, before any kernel)
from numba import njit


@njit(cache=True, error_model="numpy")
def build_pairs(x, y, radius, n, skin):
    """Candidate pairs (i < j), sorted by i then j, of the first n particles.

    x, y, radius: (N,) m; skin: m. Returns (pi, pj) as int64 arrays.
    """
    if n < 2:
        return np.empty(0, np.int64), np.empty(0, np.int64)
    r_max = radius[:n].max()
    cell = 2.0 * r_max + skin
    x0, y0 = x[:n].min(), y[:n].min()
    nx = int((x[:n].max() - x0) / cell) + 1
    ny = int((y[:n].max() - y0) / cell) + 1
    cx = np.empty(n, np.int64)
    cy = np.empty(n, np.int64)
    count = np.zeros(nx * ny + 1, np.int64)
    for i in range(n):
        cx[i] = min(int((x[i] - x0) / cell), nx - 1)
        cy[i] = min(int((y[i] - y0) / cell), ny - 1)
        count[cy[i] * nx + cx[i] + 1] += 1
    start = np.cumsum(count)
    fill = start[:-1].copy()
    members = np.empty(n, np.int64)
    for i in range(n):  # counting sort: particles of a cell in ascending order
        c = cy[i] * nx + cx[i]
        members[fill[c]] = i
        fill[c] += 1
    # two passes: count the pairs, then write them
    n_of = np.zeros(n, np.int64)
    for rep in range(2):
        if rep == 1:
            offs = np.empty(n + 1, np.int64)
            offs[0] = 0
            for i in range(n):
                offs[i + 1] = offs[i] + n_of[i]
            pi = np.empty(offs[n], np.int64)
            pj = np.empty(offs[n], np.int64)
            put = offs[:-1].copy()
        for i in range(n):
            for gy in range(max(cy[i] - 1, 0), min(cy[i] + 2, ny)):
                for gx in range(max(cx[i] - 1, 0), min(cx[i] + 2, nx)):
                    c = gy * nx + gx
                    for q in range(start[c], start[c + 1]):
                        j = members[q]
                        if j <= i:
                            continue
                        reach = radius[i] + radius[j] + skin
                        if (x[j] - x[i]) ** 2 + (y[j] - y[i]) ** 2 < reach * reach:
                            if rep == 0:
                                n_of[i] += 1
                            else:
                                pj[put[i]] = j
                                put[i] += 1
        if rep == 1:
            for i in range(n):  # sort each particle's partners (a handful: insertion sort)
                for a in range(offs[i] + 1, offs[i + 1]):
                    v = pj[a]
                    b = a - 1
                    while b >= offs[i] and pj[b] > v:
                        pj[b + 1] = pj[b]
                        b -= 1
                    pj[b + 1] = v
                for a in range(offs[i], offs[i + 1]):
                    pi[a] = i
    return pi, pj


@njit(cache=True, error_model="numpy")
def carry_history(old_i, old_j, m_old, old_area, old_ft, new_i, new_j, new_area, new_ft):
    """Copy the history of pairs present in both sorted lists; zero for new pairs.

    A pair that drops out of the list is out of reach, so it is not in contact: its history
    is dropped with it.
    """
    a = 0
    for b in range(len(new_i)):
        while a < m_old and (old_i[a] < new_i[b] or (old_i[a] == new_i[b] and old_j[a] < new_j[b])):
            a += 1
        if a < m_old and old_i[a] == new_i[b] and old_j[a] == new_j[b]:
            new_area[b] = old_area[a]
            new_ft[b] = old_ft[a]
        else:
            new_area[b] = 0.0
            new_ft[b] = 0.0


@njit(cache=True, error_model="numpy")
def max_displacement_sq(x, y, x_ref, y_ref, n):
    """Largest squared distance (m^2) of a particle from its position at the last build."""
    d = 0.0
    for i in range(n):
        d = max(d, (x[i] - x_ref[i]) ** 2 + (y[i] - y_ref[i]) ** 2)
    return d


@njit(cache=True, error_model="numpy")
def pair_index(pi, pj, m_pairs, n):
    """Where each particle's pairs lie in the sorted list, so that a particle can gather its own
    forces: pairs first_of[i]..first_of[i + 1] have pi = i; of_second[second_of[j]:second_of[j
    + 1]] are the pairs with pj = j, ascending. Returns (first_of (n+1,), second_of (n+1,),
    of_second (m_pairs,)), int64.
    """
    first_of = np.zeros(n + 1, np.int64)
    second_of = np.zeros(n + 1, np.int64)
    for p in range(m_pairs):
        first_of[pi[p] + 1] += 1
        second_of[pj[p] + 1] += 1
    for i in range(n):
        first_of[i + 1] += first_of[i]
        second_of[i + 1] += second_of[i]
    of_second = np.empty(m_pairs, np.int64)
    fill = second_of[:-1].copy()
    for p in range(m_pairs):
        of_second[fill[pj[p]]] = p
        fill[pj[p]] += 1
    return first_of, second_of, of_second
