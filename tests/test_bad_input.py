"""Bad input (issues 6 and 24): every case of the table (tests/bad_inputs.py, docs/bad_input.md) ends
in one line naming the problem and its exit status, before anything is written; whatever was in
the working directory stays as it was."""
import hashlib
import subprocess
import sys
from pathlib import Path

import pytest

from heapcore.__main__ import main as heapcore_main
from liggghts_adapter.__main__ import main as liggghts_main
from postprocess import cli as post_cli
from refsolver.cli import main
from tests.bad_inputs import CASES, FLAGS, TOML

ROOT = Path(__file__).resolve().parents[1]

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
    from heapcore.config import ConfigError
    from heapcore.run_lock import hold
    real = tmp_path / "runs" / "heap"
    real.mkdir(parents=True)
    (tmp_path / "alias").symlink_to(real)
    with hold(real):
        with pytest.raises(ConfigError, match="another process is building this heap"):
            with hold(tmp_path / "alias"):
                pass
    assert not (tmp_path / ".alias.lock").exists()  # no stray entry beside the symlink


def tree(top: Path) -> dict:
    """Every entry under top: a file's hash, a directory's None (what a refused command must keep)."""
    return {str(p.relative_to(top)): (hashlib.sha256(p.read_bytes()).hexdigest() if p.is_file() else None)
            for p in sorted(top.rglob("*"))}


RUNNABLE = [c for c in CASES if c.engine != "yade"]  # YADE's: tools/bad_input_table.py and test_yade.py


@pytest.mark.parametrize("case", RUNNABLE, ids=[f"{c.klass}: {c.what}" for c in RUNNABLE])
def test_every_case_of_the_table(capsys, tmp_path, case):
    case.prepare(tmp_path)
    before = tree(tmp_path)
    words = case.words(tmp_path)
    if case.engine == "python":  # in this process: `python -m refsolver|postprocess ARGS`
        entry = {"refsolver": main, "postprocess": post_cli.main, "heapcore": heapcore_main,
                 "liggghts_adapter": liggghts_main}[words[2]]
        status = entry(words[3:])
        err = capsys.readouterr().err.strip()
    else:
        r = subprocess.run(words, cwd=ROOT, capture_output=True, text=True, timeout=30)
        status, err = r.returncode, r.stderr.strip()
    assert status == case.status and case.message in err and err.count("\n") == 0, (status, err)
    if case.kept is None:  # refused: nothing written, nothing deleted
        assert tree(tmp_path) == before
    else:  # written, and nothing of the user's lost
        assert case.kept(tmp_path) is None, case.kept(tmp_path)
