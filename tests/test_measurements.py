"""Measurements on synthetic heaps whose dip, flank angle and mass balance are prescribed."""
import numpy as np
import pytest

from heapcore.contract import read_run
from heapcore.errors import AnalysisError
from postprocess.pressure import BasePressureProfile, fit_even_quartic, fold_and_bin
from postprocess.summary import measure
from postprocess.synthetic import dip_law, dip_law_coefficients, synthetic_heap


@pytest.fixture(scope="module")
def dip_measured(dip_heap):
    return measure(read_run(dip_heap))


def test_dip_25_percent_is_recovered_within_2_points(dip_measured):
    pr = dip_measured.profile
    assert abs(pr.p0_over_max_bins - 0.75) < 0.02
    assert abs(pr.p0_over_max_fit - 0.75) < 0.02


def test_30_degree_flanks_are_recovered_within_half_a_degree(dip_measured):
    r = dip_measured.repose
    for angle in (r.left_deg, r.right_deg, r.mean_deg):
        assert abs(angle - 30.0) < 0.5


def test_mass_balance_equals_the_prescribed_one(dip_measured):
    assert abs(dip_measured.balance.ratio - 0.97) < 1e-9


def test_bins_hold_at_least_twelve_per_half_on_average_and_integrate_to_the_total(dip_measured):
    pr, run = dip_measured.profile, dip_measured.run
    counts = pr.n_left + pr.n_right
    assert np.all(counts >= 24)
    assert 12 <= pr.particles_per_bin < 13
    assert counts.sum() == len(run.base_contacts["x"])
    # both halves' force per length integrated over the folded axis = the sum of base forces
    total = np.sum((pr.p_left + pr.p_right) * np.diff(pr.edges))
    assert total == pytest.approx(run.base_contacts["fn"].sum(), rel=1e-12)


def test_height_radius_and_centre_of_the_triangle(dip_measured):
    syn = dip_measured.run.meta["synthetic"]
    assert dip_measured.surface.height == pytest.approx(syn["height_m"], rel=0.02)
    assert dip_measured.repose.radius == pytest.approx(syn["half_width_m"], rel=0.03)
    assert abs(dip_measured.surface.centre) < 1e-3


def test_no_dip_and_another_angle(tmp_path):
    m = measure(read_run(synthetic_heap(tmp_path / "flat", dip=0.0, angle_deg=22.5, spec="2-5.5x2-5.5",
                                         base_particles=140, seed=4)))
    assert m.profile.p0_over_max_bins > 0.98 and m.profile.p0_over_max_fit > 0.98
    assert abs(m.repose.mean_deg - 22.5) < 0.5


def test_paper_scale_bins_smear_the_dip_but_the_bin_averaged_fit_does_not(tmp_path):
    # 140 particles along the base, about 5 bins a half: the paper's resolution
    m = measure(read_run(synthetic_heap(tmp_path / "paper", base_particles=140, seed=6)))
    assert m.profile.p0_over_max_bins - 0.75 > 0.02   # a bin of 0.2 R averages the dip away
    assert abs(m.profile.p0_over_max_fit - 0.75) < 0.01


def test_centre_follows_a_shifted_heap(dip_heap, dip_measured):
    run = read_run(dip_heap)
    for table in (run.particles, run.base_contacts):
        table["x"] = table["x"] + 0.37
    m = measure(run)
    assert m.surface.centre == pytest.approx(dip_measured.surface.centre + 0.37, abs=1e-9)
    assert m.profile.p0_over_max_bins == pytest.approx(dip_measured.profile.p0_over_max_bins, abs=1e-9)
    assert m.repose.mean_deg == pytest.approx(dip_measured.repose.mean_deg, abs=1e-6)


def test_fold_and_bin_by_hand():
    x = np.array([-3.0, -1.0, 1.0, 2.0, 4.0, 6.0])
    fn = np.array([1.0, 2.0, 3.0, 4.0, 5.0, 6.0])
    edges, f_left, f_right, n_left, n_right = fold_and_bin(x, fn, 0.0, 2)
    # folded r: 1 (L), 1 (R), 2 (R), 3 (L), 4 (R), 6 (R); bins {1, 1}, {2, 3}, {4, 6}
    assert np.allclose(edges, [0.0, 1.5, 3.5, 7.0])
    assert np.allclose(f_left, [2.0, 1.0, 0.0]) and np.allclose(f_right, [3.0, 4.0, 11.0])
    assert list(n_left) == [1, 1, 0] and list(n_right) == [1, 1, 2]


