"""Derived files written whole or not at all (issue 35, item 3): a write that fails, on a disk
that is full or read-only, ends in one line and leaves every file that was there as it was, with
no half-written file and no temporary left behind.

Two tiers: the failure simulated in the middle of a command (everywhere), and a real full and a
real read-only file system (a small tmpfs, mounted when the tests run as root; skipped otherwise).
"""
import errno
import hashlib
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest

from heapcore.atomic import replacing, staged, write_text
from postprocess.cli import main
from postprocess.synthetic import synthetic_heap
from tests.conftest import fill_disk


def _tree(top: Path) -> dict:
    return {str(p.relative_to(top)): hashlib.sha256(p.read_bytes()).hexdigest() if p.is_file() else None
            for p in sorted(top.rglob("*"))}


def test_replacing_keeps_the_old_file_when_the_write_fails(tmp_path):
    f = write_text(tmp_path / "a.csv", "old\n")
    with pytest.raises(OSError):
        with replacing(f) as tmp:
            tmp.write_text("half")
            raise OSError(errno.ENOSPC, "No space left on device")
    assert f.read_text() == "old\n" and sorted(p.name for p in tmp_path.iterdir()) == ["a.csv"]
    with replacing(f) as tmp:
        assert tmp.suffix == ".csv" and tmp.parent == tmp_path  # the format is known from the name
        tmp.write_text("new\n")
    assert f.read_text() == "new\n" and sorted(p.name for p in tmp_path.iterdir()) == ["a.csv"]
    umask = os.umask(0)
    os.umask(umask)
    assert f.stat().st_mode & 0o777 == 0o666 & ~umask  # as open() would have made it, not mkstemp's 0600


def test_staged_files_replace_the_old_ones_together_or_not_at_all(tmp_path):
    out = tmp_path / "study"
    out.mkdir()
    write_text(out / "a.csv", "old a\n")
    write_text(out / "b.csv", "old b\n")
    with pytest.raises(OSError):
        with staged(out) as stage:
            (stage / "a.csv").write_text("new a\n")
            raise OSError(errno.ENOSPC, "No space left on device")  # before b.csv was written
    assert (out / "a.csv").read_text() == "old a\n" and sorted(p.name for p in out.iterdir()) == ["a.csv", "b.csv"]
    with staged(out) as stage:
        (stage / "a.csv").write_text("new a\n")
        (stage / "sub").mkdir()
        (stage / "sub" / "c.csv").write_text("c\n")
    assert (out / "a.csv").read_text() == "new a\n" and (out / "b.csv").read_text() == "old b\n"
    assert (out / "sub" / "c.csv").read_text() == "c\n" and sorted(p.name for p in out.iterdir()) == ["a.csv", "b.csv", "sub"]


@pytest.fixture(scope="module")
def studied(tmp_path_factory):
    """Two synthetic heaps and a study of them written once."""
    top = tmp_path_factory.mktemp("atomic")
    for seed in (1, 2):
        synthetic_heap(top / "runs" / f"seed-{seed}", base_particles=120, seed=seed)
    assert main(["study", str(top / "runs"), "--out", str(top / "study")]) == 0
    return top


def test_a_study_that_fails_midway_leaves_the_old_study_whole(studied, tmp_path, monkeypatch, capsys):
    out = tmp_path / "study"
    shutil.copytree(studied / "study", out)
    before = _tree(out)
    real, calls = pd.DataFrame.to_csv, []

    def fill_the_disk(self, path, *a, **kw):  # the fourth table runs out of space half written
        calls.append(path)
        if len(calls) == 4:
            Path(path).write_text("configuration,ru")
            raise OSError(errno.ENOSPC, "No space left on device", str(path))
        return real(self, path, *a, **kw)
    monkeypatch.setattr(pd.DataFrame, "to_csv", fill_the_disk)
    capsys.readouterr()
    assert main(["study", str(studied / "runs"), "--out", str(out), "--fresh"]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "No space left on device" in err[0], err
    assert _tree(out) == before  # every table as it was, no half file, no staging folder


def test_a_figure_that_fails_leaves_the_old_figure(studied, tmp_path, monkeypatch, capsys):
    from matplotlib.figure import Figure
    out = tmp_path / "img"
    assert main(["plot", str(studied / "runs" / "seed-1"), "--out", str(out)]) == 0
    before = _tree(out)

    def fill_the_disk(self, fname, *a, **kw):
        Path(fname).write_bytes(b"\x89PNG half")
        raise OSError(errno.ENOSPC, "No space left on device", str(fname))
    monkeypatch.setattr(Figure, "savefig", fill_the_disk)
    capsys.readouterr()
    assert main(["plot", str(studied / "runs" / "seed-1"), "--out", str(out)]) == 1
    assert len(capsys.readouterr().err.strip().splitlines()) == 1
    assert _tree(out) == before


# -- a real file system that is full or read-only ---------------------------------------------------

def _cli(*args):
    return subprocess.run([sys.executable, "-m", "postprocess", *map(str, args)], capture_output=True, text=True,
                          timeout=120)


def test_a_real_full_disk_ends_in_one_line_and_keeps_the_old_files(studied, small_disk):
    run = small_disk / "run"
    shutil.copytree(studied / "runs" / "seed-1", run)
    assert _cli("plot", run).returncode == 0
    before = _tree(run)
    fill_disk(small_disk, 8192)  # less than one figure
    r = _cli("plot", run)
    assert r.returncode == 1 and len(r.stderr.strip().splitlines()) == 1, r.stderr
    assert "No space left on device" in r.stderr
    assert _tree(run) == before


def test_a_real_read_only_disk_ends_in_one_line_and_changes_nothing(studied, small_disk):
    run = small_disk / "run"
    shutil.copytree(studied / "runs" / "seed-1", run)
    before = _tree(run)
    subprocess.run(["mount", "-o", "remount,ro", str(small_disk)], check=True)
    for args in (("profile", run), ("plot", run), ("vtk", run)):
        r = _cli(*args)
        assert r.returncode == 1 and len(r.stderr.strip().splitlines()) == 1, (args, r.stderr)
        assert "Read-only file system" in r.stderr, (args, r.stderr)
    assert _tree(run) == before
