"""Sweeps (issue 8, item 0): the grid expands as written; a sweep runs its heaps exactly as
`refsolver run` would, skips the complete ones, and a sweep stopped by SIGTERM resumes to the
same files; on a Dask cluster as on local cores. Integration tier (~40 s)."""
import filecmp
import json
import signal
import subprocess
import sys
import time
from pathlib import Path

import re

import pytest

from heapcore.config import ConfigError
from heapcore.ensemble import expand
from tests.engines import requires_liggghts, requires_yade

ROOT = Path(__file__).resolve().parents[1]
SMALL = """
[sweep]
out = "{out}"
seeds = [1, 2]
[base]
protocol = "layered"
particles = "4x4-5.5"
force_point = "centroid"
settle_max_time = {settle}
settle_speed = {speed}
average_time = 0.01
[[config]]
name = "small"
n = {n1}
[[config]]
name = "larger"
n = {n2}
"""
FILES = ("particles.csv", "base_contacts.csv", "contacts.csv")


def _sweep_file(tmp_path, settle=0.1, speed=0.01, n1=6, n2=9):
    f = tmp_path / "sweep.toml"
    f.write_text(SMALL.format(out=tmp_path / "runs", settle=settle, speed=speed, n1=n1, n2=n2))
    return f


def _refsolver(*args, **kw):
    return subprocess.run([sys.executable, "-m", "refsolver", *map(str, args)], cwd=ROOT,
                          capture_output=True, text=True, timeout=600, **kw)


def _status(path):
    return json.loads((path / "run.json").read_text())["status"]


def test_grid_and_seeds_expand_into_named_runs(tmp_path):
    f = tmp_path / "s.toml"
    f.write_text('[sweep]\nout = "r"\nseeds = [3, 4]\n[base]\nn = 50\n[grid]\nmu = [0.3, 0.9]\n'
                 'drop_height = [0.1]\n[[config]]\nname = "a"\nparticles = "4x5"\n'
                 '[[config]]\nname = "b"\nparticles = "2-5.5x2-5.5"\nprotocol = "layered"\n')
    jobs = expand(f)
    assert len(jobs) == 2 * 2 * 1 * 2
    assert [str(j.out) for j in jobs[:2]] == ["r/a-mu-0.3-drop-height-0.1/seed-3", "r/a-mu-0.9-drop-height-0.1/seed-3"]
    last = jobs[-1].cfg
    assert (last.particles, last.protocol, last.mu, last.drop_height, last.n, last.seed) == \
        ("2-5.5x2-5.5", "layered", 0.9, 0.1, 50, 4)
    only_b = expand(f, only=["b"])  # one configuration of the file: `sweep --only b`
    assert [str(j.out) for j in only_b] == [str(j.out) for j in jobs if j.name.startswith("b-")]
    with pytest.raises(ConfigError, match=r"no \[\[config\]\] named 'c' \(there are a, b\)"):
        expand(f, only=["c"])


@pytest.mark.parametrize("text, message", [
    ('seeds = [1]\n[[config]]\nname = "a"\nwobble = 1\n', "config 'a': unknown key(s) wobble"),
    ('seeds = []\n[[config]]\nname = "a"\n', "[sweep] needs seeds"),
    ('seeds = [1]\n', "no [[config]] table"),
    ('seeds = [1]\n[[config]]\nname = "a"\nmu = -1\n', "config 'a': mu = -1 must lie in [0, 10]"),
    ('seeds = [1]\n[grid]\nmu = 0.3\n[[config]]\nname = "a"\n', "[grid] mu must be a non-empty list"),
])
def test_bad_sweep_files_are_one_line_and_run_nothing(tmp_path, text, message):
    f = tmp_path / "s.toml"
    f.write_text(f'[sweep]\nout = "{tmp_path / "r"}"\n' + text)
    with pytest.raises(ConfigError, match="^" + str(f).replace(".", r"\.") + ": .*"):
        expand(f)
    r = _refsolver("sweep", f)
    assert r.returncode == 2 and message in r.stderr and "Traceback" not in r.stderr
    assert not (tmp_path / "r").exists()


