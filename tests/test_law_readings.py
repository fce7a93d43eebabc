"""The two readings of the contact law (issue 33; docs/model.md "Two readings of the contact law"):
each difference of the author's later code on a lone contact against a force computed by hand,
the readings resolved from a configuration, and what a run records of its reading."""
import json
import math

import numpy as np
import pytest

import polycontact.contact_law as law_py
from heapcore.config import (LAW_READINGS, ConfigError, RunConfig, dt_fraction, law_label, law_switches,
                             resolve_law, validate)
from heapcore.particles import generate
from polycontact import forces
from polycontact.model import ContactModel, Material

# one contact: two 4 x 5 mm heptagons of 5000 kg/m^2 (about 0.07 kg each) under about their
# weight, F_n about 0.1 N
Y, YT, GAMMA, MU, DT = 1e7, 2.0 / 7.0 * 1e7, 0.5, 0.6, 2.5e-5
L1, L2 = 2.0e-3, 2.4e-3  # m: the force point's distances from the two centres
M_RED, M_T = 0.035, 0.012  # kg
A = 1e-11  # m^2
DAMPING = math.sqrt(M_T * YT)  # kg/s: the tangential dashpot of the paper's reading

# the law as each reading has it, written out once more by hand (Appendix A; HGM_DEM_2D's DEM_findForce)
PAPER = dict(damping_t=1.0, spring_cut=False, length_factor=1.0, approach_cap=0.0)
LATER = dict(damping_t=0.25, spring_cut=True, length_factor=4.0, approach_cap=4.0)


def _law(kernel, A_prev, ft_prev, vt, dt=DT, **reading):
    return kernel(A, A_prev, ft_prev, L1, L2, M_RED, M_T, vt, Y, YT, GAMMA, MU, dt, reading["damping_t"],
                  reading["spring_cut"], reading["length_factor"], reading["approach_cap"])


KERNELS = [pytest.param(law_py.contact_law, id="python"), pytest.param(forces.contact_law, id="numba")]


@pytest.mark.parametrize("kernel", KERNELS)
def test_the_later_characteristic_length_makes_the_normal_force_four_times_softer(kernel):
    inv_l = (L1 + L2) / (L1 * L2)
    fn_paper = _law(kernel, A, 0.0, 0.0, **PAPER)[0]  # at rest: F_n = F_el
    assert fn_paper == pytest.approx(Y * A * inv_l, rel=1e-14)
    fn = _law(kernel, A, 0.0, 0.0, **dict(PAPER, length_factor=4.0))[0]
    assert fn == pytest.approx(Y * A * inv_l / 4.0, rel=1e-14)  # icl = (r0 + r1) / (4 r0 r1)


@pytest.mark.parametrize("kernel", KERNELS)
def test_the_later_law_caps_the_normal_damping_on_approach_at_four_times_the_elastic_force(kernel):
    """On approach F_d / F_el = gamma_n sqrt(m_red / Y) (dA / A) / dt, at most 1.6 sqrt(m_red /
    m_min) at the paper's rule and gamma_n = 0.5 (dA / A <= 1): the cap binds only at a tenth of
    that dt, or with a much larger damping or a much heavier pair."""
    A_prev, dt = 0.2 * A, 0.1 * DT  # a fast approach: dA/dt = 0.8 A / dt
    inv_l = (L1 + L2) / (L1 * L2)
    f_el = Y * A * inv_l
    f_d = GAMMA * math.sqrt(M_RED * Y) * 0.8 * A / dt * inv_l
    assert f_d > 4.0 * f_el  # the case the cap is for
    assert _law(kernel, A_prev, 0.0, 0.0, dt, **PAPER)[0] == pytest.approx(f_el + f_d, rel=1e-12)
    assert _law(kernel, A_prev, 0.0, 0.0, dt, **dict(PAPER, approach_cap=4.0))[0] == pytest.approx(5.0 * f_el, rel=1e-12)
    # at the paper's rule it does not bind
    assert _law(kernel, A_prev, 0.0, 0.0, **dict(PAPER, approach_cap=4.0)) == _law(kernel, A_prev, 0.0, 0.0, **PAPER)
    # on separation both readings cut the damping at -F_el: the contact never pulls
    assert _law(kernel, 5.0 * A, 0.0, 0.0, **dict(PAPER, approach_cap=4.0))[0] == 0.0
    assert _law(kernel, 5.0 * A, 0.0, 0.0, **PAPER)[0] == 0.0


