"""Checkpoints and resume (issue 6, item 1), integration tier (~30 s): runs killed with SIGKILL
at seeded random moments, or stopped by SIGTERM, and resumed, write the same files as an
uninterrupted run, bit for bit; resume refuses what it cannot go on with, in one line."""
import filecmp
import json
import random
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from tests.engines import skip_unless_two_idle_cores

ROOT = Path(__file__).resolve().parents[1]
# a small wedge heap, checkpointed every 0.1 s of wall time (about a second of work)
WEDGE = ["--protocol", "wedge", "--n", "30", "--seed", "3", "--settle-max-time", "0.3",
         "--average-time", "0.02", "--snapshot-every", "0.05", "--threads", "1", "--quiet"]
LAYERED = ["--protocol", "layered", "--particles", "4x4-5.5", "--n", "20", "--seed", "2",
           "--force-point", "centroid", "--settle-max-time", "0.3", "--average-time", "0.02",
           "--threads", "1", "--quiet"]
FILES = ("particles.csv", "base_contacts.csv", "contacts.csv", "shapes.csv")
WEDGE_FILES = (*FILES, "snapshots/index.csv", "snapshots/positions.csv")  # the wedge takes snapshots
KILL_CHECKPOINT_S = 0.02  # wall time between the checkpoints of a run that is killed at random
INTEGRATORS = ("gear", "leapfrog")  # checkpoints hold either's state: both resume bit for bit


def _cmd(*args):
    return [sys.executable, "-m", "refsolver", *map(str, args)]


def _refsolver(*args, timeout=300):
    return subprocess.run(_cmd(*args), cwd=ROOT, capture_output=True, text=True, timeout=timeout)


def _meta(path):
    return json.loads((path / "run.json").read_text())


def _same_files(a, b, names=FILES):
    return [name for name in names if not filecmp.cmp(a / name, b / name, shallow=False)]


# what docs/refsolver.md ("Files of a resumed run") says a resumed run.json may differ in
RESUME_MAY_DIFFER = ("wall_time_s", "performance")


def _record_differs(resumed, uninterrupted):
    """The run.json keys in which a resumed run differs from the uninterrupted one, but for
    RESUME_MAY_DIFFER and config.out (the tests write the two to different paths)."""
    a, b = _meta(resumed), _meta(uninterrupted)
    for meta in (a, b):
        for key in RESUME_MAY_DIFFER:
            meta.pop(key)
        meta["config"].pop("out")
    return sorted(k for k in a.keys() | b.keys() if a.get(k) != b.get(k)) + \
        sorted(f"config.{k}" for k in a["config"] if a["config"][k] != b["config"].get(k))


def _contents(run_dir):
    """Every file under a run directory (its snapshots/ included): relative path -> bytes."""
    return {str(p.relative_to(run_dir)): p.read_bytes() for p in sorted(run_dir.rglob("*")) if p.is_file()}


