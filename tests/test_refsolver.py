"""The reference solver's kernels against independent answers (issue 3's test list)."""
import math

import numpy as np
import pytest
from shapely.geometry import Polygon, box

from refsolver.gear import correct, predict
from polycontact.geometry import (SEP_CONTACT, SEP_EDGE_OF_I, SEP_UNKNOWN, base_overlap, new_scratch,
                                pair_overlap, polygon_overlap)
from heapcore.particles import ParticleSpec, Particles, ellipse_polygon, generate, polygon_properties
from refsolver.simulation import Material, Simulation, stable_dt
from polycontact.forces import FORCE_POINT_CENTROID

INTEGRATORS = ("gear", "leapfrog")  # every test of the dynamics runs on both, each at its default dt


def _world(v, c, th):
    cs, sn = math.cos(th), math.sin(th)
    return np.stack([cs * v[:, 0] - sn * v[:, 1] + c[0], sn * v[:, 0] + cs * v[:, 1] + c[1]], axis=1)


def test_overlap_against_shapely_on_random_pairs():
    rng = np.random.default_rng(0)
    p = generate("2-5.5x2-5.5", 6000, 1)
    touching = 0
    for t in range(3000):
        P = _world(p.vertices[2 * t], (0.0, 0.0), rng.uniform(0, 2 * np.pi))
        Q = _world(p.vertices[2 * t + 1], rng.uniform(-0.004, 0.004, 2), rng.uniform(0, 2 * np.pi))
        A, cx, cy, x1, y1, x2, y2, n_cross = polygon_overlap(P, 7, Q, 7)
        sp, sq = Polygon(P), Polygon(Q)
        inter = sp.intersection(sq)
        assert A == pytest.approx(inter.area, rel=1e-9, abs=1e-18)
        if inter.area > 0:
            touching += 1
            c = inter.centroid
            assert (cx, cy) == pytest.approx((c.x, c.y), abs=1e-12)
        if n_cross == 2:
            crossing = sp.boundary.intersection(sq.boundary)
            pts = np.array([g.coords[0] for g in getattr(crossing, "geoms", [crossing])])
            for x, y in ((x1, y1), (x2, y2)):
                assert np.min(np.hypot(pts[:, 0] - x, pts[:, 1] - y)) < 1e-12
    assert touching > 1000


def test_the_pairs_code_from_the_last_evaluation_changes_where_the_kernel_starts_not_the_result():
    """pair_sep: a pair known to be apart is rejected by the line that separated it, a pair in
    contact is clipped from the same edge again; either way the overlap is the one a pair
    without history gets, to rounding."""
    rng = np.random.default_rng(4)
    p = generate("4x4-5.5", 800, 2)
    sc = new_scratch()
    kinds = {"apart": 0, "contact": 0}
    for t in range(400):
        V = np.stack([_world(p.vertices[2 * t], (0.0, 0.0), rng.uniform(0, 2 * np.pi)),
                      _world(p.vertices[2 * t + 1], rng.uniform(-0.005, 0.005, 2), rng.uniform(0, 2 * np.pi))])
        c = V.mean(axis=1)
        sep = np.full(1, SEP_UNKNOWN, np.int64)
        fresh = pair_overlap(V, 0, 7, 1, 7, c[0, 0], c[0, 1], c[1, 0], c[1, 1], sc, sep, 0)
        code = int(sep[0])
        if fresh[0] > 0.0:
            kinds["contact"] += 1
            assert code >= SEP_CONTACT
        elif code != SEP_UNKNOWN:  # the edge named separates them: every vertex of the other beyond it
            kinds["apart"] += 1
            a, q, e = (1, 0, code - SEP_EDGE_OF_I) if code >= SEP_EDGE_OF_I else (0, 1, code)
            edge = V[q, (e + 1) % 7] - V[q, e]
            rel = V[a] - V[q, e]
            assert np.all(edge[0] * rel[:, 1] - edge[1] * rel[:, 0] < 0.0)
        again = pair_overlap(V, 0, 7, 1, 7, c[0, 0], c[0, 1], c[1, 0], c[1, 1], sc, sep, 0)
        assert again == fresh and sep[0] == code  # the same state: the same path, the same bits
        V[1] += rng.uniform(-2e-5, 2e-5, 2)  # a step later, from the code, and without it
        c = V.mean(axis=1)
        kept = pair_overlap(V, 0, 7, 1, 7, c[0, 0], c[0, 1], c[1, 0], c[1, 1], sc, sep, 0)
        anew = pair_overlap(V, 0, 7, 1, 7, c[0, 0], c[0, 1], c[1, 0], c[1, 1], sc,
                            np.full(1, SEP_UNKNOWN, np.int64), 0)
        assert kept[0] == pytest.approx(anew[0], rel=1e-12, abs=1e-24)
        assert kept[1:7] == pytest.approx(anew[1:7], abs=1e-12) and kept[7] == anew[7]
    assert kinds["apart"] > 50 and kinds["contact"] > 50


