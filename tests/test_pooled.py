"""The pooled answer (postprocess.pooled) and its statistics (postprocess.stats)."""
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from postprocess.pooled import PooledCentre, random_effects
from postprocess.stats import holm, t_cdf


def test_students_distribution_function_at_its_tabled_quantiles():
    for t, dof, p in ((6.314, 1, 0.95), (2.920, 2, 0.95), (2.132, 4, 0.95), (2.228, 10, 0.975), (1.96, 1000, 0.975)):
        assert t_cdf(t, dof) == pytest.approx(p, abs=2e-4)
        assert t_cdf(-t, dof) == pytest.approx(1 - p, abs=2e-4)
    assert t_cdf(0.0, 7) == 0.5


def test_holm_multiplies_the_smallest_by_the_count_and_keeps_the_order():
    adjusted = holm([0.01, 0.04, 0.03, np.nan, 0.5])
    assert np.allclose(adjusted[[0, 1, 2, 4]], [0.04, 0.09, 0.09, 0.5]) and np.isnan(adjusted[3])


def test_random_effects_see_a_spread_between_configurations():
    rng = np.random.default_rng(3)
    alike = pd.DataFrame({"key": np.repeat(list("abcd"), 6), "m": 1.0 + rng.normal(0, 0.05, 24)})
    apart = alike.assign(m=alike["m"] + np.repeat([0.0, 0.3, -0.3, 0.6], 6))
    mean, se, tau, groups = random_effects(alike, "m")
    assert groups == 4 and tau < 0.05 and mean == pytest.approx(alike["m"].mean(), abs=0.02)
    mean2, se2, tau2, _ = random_effects(apart, "m")
    assert tau2 > 0.2 and se2 > 2 * se


def _study(name, heaps, centre):
    """A written study's tables: each heap (key, seed) a profile with the innermost bin at
    ``centre`` times its surroundings."""
    runs, prof = [], []
    for key, seed in heaps:
        run = f"runs/{name}/{key}/seed-{seed}"
        runs.append({"configuration": f"refsolver wedge {key}", "key": key, "seed": seed, "run": run,
                     "engine": "refsolver", "protocol": "wedge", "law": "paper1998", "spec": "4x5",
                     "n_particles": 1000, "gamma_n": 0.5, "mu": 0.6, "settled": True})
        for x, p in ((0.1, centre), (0.3, 1.0), (0.5, 1.0), (0.7, 0.6), (0.9, 0.2)):
            prof.append({"configuration": f"refsolver wedge {key}", "seed": seed, "run": run, "x_over_R": x,
                         "p_norm": p + 0.01 * seed})
    return {"runs": pd.DataFrame(runs), "profiles": pd.DataFrame(prof), "path": Path(name)}


def test_a_heap_two_studies_hold_counts_once_and_a_dipping_subgroup_is_found_before_correction():
    first = _study("one", [("aaaa", 1), ("aaaa", 2), ("aaaa", 3)], centre=0.8)
    second = _study("two", [("aaaa", 1), ("bbbb", 1), ("bbbb", 2), ("bbbb", 3)], centre=1.2)
    pooled = PooledCentre().compute([first, second])
    assert len(pooled.heaps) == 6 and (pooled.heaps["study"] == "one").sum() == 3
    sub = pooled.subgroups.set_index(["measure", "factor", "value"])
    dipping = sub.loc[("centre_over_ring", "configuration", "refsolver wedge aaaa")]
    assert dipping["mean"] < 0.85 and dipping["below_1_at_2se"]
    assert dipping["p_below_1_holm"] >= dipping["p_below_1"]
    everything = pooled.pooled.set_index(["scope", "measure"]).loc[("all heaps", "centre_over_ring")]
    assert everything["heaps"] == 6 and everything["configurations"] == 2