def test_bin_averaged_fit_is_exact_for_a_quartic():
    coef = np.array(dip_law_coefficients(0.3))
    edges = np.linspace(0.0, 1.0, 6)
    fine = np.linspace(0.0, 1.0, 200001)
    p = [dip_law(fine[(fine >= a) & (fine <= b)], 0.3).mean() for a, b in zip(edges[:-1], edges[1:])]
    assert np.allclose(fit_even_quartic(edges[:-1], edges[1:], np.array(p)), coef, atol=1e-4)


def test_too_few_base_contacts_is_an_analysis_error(small_heap):
    run = read_run(small_heap)
    with pytest.raises(AnalysisError, match="too few for two bins"):
        BasePressureProfile(min_per_bin=40).compute(run)
    with pytest.raises(AnalysisError, match="positive integer"):
        BasePressureProfile(min_per_bin=0)


def test_a_small_heap_is_binned_with_fewer_contacts_only_when_allowed(small_heap):
    run = read_run(small_heap)
    n_base = len(run.base_contacts["x"])
    asked = n_base  # far too many per bin for this heap
    pr = BasePressureProfile(min_per_bin=asked, fewer_if_needed=True).compute(run)
    assert pr.min_per_bin_asked == asked and 1 <= pr.min_per_bin < asked
    assert np.sum(pr.s <= 1.0) >= 3  # the quartic's three bins inside R
    with pytest.raises(AnalysisError, match="bins lie inside the heap radius|too few for two bins"):
        BasePressureProfile(min_per_bin=pr.min_per_bin + 1).compute(run)  # the most that fits
    # the same profile as asking for that number outright
    direct = BasePressureProfile(min_per_bin=pr.min_per_bin).compute(run)
    assert np.array_equal(direct.p, pr.p) and direct.p0_over_max_fit == pr.p0_over_max_fit
    # a heap that is large enough keeps the number asked
    assert BasePressureProfile(min_per_bin=2, fewer_if_needed=True).compute(run).min_per_bin == 2


def _strata_of(x, y, t_release, centre=0.0, height=1.0):
    from types import SimpleNamespace
    from heapcore.contract import Run
    from postprocess.strata import Strata
    n = len(x)
    run = Run(path="synthetic", meta={}, particles={"id": np.arange(n), "x": np.asarray(x), "y": np.asarray(y),
                                                      "t_release": np.asarray(t_release)}, base_contacts={})
    return Strata().compute(run, SimpleNamespace(centre=centre, height=height))


def test_strata_of_a_self_similar_heap_give_sqrt_q_and_of_a_carpet_about_one():
    """A triangle filled uniformly and in order of growth (each particle at a random point of
    the triangle of area proportional to its release rank) has S_q = sqrt(q); a heap whose
    first tenth is spread over its whole foot (a carpet) has S_0.1 near 1, with those
    particles lowest."""
    rng = np.random.default_rng(5)
    n = 20000
    rank = (np.arange(n) + rng.uniform(size=n)) / n
    scale = np.sqrt(rank)  # the triangle grown to this particle holds a fraction rank of the area
    u, v = rng.uniform(size=n), rng.uniform(size=n)
    flip = u + v > 1.0
    u[flip], v[flip] = 1.0 - u[flip], 1.0 - v[flip]
    # the triangle (-1, 0), (1, 0), (0, 1), scaled about its apex's foot: the wedge grown self-similarly
    x, y = scale * (u - (1.0 - u - v)), scale * v  # barycentric: u at (1, 0), v at (0, 1)
    st = _strata_of(x, y, rank)
    for q in (0.1, 0.2, 0.5):
        assert st.s_q[q] == pytest.approx(np.sqrt(q), abs=0.02)
    assert np.all(np.diff(st.stratum_spread) > 0)  # shells, each wider than the one before
    carpet_x = np.where(rank < 0.1, rng.uniform(-1.0, 1.0, n), x * 0.8)
    carpet_y = np.where(rank < 0.1, 0.01, y * 0.8 + 0.01)
    st = _strata_of(carpet_x, carpet_y, rank)
    assert st.s_q[0.1] > 1.0 and st.stratum_height[0] < st.stratum_height[-1]


