"""The few statistics the dip measures need, without SciPy: Student's t quantiles and
distribution function, and Holm's correction for many tests (issues 33, 43)."""
from __future__ import annotations

import math

import numpy as np

# Student's t quantiles for 1-10 degrees of freedom, and the normal's (from 30 on): 0.95 for a
# one-sided 95 % bound, 0.975 for a two-sided 95 % band
T_QUANTILES = {
    0.95: ((6.314, 2.920, 2.353, 2.132, 2.015, 1.943, 1.895, 1.860, 1.833, 1.812), 1.645),
    0.975: ((12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228), 1.960),
}


def t_quantile(q: float, dof: int) -> float:
    """Student's t quantile q (0.95 or 0.975) for ``dof`` >= 1 degrees of freedom; linear in dof
    from 10 to 30 (within 0.01 of the exact value), the normal's beyond."""
    table, normal = T_QUANTILES[q]
    if dof <= len(table):
        return table[dof - 1]
    return normal + (table[-1] - normal) * max(0.0, (30 - dof) / 20)


def t_quantiles(q: float, dof) -> np.ndarray:
    """``t_quantile`` elementwise over an array of degrees of freedom (NaN where dof < 1)."""
    dof = np.asarray(dof)
    values, where = np.unique(dof, return_inverse=True)
    t = np.array([t_quantile(q, int(d)) if d >= 1 else np.nan for d in values], float)
    return t[where].reshape(dof.shape)


def t_cdf(t: float, dof: int) -> float:
    """P(T <= t) for Student's t with an integer ``dof`` >= 1 degrees of freedom, exact (the
    finite series of Abramowitz and Stegun 26.7.3-4 in theta = atan(t / sqrt(dof))); the normal's
    beyond 200 degrees of freedom."""
    if not np.isfinite(t):
        return 1.0 if t > 0 else 0.0
    if dof > 200:
        return 0.5 * math.erfc(-t / math.sqrt(2.0))
    theta = math.atan(abs(t) / math.sqrt(dof))
    c2, s = math.cos(theta) ** 2, math.sin(theta)
    if dof % 2:  # odd
        term, total = 1.0, 1.0
        for k in range(1, (dof - 1) // 2):
            term *= c2 * (2 * k) / (2 * k + 1)
            total += term
        a = (2.0 / math.pi) * (theta + (s * math.cos(theta) * total if dof > 1 else 0.0))
    else:
        term, total = 1.0, 1.0
        for k in range(1, dof // 2):
            term *= c2 * (2 * k - 1) / (2 * k)
            total += term
        a = s * total
    return 0.5 * (1.0 + a) if t >= 0 else 0.5 * (1.0 - a)


def holm(p_values) -> np.ndarray:
    """Holm's step-down adjustment of m p-values (family-wise error rate): the k-th smallest is
    multiplied by m - k + 1, kept non-decreasing, capped at 1. NaN stays NaN and is not counted."""
    p = np.asarray(p_values, float)
    out = np.full(p.shape, np.nan)
    ok = np.flatnonzero(np.isfinite(p))
    order = ok[np.argsort(p[ok], kind="stable")]
    m, running = len(order), 0.0
    for k, i in enumerate(order):
        running = max(running, min(1.0, (m - k) * p[i]))
        out[i] = running
    return out