def test_a_sweep_runs_each_heap_as_run_would_and_skips_the_complete_ones(tmp_path):
    f = _sweep_file(tmp_path)
    r = _refsolver("sweep", f, "--workers", 2, "--quiet")
    assert r.returncode == 0, r.stderr[-2000:]
    assert "complete 4" in r.stdout
    jobs = expand(f)
    assert all(_status(j.out) == "complete" for j in jobs)
    direct = tmp_path / "direct"
    cfg = jobs[-1].cfg
    r = _refsolver("run", "--protocol", "layered", "--particles", "4x4-5.5", "--force-point", "centroid",
                   "--settle-max-time", 0.1, "--average-time", 0.01, "--n", cfg.n, "--seed", cfg.seed,
                   "--threads", 1, "--quiet", "--out", direct)
    assert r.returncode == 0, r.stderr[-2000:]
    assert all(filecmp.cmp(direct / n, jobs[-1].out / n, shallow=False) for n in FILES)
    stamps = {j.out: (j.out / "run.json").stat().st_mtime_ns for j in jobs}
    r = _refsolver("sweep", f, "--quiet")
    assert r.returncode == 0 and "complete 4" in r.stdout
    assert {j.out: (j.out / "run.json").stat().st_mtime_ns for j in jobs} == stamps  # nothing rerun


