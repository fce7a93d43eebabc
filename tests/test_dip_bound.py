"""The smallest dip an ensemble excludes (postprocess.dip_bound) on ensembles of known answer."""
import numpy as np
import pandas as pd
import pytest

from postprocess.dip_bound import DipBound, t_quantile
from postprocess.study import ensemble_profiles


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
    ens = ensemble_profiles(_profiles(centre), np.round(np.arange(0.0, 1.001, 0.05), 4))
    row = DipBound().compute(ens).table.iloc[0]
    se = centre.std(ddof=1) / np.sqrt(5)
    assert row["seeds"] == 5 and row["p0_mean"] == pytest.approx(1.0) and row["p0_se"] == pytest.approx(se)
    assert row["dip_depth_of_mean"] == pytest.approx(0.0, abs=1e-12)
    assert row["dip_depth_excluded_95"] == pytest.approx(2.132 * se, rel=1e-9)


def test_a_dipping_ensemble_bounds_its_dip_from_above():
    centre = np.array([0.88, 0.92, 0.90, 0.91, 0.89])  # a 10 % dip under a flat shoulder of 1
    ens = ensemble_profiles(_profiles(centre), np.round(np.arange(0.0, 1.001, 0.05), 4))
    row = DipBound().compute(ens).table.iloc[0]
    assert row["dip_depth_of_mean"] == pytest.approx(0.10, abs=1e-9)
    se = centre.std(ddof=1) / np.sqrt(5)
    assert row["dip_depth_excluded_95"] == pytest.approx(0.10 + 2.132 * se, rel=1e-9)


def test_one_seed_bounds_nothing():
    ens = ensemble_profiles(_profiles([0.9]), np.round(np.arange(0.0, 1.001, 0.05), 4))
    assert np.isnan(DipBound().compute(ens).table.iloc[0]["dip_depth_excluded_95"])


def test_students_quantiles():
    assert t_quantile(0.95, 4) == 2.132 and t_quantile(0.95, 1) == 6.314 and t_quantile(0.95, 100) == 1.645
    assert t_quantile(0.95, 20) == pytest.approx(1.725, abs=0.01)
    assert t_quantile(0.975, 4) == 2.776 and t_quantile(0.975, 20) == pytest.approx(2.086, abs=0.01)


def test_the_table_says_what_one_seed_cannot_bound():
    from postprocess.dip_bound import format_dip_bound_table
    grid = np.round(np.arange(0.0, 1.001, 0.05), 4)
    ens = pd.concat([ensemble_profiles(_profiles([1.02, 0.98, 1.0], label="five"), grid),
                     ensemble_profiles(_profiles([0.9], label="one"), grid)])
    text = format_dip_bound_table(DipBound().compute(ens).table)
    five, one = text.splitlines()[2:]
    assert five.startswith("| five | 3 | 1.000 ± 0.012 | 1.000 | 0.000 | 0.034 |")
    assert one == "| one | 1 | 0.900 | 1.000 | 0.100 | - (one seed) |"