@pytest.mark.parametrize("kernel", KERNELS)
def test_the_later_tangential_damping_carries_a_prefactor_of_a_quarter(kernel):
    limit = MU * Y * A * (L1 + L2) / (L1 * L2)
    vt = 0.2 * limit / DAMPING  # m/s: far from the Coulomb limit
    spring = 0.1 * limit
    for c_t in (1.0, 0.25):
        fn, ft, ft_el = _law(kernel, A, spring, vt, **dict(PAPER, damping_t=c_t))
        assert ft_el == pytest.approx(spring + YT * vt * DT, rel=1e-14)
        assert ft == pytest.approx(ft_el + c_t * math.sqrt(M_T * YT) * vt, rel=1e-14)
        assert abs(ft) < MU * fn


@pytest.mark.parametrize("kernel", KERNELS)
def test_the_paper_charges_the_spring_to_the_coulomb_limit_where_the_later_law_keeps_it(kernel):
    """The spring within the limit, spring plus damping beyond it: both cut the force, but only
    the paper's reading sets the spring, the history, to the limit."""
    limit = MU * Y * A * (L1 + L2) / (L1 * L2)
    vt = 0.3 * limit / DAMPING  # m/s: a damping force of 0.3 of the limit
    ft_prev = 0.9 * limit - YT * vt * DT  # the spring reaches 0.9 of the limit this step
    fn, ft, ft_el = _law(kernel, A, ft_prev, vt, **PAPER)
    assert fn == pytest.approx(limit / MU, rel=1e-14)
    assert ft == pytest.approx(limit, rel=1e-14) and ft_el == pytest.approx(limit, rel=1e-14)
    fn, ft, ft_el = _law(kernel, A, ft_prev, vt, **dict(PAPER, spring_cut=True))
    assert ft == pytest.approx(limit, rel=1e-14)
    assert ft_el == pytest.approx(0.9 * limit, rel=1e-12)  # the spring alone is kept


@pytest.mark.parametrize("kernel", KERNELS)
def test_the_later_law_cuts_the_spring_on_its_own_before_the_damping_is_added(kernel):
    """A spring above the limit (the normal force fell) and a damping against it: the paper cuts
    only the sum, which lies within the limit, and keeps the spring above it; the later law cuts
    the spring first."""
    limit = MU * Y * A * (L1 + L2) / (L1 * L2)
    vt = -0.5 * limit / DAMPING  # m/s: a damping force of -0.5 of the limit
    ft_prev = 1.3 * limit - YT * vt * DT  # the spring is at 1.3 of the limit this step
    fn, ft, ft_el = _law(kernel, A, ft_prev, vt, **PAPER)
    assert ft_el == pytest.approx(1.3 * limit, rel=1e-12) and ft == pytest.approx(0.8 * limit, rel=1e-12)
    fn, ft, ft_el = _law(kernel, A, ft_prev, vt, **dict(PAPER, spring_cut=True))
    assert ft_el == pytest.approx(limit, rel=1e-14) and ft == pytest.approx(0.5 * limit, rel=1e-12)


