"""A study of many runs (issue 8): grouped by configuration, profiles averaged over seeds with
their standard error, small result files from which the figures are redrawn. Unit tier, on
synthetic heaps whose dip is known."""
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from heapcore.contract import read_run
from postprocess.study import Study, read_study
from postprocess.synthetic import synthetic_heap

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    d = tmp_path_factory.mktemp("study")
    for seed in (1, 2, 3):  # two configurations of three seeds: a dip of 0.3 and none
        synthetic_heap(d / f"dip/seed-{seed}", dip=0.3, seed=seed, base_particles=120)
        synthetic_heap(d / f"flat/seed-{seed}", dip=0.0, seed=seed, base_particles=120, spec="4x4-5.5")
    stopped = synthetic_heap(d / "stopped", dip=0.3, seed=9, base_particles=120)
    meta = json.loads((stopped / "run.json").read_text())
    meta.update(status="interrupted", status_reason="SIGTERM at step 10")
    (stopped / "run.json").write_text(json.dumps(meta))
    return d


def test_profiles_average_over_seeds_and_keep_the_dip(runs):
    study = Study(min_per_bin=6).compute([read_run(p.parent) for p in sorted(runs.rglob("run.json"))])
    assert len(study.measurements) == 6 and [p for p, _, _ in study.left_out] == [str(runs / "stopped")]
    assert sorted(study.per_run.groupby("configuration")["seed"].apply(list).map(sorted).tolist()) == [[1, 2, 3]] * 2
    by_dip = {}
    for label, g in study.ensemble.groupby("configuration"):
        centre, peak = g["p_norm_mean"].iloc[0], g["p_norm_mean"].max()
        by_dip[label] = 1.0 - centre / peak
        assert (g["seeds"] == 3).all() and np.isfinite(g["p_norm_se"]).all()
    assert sorted(by_dip.values()) == pytest.approx([0.0, 0.3], abs=0.08)


