"""tools/centroid_test.py: the pre-registered reading of issue 33's centroid test."""
import csv
import importlib.util
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
spec = importlib.util.spec_from_file_location("centroid_test", ROOT / "tools" / "centroid_test.py")
centroid_test = importlib.util.module_from_spec(spec)
spec.loader.exec_module(centroid_test)


def test_the_rule_says_stands_falls_or_outside():
    chord = [1.05, 1.10, 1.00, 1.12, 1.08, 1.03, 1.11, 1.06, 1.09, 1.07]
    assert centroid_test.verdict([0.85, 0.90, 0.88, 0.92, 0.86], chord)["verdict"] == "stands"
    assert centroid_test.verdict([1.00, 1.10, 1.05, 1.12, 0.98], chord)["verdict"] == "falls"
    # far above the chord: the rule names no outcome for it
    assert centroid_test.verdict([1.30, 1.35, 1.28, 1.33, 1.31], chord)["verdict"] == "outside the rule"
    # below the chord by more than 2 se but not below 1: the lead does not stand
    above_one = centroid_test.verdict([1.01, 1.02, 1.015, 1.012, 1.018], [1.3, 1.35, 1.32, 1.29, 1.33])
    assert above_one["z"] < -2 and above_one["verdict"] == "outside the rule"


def test_the_standard_error_is_the_sample_one():
    m, se = centroid_test.mean_se([1.0, 2.0, 3.0])
    assert m == pytest.approx(2.0) and se == pytest.approx(1.0 / 3 ** 0.5)


def test_the_chord_reference_is_the_committed_studys_by_kind():
    """The chord's heaps picked from runs.csv give the committed centre.csv, kind by kind."""
    chord = ROOT / "docs" / "data" / "author-law"
    with open(chord / "centre.csv", newline="") as f:
        rows = {r["configuration"]: r for r in csv.DictReader(f)}
    for kind in centroid_test.KINDS:
        values = centroid_test.centre_over_next(chord / "runs.csv", centroid_test.CHORD_LAW, (kind,))
        row = rows[f"refsolver wedge {kind}, law {centroid_test.CHORD_LAW}"]
        assert len(values) == int(row["runs"]) == 5
        m, se = centroid_test.mean_se(values)
        assert m == pytest.approx(float(row["centre_over_next"]), rel=1e-12)
        assert se == pytest.approx(float(row["centre_over_next_se"]), rel=1e-12)


def test_only_seeds_four_to_eight_count(tmp_path):
    fields = ["protocol", "law", "spec", "seed", "centre_next_centre"]
    with open(tmp_path / "runs.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(fields)
        for seed in range(1, 9):
            w.writerow(["wedge", centroid_test.CENTROID_LAW, "4x4-5.5", seed, 0.5 if seed < 4 else 1.0])
        w.writerow(["layered", centroid_test.CENTROID_LAW, "4x4-5.5", 5, 9.0])
    values = centroid_test.centre_over_next(tmp_path / "runs.csv", centroid_test.CENTROID_LAW,
                                            seeds=centroid_test.TEST_SEEDS)
    assert values == [1.0] * 5


def test_a_missing_table_is_one_line(tmp_path, capsys):
    assert centroid_test.main(["--parts", str(tmp_path)]) == 2
    assert capsys.readouterr().err.count("\n") == 1