def test_vertex_on_edge_and_nested_overlaps():
    square = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]) * 1e-3
    # a vertex of a diamond exactly on the square's top edge: touching, no area
    diamond = np.array([[0.5, 1.0], [1.0, 1.5], [0.5, 2.0], [0.0, 1.5]]) * 1e-3
    assert polygon_overlap(diamond, 4, square, 4)[0] == pytest.approx(0.0, abs=1e-18)
    # pushed in by a tenth: a triangle of area 0.01 mm^2, crossing twice
    A, *_, n_cross = polygon_overlap(diamond - (0.0, 1e-4), 4, square, 4)
    assert A == pytest.approx(Polygon(diamond - (0.0, 1e-4)).intersection(Polygon(square)).area, rel=1e-12)
    assert n_cross == 2
    # nested: the small one inside, no crossing at all
    small = square * 0.2 + 3e-4
    A, cx, cy, *_, n_cross = polygon_overlap(small, 4, square, 4)
    assert A == pytest.approx(Polygon(small).area, rel=1e-12) and n_cross == 0


def test_base_overlap_against_shapely():
    rng = np.random.default_rng(1)
    p = generate("4x4-5.5", 500, 2)
    for k in range(500):
        P = _world(p.vertices[k], (0.0, rng.uniform(-0.002, 0.003)), rng.uniform(0, 2 * np.pi))
        A, cx, cy, x1, y1, x2, y2, n_cross = base_overlap(P, 7)
        inter = Polygon(P).intersection(box(-1, -1, 1, 0))
        assert A == pytest.approx(inter.area, rel=1e-9, abs=1e-18)
        if 1e-15 < inter.area < Polygon(P).area - 1e-15:
            assert n_cross == 2 and abs(y1) < 1e-15 and abs(y2) < 1e-15


def _pair(gamma_n=0.0, mu=0.0, speed=1.0, force_point=0, integrator="gear"):
    p = generate("4x5", 2, 3)
    m = Material(g=0.0, gamma_n=gamma_n, mu=mu, force_point=force_point)
    sim = Simulation(p, m, stable_dt(p.mass(m.rho2d).min(), m.Y, integrator), skin=0.0014,
                     integrator=integrator)
    sim.activate(-0.0045, 0.05, 0.3, speed, 0.0, 0.0, 0.0)  # well above the base
    sim.activate(0.0045, 0.0505, 1.1, -speed, 0.0, 0.0, 0.0)
    return sim


def _collide(sim, steps=600):
    ke0 = sim.kinetic_energy().sum()
    forces = []
    touched = False
    for _ in range(steps):
        sim.run(1)
        _, _, out = sim.contacts()
        touched |= len(out) > 0
        forces.append(out[:, 2:4].copy())
    assert touched
    return sim.kinetic_energy().sum() / ke0, forces


def _regular_pair(gamma_n, mu=0.0, speed=1.0, integrator="gear", dt_scale=1.0):
    """Two regular heptagons of 4.5 mm, vertex against vertex on the x axis: a central collision."""
    v = ellipse_polygon(0.0045, 0.0045, 0.0)
    area, c, j = polygon_properties(v)
    verts = np.stack([v - c, v - c])
    parts = Particles(ParticleSpec((0.0045, 0.0045), (0.0045, 0.0045)), 0, verts, np.full(2, 0.0045),
                      np.full(2, 0.0045), np.zeros(2), np.zeros(2), np.full(2, area), np.full(2, j), 0)
    m = Material(g=0.0, gamma_n=gamma_n, mu=mu)
    sim = Simulation(parts, m, dt_scale * stable_dt(parts.mass(m.rho2d).min(), m.Y, integrator),
                     skin=0.0014, integrator=integrator)
    sim.activate(-0.0046, 0.05, 0.0, speed, 0.0, 0.0, 0.0)
    sim.activate(0.0046, 0.05, np.pi, -speed, 0.0, 0.0, 0.0)
    return sim


@pytest.mark.parametrize("integrator", INTEGRATORS)
def test_elastic_central_collision_conserves_energy(integrator):
    ratio, forces = _collide(_regular_pair(gamma_n=0.0, integrator=integrator))
    assert ratio == pytest.approx(1.0, abs=1e-3)