@pytest.mark.parametrize("kernel", KERNELS)
def test_the_whole_later_law_on_one_contact_needs_every_one_of_its_differences(kernel):
    """One approaching contact whose spring lies above the limit, with a damping against it, under
    hgm2014's four switches, against the force by hand; the same contact with any one switch put
    back to the paper's gives another force."""
    A_prev, dt = 0.1 * A, 0.1 * DT  # an approach fast enough for the cap
    inv_l = (L1 + L2) / (L1 * L2) / 4.0
    f_el = Y * A * inv_l
    assert GAMMA * math.sqrt(M_RED * Y) * 0.9 * A / dt * inv_l > 4.0 * f_el
    fn = 5.0 * f_el
    limit = MU * fn
    vt = -4.0 * 0.8 * limit / DAMPING  # the later law's damping: -0.8 of the limit
    ft_prev = 1.3 * limit - YT * vt * dt
    later = _law(kernel, A_prev, ft_prev, vt, dt, **LATER)
    assert later == pytest.approx((fn, 0.2 * limit, limit), rel=1e-12)
    for name, paper_value in PAPER.items():
        one_back = _law(kernel, A_prev, ft_prev, vt, dt, **dict(LATER, **{name: paper_value}))
        assert one_back != pytest.approx(later, rel=1e-6), name


def test_the_readings_give_the_kernels_their_switches():
    material = Material.from_config(resolve_law(RunConfig(law="hgm2014")))
    later = material.law(1e-5)
    assert (later.force_point, later.damping_t, later.spring_cut, later.length_factor, later.approach_cap,
            material.floor_thickness) == (forces.FORCE_POINT_CENTROID, 0.25, True, 4.0, 4.0, 0.006)
    paper_material = Material.from_config(RunConfig())
    paper = paper_material.law(1e-5)
    assert (paper.force_point, paper.damping_t, paper.spring_cut, paper.length_factor, paper.approach_cap,
            paper_material.floor_thickness) == (forces.FORCE_POINT_CHORD, 1.0, False, 1.0, 0.0, 0.0)
    # the base is a record of its own: the slab's centroid 3 mm under y = 0, the half-plane's l2 infinite
    parts = generate("4x5", 1, 1)
    slab = ContactModel(parts, material, 1e-5, 1e-3)._base()
    half_plane = ContactModel(parts, paper_material, 1e-5, 1e-3)._base()
    assert slab.present and slab.l2_y == -0.003 and np.isnan(half_plane.l2_y) and half_plane.mu == 0.6


def _resting_particle(floor_thickness, x=0.01):
    """A 4 x 5 heptagon pressed 0.2 mm into the base at x (m), its base contact evaluated."""
    parts = generate("4x5", 1, 1)
    model = ContactModel(parts, Material(g=0.0, gamma_n=0.0, floor_thickness=floor_thickness), 1e-5, 1e-3)
    low = parts.vertices[0][:, 1].min()
    model.activate(x, -low - 2e-4, 0.0, 0.0, 0.0, 0.0, 0.0)
    model.contact_forces(model.positions().copy(), np.zeros((1, 3)))
    ids, out = model.base_contacts()
    return out[0], model.positions()[0]


def test_a_slab_floor_stiffens_the_base_contact_by_its_own_inverse_distance():
    """hgm2014's floor is a polygon, a slab 6 mm thick: l2 is the force point's distance from
    the slab's centroid (under the source, 3 mm below the surface), not infinite."""
    half, centre = _resting_particle(0.0)
    slab, _ = _resting_particle(0.006)
    assert slab[0] == pytest.approx(half[0], rel=1e-12)  # the same overlap
    sx, sy = half[4], half[5]
    l1 = math.hypot(sx - centre[0], sy - centre[1])
    l2 = math.hypot(sx - 0.0, sy + 0.003)
    assert half[2] == pytest.approx(Y * half[0] / l1, rel=1e-12)
    assert slab[2] == pytest.approx(Y * half[0] * (1.0 / l1 + 1.0 / l2), rel=1e-12)
    far, _ = _resting_particle(0.006, x=0.3)  # 30 cm from the slab's centroid: nearly the half-plane
    assert far[2] == pytest.approx(half[2], rel=0.02)


