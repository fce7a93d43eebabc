"""The same heap kinds in two engines (postprocess.engine_contrast): means, differences in
standard errors, and the contrast command on written studies."""
import numpy as np
import pandas as pd
import pytest

from heapcore.errors import AnalysisError
from postprocess import cli
from postprocess.engine_contrast import EngineContrast


def _heaps(engine, angles, protocol="wedge", spec="4x5", n=2600, centre=(0.8, 0.8)):
    runs = pd.DataFrame({"configuration": f"{engine} {protocol} {spec}", "run": [f"{engine}/{spec}/{k}" for k in
                         range(len(angles))], "engine": engine, "protocol": protocol, "spec": spec,
                         "n_particles": n, "angle_deg": angles, "height_m": 0.1, "p0_over_max_bins": 1.0,
                         "p0_over_max_fit": 1.0})
    profiles = pd.concat([pd.DataFrame({"run": run, "x_over_R": [0.1, 0.3, 0.5], "p_norm": [*centre, 0.5]})
                          for run in runs["run"]])
    return runs, profiles


def _both(*parts):
    return (pd.concat([p[0] for p in parts], ignore_index=True), pd.concat([p[1] for p in parts], ignore_index=True))


def test_the_difference_is_read_in_standard_errors_of_both_engines():
    runs, prof = _both(_heaps("refsolver", [24.0, 25.0, 26.0]), _heaps("yade", [27.0, 28.0]))
    t = EngineContrast().compute(runs, prof).table.set_index("engine")
    assert t.loc["refsolver", "angle_deg"] == pytest.approx(25.0) and t.loc["yade", "runs"] == 2
    se = np.hypot(1.0 / np.sqrt(3), 0.5)  # the standard errors of 24, 25, 26 and of 27, 28
    assert t.loc["yade", "angle_deg_diff"] == pytest.approx(2.5)
    assert t.loc["yade", "angle_deg_in_se"] == pytest.approx(2.5 / se)
    assert t.loc["yade", "centre_over_next"] == pytest.approx(1.0)  # from the profiles: 0.8 / 0.8


def test_a_single_heap_gets_the_reference_engines_scatter():
    runs, prof = _both(_heaps("refsolver", [24.0, 25.0, 26.0]), _heaps("yade", [28.0]))
    yade = EngineContrast().compute(runs, prof).table.set_index("engine").loc["yade"]
    assert yade["angle_deg_diff_se"] == pytest.approx(np.hypot(1.0, 1.0 / np.sqrt(3)))


def test_only_kinds_that_two_engines_built_are_compared_wedges_first():
    runs, prof = _both(_heaps("refsolver", [24.0, 25.0]), _heaps("yade", [25.0, 26.0]),
                       _heaps("refsolver", [23.0, 24.0], protocol="layered", spec="4x4-5.5", n=3400),
                       _heaps("yade", [25.0, 26.0], protocol="layered", spec="4x4-5.5", n=3400),
                       _heaps("refsolver", [28.0, 29.0], spec="2-5.5x2-5.5", n=2000))
    c = EngineContrast().compute(runs, prof)
    assert c.kinds == ["wedge 4x5, 2600", "layered 4x4-5.5, 3400"]
    assert set(c.table["kind"]) == set(c.kinds)


def _write_study(path, runs, prof):
    path.mkdir()
    runs.to_csv(path / "runs.csv", index=False)
    prof.to_csv(path / "profiles.csv", index=False)
    ens = prof.merge(runs[["run", "configuration"]]).groupby(["configuration", "x_over_R"], as_index=False)["p_norm"]
    ens = ens.mean().rename(columns={"p_norm": "p_norm_mean"}).assign(p_norm_se=0.01, seeds=2, protocol="wedge")
    ens.to_csv(path / "ensemble.csv", index=False)
    pd.DataFrame({"configuration": []}).to_csv(path / "table.csv", index=False)


def test_the_contrast_command_writes_its_files_and_fills_the_doc(tmp_path, capsys):
    _write_study(tmp_path / "a", *_heaps("refsolver", [24.0, 25.0]))
    _write_study(tmp_path / "b", *_heaps("yade", [27.0, 28.0], centre=(0.6, 0.8)))
    doc = tmp_path / "results.md"
    doc.write_text("text\n<!-- contrast:engines:start -->\nold\n<!-- contrast:engines:end -->\nmore\n")
    assert cli.main(["contrast", str(tmp_path / "a"), str(tmp_path / "b"), "--out", str(tmp_path / "engines"),
                     "--doc", str(doc)]) == 0
    assert "| | yade - refsolver (in se) | | 3.00 (+4.2) |" in (tmp_path / "engines" / "contrast.md").read_text()
    assert (tmp_path / "engines" / "contrast.png").stat().st_size > 10_000
    body = doc.read_text()
    assert "old" not in body and "| wedge 4x5, 2600 | yade | 2 | 27.50 ± 0.50 |" in body and body.endswith("more\n")


def test_studies_without_a_shared_kind_are_refused_in_one_line(tmp_path, capsys):
    _write_study(tmp_path / "a", *_heaps("refsolver", [24.0, 25.0]))
    _write_study(tmp_path / "b", *_heaps("yade", [27.0, 28.0], spec="3x5"))
    assert cli.main(["contrast", str(tmp_path / "a"), str(tmp_path / "b"), "--out", str(tmp_path / "o")]) == 1
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "no heap kind (protocol, particles, count) built by refsolver and another" in err
    assert cli.main(["contrast", str(tmp_path / "nothing"), "--out", str(tmp_path / "o")]) == 2
    assert not (tmp_path / "o").exists()


def test_two_parameter_sets_of_one_kind_in_one_engine_are_refused():
    corner = _heaps("refsolver", [26.0, 27.0])
    corner[0]["configuration"] = "refsolver wedge 4x5, gamma_n 4"
    runs, prof = _both(_heaps("refsolver", [24.0, 25.0]), corner, _heaps("yade", [25.0, 26.0]))
    with pytest.raises(AnalysisError, match="refsolver has 2 configurations of wedge 4x5, 2600"):
        EngineContrast().compute(runs, prof)
