"""Polydisperse heptagons inscribed in ellipses (docs/model.md "Particles"; paper Sec. 3.1, Fig. 5).

numpy only: the YADE scripts import this module under Debian's Python to build the very same
particles from the same specification and seed.

A particle spec names the FULL ellipse axes in millimetres, as the paper's tables do:
``4x5`` (a = 4 mm, b = 5 mm), ``4x4-5.5`` (a = 4 mm, b ~ U[4, 5.5] mm),
``2-5.5x2-5.5`` (a, b ~ U[2, 5.5] mm independently).
"""
from __future__ import annotations

import math
import re
from dataclasses import dataclass

import numpy as np

N_CORNERS = 7
MIN_INTERIOR_ANGLE = math.pi / 2  # the fast overlap routine needs angles >= 90 deg (paper A.2)

# ASCII digits and nothing between them: '4 x 5' and full-width digits are refused, not read
_RANGE = r"([0-9]+(?:\.[0-9]+)?)(?:-([0-9]+(?:\.[0-9]+)?))?"
_SPEC = re.compile(rf"{_RANGE}x{_RANGE}", re.ASCII)


@dataclass(frozen=True)
class ParticleSpec:
    """Ranges of the full ellipse axes, in m."""

    a_range: tuple[float, float]
    b_range: tuple[float, float]
    n_corners: int = N_CORNERS

    @classmethod
    def parse(cls, text: str) -> "ParticleSpec":
        """Parse ``4x5``, ``4x4-5.5`` or ``2-5.5x2-5.5`` (millimetres)."""
        m = _SPEC.fullmatch(text) if isinstance(text, str) else None
        if not m:
            raise ValueError(f"particle spec {text!r} is not of the form AxB, A-A'xB or A-A'xB-B' (mm)")
        a0, a1, b0, b1 = m.groups()
        a = (float(a0) * 1e-3, float(a1 or a0) * 1e-3)
        b = (float(b0) * 1e-3, float(b1 or b0) * 1e-3)
        for name, (lo, hi) in (("a", a), ("b", b)):
            if not 0 < lo <= hi:
                raise ValueError(f"particle spec {text!r}: range of {name} must be positive and ascending")
        return cls(a, b)

    @property
    def label(self) -> str:
        def r(lo, hi):
            f = lambda v: f"{v * 1e3:g}"
            return f(lo) if lo == hi else f"{f(lo)}-{f(hi)}"
        return f"{r(*self.a_range)}x{r(*self.b_range)}"

    @property
    def monodisperse(self) -> bool:
        return self.a_range[0] == self.a_range[1] and self.b_range[0] == self.b_range[1]


@dataclass
class Particles:
    """A set of polygons in their body frames (centroid at the origin).

    vertices: (N, n, 2) m, counter-clockwise; a, b: (N,) full axes, m; t0: (N,) start angle, rad;
    theta0: (N,) initial orientation, rad; area: (N,) m^2; inertia_per_density: (N,) m^4, the
    second moment of area about the centroid (I = rho2D * this); redrawn: how many draws were
    rejected for an interior angle below 90 degrees.
    """

    spec: ParticleSpec
    seed: int
    vertices: np.ndarray
    a: np.ndarray
    b: np.ndarray
    t0: np.ndarray
    theta0: np.ndarray
    area: np.ndarray
    inertia_per_density: np.ndarray
    redrawn: int

    def __len__(self) -> int:
        return len(self.area)

    def mass(self, rho2d: float) -> np.ndarray:
        """kg, for a 2D density rho2d in kg/m^2."""
        return rho2d * self.area

    def inertia(self, rho2d: float) -> np.ndarray:
        """kg m^2 about the centroid."""
        return rho2d * self.inertia_per_density

    @property
    def circumradius(self) -> np.ndarray:
        """Largest distance of a vertex from the centroid, m."""
        return np.max(np.hypot(self.vertices[..., 0], self.vertices[..., 1]), axis=1)

    @property
    def mean_diameter(self) -> float:
        """Mean diameter of the discs of the particles' areas, m (the length unit of the skin
        and of the layered rule)."""
        return float(np.mean(2.0 * np.sqrt(self.area / np.pi)))

    @property
    def inradius(self) -> np.ndarray:
        """Smallest distance of an edge's line from the centroid, m (the largest circle about
        the centroid inside the polygon)."""
        v = self.vertices
        e = v[:, _next_index(v.shape[1])] - v
        cross = v[..., 0] * e[..., 1] - v[..., 1] * e[..., 0]  # |v x e| = distance * |e|
        return np.min(np.abs(cross) / np.hypot(e[..., 0], e[..., 1]), axis=1)