def test_a_configuration_resolves_its_reading_switch_by_switch():
    assert law_switches(RunConfig()) == LAW_READINGS["paper1998"]
    assert law_switches(RunConfig(law="hgm2014")) == LAW_READINGS["hgm2014"]
    likeliest = RunConfig(tangential_damping=0.25, tangential_cut="spring")
    assert law_switches(likeliest) == dict(LAW_READINGS["paper1998"], tangential_damping=0.25, tangential_cut="spring")
    assert law_label(likeliest) == "paper1998 + tangential_damping 0.25, tangential_cut spring"
    assert law_label(RunConfig(law="hgm2014", floor_thickness=0.0)) == "hgm2014 + floor_thickness 0"
    assert law_label(resolve_law(RunConfig(law="hgm2014"))) == "hgm2014"


def test_gear_runs_at_the_papers_rule_only_under_a_tangential_damping_it_is_stable_for():
    assert dt_fraction(RunConfig()) == 0.5
    assert dt_fraction(RunConfig(tangential_damping=0.25)) == 1.0
    assert dt_fraction(RunConfig(law="hgm2014")) == 1.0
    assert dt_fraction(RunConfig(law="hgm2014", integrator="leapfrog")) == 1.0
    validate(RunConfig(law="hgm2014", dt_fraction=1.0))
    with pytest.raises(ConfigError, match="exceeds the stability rule of the gear integrator under this law, 0.5"):
        validate(RunConfig(dt_fraction=1.0))
    with pytest.raises(ConfigError, match="exceeds the stability rule of the gear integrator under this law, 1"):
        validate(RunConfig(law="hgm2014", dt_fraction=1.5))


@pytest.mark.parametrize("cfg, message", [
    (dict(law="hgm2015"), "law 'hgm2015' is not one of the readings: paper1998, hgm2014"),
    (dict(tangential_cut="both"), "tangential_cut 'both' is not sum or spring"),
    (dict(tangential_damping=-1.0), "tangential_damping = -1.0 must lie in [0, 10]"),
    (dict(length_factor=0.0), "length_factor = 0.0 must lie in [0.1, 10]"),
    (dict(approach_cap=-4.0), "approach_cap = -4.0 must lie in [0, 1000] (0: no cap)"),
    (dict(floor_thickness=2.0), "floor_thickness = 2.0 m must lie in [0, 1] (0: the half-plane)"),
])
def test_a_bad_switch_is_refused_in_one_line(cfg, message):
    with pytest.raises(ConfigError) as e:
        validate(RunConfig(**cfg))
    assert str(e.value) == message


def test_a_run_records_its_reading_and_the_papers_keeps_its_old_configuration(tmp_path):
    from postprocess.compare import configuration
    from refsolver import run as R
    runs = {}
    for name, extra in (("paper", {}), ("later", {"law": "hgm2014"})):
        cfg = RunConfig(protocol="layered", particles="4x5", n=6, seed=1, drop_height=0.1, settle_max_time=0.05,
                        threads=1, out=str(tmp_path / name), **extra)
        runs[name] = json.loads((R.run(cfg, progress_stream=None) / "run.json").read_text())
    later, paper = runs["later"], runs["paper"]
    assert later["contact_law"] == {"reading": "hgm2014", "label": "hgm2014", **LAW_READINGS["hgm2014"]}
    assert later["material"]["force_point"] == "centroid" and later["material"]["law"]["label"] == "hgm2014"
    assert later["config"]["tangential_damping"] == 0.25 and later["dt_rule"]["fraction_of_paper_rule"] == 1.0
    assert paper["contact_law"]["label"] == "paper1998" and "law" not in paper["material"]
    assert configuration(later)[0].endswith(", law hgm2014")
    assert configuration(paper)[0] == "refsolver layered 4x5"


def test_the_law_record_fits_debian_numbas_parallel_loops():
    """Debian 12's numba 0.56 fails to lower a parallel loop that takes a record of more than 15
    fields ("CALL_FUNCTION_EX with **kwargs not supported"), and YADE's polygon2d engine runs on
    it: the law's record must stay within 15."""
    assert len(forces.LawParameters._fields) <= 15