def test_strata_need_release_times_and_take_ties_in_id_order():
    st = _strata_of(np.linspace(-1, 1, 50), np.zeros(50), np.full(50, np.nan))
    assert not st.available and st.s_q is None
    # one layer released at once: the order of the ids decides (here from the left)
    st = _strata_of(np.linspace(-1, 1, 100), np.zeros(100), np.zeros(100))
    assert st.s_q[0.5] == pytest.approx(1.0, abs=0.03)
    assert st.stratum_spread[0] > 1.0 and st.stratum_spread[4] < 0.25  # the far left, then the middle


def _poured(tmp_path, path):
    """A synthetic heap whose particles were released 0.01 s apart in id order, each falling
    freely (no contact, no sideways speed) in the snapshot of its release and then, one snapshot
    each, at the points of ``path``, [(fraction of its final x, touching?), ...], and at its final
    place from then on; snapshots every 0.01 s."""
    from heapcore.contract import read_run, write_snapshots
    from postprocess.synthetic import synthetic_heap
    run = read_run(synthetic_heap(tmp_path / "h", base_particles=24))
    p = run.particles
    n = len(p["id"])
    run.particles["t_release"] = 0.01 * np.arange(n)
    path = [(0.0, False), *path, (1.0, True)]
    snaps = []
    for k in range(n + len(path)):
        m = min(k + 1, n)  # released by t = 0.01 k
        step = np.clip(k - np.arange(m), 0, len(path) - 1)
        frac = np.array([path[j][0] for j in step])
        touch = np.array([path[j][1] for j in step])
        snaps.append((0.01 * k + 0.005, {
            "id": p["id"][:m], "x": frac * p["x"][:m], "y": p["y"][:m], "theta": p["theta"][:m],
            "vx": np.where(step > 0, 0.1, 0.0), "vy": np.full(m, -1.0), "omega": np.zeros(m),
            "n_contacts": touch.astype(np.int64)}))
    write_snapshots(run.path / "snapshots", snaps)
    return run


def test_landings_tell_a_carpet_run_out_along_the_surface_from_one_thrown_in_flight(tmp_path):
    from postprocess.landing import Landing
    from postprocess.strata import Strata
    from postprocess.surface import HeapSurface
    rolled = _poured(tmp_path / "a", [(0.0, True), (0.5, True)])  # struck at the source, rolled out
    surface = HeapSurface().compute(rolled)
    lg = Landing().compute(rolled, surface)
    assert lg.strike_spread[0.2] < 0.05 < lg.final_spread[0.2]
    assert lg.final_spread[0.2] == pytest.approx(Strata().compute(rolled, surface).s_q[0.2], rel=1e-9)
    assert np.allclose(lg.table["path_contact"], np.abs(lg.table["x_final"]))
    assert np.all(lg.stratum_flight_share == 0.0)
    flown = Landing().compute(_poured(tmp_path / "b", [(0.0, True), (0.25, False), (0.5, False), (0.75, True)]))
    x = np.abs(flown.table["x_final"])
    assert np.allclose(flown.table["path_flight"], 0.25 * x) and np.allclose(flown.table["path_mixed"], 0.5 * x)
    assert np.allclose(flown.table["path_contact"], 0.25 * x)
    assert flown.stratum_flight_share == pytest.approx(0.25)


def test_landings_need_fine_snapshots(tmp_path):
    from heapcore.contract import read_snapshots, write_snapshots
    from heapcore.errors import AnalysisError
    from postprocess.landing import Landing
    run = _poured(tmp_path, [])
    coarse = [(10.0 * t, tab) for t, tab in read_snapshots(run.path)]  # 0.1 s apart
    write_snapshots(run.path / "snapshots", coarse)
    with pytest.raises(AnalysisError, match="0.1 s apart; following the particles needs at most 0.02 s"):
        Landing().compute(run)


def test_a_single_heaps_bin_dip_carries_its_uncertainty():
    """issue 38, item 2: p = n mean(F_n) / (2 w), so se(p) = sqrt(n) sd(F_n) / (2 w); a bin of
    equal forces has none, and the dip's uncertainty is the two bins' in quadrature."""
    from postprocess.pressure import _bin_standard_errors
    x = np.array([-0.001, 0.001, 0.004, -0.004])  # two bins of two (folded about 0)
    fn = np.array([1.0, 3.0, 2.0, 2.0])
    se = _bin_standard_errors(x, fn, 0.0, 2, np.array([0.5, 0.5]))
    assert se[0] == pytest.approx(np.sqrt(2) * np.sqrt(2.0) / 1.0) and se[1] == 0.0
