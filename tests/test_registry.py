"""Measurements that register themselves (postprocess.registry, issue 44): a toy measurement in
one file (tests/toy_measurement.py) and one registration line, seen in summary.json, in profile's
lines and in a study's tables; names that are taken are refused."""
import json
import math

import pytest

from heapcore.contract import read_run
from heapcore.errors import ConfigError
from postprocess.registry import Registered, register, unregister
from postprocess.summary import format_summary, measure, write_results
from postprocess.synthetic import synthetic_heap


@pytest.fixture
def toy():
    from tests.toy_measurement import TOY
    register(TOY)  # the one registration line
    yield TOY
    unregister(TOY.name)


def test_a_registered_measurement_reaches_summary_json_profile_and_a_study(toy, tmp_path):
    from postprocess.study import Study
    runs = [read_run(synthetic_heap(tmp_path / f"seed-{s}", dip=0.0, seed=s, base_particles=120, angle_deg=25 + s))
            for s in (1, 2)]
    m = measure(runs[0])
    write_results(m)
    written = json.loads((runs[0].path / "summary.json").read_text())
    assert written["toy_aspect"]["h_over_R"] == pytest.approx(m.surface.height / m.repose.radius)
    assert math.tan(math.radians(26)) == pytest.approx(written["toy_aspect"]["h_over_R"], rel=0.1)
    assert "toy_aspect     h/R " in format_summary(m)
    study = Study(min_per_bin=4).compute(runs)
    assert list(study.per_run.columns)[-1] == "toy_h_over_R"
    assert study.per_run["toy_h_over_R"].between(0.4, 0.6).all()
    row = study.table.iloc[0]
    assert row["toy_h_over_R"] == pytest.approx(study.per_run["toy_h_over_R"].mean())
    assert row["toy_h_over_R_se"] > 0  # two heaps of different angles
    study.write(tmp_path / "study")
    assert "toy_h_over_R" in (tmp_path / "study" / "runs.csv").read_text().splitlines()[0]
    assert "toy_h_over_R_se" in (tmp_path / "study" / "table.csv").read_text().splitlines()[0]


def test_without_registered_measurements_nothing_is_added(tmp_path):
    from postprocess.study import RUN_COLUMNS, run_columns
    assert run_columns() == RUN_COLUMNS
    m = measure(read_run(synthetic_heap(tmp_path / "r", dip=0.0, base_particles=120)))
    assert m.extra == {}


def test_names_taken_are_refused(toy):
    with pytest.raises(ConfigError, match="summary.json has already"):
        register(Registered(name="height_m", compute=lambda m: 0, summary=lambda r: r))
    with pytest.raises(ConfigError, match="summary.json has already"):
        register(Registered(name="toy_aspect", compute=lambda m: 0, summary=lambda r: r))
    with pytest.raises(ConfigError, match="angle_deg taken"):
        register(Registered(name="other", compute=lambda m: 0, summary=lambda r: r, columns={"angle_deg": float}))