def test_the_study_is_written_and_its_figure_redrawn_from_the_files_alone(runs, tmp_path):
    out, img, doc = tmp_path / "data", tmp_path / "img", tmp_path / "results.md"
    doc.write_text("# Results\n<!-- study:data:start -->\nold\n<!-- study:data:end -->\nkept\n"
                   "<!-- centre:data:start -->\n<!-- centre:data:end -->\n")
    r = subprocess.run([sys.executable, "-m", "postprocess", "study", str(runs), "--out", str(out),
                        "--img", str(img), "--min-per-bin", "6", "--doc", str(doc)], cwd=ROOT,
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr[-2000:]
    text = doc.read_text()
    assert "old" not in text and "kept\n" in text and text.count("| synthetic") == 4  # the table, the centre's
    assert "6 complete runs; left out (not complete): " in text
    assert "leaving out" in r.stderr and "stopped" in r.stderr
    files = read_study(out)
    assert len(files["runs"]) == 6 and set(files["ensemble"]["seeds"]) == {3}
    assert "interrupted (SIGTERM at step 10)" in (out / "PROVENANCE.md").read_text()
    assert (out / "triangle.csv").read_text().startswith("configuration,runs,fill,")  # no paper heap: no rows
    assert len(list(img.glob("heap-*.png"))) == 2
    centre = pd.read_csv(out / "centre.csv").set_index("configuration")["centre_over_next"]
    assert len(centre) == 2  # the dip of 0.3 (4x5) lowers the centre below the flat heap's (4x4-5.5)
    assert centre["synthetic wedge 4x5"] < 1 and centre["synthetic wedge 4x5"] < centre["synthetic wedge 4x4-5.5"]
    (img / "profiles.png").unlink()
    r = subprocess.run([sys.executable, "-m", "postprocess", "study", "--out", str(out), "--img", str(img),
                        "--from-data"], cwd=ROOT, capture_output=True, text=True)
    assert r.returncode == 0 and (img / "profiles.png").stat().st_size > 10000, r.stderr[-2000:]


def test_configuration_ignores_seed_and_layer_widths_but_not_the_layer_rule_its_slope_or_time_step(tmp_path):
    from postprocess.compare import configuration
    metas = [json.loads((synthetic_heap(tmp_path / f"s{k}", base_particles=40, seed=k) / "run.json").read_text())
             for k in (1, 2)]
    for k, m in enumerate(metas):  # a layered run's layers follow from the particles drawn
        m["release"]["layers"] = {"rule": "W_k = W_0 - 2 k h / tan(layer_angle)", "W_0_m": 0.3 + 0.01 * k,
                                  "n_layers": 20 + k}
        m["dt_rule"] = {"fraction_of_paper_rule": 0.5}
    assert configuration(metas[0])[1] == configuration(metas[1])[1]
    other_rule = {**metas[1]["release"]["layers"], "rule": "another"}
    assert configuration(metas[0])[1] != configuration({**metas[1], "release": {**metas[1]["release"],
                                                                               "layers": other_rule}})[1]
    # the rule's slope: the default 45 degrees as if unrecorded (heaps measured before it was),
    # another slope a configuration of its own, named in the label
    def at(angle, m=metas[1]):
        return configuration({**m, "release": {**m["release"], "layers": {**m["release"]["layers"],
                                                                        "layer_angle_deg": angle}}})
    assert at(45.0) == configuration(metas[0])
    assert at(32.0)[1] != at(45.0)[1] != at(40.0)[1] != at(32.0)[1]
    assert at(32.0)[0] == configuration(metas[0])[0] + ", layers at 32 deg"
    metas[1]["dt_rule"] = {"fraction_of_paper_rule": 1.0}
    assert configuration(metas[0])[1] != configuration(metas[1])[1]
    metas[1]["dt_rule"] = {"formula": "0.1 pi sqrt(m_min / Y)"}  # written before refsolver 0.2
    assert configuration(metas[1])[1] == configuration({**metas[1], "dt_rule": {"fraction_of_paper_rule": 1.0}})[1]


def test_a_study_carries_the_heaps_whose_run_directories_are_gone(runs, tmp_path):
    """A run directory lives on one machine; the study's files are committed. Rewriting the study
    from the runs at hand keeps the heaps measured before, replaces a heap measured again, refuses
    other measurement parameters, and drops the earlier heaps only when asked (--fresh)."""
    out = tmp_path / "data"

    def study(*args):
        return subprocess.run([sys.executable, "-m", "postprocess", "study", *map(str, args), "--out", str(out),
                               "--img", str(tmp_path / "img")], cwd=ROOT, capture_output=True, text=True)

    assert study(runs, "--min-per-bin", "6").returncode == 0
    before = read_study(out)
    r = study(runs / "dip" / "seed-1", "--min-per-bin", "6")  # the other five heaps are "gone"
    assert r.returncode == 0 and "carrying 5 heaps" in r.stderr, r.stderr[-2000:]
    after = read_study(out)
    assert len(after["runs"]) == 6 and len(after["profiles"]) == len(before["profiles"])
    cols = ["angle_deg", "p0_over_max_bins", "p0_over_max_fit", "mass_balance", "runs"]
    assert np.allclose(after["table"][cols].to_numpy(float), before["table"][cols].to_numpy(float))
    assert np.allclose(after["ensemble"]["p_norm_mean"], before["ensemble"]["p_norm_mean"])
    assert json.loads((out / "study.json").read_text())["measured_here"] == [str(runs / "dip" / "seed-1")]
    r = study(runs / "dip" / "seed-1", "--min-per-bin", "4")
    assert r.returncode != 0 and "measured with min_per_bin 6" in r.stderr.strip().splitlines()[-1]
    assert len(read_study(out)["runs"]) == 6  # nothing written
    assert study(runs / "dip" / "seed-1", "--min-per-bin", "6", "--fresh").returncode == 0
    assert len(read_study(out)["runs"]) == 1


def test_every_seed_counts_at_every_point_it_reaches():
    """Two seeds whose bins fall at different x/R: the ensemble interpolates each, so both count
    at every common point (no zigzag of alternating subsets), the innermost bin is held to the
    centre, and a run's wide outermost bin is not bridged."""
    from postprocess.study import ensemble_profiles
    import pandas as pd
    a = {"x": [0.08, 0.26, 0.44, 0.62], "p": [0.8, 0.9, 0.7, 0.5]}
    b = {"x": [0.10, 0.30, 0.50, 0.70, 1.40], "p": [0.6, 0.7, 0.5, 0.3, 0.05]}
    rows = [{"configuration": "c", "seed": s, "x_over_R": x, "p_norm": p}
            for s, r in ((1, a), (2, b)) for x, p in zip(r["x"], r["p"])]
    e = ensemble_profiles(pd.DataFrame(rows), np.round(np.arange(0.0, 1.201, 0.05), 4)).set_index("x_over_R")
    assert e.loc[0.0, "p_norm_mean"] == pytest.approx((0.8 + 0.6) / 2) and e.loc[0.0, "seeds"] == 2
    assert (e.loc[0.0:0.6, "seeds"] == 2).all()
    at_02 = (0.8 + 0.1 * (0.2 - 0.08) / 0.18, 0.6 + 0.1 * (0.2 - 0.1) / 0.2)  # each seed, linearly
    assert e.loc[0.2, "p_norm_mean"] == pytest.approx(np.mean(at_02))
    assert e.loc[0.2, "p_norm_se"] == pytest.approx(np.std(at_02, ddof=1) / np.sqrt(2))
    assert e.loc[0.65:0.7, "seeds"].tolist() == [1, 1] and 0.75 not in e.index  # 0.70 -> 1.40 not bridged


def test_refsolvers_leapfrog_is_a_configuration_of_its_own_and_gear_keeps_its_old_key(tmp_path):
    from postprocess.compare import configuration
    meta = json.loads((synthetic_heap(tmp_path / "s", base_particles=40, seed=1) / "run.json").read_text())
    meta = {**meta, "engine": "refsolver", "dt_rule": {"fraction_of_paper_rule": 1.0}}
    old = configuration(meta)  # written before refsolver 0.3: no integrator in its config
    gear = configuration({**meta, "config": {**meta.get("config", {}), "integrator": "gear"}})
    leapfrog = configuration({**meta, "config": {**meta.get("config", {}), "integrator": "leapfrog"}})
    assert gear == old
    assert leapfrog[1] != gear[1] and leapfrog[0] == gear[0] + ", leapfrog"
    half = {**meta, "dt_rule": {"fraction_of_paper_rule": 0.5},
            "config": {**meta.get("config", {}), "integrator": "leapfrog", "dt_fraction": 0.5}}
    assert configuration(half)[0] == leapfrog[0] + ", dt 0.5 x the paper's rule" and configuration(half)[1] != leapfrog[1]
    yade = {**meta, "engine": "yade", "config": {**meta.get("config", {}), "integrator": "leapfrog"}}
    assert configuration(yade) == configuration({**yade, "config": {}})  # YADE has no choice to record


def test_yades_polygon2d_heaps_are_a_configuration_of_their_own_and_cgal_keeps_its_old_key(tmp_path):
    from postprocess.compare import configuration
    meta = json.loads((synthetic_heap(tmp_path / "s", base_particles=40, seed=1) / "run.json").read_text())
    old = {**meta, "engine": "yade", "yade": {"prism_thickness_m": 0.005}}  # before the choice: cgal
    cgal = {**old, "yade": {**old["yade"], "contact": "cgal"}}
    polygon2d = {**old, "yade": {**old["yade"], "contact": "polygon2d"}}
    assert configuration(cgal) == configuration(old)
    assert configuration(polygon2d)[1] != configuration(cgal)[1]
    assert configuration(polygon2d)[0] == configuration(cgal)[0] + ", polygon2d"


def test_configurations_that_share_a_label_are_named_by_the_parameters_they_change():
    import pandas as pd
    from postprocess.compare import label_configurations
    rows = [("a", 0.40, 0.5), ("a", 0.40, 0.5), ("b", 0.15, 0.5), ("c", 0.40, 2.0), ("d", 0.40, 0.5)]
    per_run = pd.DataFrame([{"label": "refsolver wedge 4x5", "key": k, "drop_height_m": h, "gamma_n": g,
                             "mu": 0.6, "Y_N_m": 1e7, "release_rate_per_s": 200.0, "release_speed_m_s": 0.2,
                             "mu_base": float("nan")} for k, h, g in rows])
    labels = dict(zip(per_run["key"], label_configurations(per_run)["label"]))
    assert labels["b"] == "refsolver wedge 4x5, drop 0.15 m"
    assert labels["c"] == "refsolver wedge 4x5, gamma_n 2"
    # a and d differ in nothing listed (say, the force point): their keys tell them apart
    assert labels["a"] == "refsolver wedge 4x5 #a" and labels["d"] == "refsolver wedge 4x5 #d"


def test_a_study_written_under_the_old_dip_names_is_read_and_rewritten_under_one_name(runs, tmp_path):
    """Issue 38: p0_over_max (1 = no dip) and dip_depth (1 - p0_over_max) are the only names a
    study writes; a committed study under the old ones (dip_bins, dip_fit, dip_excluded_95,
    dip_of_mean, also with a suffix) still reads, and its heaps carry into the new one."""
    from postprocess.study import OLD_COLUMN_NAMES
    out = tmp_path / "data"

    def study(*args):
        return subprocess.run([sys.executable, "-m", "postprocess", "study", *map(str, args), "--out", str(out),
                               "--img", str(tmp_path / "img")], cwd=ROOT, capture_output=True, text=True)

    assert study(runs, "--min-per-bin", "6").returncode == 0
    today = {f.name: f.read_text() for f in out.glob("*.csv")}
    for name, text in today.items():  # back to the old names, as the studies of before wrote them
        head, _, rest = text.partition("\n")
        for new_prefix, old in ((n, o) for o, n in OLD_COLUMN_NAMES.items()):
            head = ",".join(old + c[len(new_prefix):] if c.startswith(new_prefix) else c for c in head.split(","))
        (out / name).write_text(head + "\n" + rest)
    assert "dip_bins" in (out / "runs.csv").read_text().partition("\n")[0]
    old = read_study(out)
    assert {"p0_over_max_bins", "p0_over_max_fit", "p0_over_max_bins_centre"} <= set(old["runs"].columns)
    assert "dip_depth_excluded_95" in old["table"] and "dip_bins_se" not in old["table"]
    r = study(runs / "dip" / "seed-1", "--min-per-bin", "6")  # five heaps carried from the old-named files
    assert r.returncode == 0 and "carrying 5 heaps" in r.stderr, r.stderr[-2000:]
    for name in ("runs.csv", "table.csv", "dip_bound.csv", "fold_axes.csv"):
        header = (out / name).read_text().partition("\n")[0].split(",")
        assert not [c for c in header if any(c == o or c.startswith(o + "_") for o in OLD_COLUMN_NAMES)], name
        assert (out / name).read_text() == today[name], f"{name} changed beyond its header"
    provenance = (out / "PROVENANCE.md").read_text()  # the first write's line is kept, not overwritten
    assert provenance.count("Written ") == 2 and "## Earlier writes\n- Written " in provenance


def test_a_failed_heap_stays_on_record_when_the_study_is_written_again(runs, tmp_path):
    """A heap that failed (the law could not release it) is a result: rewriting the study from
    the runs at hand, without its directory, keeps it among the left out (study.json's
    "failed", PROVENANCE.md); one that was only interrupted is not carried."""
    out = tmp_path / "data"
    failed = synthetic_heap(tmp_path / "failed", dip=0.3, seed=7, base_particles=120)
    meta = json.loads((failed / "run.json").read_text())
    meta.update(status="failed", status_reason="particle 52 would be created touching particle 51")
    (failed / "run.json").write_text(json.dumps(meta))

    def study(*args):
        r = subprocess.run([sys.executable, "-m", "postprocess", "study", *map(str, args), "--out", str(out),
                            "--img", str(tmp_path / "img"), "--min-per-bin", "6"], cwd=ROOT, capture_output=True,
                           text=True)
        assert r.returncode == 0, r.stderr[-2000:]
        return json.loads((out / "study.json").read_text())

    first = study(runs, failed)  # runs holds an interrupted heap too ("stopped")
    assert [f[:2] for f in first["failed"]] == [[str(failed), "failed"]]
    again = study()  # no run at hand: all carried
    assert again["failed"] == first["failed"] and again["carried"]
    provenance = (out / "PROVENANCE.md").read_text()
    assert f"- {failed}: failed (particle 52" in provenance and str(runs / "stopped") not in provenance