@pytest.mark.parametrize("integrator", INTEGRATORS)
def test_oblique_elastic_collision_is_not_conservative(integrator):
    """The area-overlap law has no potential: an oblique collision without any damping still
    changes the kinetic energy (here it loses 12 %, the same at dt / 10: not a time-step error)."""
    ratio, _ = _collide(_pair(gamma_n=0.0, mu=0.0, integrator=integrator))
    assert 0.8 < ratio < 0.95


def restitution(gamma_n, integrator, dt_scale=1.0):
    """Coefficient of restitution of the central collision of two regular heptagons at 1 m/s
    each, mu = 0.6, at dt_scale times the integrator's default dt: the square root of the
    kinetic energy after over before (bench/restitution.py plots it against gamma_n)."""
    sim = _regular_pair(gamma_n=gamma_n, mu=0.6, integrator=integrator, dt_scale=dt_scale)
    return math.sqrt(_collide(sim, steps=round(600 / dt_scale))[0])


def test_both_integrators_converge_to_the_same_restitution():
    """The same law integrated two ways. At a tenth of their default dt the two agree to 0.2 %
    (measured: e = 0.6531 and 0.6533 at gamma_n = 0.5, 0.2693 and 0.2697 at 2); at their
    defaults each lies within 4 % of that (Gear at half the paper's rule 0.6562 and 0.2736,
    leapfrog at the rule 0.6597 and 0.2789: the dA/dt damping is a backward difference)."""
    for gamma in (0.5, 2.0):
        converged = restitution(gamma, "gear", 0.1)
        assert restitution(gamma, "leapfrog", 0.1) == pytest.approx(converged, rel=2e-3)
        for integrator in INTEGRATORS:
            assert restitution(gamma, integrator) == pytest.approx(converged, rel=0.04)


@pytest.mark.parametrize("integrator", INTEGRATORS)
def test_restitution_falls_as_damping_rises_and_forces_stay_physical(integrator):
    ratios = []
    for gamma in (0.1, 0.3, 0.5, 1.0):
        ratio, forces = _collide(_regular_pair(gamma_n=gamma, mu=0.6, integrator=integrator))
        ratios.append(ratio)
        for f in forces:
            if len(f):
                assert np.all(f[:, 0] >= 0.0)  # the normal force never pulls
                assert np.all(np.abs(f[:, 1]) <= 0.6 * f[:, 0] * (1 + 1e-12))  # Coulomb
    assert all(a > b for a, b in zip(ratios, ratios[1:]))


def _flat_block(mu=0.6, tilt_deg=0.0, integrator="gear", mu_base=None):
    """A wide, flat heptagon (10 x 2.6 mm) resting on its long edge on a base tilted by tilt_deg.

    Its time step is the integrator's default: for Gear half the paper's rule (at the rule itself
    the rocking mode of this long flat contact keeps a limit cycle of about 1e-8 J under Gear;
    at half of it the block comes to rest to 1e-30 J, docs/refsolver.md "The time step"), for
    leapfrog the rule.
    """
    v = np.array([[-5.0, -1.0], [5.0, -1.0], [5.5, 0.0], [5.0, 1.0], [0.0, 1.6], [-5.0, 1.0], [-5.5, 0.0]]) * 1e-3
    area, c, j = polygon_properties(v)
    parts = Particles(ParticleSpec((0.011, 0.011), (0.0026, 0.0026)), 0, (v - c)[None], np.array([0.011]),
                      np.array([0.0026]), np.zeros(1), np.zeros(1), np.array([area]), np.array([j]), 0)
    a = math.radians(tilt_deg)
    m = Material(mu=mu, force_point=FORCE_POINT_CENTROID, g=9.81 * math.cos(a), g_x=9.81 * math.sin(a),
                 mu_base=mu_base)
    sim = Simulation(parts, m, stable_dt(parts.mass(m.rho2d)[0], m.Y, integrator), skin=0.001,
                     integrator=integrator)
    sim.activate(0.0, -(v - c)[:, 1].min() + 1e-7, 0.0, 0.0, 0.0, 0.0, 0.0)
    return sim


def _steps(sim, gear_steps):
    """The steps that span the time of ``gear_steps`` Gear steps (leapfrog's dt is twice Gear's)."""
    return gear_steps if sim.integrator == "gear" else gear_steps // 2


