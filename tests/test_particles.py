"""The shared heptagon generator (docs/model.md "Particles")."""
import math

import numpy as np
import pytest

from heapcore.particles import (ParticleSpec, ellipse_polygon, generate, interior_angles,
                                 polygon_properties)


def test_spec_parsing_uses_full_axes_in_mm():
    assert ParticleSpec.parse("4x5") == ParticleSpec((0.004, 0.004), (0.005, 0.005))
    assert ParticleSpec.parse("4x4-5.5").b_range == (0.004, 0.0055)
    s = ParticleSpec.parse("2-5.5x2-5.5")
    assert s.a_range == s.b_range == (0.002, 0.0055) and s.label == "2-5.5x2-5.5"
    assert ParticleSpec.parse("4x5").monodisperse and not s.monodisperse


@pytest.mark.parametrize("bad", ["4", "4x", "x5", "4y5", "5-4x5", "0x5", "-4x5"])
def test_bad_specs_are_refused(bad):
    with pytest.raises(ValueError, match="particle spec"):
        ParticleSpec.parse(bad)


def test_monodisperse_area_is_independent_of_start_angle():
    n, a, b = 7, 0.004, 0.005
    expected = n / 2 * (a / 2) * (b / 2) * math.sin(2 * math.pi / n)
    p = generate("4x5", 200, seed=11)
    assert np.allclose(p.area, expected, rtol=1e-12)
    assert np.ptp(p.t0) > 0.5 * 2 * math.pi / n  # the shapes do vary


def test_properties_match_a_raster_integration():
    v = ellipse_polygon(0.004, 0.0055, 0.3)
    area, c, j = polygon_properties(v)
    # integrate over a fine grid: inside test by the sign of every edge's cross product
    g = np.linspace(-0.003, 0.003, 1501)
    h = g[1] - g[0]
    X, Y = np.meshgrid(g, g)
    inside = np.ones_like(X, dtype=bool)
    for k in range(len(v)):
        (x0, y0), (x1, y1) = v[k], v[(k + 1) % len(v)]
        inside &= (x1 - x0) * (Y - y0) - (y1 - y0) * (X - x0) >= 0
    dA = h * h
    assert area == pytest.approx(inside.sum() * dA, rel=2e-3)
    cx, cy = (X[inside].sum() * dA / area, Y[inside].sum() * dA / area)
    assert (c[0], c[1]) == pytest.approx((cx, cy), abs=2e-6)
    J = (((X - c[0]) ** 2 + (Y - c[1]) ** 2)[inside]).sum() * dA
    assert j == pytest.approx(J, rel=3e-3)


def test_generated_particles_are_centred_convex_and_obtuse():
    p = generate("2-5.5x2-5.5", 300, seed=2)
    for v in p.vertices:
        area, c, _ = polygon_properties(v)
        assert np.allclose(c, 0.0, atol=1e-15)
        assert area > 0
        assert interior_angles(v).min() >= math.pi / 2 - 1e-12
    assert p.redrawn > 0  # axes up to 2.75:1 make some heptagons with acute corners
    assert np.all((p.a >= 0.002) & (p.a <= 0.0055) & (p.b >= 0.002) & (p.b <= 0.0055))


def test_same_seed_same_particles_other_seed_other_particles():
    a, b, c = generate("4x4-5.5", 50, 7), generate("4x4-5.5", 50, 7), generate("4x4-5.5", 50, 8)
    assert np.array_equal(a.vertices, b.vertices) and np.array_equal(a.theta0, b.theta0)
    assert not np.allclose(a.b, c.b)