def _next_index(n: int) -> np.ndarray:
    """Index of the following corner: (1, 2, ..., n-1, 0)."""
    return np.r_[1:n, 0]


def ellipse_polygon(a: float, b: float, t0: float, n: int = N_CORNERS) -> np.ndarray:
    """Corners (n, 2) at parametric angles t0 + 2 pi k / n on the ellipse of full axes a, b."""
    t = t0 + 2.0 * np.pi * np.arange(n) / n
    return np.stack([0.5 * a * np.cos(t), 0.5 * b * np.sin(t)], axis=1)


def polygon_area(v: np.ndarray) -> float:
    """Signed area (m^2) of a polygon with vertices v (k, 2): positive when counter-clockwise
    (the shoelace formula; 0 for a degenerate one)."""
    x, y = v[:, 0], v[:, 1]
    nxt = _next_index(len(v))
    return 0.5 * float((x * y[nxt] - x[nxt] * y).sum())


def polygon_properties(v: np.ndarray) -> tuple[float, np.ndarray, float]:
    """Area (m^2), centroid (2,) and second moment of area about the centroid (m^4) of a
    counter-clockwise polygon v (n, 2)."""
    x, y = v[:, 0], v[:, 1]
    nxt = _next_index(len(v))
    xn, yn = x[nxt], y[nxt]
    cross = x * yn - xn * y
    area = polygon_area(v)
    cx = ((x + xn) * cross).sum() / (6.0 * area)
    cy = ((y + yn) * cross).sum() / (6.0 * area)
    # second moment about the origin, then parallel-axis shift to the centroid
    j0 = ((x * x + x * xn + xn * xn + y * y + y * yn + yn * yn) * cross).sum() / 12.0
    return float(area), np.array([cx, cy]), float(j0 - area * (cx * cx + cy * cy))


def interior_angles(v: np.ndarray) -> np.ndarray:
    """Interior angle at each corner of a convex counter-clockwise polygon, rad."""
    n = len(v)
    prev = v[np.r_[n - 1, 0:n - 1]] - v
    nxt = v[_next_index(n)] - v
    cosang = (prev * nxt).sum(1) / (np.linalg.norm(prev, axis=1) * np.linalg.norm(nxt, axis=1))
    return np.arccos(np.clip(cosang, -1.0, 1.0))


def generate(spec: ParticleSpec | str, n: int, seed: int, max_redraws: int = 100_000) -> Particles:
    """Draw n heptagons of the given spec with numpy's default_rng(seed).

    Per particle, in this order: a, b (uniform in their ranges), t0 (uniform in [0, 2 pi / n)),
    then the orientation theta0 (uniform in [0, 2 pi)). A draw with an interior angle below
    90 degrees is redrawn and counted.
    """
    if isinstance(spec, str):
        spec = ParticleSpec.parse(spec)
    if n < 1:
        raise ValueError(f"number of particles must be >= 1, got {n}")
    rng = np.random.default_rng(seed)
    k = spec.n_corners
    verts = np.empty((n, k, 2))
    a = np.empty(n); b = np.empty(n); t0 = np.empty(n); theta0 = np.empty(n)
    area = np.empty(n); inertia = np.empty(n)
    redrawn = 0
    for i in range(n):
        while True:
            ai = rng.uniform(*spec.a_range)
            bi = rng.uniform(*spec.b_range)
            ti = rng.uniform(0.0, 2.0 * np.pi / k)
            v = ellipse_polygon(ai, bi, ti, k)
            if interior_angles(v).min() >= MIN_INTERIOR_ANGLE - 1e-12:
                break
            redrawn += 1
            if redrawn > max_redraws:
                raise ValueError(f"particle spec {spec.label}: no heptagon with all interior angles "
                                 f">= 90 deg after {max_redraws} draws (axes too unequal)")
        ar, c, j = polygon_properties(v)
        verts[i] = v - c
        a[i], b[i], t0[i], area[i], inertia[i] = ai, bi, ti, ar, j
        theta0[i] = rng.uniform(0.0, 2.0 * np.pi)
    return Particles(spec, seed, verts, a, b, t0, theta0, area, inertia, redrawn)
