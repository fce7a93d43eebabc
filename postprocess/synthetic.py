"""Synthetic run directories whose answers are known, for tests and the demo.

A synthetic heap is a triangle of particles on a hexagonal lattice, every particle wholly below
the two flank lines of a prescribed angle; the bottom row rests on the base. Its base contacts
carry normal forces drawn from a prescribed pressure law with a prescribed dip, scaled so that
their sum is a prescribed multiple of the heap's weight. Nothing here is physics: it is a fixture
whose dip, flank angle and mass balance the post-processing must recover.

Pressure laws (on s = |x - x_dip| / R, R the half-width of the triangle, x_dip = x_c + offset R):
- ``quartic`` (the default): the even quartic f(s) = c0 + c2 s^2 + c4 s^4 with f(0) = 1 - dip,
  max f = 1 and f(1) = 0; for dip = 0 it is 1 - s^4, which has its maximum at the centre;
- ``gaussian``: a narrow dip of another shape than the fit's, f(s) = (1 - s^4) (1 - A exp(-s^2 /
  (2 w^2))) with w the dip's width in R, and A chosen so that 1 - f(0) / max f = dip.
An ``offset`` moves the dip (and the whole law) off the triangle's centre; run.json's
release.source_x_m then says where it is, as a wedge's source axis would (postprocess.fold_axes).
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


DIP_SHAPES = ("quartic", "gaussian")


def gaussian_dip_law(s: np.ndarray, dip: float, width: float) -> np.ndarray:
    """(1 - s^4) (1 - A exp(-s^2 / (2 width^2))) on s >= 0, clipped at 0, with A such that its
    centre is ``dip`` below its maximum (found by bisection on a fine grid of s)."""
    if not 0.0 < width <= 1.0:
        raise ValueError(f"dip width must lie in (0, 1] of R, got {width}")
    grid = np.linspace(0.0, 1.0, 4001)

    def law(x, amp):
        return np.clip((1.0 - x ** 4) * (1.0 - amp * np.exp(-x ** 2 / (2.0 * width ** 2))), 0.0, None)

    def depth(amp):
        f = law(grid, amp)
        return 1.0 - f[0] / f.max()
    lo, hi = 0.0, 1.0
    if not depth(hi) >= dip:
        raise ValueError(f"a gaussian dip of width {width} cannot be {dip} deep")
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if depth(mid) < dip else (lo, mid)
    return law(np.asarray(s, dtype=float), 0.5 * (lo + hi))


def synthetic_heap(out, dip: float = 0.25, angle_deg: float = 30.0, base_particles: int = 300,
                   spec: str = "4x5", shape: str = "polygon", mass_balance: float = 1.0,
                   seed: int = 1, rho2d: float = 5000.0, g: float = 9.81, overwrite: bool = False,
                   dip_shape: str = "quartic", dip_width: float = 0.2, dip_offset: float = 0.0):
    """Write a synthetic run directory to ``out`` and return its path.

    base_particles: lattice sites along the base (the flanks' feet cut off a few of them);
    dip_shape: ``DIP_SHAPES``; dip_width: the gaussian dip's width in R; dip_offset: where the
    dip sits, in R from the triangle's centre.
    """
    t_start = time.perf_counter()
    dip_law_coefficients(dip)  # checks the dip before any work
    if dip_shape not in DIP_SHAPES:
        raise ValueError(f"dip shape must be one of {', '.join(DIP_SHAPES)}, got {dip_shape!r}")
    if not abs(dip_offset) < 0.5:
        raise ValueError(f"dip offset must lie within +-0.5 R, got {dip_offset}")
    if dip_shape == "gaussian":
        gaussian_dip_law(np.zeros(1), dip, dip_width)  # checks width and depth before any work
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
    s_dip = np.abs(base_x - dip_offset * radius) / radius
    fn = dip_law(s_dip, dip) if dip_shape == "quartic" else gaussian_dip_law(s_dip, dip, dip_width)
    if not np.all(np.isfinite(fn)) or not fn.sum() > 0:
        raise ValueError("the pressure law leaves no force on the base")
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
        "release": {"kind": "synthetic lattice, no dynamics", "source_x_m": dip_offset * radius},
        "settle": {"reached": True, "note": "synthetic: static by construction"},
        "averaging_window": None,
        "counts": {},
        "wall_time_s": time.perf_counter() - t_start,
        "status": "complete",
        "status_reason": "",
        "synthetic": {"dip_depth": dip, "angle_deg": angle_deg, "mass_balance": mass_balance,
                      "dip_shape": dip_shape, "dip_width_R": dip_width if dip_shape == "gaussian" else None,
                      "dip_offset_R": dip_offset,
                      "law": ("even quartic, f(0) = 1 - dip, max 1, f(1) = 0" if dip_shape == "quartic" else
                              "(1 - s^4)(1 - A exp(-s^2 / (2 w^2))), 1 - f(0)/max f = dip"),
                      "half_width_m": radius, "height_m": height, "lattice_spacing_m": s},
    }
    return write_run(out, meta, particles, base, shapes=shapes, overwrite=overwrite)