@pytest.mark.parametrize("integrator", INTEGRATORS)
def test_block_on_a_tilted_base_sticks_below_and_slides_above_the_friction_angle(integrator):
    stay = _flat_block(tilt_deg=math.degrees(math.atan(0.5)), integrator=integrator)
    stay.run(_steps(stay, 8000))
    x_before = stay.positions()[0, 0]
    stay.run(_steps(stay, 8000))
    assert abs(stay.positions()[0, 0] - x_before) < 1e-6
    slide = _flat_block(tilt_deg=math.degrees(math.atan(0.7)), integrator=integrator)
    slide.run(_steps(slide, 16000))
    t = slide.state.time
    # sliding: acceleration g (sin a - mu cos a) along the base
    a = math.atan(0.7)
    expected = 0.5 * 9.81 * (math.sin(a) - 0.6 * math.cos(a)) * t * t
    assert slide.positions()[0, 0] == pytest.approx(expected, rel=0.05)


def test_the_base_has_a_friction_of_its_own_when_given_one():
    """mu_base = 0.3 under particles of mu = 0.6: at tan(a) = 0.5 the block that sticks with the
    particles' mu slides, at the acceleration of the base's mu."""
    slide = _flat_block(tilt_deg=math.degrees(math.atan(0.5)), integrator="leapfrog", mu_base=0.3)
    slide.run(8000)
    a, t = math.atan(0.5), slide.state.time
    expected = 0.5 * 9.81 * (math.sin(a) - 0.3 * math.cos(a)) * t * t
    assert slide.positions()[0, 0] == pytest.approx(expected, rel=0.05)


@pytest.mark.parametrize("integrator", INTEGRATORS)
def test_particle_at_rest_on_the_base_carries_its_weight(integrator):
    sim = _flat_block(tilt_deg=0.0, integrator=integrator)
    sim.run(_steps(sim, 40000))
    ids, out = sim.base_contacts()
    weight = sim.state.mass[0] * 9.81
    assert out[:, 2].sum() / weight == pytest.approx(1.0, abs=1e-6)


def test_gear_error_on_a_harmonic_oscillator_falls_at_high_order():
    omega = 2 * np.pi

    def error(dt):
        r = np.zeros((6, 1, 3))
        r[0, 0, 0] = 1.0
        r[2, 0, 0] = 0.5 * dt * dt * -omega ** 2
        pred, corr, acc = np.zeros_like(r), np.zeros_like(r), np.zeros((1, 3))
        for _ in range(round(1.0 / dt)):
            predict(r, 1, pred)
            acc[0, 0] = -omega ** 2 * pred[0, 0, 0]
            correct(pred, acc, dt, 1, corr)
            acc[0, 0] = -omega ** 2 * corr[0, 0, 0]
            correct(pred, acc, dt, 1, r)
        return abs(r[0, 0, 0] - math.cos(omega * 1.0))

    e1, e2 = error(1e-3), error(5e-4)
    order = math.log2(e1 / e2)
    assert e1 < 1e-6
    assert order > 2.5


@pytest.mark.parametrize("busy, cores, idle", [(0, 2, 2), (1, 2, 1), (5, 2, 1), (0, 1, 1), (1, 4, 3)])
def test_default_threads_are_the_cores_other_tasks_leave_idle(monkeypatch, busy, cores, idle):
    import numba
    from polycontact import numba_setup
    monkeypatch.setattr(numba_setup.os, "cpu_count", lambda: cores)
    monkeypatch.setattr(numba.config, "NUMBA_NUM_THREADS", 4)
    assert numba_setup.idle_cores(busy) == idle


def test_runnable_tasks_are_read_from_proc_loadavg(tmp_path):
    from polycontact.numba_setup import other_runnable
    (tmp_path / "loadavg").write_text("0.50 0.40 0.30 3/250 1234\n")
    assert other_runnable(tmp_path / "loadavg") == 2.0  # two besides the reader


def test_a_task_runnable_for_a_moment_is_not_a_busy_core(tmp_path, monkeypatch):
    """The median of several reads: a kernel thread that wakes for one read is not a busy core,
    and a job that waits for one read still is."""
    from polycontact import numba_setup
    f = tmp_path / "loadavg"

    def reads(first, then):
        f.write_text(f"0.5 0.4 0.3 {first}/250 1\n")
        it = iter(then)
        monkeypatch.setattr(numba_setup.time, "sleep", lambda s: f.write_text(f"0.5 0.4 0.3 {next(it)}/250 1\n"))
        return numba_setup.other_runnable(f)

    assert reads(1, [2, 1, 1, 1]) == 0.0  # idle, but for a moment
    assert reads(3, [3, 1, 3, 3]) == 2.0  # two jobs, one of which waited for a moment


