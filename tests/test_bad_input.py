"""Bad input to `python -m refsolver run` (issue 6, item 3): every case, from a flag or a TOML key,
ends in one line naming the problem and exit status 2, before anything is written; an existing
output directory stays as it was."""
import subprocess
import sys
from pathlib import Path

import pytest

from refsolver.cli import main

ROOT = Path(__file__).resolve().parents[1]

FLAGS = [  # (flags, what the message must say)
    (["--n", "0"], "n = 0 must be a positive integer"),
    (["--seed", "-1"], "seed = -1 must be a non-negative integer"),
    (["--particles", "4x"], "particle spec '4x' is not of the form"),
    (["--particles", "0x5"], "range of a must be positive"),
    (["--particles", "2-1x5"], "range of a must be positive and ascending"),
    (["--rho2d", "0"], "rho2d = 0.0 must be a positive number"),
    (["--Y", "nan"], "Y = nan must be a finite number"),
    (["--mu", "11"], "mu = 11.0 must lie in [0, 10]"),
    (["--gamma-n", "-1"], "gamma_n = -1.0 must lie in [0, 10]"),
    (["--mu-base", "-0.1"], "mu_base = -0.1 must lie in [0, 10]"),
    (["--source-gap", "-0.1"], "source_gap = -0.1 m must lie in [0, 1]"),
    (["--rocking-damping", "101"], "rocking_damping = 101.0 must lie in [0, 100]"),
    (["--snapshot-every", "0.001"], "snapshot_every = 0.001 s must be 0 (none) or at least 0.01 s"),
    (["--g", "0"], "g = 0.0 must be a positive number"),
    (["--dt", "1"], "exceeds the stability rule"),
    (["--dt-fraction", "1"], "dt_fraction = 1 of the paper's rule exceeds the stability rule of the gear integrator, 0.5"),
    (["--integrator", "leapfrog", "--dt-fraction", "1.2"],
     "dt_fraction = 1.2 of the paper's rule exceeds the stability rule of the leapfrog integrator, 1"),
    (["--integrator", "verlet"], "integrator 'verlet' is not one of this engine's: gear, leapfrog"),
    (["--dt-fraction", "0"], "dt_fraction = 0.0 must be a positive number"),
    (["--drop-height", "0"], "drop_height = 0.0 must be a positive number"),
    (["--release-speed", "-1"], "release_speed = -1.0 must be >= 0"),
    (["--release-rate", "0"], "release_rate = 0.0 must be a positive number"),
    (["--protocol", "heap"], "protocol 'heap' is not wedge or layered"),
    (["--force-point", "middle"], "force_point 'middle' is not chord or centroid"),
    (["--settle-ke", "-1"], "settle_ke = -1.0 must be a positive number"),
    (["--average-time", "0"], "average_time = 0.0 must be a positive number"),
    (["--skin", "0"], "skin = 0.0 must be a positive number"),
    (["--threads", "-1"], "threads = -1 must be >= 0"),
    (["--layer-angle-deg", "90"], "layer_angle_deg = 90.0 must lie in (0, 90)"),
]
TOML = [  # (file text, what the message must say)
    ('mu = "x"\n', "mu = 'x' must be a number"),
    ('n = 2.5\n', "n = 2.5 must be an integer"),
    ('gamma_n = true\n', "gamma_n = True must be a number"),
    ('particles = 45\n', "particles = 45 must be a string"),
    ('ballistic = "maybe"\n', "ballistic = 'maybe' must be true or false"),
    ('Y = [1]\n', "Y = [1] must be a number"),
    ('integrator = 2\n', "integrator = 2 must be a string"),
    ('foo = 1\n', "unknown key 'foo'"),
    ('n = \n', "cannot read TOML"),
    ('dt = 1.0\n', "exceeds the stability rule"),
]


def _untouched_out(tmp_path):
    out = tmp_path / "run"
    out.mkdir()
    (out / "keep.txt").write_text("an earlier result\n")
    return out


def _check(capsys, argv, message, out):
    code = main(["run", "--quiet", "--overwrite", "--out", str(out), *argv])
    err = capsys.readouterr().err.strip()
    assert code == 2
    assert err.count("\n") == 0 and err.startswith("refsolver") and message in err, err
    assert sorted(p.name for p in out.iterdir()) == ["keep.txt"]
    assert (out / "keep.txt").read_text() == "an earlier result\n"


@pytest.mark.parametrize("flags, message", FLAGS, ids=[" ".join(f) for f, _ in FLAGS])
def test_bad_flag(capsys, tmp_path, flags, message):
    _check(capsys, flags, message, _untouched_out(tmp_path))


@pytest.mark.parametrize("text, message", TOML, ids=[t.strip() for t, _ in TOML])
def test_bad_toml_key(capsys, tmp_path, text, message):
    toml = tmp_path / "bad.toml"
    toml.write_text(text)
    _check(capsys, ["--config", str(toml)], message, _untouched_out(tmp_path))


def test_existing_run_is_refused_without_overwrite(capsys, tmp_path):
    out = _untouched_out(tmp_path)
    code = main(["run", "--quiet", "--n", "5", "--out", str(out)])
    assert code == 2 and "refusing to overwrite" in capsys.readouterr().err
    assert sorted(p.name for p in out.iterdir()) == ["keep.txt"]


def test_no_traceback_from_the_process(tmp_path):
    toml = tmp_path / "bad.toml"
    toml.write_text('mu = "x"\n')
    r = subprocess.run([sys.executable, "-m", "refsolver", "run", "--config", str(toml), "--out",
                        str(tmp_path / "run")], cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert r.returncode == 2 and "Traceback" not in r.stderr and r.stderr.count("\n") == 1
    assert not (tmp_path / "run").exists()


def test_overwrite_replaces_only_a_run_directory(capsys, tmp_path):
    """--overwrite on a directory of someone's files refuses, names them and deletes nothing."""
    out = _untouched_out(tmp_path)
    code = main(["run", "--quiet", "--n", "5", "--overwrite", "--out", str(out)])
    err = capsys.readouterr().err.strip()
    assert code == 2 and err.count("\n") == 0 and "not a heapdip run (keep.txt)" in err, err
    assert sorted(p.name for p in out.iterdir()) == ["keep.txt"]


def test_out_that_is_a_file_is_one_line(capsys, tmp_path):
    out = tmp_path / "notes.txt"
    out.write_text("mine\n")
    code = main(["run", "--quiet", "--n", "5", "--overwrite", "--out", str(out)])
    err = capsys.readouterr().err.strip()
    assert code == 2 and err.count("\n") == 0 and "is a file, not a directory" in err, err
    assert out.read_text() == "mine\n"


def test_the_lock_is_the_same_through_a_symlink(tmp_path):
    from refsolver.config import ConfigError
    from refsolver.run_lock import hold
    real = tmp_path / "runs" / "heap"
    real.mkdir(parents=True)
    (tmp_path / "alias").symlink_to(real)
    with hold(real):
        with pytest.raises(ConfigError, match="another process is building this heap"):
            with hold(tmp_path / "alias"):
                pass
    assert not (tmp_path / ".alias.lock").exists()  # no stray entry beside the symlink
