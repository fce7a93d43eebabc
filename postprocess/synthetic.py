"""Synthetic run directories whose answers are known, for tests and the demo.

A synthetic heap is a triangle of particles on a hexagonal lattice, every particle wholly below
the two flank lines of a prescribed angle; the bottom row rests on the base. Its base contacts
carry normal forces drawn from a prescribed pressure law with a prescribed dip, scaled so that
their sum is a prescribed multiple of the heap's weight. Nothing here is physics: it is a fixture
whose dip, flank angle and mass balance the post-processing must recover.

Pressure law (on s = |x - x_c| / R, R the half-width of the triangle): the even quartic
f(s) = c0 + c2 s^2 + c4 s^4 with f(0) = 1 - dip, max f = 1 and f(1) = 0; for dip = 0 it is
1 - s^4, which has its maximum at the centre.
"""
from __future__ import annotations

import math
import time

import numpy as np

from postprocess import __version__
from heapcore.contract import refuse_unwritable, write_run
from heapcore.particles import ParticleSpec, generate


def dip_law_coefficients(dip: float) -> tuple[float, float, float]:
    """(c0, c2, c4) of the even quartic with f(0) = 1 - dip, max 1 and f(1) = 0."""
    if not 0.0 <= dip < 1.0:
        raise ValueError(f"dip must lie in [0, 1), got {dip}")
    c0 = 1.0 - dip
    # c4 = -q with q^2 - (2 c0 + 4 dip) q + c0^2 = 0 (from f(1) = 0 and max f = 1); c2 = q - c0 >= 0
    b = 2.0 * c0 + 4.0 * dip
    q = 0.5 * (b + math.sqrt(b * b - 4.0 * c0 * c0))
    return c0, q - c0, -q


def dip_law(s: np.ndarray, dip: float) -> np.ndarray:
    c0, c2, c4 = dip_law_coefficients(dip)
    return np.clip(c0 + c2 * s ** 2 + c4 * s ** 4, 0.0, None)


def synthetic_heap(out, dip: float = 0.25, angle_deg: float = 30.0, base_particles: int = 300,
                   spec: str = "4x5", shape: str = "polygon", mass_balance: float = 1.0,
                   seed: int = 1, rho2d: float = 5000.0, g: float = 9.81, overwrite: bool = False):
    """Write a synthetic run directory to ``out`` and return its path.

    base_particles: lattice sites along the base (the flanks' feet cut off a few of them).
    """
    t_start = time.perf_counter()
    dip_law_coefficients(dip)  # checks the dip before any work
    if base_particles < 4:
        raise ValueError(f"base_particles must be >= 4, got {base_particles}")
    if not mass_balance > 0:
        raise ValueError(f"mass balance must be positive, got {mass_balance}")
    if not 0.0 < angle_deg < 80.0:
        raise ValueError(f"flank angle must lie in (0, 80) degrees, got {angle_deg}")
    ps = ParticleSpec.parse(spec)
    refuse_unwritable(out, overwrite)  # before the work
    s = 1.02 * max(ps.a_range[1], ps.b_range[1])  # lattice spacing > any circumdiameter
    dy = s * math.sqrt(3.0) / 2.0
    half = base_particles // 2
    radius = half * s
    tan_a = math.tan(math.radians(angle_deg))
    height = radius * tan_a

    sites = []
    for j in range(int(height / dy) + 1):
        y = 0.5 * s + j * dy
        offset = 0.5 * s if j % 2 == 0 else 0.0
        n = int(radius / s) + 1
        for i in range(-n - 1, n + 1):
            sites.append((i * s + offset, y, j))
    sites = np.array(sites)
    parts = generate(ps, len(sites), seed)
    c, sn = np.cos(parts.theta0), np.sin(parts.theta0)
    v = parts.vertices
    wx = c[:, None] * v[..., 0] - sn[:, None] * v[..., 1] + sites[:, 0:1]
    wy = sn[:, None] * v[..., 0] + c[:, None] * v[..., 1] + sites[:, 1:2]
    bottom = sites[:, 2] == 0
    wy_shift = np.where(bottom, wy.min(axis=1), 0.0)  # the bottom row rests on y = 0
    wy = wy - wy_shift[:, None]
    keep = np.all(wy <= height - np.abs(wx) * tan_a, axis=1)
    idx = np.flatnonzero(keep)
    x, y = sites[idx, 0], sites[idx, 1] - wy_shift[idx]
    area = parts.area[idx]
    mass = rho2d * area
    n = len(idx)
    ids = np.arange(n)
    # release time of a wedge that grows by similar triangles at a constant rate: t ~ h'^2
    t_release = 10.0 * ((y + np.abs(x) * tan_a) / height) ** 2

    on_base = bottom[idx]
    base_ids = ids[on_base]
    lowest = np.argmin(wy[idx][on_base], axis=1)
    base_x = wx[idx][on_base][np.arange(on_base.sum()), lowest]
    fn = dip_law(np.abs(base_x) / radius, dip)
    fn *= mass_balance * g * mass.sum() / fn.sum()

    if shape == "polygon":
        radius_col = np.full(n, np.nan)
        a, b = parts.a[idx], parts.b[idx]
        shapes = {int(i): parts.vertices[k] for i, k in zip(ids, idx)}
    elif shape == "disc":  # discs of the heptagons' areas at the same sites
        radius_col = np.sqrt(area / np.pi)
        a = b = np.full(n, np.nan)
        shapes = None
        y = np.where(on_base, radius_col, sites[idx, 1])
    else:
        raise ValueError(f"shape must be polygon or disc, got {shape!r}")

    particles = {"id": ids, "x": x, "y": y, "theta": parts.theta0[idx], "area": area, "mass": mass,
                 "a": a, "b": b, "radius": radius_col, "t_release": t_release}
    base = {"particle_id": base_ids, "x": base_x, "fn": fn, "ft": np.zeros(len(base_ids))}
    meta = {
        "engine": "synthetic",
        "engine_version": __version__,
        "protocol": "wedge",
        "particles": {"shape": shape, "spec": ps.label, "n_corners": ps.n_corners,
                      "a_range_m": list(ps.a_range), "b_range_m": list(ps.b_range),
                      "polydisperse": not ps.monodisperse, "seed": seed, "redrawn": parts.redrawn},
        "material": {"rho2d": rho2d, "Y": 1e7, "mu": 0.6, "gamma_n": 0.5},
        "g": g,
        "dt": None,
        "release": {"kind": "synthetic lattice, no dynamics"},
        "settle": {"reached": True, "note": "synthetic: static by construction"},
        "averaging_window": None,
        "counts": {},
        "wall_time_s": time.perf_counter() - t_start,
        "status": "complete",
        "status_reason": "",
        "synthetic": {"dip": dip, "angle_deg": angle_deg, "mass_balance": mass_balance,
                      "law": "even quartic, f(0) = 1 - dip, max 1, f(1) = 0",
                      "half_width_m": radius, "height_m": height, "lattice_spacing_m": s},
    }
    return write_run(out, meta, particles, base, shapes=shapes, overwrite=overwrite)