@pytest.mark.slow
def test_a_sweep_stopped_by_sigterm_resumes_to_the_same_files(tmp_path):
    f = _sweep_file(tmp_path, settle=1.0, speed=1e-9, n1=30, n2=40)  # ~2 s each, never settled early
    p = subprocess.Popen([sys.executable, "-m", "refsolver", "sweep", str(f), "--workers", "2", "--quiet"],
                         cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    jobs = expand(f)
    while not all((j.out / "run.json").exists() for j in jobs[:2]):  # seed 1 of both is running
        assert p.poll() is None, p.communicate()
        time.sleep(0.05)
    time.sleep(1.0)
    p.send_signal(signal.SIGTERM)
    out, err = p.communicate(timeout=120)
    assert p.returncode == 130, err[-2000:]
    assert "stopped_by SIGTERM" in out
    states = [j.state() for j in jobs]
    assert "interrupted" in states and "complete" not in states[2:], states
    r = _refsolver("sweep", f, "--workers", 2, "--quiet")
    assert r.returncode == 0 and "complete 4" in r.stdout, r.stderr[-2000:]
    reference = tmp_path / "reference"
    cfg = jobs[1].cfg
    r = _refsolver("run", "--protocol", "layered", "--particles", "4x4-5.5", "--force-point", "centroid",
                   "--settle-max-time", 1.0, "--settle-speed", 1e-9, "--average-time", 0.01, "--n", cfg.n,
                   "--seed", cfg.seed,
                   "--threads", 1, "--quiet", "--out", reference)
    assert r.returncode == 0
    assert all(filecmp.cmp(reference / n, jobs[1].out / n, shallow=False) for n in FILES)


@pytest.mark.slow
def test_a_sweep_runs_on_a_dask_cluster(tmp_path):
    distributed = pytest.importorskip("distributed", reason="dask.distributed not installed (pip install distributed)")
    f = _sweep_file(tmp_path)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster:
        r = _refsolver("sweep", f, "--scheduler", cluster.scheduler_address, "--quiet")
    assert r.returncode == 0 and "complete 4" in r.stdout, r.stderr[-2000:]
    assert all(_status(j.out) == "complete" for j in expand(f))


def test_a_directory_that_is_not_a_resumable_run_is_left_alone(tmp_path):
    f = _sweep_file(tmp_path)
    first = expand(f)[0].out
    first.mkdir(parents=True)
    (first / "notes.txt").write_text("mine")
    r = _refsolver("sweep", f, "--quiet")
    assert r.returncode == 1 and "it holds files that are not a resumable run" in r.stderr
    assert (first / "notes.txt").read_text() == "mine" and not (first / "run.json").exists()
    assert "complete 3" in r.stdout and "foreign 1" in r.stdout


def test_a_heap_of_the_committed_study_is_not_built_again(tmp_path):
    """A run directory lives on one machine, the study's runs.csv is committed: a sweep that
    names it (``measured``) counts its heaps as done and builds only the others."""
    f = _sweep_file(tmp_path)
    first = expand(f)[0].out
    study = tmp_path / "runs.csv"
    second = expand(f)[1].out  # measured by a refsolver that built its heaps otherwise: built again
    study.write_text(f"configuration,seed,run,engine,protocol,engine_version\n"
                     f"refsolver layered 4x4-5.5,1,{first},refsolver,layered,\n"
                     f"refsolver layered 4x4-5.5,1,{second},refsolver,layered,0.1.0\n")
    f.write_text(f.read_text().replace("seeds = [1, 2]", f'seeds = [1, 2]\nmeasured = "{study}"'))
    r = _refsolver("sweep", f, "--list")
    assert r.stdout.splitlines()[0].split() == ["measured", str(first)]
    assert [line.split()[0] for line in r.stdout.splitlines()[1:]] == ["new"] * 3
    r = _refsolver("sweep", f, "--workers", 2, "--quiet")
    assert r.returncode == 0 and "measured 1" in r.stdout and "complete 3" in r.stdout, r.stderr[-2000:]
    assert not first.exists()
    study.write_text("configuration,seed\n")
    r = _refsolver("sweep", f, "--list")
    assert r.returncode == 2 and "not a study's runs.csv" in r.stderr and "Traceback" not in r.stderr


def test_a_heap_that_another_process_builds_is_neither_resumed_nor_started_again(tmp_path):
    """Two sweeps over one runs directory: the one that finds a heap held leaves it alone, and a
    resume of a held heap is one error line that writes nothing (heapcore.run_lock)."""
    from heapcore.run_lock import hold, is_held, lock_file
    f = _sweep_file(tmp_path)
    jobs = expand(f)
    held, free = jobs[0].out, jobs[1].out
    held.mkdir(parents=True)
    with hold(held):
        assert is_held(held) and not is_held(free) and lock_file(held).parent == held.parent
        with pytest.raises(ConfigError, match="another process is building this heap"):
            with hold(held):
                pass
        r = _refsolver("resume", held)
        assert r.returncode == 2 and "another process is building this heap" in r.stderr
        assert len(r.stderr.strip().splitlines()) == 1 and list(held.iterdir()) == []
        r = _refsolver("sweep", f, "--workers", 1, "--quiet")
        assert r.returncode == 0, r.stderr[-2000:]
        assert f"skipping {held}: another process builds it" in r.stderr
        assert list(held.iterdir()) == [] and all(_status(j.out) == "complete" for j in jobs[1:])
    assert not is_held(held)


MIXED = """
[sweep]
out = "{out}"
seeds = [2]
[base]
protocol = "layered"
particles = "4x4-5.5"
force_point = "centroid"
settle_max_time = 1.0
average_time = 0.02
[[config]]
name = "ref"
n = 6
[[config]]
name = "yade"
engine = "yade"
n = 6
[[config]]
name = "lig"
engine = "liggghts"
n = 20
seeds = [10007]
vars = {{ protocol = "layered", settle_max = 0.5 }}
"""


def test_one_sweep_file_mixes_the_three_engines(tmp_path):
    """Each [[config]] names its engine; each heap becomes that engine's own command, with the
    shared keys as flags (YADE's leapfrog by default), LIGGGHTS' variables as -var pairs and its
    own prime seeds; the same rule for what is built already."""
    f = tmp_path / "mixed.toml"
    f.write_text(MIXED.format(out=tmp_path / "runs"))
    jobs = {j.name: j for j in expand(f)}
    assert [(j.engine, j.seed) for j in jobs.values()] == [("refsolver", 2), ("yade", 2), ("liggghts", 10007)]
    ref, yade, lig = (jobs[k].command(1) for k in ("ref", "yade", "lig"))
    assert ref[1:4] == ["-m", "refsolver", "run"] and ref[ref.index("--n") + 1] == "6"
    assert yade[0].endswith("tools/yade-repeatable") and yade[yade.index("-x") + 1].endswith("yade_scripts/heap.py")
    assert yade[yade.index("--integrator") + 1] == "leapfrog" and yade[yade.index("--seed") + 1] == "2"
    assert yade[yade.index("--drop-height") + 1] == "0.1" and yade[yade.index("--contact") + 1] == "polygon2d"  # YADE's defaults
    assert yade[yade.index("--out") + 1] == str(tmp_path / "runs" / "yade" / "seed-2")
    assert lig[:4] == [sys.executable, "-m", "liggghts_adapter", "run"]
    assert lig[4:6] == ["20", str((tmp_path / "runs" / "lig" / "seed-10007").absolute())]
    assert lig[lig.index("seed") + 1] == "10007" and ["-var", "settle_max", "0.5"] == lig[-3:]
    # a complete YADE heap of another heapcore version is another heap: left alone; a LIGGGHTS one is kept
    for job, version in ((jobs["yade"], "0.0.1"), (jobs["lig"], None)):
        job.out.mkdir(parents=True)
        meta = {"status": "complete", "protocol": "layered", "engine": job.engine}
        if version:
            meta["code"] = {"heapcore": version}
        (job.out / "run.json").write_text(json.dumps(meta))
    assert (jobs["yade"].state(), jobs["lig"].state(), jobs["ref"].state()) == ("other-version", "complete", "new")


@pytest.mark.parametrize("text, message", [
    ('[[config]]\nname = "a"\nengine = "lammps"\n', "engine 'lammps' is not one of liggghts, refsolver, yade"),
    ('[[config]]\nname = "a"\nengine = "liggghts"\nn = 10\nmu = 0.3\n', "unknown LIGGGHTS key(s) mu (n, np, vars)"),
    ('[[config]]\nname = "a"\nengine = "liggghts"\nn = 10\nseeds = [10008]\n', "seed 10008 must be a prime above 10000"),
    ('[[config]]\nname = "a"\nengine = "yade"\nwobble = 2\n', "config 'a': unknown key(s) wobble"),
])
def test_bad_engine_configs_are_one_line(tmp_path, text, message):
    f = tmp_path / "s.toml"
    f.write_text(f'[sweep]\nout = "{tmp_path / "r"}"\nseeds = [1]\n' + text)
    with pytest.raises(ConfigError, match=re.escape(message)):
        expand(f)


@pytest.mark.slow
@pytest.mark.yade
@pytest.mark.liggghts
@requires_yade
@requires_liggghts
def test_a_mixed_sweep_builds_heaps_of_the_three_engines(tmp_path):
    """One command, three engines: every heap complete and balanced, each made by its engine;
    a second call builds nothing."""
    from heapcore.contract import read_run
    f = tmp_path / "mixed.toml"
    f.write_text(MIXED.format(out=tmp_path / "runs"))
    r = subprocess.run([sys.executable, "-m", "heapcore", "sweep", str(f), "--workers", "2", "--quiet"],
                       cwd=ROOT, capture_output=True, text=True, timeout=1500)
    assert r.returncode == 0 and "complete 3" in r.stdout, r.stdout + r.stderr[-3000:]
    for job in expand(f):
        run = read_run(job.out)
        assert run.meta["engine"] == job.engine and run.status == "complete"
        weight = float(run.particles["mass"].sum()) * run.g
        assert float(run.base_contacts["fn"].sum()) == pytest.approx(weight, rel=0.02), job.engine
    stamps = [(j.out / "run.json").stat().st_mtime_ns for j in expand(f)]
    r = subprocess.run([sys.executable, "-m", "heapcore", "sweep", str(f), "--quiet"], cwd=ROOT,
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0 and [(j.out / "run.json").stat().st_mtime_ns for j in expand(f)] == stamps
