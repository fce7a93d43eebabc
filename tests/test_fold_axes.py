"""Measures that cannot hide a dip (issue 34, item 4), integration tier: known-answer heaps with
narrow gaussian dips and dips off the heap's centre, measured at the paper's bins; the profile
folded about x_c, the source's axis and the apex; each study row with its detection limit."""
import json

import numpy as np
import pytest

from heapcore.contract import read_run
from postprocess.summary import measure, summary
from postprocess.synthetic import gaussian_dip_law, synthetic_heap


def test_the_gaussian_law_has_the_prescribed_depth():
    s = np.linspace(0.0, 1.0, 4001)
    for width in (0.1, 0.3):
        f = gaussian_dip_law(s, 0.2, width)
        assert 1.0 - f[0] / f.max() == pytest.approx(0.2, abs=1e-6)
        assert s[np.argmax(f)] < 3 * width  # the shoulder is the dip's, not the heap's foot
    with pytest.raises(ValueError, match="dip width must lie in"):
        gaussian_dip_law(s, 0.2, 0.0)


@pytest.fixture(scope="module")
def narrow(tmp_path_factory):
    """A gaussian dip 0.1 R wide and 20 % deep at the base of about the paper's 4000 heaps."""
    return synthetic_heap(tmp_path_factory.mktemp("narrow") / "heap", dip=0.2, base_particles=150,
                          dip_shape="gaussian", dip_width=0.1)


def test_the_quartic_fit_misses_a_narrow_dip_that_the_bins_see(narrow):
    m = measure(read_run(narrow), 12)
    assert 1.0 - m.profile.p0_over_max_bins > 0.1  # the bins read 0.137 of it
    assert 1.0 - m.profile.p0_over_max_fit < 0.06  # the fit 0.044: the quartic cannot bend that fast
    apex = m.axes.axes["apex"]
    assert abs(apex["offset_m"]) < 1e-3  # the triangle's flanks meet above its centre


def test_a_dip_off_the_centre_is_found_by_folding_about_its_axis(tmp_path):
    path = synthetic_heap(tmp_path / "off", dip=0.2, base_particles=150, dip_shape="gaussian",
                          dip_width=0.1, dip_offset=0.1)
    m = measure(read_run(path), 12)
    s = summary(m)
    radius = read_run(path).meta["synthetic"]["half_width_m"]
    assert s["source_x_m"] == pytest.approx(0.1 * radius)
    about_centre, about_source = s["fold_axes"]["centre"], s["fold_axes"]["source"]
    # folded about x_c both halves smear the dip; about its own axis it reads as if centred
    assert 1.0 - about_source["p0_over_max_bins"] > 1.0 - about_centre["p0_over_max_bins"] + 0.02
    assert about_source["centre_over_next"] < about_centre["centre_over_next"] - 0.02
    assert json.loads(json.dumps(s))["fold_axes"]["source"]["x_m"] == pytest.approx(0.1 * radius)


def test_a_study_carries_the_axes_and_each_rows_detection_limit(tmp_path):
    from postprocess.study import Study, format_fold_axes_table
    from postprocess.compare import format_table
    runs = [read_run(synthetic_heap(tmp_path / f"s{k}", dip=0.1 + 0.05 * k, base_particles=60, seed=k))
            for k in range(1, 4)]
    study = Study(min_per_bin=4).compute(runs)
    for c in ("centre_x_m", "source_x_m", "apex_x_m", "p0_over_max_bins_source", "p0_over_max_fit_apex", "centre_next_centre"):
        assert study.per_run[c].notna().all(), c
    md = format_table(study.table)
    assert "dip depths excluded at 95 %" in md.splitlines()[0] and "> " in md.splitlines()[2]
    assert "| apex |" in format_fold_axes_table(study.axes)
    study.write(tmp_path / "study")
    assert (tmp_path / "study" / "fold_axes.csv").is_file()


def test_synthetic_refuses_a_dip_it_cannot_make(tmp_path, capsys):
    from postprocess.cli import main
    assert main(["synthetic", str(tmp_path / "x"), "--dip-shape", "gaussian", "--dip-width", "2"]) == 2
    err = capsys.readouterr().err.strip()
    assert "dip width must lie in (0, 1]" in err and "\n" not in err
    assert not (tmp_path / "x").exists()
