"""Detection in true depth at a kind's own bins and scatter (postprocess.dip_power)."""
import numpy as np
import pytest

from postprocess.dip_power import FWHM_PER_SIGMA, DipPower, bin_edges, dip_amplitude

GRID = np.round(np.arange(0.0, 1.201, 0.05), 4)


def test_bin_edges_put_each_centre_half_way_between_its_edges():
    centres = np.array([0.1, 0.32, 0.55, 0.8])
    edges = bin_edges(centres)
    assert edges[0] == 0.0 and np.allclose(0.5 * (edges[:-1] + edges[1:]), centres)


def test_the_amplitude_gives_the_true_depth_asked_on_a_rising_and_a_flat_mean():
    fine = np.linspace(0.0, 1.0, 1201)
    sigma = 0.25 / FWHM_PER_SIGMA
    for mean in (np.ones_like(fine), 1.15 - 0.15 * fine / fine[-1], 1.0 - fine ** 4):
        for depth in (0.05, 0.2):
            a = dip_amplitude(mean, fine, sigma, depth)
            f = mean * (1.0 - a * np.exp(-fine ** 2 / (2 * sigma ** 2)))
            assert 1.0 - f[0] / f.max() == pytest.approx(depth, abs=1e-6)
    # a centre 15 % above its surroundings needs a deeper gaussian for the same true depth
    assert dip_amplitude(1.15 - 0.15 * fine, fine, sigma, 0.1) > dip_amplitude(np.ones_like(fine), fine, sigma, 0.1)


def _kind(scatter, seeds=5, seed=1):
    """Seeds' curves on GRID from bins 0.2 R wide of a flat-topped profile, with scatter."""
    rng = np.random.default_rng(seed)
    bins = [np.arange(0.1 + 0.01 * k, 1.0, 0.2) for k in range(seeds)]
    truth = lambda s: np.where(s < 0.4, 1.0, 1.0 - ((s - 0.4) / 0.7) ** 2)  # noqa: E731
    curves = []
    for b in bins:
        p = truth(b) + rng.normal(0.0, scatter, len(b))
        curves.append(np.where(GRID <= b[-1], np.interp(GRID, b, p), np.nan))
    return np.array(curves), bins


def test_power_grows_with_depth_and_falls_with_scatter():
    depths = (0.0, 0.05, 0.1, 0.2, 0.4)
    quiet = DipPower(widths=(0.5,), depths=depths, ensembles=400).compute(*_kind(0.01), GRID)
    noisy = DipPower(widths=(0.5,), depths=depths, ensembles=400).compute(*_kind(0.06), GRID)
    for run in (quiet, noisy):
        p = run.power["power"].to_numpy()
        assert np.all(np.diff(p[1:]) >= -0.05) and p[-1] >= p[1] and p[-1] > 0.95
        assert run.false_alarm < 0.15  # nominally 5 %
    assert quiet.smallest[0.5][0.8] < noisy.smallest[0.5][0.8]
    assert quiet.smallest[0.5][0.8] <= 0.1


def test_a_narrow_dip_is_harder_to_find_than_a_wide_one_through_the_same_bins():
    run = DipPower(widths=(0.1, 0.5), depths=(0.1, 0.2, 0.3, 0.5, 0.7, 0.9), ensembles=300).compute(*_kind(0.06), GRID)
    at = run.power.set_index(["width_R", "depth"])["power"]
    assert at[(0.1, 0.2)] < at[(0.5, 0.2)]