def _rolling_heptagon(rocking: float, speed: float = 0.3, gamma_n: float = 4.0, t: float = 1.5) -> float:
    """A 4 x 5 mm heptagon at rest on the base, set rolling to +x at ``speed`` (m/s; omega =
    -speed / y_centre); its run-out (m) after t s."""
    parts = generate("4x5", 1, 1)
    m = Material(gamma_n=gamma_n, rocking=rocking)
    sim = Simulation(parts, m, stable_dt(float(parts.mass(m.rho2d)[0]), m.Y, "leapfrog"),
                     skin=0.3 * parts.mean_diameter, integrator="leapfrog")
    low = float((parts.vertices[0] @ np.array([math.sin(parts.theta0[0]), math.cos(parts.theta0[0])])).min())
    sim.activate(0.0, -low + 1e-5, float(parts.theta0[0]), 0.0, 0.0, 0.0, 0.0)
    sim.run(int(0.2 / sim.dt))
    x0, y_c = sim.positions()[0, :2]
    sim.state.motion[1, 0] = (speed * sim.dt, 0.0, -speed / y_c * sim.dt)
    sim.state.energy_in += 0.5 * float(sim.state.mass[0]) * speed ** 2 * 2.0
    sim.run(int(t / sim.dt))
    return float(sim.positions()[0, 0] - x0)


def test_rocking_damping_stops_a_rolling_heptagon_that_the_papers_law_lets_roll():
    """The paper's damping acts on dA/dt, which a rocking about the contact leaves at zero, so a
    heptagon at 0.3 m/s runs about 2.8 cm (docs/refsolver.md, "Rocking damping"); the dashpot
    spread along the chord, x10, stops it about where a rigid heptagon whose corners strike
    plastically would stop, 1.1 cm on (docs/investigations/growth-and-dip.md)."""
    paper, damped = _rolling_heptagon(0.0), _rolling_heptagon(10.0)
    assert paper > 0.02
    assert 0.0 < damped < 0.6 * paper and damped < 0.015


def test_the_rocking_couple_between_two_particles_opposes_their_relative_rotation():
    """Two heptagons pressed together, one spinning, no gravity: one leapfrog step with the
    rocking damping on changes only the spins, by a couple equal and opposite on the two, that
    slows their relative rotation and scales with the damping."""
    parts = generate("4x5", 2, 3)

    def spins(rocking):
        m = Material(gamma_n=2.0, g=0.0, rocking=rocking)
        sim = Simulation(parts, m, stable_dt(float(parts.mass(m.rho2d).min()), m.Y, "leapfrog"),
                         skin=0.3 * parts.mean_diameter, integrator="leapfrog")
        sim.guard = None  # the overlap's spring energy is not brought in by a release
        sim.activate(0.0, 0.05, 0.0, 0.0, 0.0, 0.0, 0.0)
        gap = parts.vertices[0][:, 0].max() - parts.vertices[1][:, 0].min() - 2e-4  # overlapping
        sim.activate(gap, 0.05, 0.0, 0.0, 0.0, 40.0, 0.0)
        sim.run(1)
        assert len(sim.contacts()[0]) == 1
        return sim.velocities(), sim.state.inertia[:2]

    (v0, inertia), (v1, _), (v2, _) = spins(0.0), spins(1.0), spins(2.0)
    np.testing.assert_array_equal(v1[:, :2], v0[:, :2])  # no force, a couple
    dL = (v1[:, 2] - v0[:, 2]) * inertia
    assert dL[1] < 0.0 < dL[0]  # against omega_j - omega_i = 40 rad/s
    assert dL[0] == pytest.approx(-dL[1], rel=1e-9)
    assert (v2[:, 2] - v0[:, 2]) * inertia == pytest.approx(2.0 * dL, rel=1e-6)


def test_the_kernel_cache_follows_the_compiled_sources_only():
    """The compiled-kernel cache is keyed on the modules numba compiles, what they import
    included (forces.py jits contact_law.py's law), and not on the orchestration around them."""
    from polycontact.numba_setup import kernel_sources
    names = {f.name for f in kernel_sources()}
    assert {"contact_law.py", "geometry.py", "forces.py", "dynamics.py", "leapfrog.py", "gear.py"} <= names
    assert not names & {"run.py", "cli.py", "simulation.py", "model.py"}
    assert {f.parent.name for f in kernel_sources()} == {"polycontact", "refsolver"}
