"""The centre's shape (innermost bin over the next), per configuration and wedge against layered
per engine (postprocess.centre_shape). Unit tier, on hand-made profiles whose ratios are known."""
import numpy as np
import pandas as pd
import pytest

from postprocess.centre_shape import CentreShape, centre_over_next, format_centre_table


def heaps(rows):
    """rows: (configuration, engine, protocol, run, [p of bins 1, 2, 3]); the bins' x/R are given
    outermost first, so the ratio must come from sorting them."""
    per_run = pd.DataFrame([{"configuration": c, "engine": e, "protocol": p, "run": r} for c, e, p, r, _ in rows])
    profiles = pd.DataFrame([{"run": r, "x_over_R": x, "p_norm": v}
                             for _, _, _, r, ps in rows for x, v in zip((0.5, 0.3, 0.1)[-len(ps):], ps[::-1])])
    return per_run, profiles


def test_the_ratio_is_the_innermost_bin_over_the_next_whatever_their_order():
    assert centre_over_next([0.5, 0.1, 0.3], [0.4, 0.9, 1.0]) == pytest.approx(0.9)
    assert np.isnan(centre_over_next([0.1], [0.8]))


def test_configurations_and_the_wedge_layered_contrast_of_each_engine():
    per_run, profiles = heaps([
        ("a wedge", "eng", "wedge", "w1", [0.9, 1.0, 0.5]),   # 0.9: a dip
        ("a wedge", "eng", "wedge", "w2", [1.0, 1.0, 0.5]),   # 1.0: flat
        ("b wedge", "eng", "wedge", "w3", [1.1, 1.0, 0.5]),   # another size, pooled with the first
        ("layered", "eng", "layered", "l1", [1.2, 1.0, 0.5]),
        ("layered", "eng", "layered", "l2", [1.3, 1.0, 0.5]),
        ("layered", "eng", "layered", "l3", [0.8]),           # one bin: no ratio, left out
        ("other", "solo", "wedge", "s1", [0.7, 1.0]),         # an engine with one protocol: no contrast
        ("other", "solo", "wedge", "s2", [0.8, 1.0]),
    ])
    shape = CentreShape().compute(per_run, profiles)
    t = shape.table.set_index("configuration")
    assert t.loc["a wedge", "centre_over_next"] == pytest.approx(0.95)
    assert t.loc["a wedge", "centre_over_next_se"] == pytest.approx(0.05)  # std 0.0707 (ddof 1) / sqrt 2
    assert t.loc["a wedge", "below_next"] == 1 and t.loc["layered", "runs"] == 2
    assert np.isnan(t.loc["b wedge", "centre_over_next_se"])
    assert shape.contrast["engine"].tolist() == ["eng"]
    c = shape.contrast.iloc[0]
    assert (c.wedge_runs, c.layered_runs) == (3, 2)
    assert c.wedge == pytest.approx(1.0) and c.layered == pytest.approx(1.25)
    assert c.difference == pytest.approx(-0.25)
    assert c.difference_se == pytest.approx(np.hypot(0.1 / np.sqrt(3), 0.05))
    assert c.in_se == pytest.approx(c.difference / c.difference_se)
    text = format_centre_table(shape)
    assert "| a wedge | 2 | 0.950 ± 0.050 | 1 |" in text and "| b wedge | 1 | 1.100 | 0 |" in text
    assert "| eng | 1.000 ± 0.058 (3) | 1.250 ± 0.050 (2) | -0.250 ± 0.076 |" in text
