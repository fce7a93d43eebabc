"""A small wedge heap built by the reference solver, end to end (integration tier: ~1 minute)."""
import filecmp
import json
import subprocess
import sys

import numpy as np
import pytest

from heapcore.contract import read_run
from postprocess.summary import measure
from tests.engines import skip_unless_two_idle_cores

def wedge(n, settle_max_time):
    """Flags of a small wedge heap: from 10 cm at 1 m/s (from the paper's 40 cm they scatter)."""
    return ["--protocol", "wedge", "--particles", "4x4-5.5", "--n", n, "--seed", "3",
            "--drop-height", "0.1", "--release-speed", "1.0", "--release-rate", "100",
            "--force-point", "centroid", "--settle-max-time", settle_max_time, "--quiet"]


HEAP = wedge(150, 2)  # a heap, not a carpet


def refsolver(*args):
    return subprocess.run([sys.executable, "-m", "refsolver", "run", *map(str, args)],
                          capture_output=True, text=True, timeout=900)


# one thread against two on a smaller heap (80 particles: seconds on an idle machine); beside other
# work two threads run many times slower than one (docs/performance.md), so then it skips
PAIR = [*wedge(80, 0.5), "--integrator", "leapfrog"]  # leapfrog: half the steps, a quarter of the evaluations


def _build(args, out):
    r = refsolver(*args, "--out", out)
    assert r.returncode == 0, r.stderr[-3000:]
    return out


@pytest.fixture(scope="module")
def heaps(tmp_path_factory):
    """The 150-particle heap on one thread, as heaps[1]."""
    return {1: _build([*HEAP, "--threads", 1], tmp_path_factory.mktemp("heap") / "t1")}


@pytest.fixture(scope="module")
def leapfrog_heap(tmp_path_factory):
    """The same heap built by leapfrog at the paper's rule (a quarter of Gear's force evaluations),
    with a snapshot every 0.2 s of its growth."""
    return _build([*HEAP, "--threads", 1, "--integrator", "leapfrog", "--snapshot-every", 0.2],
                  tmp_path_factory.mktemp("heap") / "lf")


@pytest.fixture(scope="module")
def thread_pair(tmp_path_factory):
    skip_unless_two_idle_cores()
    d = tmp_path_factory.mktemp("pair")
    return {t: _build([*PAIR, "--threads", t], d / f"t{t}") for t in (1, 2)}


@pytest.mark.parametrize("integrator", ["gear", "leapfrog"])
def test_heap_settles_and_its_base_carries_its_weight(heaps, leapfrog_heap, integrator):
    run = read_run(heaps[1] if integrator == "gear" else leapfrog_heap)
    assert run.status == "complete"
    assert run.meta["config"]["integrator"] == integrator and integrator in run.meta["integrator"].lower()
    assert run.meta["settle"]["reached"]
    assert len(run.particles["id"]) == 150
    m = measure(run, min_per_bin=3)
    assert abs(m.balance.ratio - 1.0) < 0.005
    assert 10.0 < m.repose.mean_deg < 40.0  # a heap with flanks, not a carpet


@pytest.mark.two_threads
def test_two_threads_give_the_same_files_as_one(thread_pair):
    for name in ("particles.csv", "shapes.csv", "base_contacts.csv", "contacts.csv"):
        assert filecmp.cmp(thread_pair[1] / name, thread_pair[2] / name, shallow=False), name
    a, b = (json.loads((thread_pair[k] / "run.json").read_text()) for k in (1, 2))
    assert a["steps"] == b["steps"] and a["events"] == b["events"]
    assert a["counts"]["particles"] == 80 and a["counts"]["contacts"] > 40
    assert (a["performance"]["threads"], b["performance"]["threads"]) == (1, 2)


def test_contacts_obey_coulomb_and_never_pull(heaps):
    c = read_run(heaps[1]).contacts
    assert len(c["fn"]) > 100
    assert np.all(c["fn"] >= 0.0)
    assert np.all(np.abs(c["ft"]) <= 0.6 * c["fn"] * (1 + 1e-9))
    assert np.allclose(np.hypot(c["nx"], c["ny"]), 1.0)


@pytest.mark.parametrize("args, message", [
    (["--dt", "1e-3"], "exceeds the stability rule"),
    (["--particles", "4by5"], "particle spec"),
    (["--protocol", "pile"], "protocol 'pile'"),
    (["--mu", "-1"], "mu = -1.0"),
    (["--n", "0"], "n = 0"),
])
def test_bad_input_is_refused_before_anything_is_written(tmp_path, args, message):
    out = tmp_path / "run"
    r = refsolver("--n", "10", "--out", out, *args)
    assert r.returncode == 2
    assert message in r.stderr and "Traceback" not in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1
    assert not out.exists()


def test_an_existing_run_is_not_overwritten(heaps):
    before = (heaps[1] / "particles.csv").read_bytes()
    r = refsolver("--n", "10", "--out", heaps[1])
    assert r.returncode == 2 and "refusing to overwrite" in r.stderr
    assert (heaps[1] / "particles.csv").read_bytes() == before


