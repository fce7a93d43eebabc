"""The smallest dip an ensemble excludes (postprocess.dip_bound) on ensembles of known answer."""
import numpy as np
import pandas as pd
import pytest

from postprocess.dip_bound import DipBound, t_quantile
from postprocess.study import ensemble_profiles, seed_curves

GRID = np.round(np.arange(0.0, 1.001, 0.05), 4)


def _bound(profiles):
    return DipBound().compute(ensemble_profiles(profiles, GRID), seed_curves(profiles, GRID), GRID).table


def _profiles(centre_values, shoulder=1.0, label="wedge"):
    """Seeds' folded profiles: the centre bin at x/R 0.05 with the given values, a flat shoulder
    of ``shoulder`` at 0.3-0.9."""
    rows = []
    for seed, c in enumerate(centre_values, start=1):
        for x, p in ((0.05, c), (0.3, shoulder), (0.6, shoulder), (0.9, shoulder)):
            rows.append({"configuration": label, "seed": seed, "run": f"r{seed}", "x_over_R": x, "p_norm": p})
    return pd.DataFrame(rows)


def test_a_flat_ensemble_excludes_only_dips_beyond_t_standard_errors():
    centre = np.array([1.02, 0.98, 1.01, 0.99, 1.00])  # five seeds, mean 1, se 0.00707
    row = _bound(_profiles(centre)).iloc[0]
    se = centre.std(ddof=1) / np.sqrt(5)
    assert row["seeds"] == 5 and row["p0_mean"] == pytest.approx(1.0) and row["p0_se"] == pytest.approx(se)
    assert row["dip_depth_of_mean"] == pytest.approx(0.0, abs=1e-12)
    # a shoulder without scatter: the paired bound is the fixed-maximum one
    assert row["dip_depth_excluded_95"] == pytest.approx(2.132 * se, rel=1e-9)
    assert row["dip_depth_excluded_95_fixed_max"] == pytest.approx(2.132 * se, rel=1e-9)
    assert row["centre_over_shoulder"] == pytest.approx(1.0) and not row["dip_found_95"]


def test_a_dipping_ensemble_bounds_its_dip_from_above():
    centre = np.array([0.88, 0.92, 0.90, 0.91, 0.89])  # a 10 % dip under a flat shoulder of 1
    row = _bound(_profiles(centre)).iloc[0]
    assert row["dip_depth_of_mean"] == pytest.approx(0.10, abs=1e-9)
    se = centre.std(ddof=1) / np.sqrt(5)
    assert row["dip_depth_excluded_95"] == pytest.approx(0.10 + 2.132 * se, rel=1e-9)
    assert row["centre_over_shoulder"] == pytest.approx(0.90) and row["dip_found_95"]


def test_one_seed_bounds_nothing():
    row = _bound(_profiles([0.9])).iloc[0]
    assert np.isnan(row["dip_depth_excluded_95"]) and np.isnan(row["dip_depth_excluded_95_fixed_max"])


def test_students_quantiles():
    assert t_quantile(0.95, 4) == 2.132 and t_quantile(0.95, 1) == 6.314 and t_quantile(0.95, 100) == 1.645
    assert t_quantile(0.95, 20) == pytest.approx(1.725, abs=0.01)
    assert t_quantile(0.975, 4) == 2.776 and t_quantile(0.975, 20) == pytest.approx(2.086, abs=0.01)


def test_the_table_says_what_one_seed_cannot_bound():
    from postprocess.dip_bound import format_dip_bound_table
    text = format_dip_bound_table(_bound(pd.concat([_profiles([1.02, 0.98, 1.0], label="five"),
                                                    _profiles([0.9], label="one")])))
    five, one = text.splitlines()[2:]
    assert five == "| five | 3 | 1.000 ± 0.012 | 1.000 | 0.000 | 1.000 ± 0.002 (0.10) | no | 0.034 | 0.034 |"
    assert one == "| one | 1 | 0.900 | 1.000 | 0.100 | - (one seed) | - (one seed) | - (one seed) | - (one seed) |"


def _anticorrelated_ensembles(depth, ensembles=4000, seeds=5, seed=43):
    """Ensembles of seeds' profiles on x/R = 0, 0.05, ..., 1 (array: ensembles, seeds, points)
    around a true profile with its maximum 1 at x/R 0.3 and a centre dip of ``depth``; each
    seed's centre scatters by 0.04 and the points beside it move the other way (load passed
    between neighbouring bins: r = -0.9 at the shoulder), as in the committed heaps."""
    x = np.round(np.arange(0.0, 1.001, 0.05), 4)
    true = np.where(x <= 0.3, 1.0 - depth * np.cos(np.pi * x / 0.6) ** 2, 1.0 - ((x - 0.3) / 0.75) ** 2)
    rng = np.random.default_rng(seed)
    e = rng.normal(0.0, 0.04, (ensembles, seeds, 1))
    beside = np.where(x == 0.0, 1.0, -0.9 * np.exp(-((x - 0.25) / 0.15) ** 2))
    curves = true + e * beside + np.where(x == 0.0, 0.0, rng.normal(0.0, 0.01, (ensembles, seeds, len(x))))
    return x, curves


def _fixed_max_bound(x, curves):
    """The earlier bound: the mean centre's one-sided lower limit over the mean profile's maximum."""
    mean = curves.mean(axis=-2)
    se0 = curves[..., 0].std(axis=-1, ddof=1) / np.sqrt(curves.shape[-2])
    return np.maximum(0.0, 1.0 - (mean[..., 0] - t_quantile(0.95, curves.shape[-2] - 1) * se0) / mean.max(axis=-1))


def test_the_paired_bound_carries_the_shoulders_scatter_and_holds_its_coverage():
    from postprocess.dip_bound import paired_bound
    depth = 0.05
    x, curves = _anticorrelated_ensembles(depth)
    paired = paired_bound(curves, x)["dip_depth_excluded_95"]
    fixed = _fixed_max_bound(x, curves)
    # the true depth excluded (bound below it) in at most 5 % of the ensembles, within the
    # Monte Carlo error of 4000 (3 standard errors: 1 %)
    assert np.mean(paired < depth) <= 0.06
    assert np.mean(fixed < depth) > 0.10  # the fixed maximum misses the anti-correlation
    assert paired.mean() > fixed.mean() + 0.01


def test_the_paired_test_finds_a_deep_dip_and_rarely_a_missing_one():
    from postprocess.dip_bound import paired_bound
    _, deep = _anticorrelated_ensembles(0.15, ensembles=1000)
    x, flat = _anticorrelated_ensembles(0.0, ensembles=1000)
    assert np.mean(paired_bound(deep, x)["dip_found_95"]) > 0.9
    assert np.mean(paired_bound(flat, x)["dip_found_95"]) < 0.08  # nominal 5 %, the shoulder picked from the data


def test_points_low_on_the_flank_set_no_bound():
    """A seed that alone reaches far out, with t for one degree of freedom, must not blow the bound
    up: the foot is no candidate maximum."""
    from postprocess.dip_bound import paired_bound
    x = np.round(np.arange(0.0, 1.001, 0.05), 4)
    base = np.where(x <= 0.3, 1.0, 1.0 - ((x - 0.3) / 0.75) ** 2)
    curves = np.array([base * f for f in (1.0, 1.01, 0.99)])
    curves[1:, x > 0.85] = np.nan
    curves[0, x > 0.85] = [0.3, 0.02, 0.2]
    out = paired_bound(curves, x)
    assert 0.0 <= out["dip_depth_excluded_95"] < 0.05