def _start(args, out, every=0.1):
    """Start a run checkpointed every `every` s of wall time and wait until its run directory
    (with the first checkpoint) exists."""
    p = subprocess.Popen(_cmd("run", *args, "--checkpoint-every", every, "--out", out), cwd=ROOT,
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    while not (out / "run.json").exists():
        assert p.poll() is None, p.communicate()
        time.sleep(0.005)
    return p


@pytest.fixture(scope="module", params=INTEGRATORS)
def reference(request, tmp_path_factory):
    """(the uninterrupted wedge run of one integrator, the flags that made it)."""
    args = [*WEDGE, "--integrator", request.param]
    d = tmp_path_factory.mktemp("reference")
    r = _refsolver("run", *args, "--out", d / "wedge")
    assert r.returncode == 0, r.stderr[-2000:]
    assert not (d / "wedge" / "checkpoint.npz").exists()  # a complete run drops its checkpoint
    return d / "wedge", args


def _steps_written(out):
    """The steps of the last checkpoint's run.json (-1 while it is being replaced)."""
    try:
        return _meta(out)["steps"]
    except (OSError, ValueError, KeyError):
        return -1


@pytest.mark.parametrize("kills", [2, pytest.param(5, marks=pytest.mark.slow)])
def test_runs_killed_at_random_moments_resume_to_the_same_files(reference, tmp_path, kills):
    reference, args = reference
    rng = random.Random(6 + kills)
    steps = _meta(reference)["steps"]
    killed_at = []
    for k in range(kills):
        out = tmp_path / f"kill{k}"
        # checkpoints 0.02 s apart: on a fast machine the whole run takes well under a second, and
        # coarser ones left too few moments to kill at (CI once saw 2 of 5 kills come after the end)
        p = _start(args, out, every=KILL_CHECKPOINT_S)
        # one kill in each part of the run (1 / kills of it), by its progress rather than by the clock (a loaded
        # machine is slower), and at a random moment between two checkpoints
        target = steps * (k + rng.uniform(0.2, 0.9)) / kills
        while _steps_written(out) < target and p.poll() is None:
            time.sleep(0.002)
        time.sleep(rng.uniform(0.0, KILL_CHECKPOINT_S))
        p.send_signal(signal.SIGKILL)
        p.communicate()
        meta = _meta(out)
        if meta["status"] == "complete":  # the kill came after the end: nothing to resume
            killed_at.append(steps)
        else:
            assert meta["status"] == "interrupted" and (out / "checkpoint.npz").is_file()
            killed_at.append(meta["steps"])
            r = _refsolver("resume", out, "--quiet")
            assert r.returncode == 0, r.stderr[-2000:]
        assert _meta(out)["status"] == "complete"
        assert not (out / "checkpoint.npz").exists()
        assert _same_files(reference, out, WEDGE_FILES) == [], f"kill {k} at step {killed_at[-1]}"
        assert _record_differs(out, reference) == [], f"kill {k} at step {killed_at[-1]}"
    print("killed at steps", killed_at, "of", steps)
    assert sum(0 < s < steps for s in killed_at) >= kills - 1, killed_at  # most kills land mid-run


def _stopped(args, tmp_path):
    """(an uninterrupted run, the same run stopped by SIGTERM 40 % of the way through)."""
    ref = tmp_path / "ref"
    assert _refsolver("run", *args, "--out", ref).returncode == 0
    out = tmp_path / "stopped"
    p = _start(args, out)
    while _steps_written(out) < 0.4 * _meta(ref)["steps"] and p.poll() is None:
        time.sleep(0.002)
    p.send_signal(signal.SIGTERM)
    _, err = p.communicate()
    assert p.returncode == 130, err[-2000:]
    return ref, out


@pytest.mark.parametrize("integrator", INTEGRATORS)
def test_sigterm_checkpoints_at_a_safe_point_and_resume_finishes_it(tmp_path, integrator):
    args = [*LAYERED, "--integrator", integrator]
    ref, out = _stopped(args, tmp_path)
    meta = _meta(out)
    assert meta["status"] == "interrupted" and meta["status_reason"].startswith("SIGTERM at step ")
    assert "refsolver resume" in meta["status_reason"]
    r = _refsolver("run", *args, "--out", out)  # a second `run` does not overwrite it
    assert r.returncode == 2 and "holds an unfinished run" in r.stderr
    r = _refsolver("resume", out, "--quiet")
    assert r.returncode == 0, r.stderr[-2000:]
    assert _same_files(ref, out) == [] and _record_differs(out, ref) == []


@pytest.mark.two_threads
def test_a_run_resumed_on_two_threads_writes_the_same_files(tmp_path):
    """The kernels' sums do not depend on the thread count (docs/refsolver.md), so a heap may
    resume on other threads than it started on (skipped on a busy machine, where it takes minutes)."""
    skip_unless_two_idle_cores()
    ref, out = _stopped([*LAYERED, "--integrator", "gear"], tmp_path)
    r = _refsolver("resume", out, "--quiet", "--threads", 2)
    assert r.returncode == 0, r.stderr[-2000:]
    assert _meta(out)["performance"]["threads"] == 2 and _same_files(ref, out) == []
    assert _record_differs(out, ref) == []  # config.threads stays the run's own


def _error(r):
    lines = [ln for ln in r.stderr.splitlines() if ln.startswith("refsolver: error:")]
    assert r.returncode == 2 and len(lines) == 1 and "Traceback" not in r.stderr, r.stderr[-2000:]
    return lines[0]


@pytest.fixture()
def killed(tmp_path):
    """A run killed early: its directory holds a checkpoint."""
    out = tmp_path / "killed"
    p = _start(WEDGE, out)
    p.send_signal(signal.SIGKILL)
    p.communicate()
    return out


def test_resume_refuses_a_complete_run(reference):
    reference, _ = reference
    before = (reference / "run.json").read_bytes()
    assert "status 'complete'; only an interrupted run resumes" in _error(_refsolver("resume", reference))
    assert (reference / "run.json").read_bytes() == before


@pytest.mark.parametrize("damage, message", [
    (lambda p: p.write_bytes(p.read_bytes()[:len(p.read_bytes()) // 2]), "truncated or corrupt checkpoint"),
    (lambda p: p.unlink(), "no checkpoint to resume from"),
    ("format", "checkpoint format 99 is unknown"),
])
def test_resume_refuses_a_broken_checkpoint_and_leaves_it(killed, damage, message):
    ck = killed / "checkpoint.npz"
    if damage == "format":
        import numpy as np
        with np.load(ck) as z:
            arrays = {k: z[k] for k in z.files}
        header = json.loads(str(arrays["header"]))
        header["format"] = 99
        arrays["header"] = np.array(json.dumps(header))
        np.savez(ck, **arrays)
    else:
        damage(ck)
    before = _contents(killed)
    assert message in _error(_refsolver("resume", killed))
    assert _contents(killed) == before


def test_resume_refuses_a_checkpoint_of_another_integrator(killed):
    meta = _meta(killed)
    meta["config"]["integrator"] = "leapfrog"  # the checkpoint holds Gear's state
    (killed / "run.json").write_text(json.dumps(meta))
    before = (killed / "checkpoint.npz").read_bytes()
    assert "checkpoint of the gear integrator, the run's config gives leapfrog" in _error(
        _refsolver("resume", killed))
    assert (killed / "checkpoint.npz").read_bytes() == before


def test_resume_refuses_a_config_from_an_unknown_version(killed):
    meta = _meta(killed)
    meta["config"]["wobble"] = 1
    (killed / "run.json").write_text(json.dumps(meta))
    assert "config from an unknown version of heapdip (unknown key(s) wobble)" in _error(
        _refsolver("resume", killed))



def test_a_checkpoint_that_cannot_be_written_keeps_the_previous_and_the_run_goes_on(tmp_path, monkeypatch,
                                                                                    capsys):
    from heapcore import checkpoint
    from heapcore.config import RunConfig
    from refsolver.run import run
    real_save, calls = checkpoint.save, []

    def save_until_the_disk_is_full(path, *args):
        calls.append(path)
        if len(calls) > 1:
            raise OSError(28, "No space left on device")
        real_save(path, *args)

    monkeypatch.setattr(checkpoint, "save", save_until_the_disk_is_full)
    cfg = RunConfig(protocol="layered", particles="4x4-5.5", n=8, seed=2, force_point="centroid",
                    settle_max_time=0.1, average_time=0.01, threads=1, out=str(tmp_path / "run"))
    path = run(cfg, progress_stream=None, checkpoint_every=1e-9)
    assert len(calls) > 2 and _meta(path)["status"] == "complete"
    assert "checkpoint not written ([Errno 28] No space left on device); the previous one is kept" in \
        capsys.readouterr().err


def test_a_signal_right_after_the_first_checkpoint_stops_at_the_first_safe_point(tmp_path, monkeypatch):
    """SIGTERM arriving once the first checkpoint is written, before the build has begun (as a
    sweep's stop can), is kept for the first safe point: the run ends interrupted, resumable,
    instead of being killed (CI saw a YADE heap killed so, exit -15)."""
    import os
    from heapcore import checkpoint
    from heapcore.config import RunConfig
    from refsolver.run import run
    real_save, calls = checkpoint.save, []

    def save_then_signal(path, *args):
        real_save(path, *args)
        calls.append(path)
        if len(calls) == 1:
            os.kill(os.getpid(), signal.SIGTERM)

    monkeypatch.setattr(checkpoint, "save", save_then_signal)
    cfg = RunConfig(protocol="layered", particles="4x4-5.5", n=8, seed=2, force_point="centroid",
                    settle_max_time=0.1, average_time=0.01, threads=1, out=str(tmp_path / "run"))
    path = run(cfg, progress_stream=None)
    meta = _meta(path)
    assert meta["status"] == "interrupted" and meta["status_reason"].startswith("SIGTERM")
    assert (path / "checkpoint.npz").is_file() and len(calls) == 2  # the first, and the stop's


def test_resume_clears_what_a_killed_write_left_behind(killed):
    leftover = killed.parent / ".killed.k3j_9x0q"  # write_run's temporary, cut short by the kill
    other = killed.parent / ".killed.5.abcdefgh"  # a sibling run's ("killed.5") temporary
    for d in (leftover, other):
        d.mkdir()
        (d / "particles.csv").write_text("id\n")
    r = _refsolver("resume", killed, "--quiet")
    assert r.returncode == 0, r.stderr[-2000:]
    assert not leftover.exists() and other.exists()