def test_snapshots_follow_the_heap_as_it_grows(leapfrog_heap):
    """Every 0.2 s a snapshot of the particles in play; the last one, taken in the settling, is
    the heap that was then measured, and the growth history measures each like the final heap."""
    from heapcore.contract import read_snapshots
    from postprocess.growth import GrowthHistory
    run = read_run(leapfrog_heap)
    snaps = read_snapshots(leapfrog_heap)
    times = np.array([t for t, _ in snaps])
    n = np.array([len(tab["id"]) for _, tab in snaps])
    assert len(snaps) >= 8 and np.all(np.diff(times) > 0.19) and np.all(np.diff(n) >= 0)
    assert n[0] < n[-1] == len(run.particles["id"])
    last = snaps[-1][1]
    moved = np.hypot(last["x"] - run.particles["x"], last["y"] - run.particles["y"])
    assert np.max(moved) < 2e-3  # the settling's last 0.2 s or less: at rest to within a corner
    g = GrowthHistory().compute(run)
    assert g.available and len(g.table["time_s"]) == len(snaps)
    h = g.table["height_m"]
    assert h[-1] == pytest.approx(measure(run, fewer_if_needed=True).surface.height, rel=0.05)
    assert np.all(g.table["n_in_heap"] <= n) and g.table["n_in_heap"][-1] == n[-1]  # the stream left out
    assert h[np.isfinite(h)][0] < 0.6 * h[-1]  # it grew
    assert np.isfinite(g.table["mean_deg"][-1])
    # the base's forces at rest carry the heap's weight, as the final averaged ones do
    weight = float(np.sum(run.particles["mass"])) * 9.81
    assert np.sum(last["base_fn"]) == pytest.approx(weight, rel=0.02)
    assert np.all(np.isnan(last["base_x"]) == (last["base_fn"] == 0.0))
    final = measure(run, fewer_if_needed=True)
    assert 0.0 < g.table["p0_over_max_fit"][-1] <= 1.0
    assert g.table["p0_over_max_bins"][-1] == pytest.approx(final.profile.p0_over_max_bins, abs=0.15)


def test_a_study_of_runs_with_snapshots_writes_their_growth(leapfrog_heap, tmp_path):
    import pandas as pd
    r = subprocess.run([sys.executable, "-m", "postprocess", "study", str(leapfrog_heap), "--min-per-bin", "4",
                        "--out", str(tmp_path / "study")], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr[-2000:]
    growth = pd.read_csv(tmp_path / "study" / "growth.csv")
    runs = pd.read_csv(tmp_path / "study" / "runs.csv")
    assert len(growth) >= 8 and (tmp_path / "study" / "growth.png").is_file()
    assert growth["time_s"].is_monotonic_increasing and growth["n_in_heap"].iloc[-1] == 150
    assert 0.0 < runs["S_0.2"].iloc[0] < 3.0 and runs["gamma_n"].iloc[0] == 0.5


def test_a_source_that_rises_with_the_heap_drops_every_particle_from_the_same_gap(tmp_path):
    """--source-gap: each particle is created source_gap above the highest point of the particles
    that have hit something, so its first strike comes after a fall of about that gap, while the
    heap grows (the snapshots follow each particle from its creation)."""
    from heapcore.contract import read_run, read_snapshots
    out = _build(["--protocol", "wedge", "--particles", "4x5", "--n", 40, "--seed", 3, "--integrator", "leapfrog",
                  "--threads", 1, "--source-gap", 0.03, "--release-rate", 50, "--release-speed", 0.5,
                  "--settle-max-time", 0.5, "--snapshot-every", 0.01], tmp_path / "rise")
    run = read_run(out)
    assert run.meta["status"] == "complete" and run.meta["release"]["source_gap_m"] == 0.03
    first_y = {}
    for _, tab in read_snapshots(out):  # the first sight of each particle: falling, just created
        for i, y, vx in zip(tab["id"], tab["y"], tab["vx"]):
            if int(i) not in first_y and vx == 0.0:
                first_y[int(i)] = float(y)
    ys = np.array([first_y[i] for i in sorted(first_y)])
    assert len(ys) >= 30 and ys[-1] > ys[0] + 0.01  # the source rose with the heap
    assert np.max(ys) < 0.03 + float(np.max(run.particles["y"])) + 0.02  # never far above it


def test_a_study_written_again_keeps_the_growth_of_the_heaps_it_carries(leapfrog_heap, tmp_path):
    """growth.csv is a study's file like runs.csv: a heap whose run directory is gone keeps its
    history when the study is written again from the runs at hand (it was dropped before)."""
    import json
    import shutil
    import pandas as pd
    other = tmp_path / "other-seed"
    shutil.copytree(leapfrog_heap, other)
    meta = json.loads((other / "run.json").read_text())
    meta["particles"]["seed"] = 99  # another heap of the same configuration
    (other / "run.json").write_text(json.dumps(meta))

    def study(*runs):
        r = subprocess.run([sys.executable, "-m", "postprocess", "study", *map(str, runs), "--min-per-bin", "4",
                            "--out", str(tmp_path / "study")], capture_output=True, text=True, timeout=300)
        assert r.returncode == 0, r.stderr[-2000:]
        return pd.read_csv(tmp_path / "study" / "growth.csv")

    both = study(leapfrog_heap, other)
    assert set(both["run"]) == {str(leapfrog_heap), str(other)}
    again = study(other)  # leapfrog_heap's directory "gone": carried
    assert set(again["run"]) == {str(leapfrog_heap), str(other)} and len(again) == len(both)
