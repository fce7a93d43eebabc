"""Nothing of the user's lost (issue 35): --overwrite replaces only what heapdip wrote, a write
that fails (a full disk, a read-only directory) leaves the run directory as it was, the user's
files included, and a write cut short by a kill gives them back on resume."""
import errno
import hashlib

import pytest

from heapcore import contract
from heapcore.contract import ContractError, clear_cut_short_writes, read_run, write_run
from heapcore.resumable import Checkpointer
from postprocess.synthetic import synthetic_heap


def _tree(top):
    return {str(p.relative_to(top)): hashlib.sha256(p.read_bytes()).hexdigest() if p.is_file() else None
            for p in sorted(top.rglob("*"))}


@pytest.fixture
def users_run(tmp_path):
    """A run directory that also holds the user's notes and an analysis folder."""
    run = synthetic_heap(tmp_path / "runB", base_particles=30, seed=5)
    (run / "my_notes.txt").write_text("notes\n")
    (run / "analysis").mkdir()
    (run / "analysis" / "fit.py").write_text("fit\n")
    return run


def _rewrite(path, **kw):
    run = read_run(path)
    return write_run(path, run.meta, run.particles, run.base_contacts, shapes=run.shapes, overwrite=True, **kw)


def test_overwrite_keeps_what_heapdip_did_not_write(users_run):
    (users_run / "profile.csv").write_text("stale\n")  # heapdip's own derived file: replaced
    _rewrite(users_run)
    assert (users_run / "my_notes.txt").read_text() == "notes\n"
    assert (users_run / "analysis" / "fit.py").read_text() == "fit\n"
    assert not (users_run / "profile.csv").exists()
    assert contract.foreign_entries(users_run) == ["analysis", "my_notes.txt"]
    assert sorted(p.name for p in users_run.parent.iterdir()) == ["runB"]  # no temporary left


@pytest.mark.parametrize("code", [errno.ENOSPC, errno.EROFS], ids=["full disk", "read-only"])
def test_a_failed_write_leaves_the_run_and_the_users_files_as_they_were(users_run, monkeypatch, code):
    before = _tree(users_run)
    real = contract._exchange

    def failing(a, b):  # the failure comes at the last moment: the user's files are in the new run
        raise OSError(code, "simulated")
    monkeypatch.setattr(contract, "_exchange", failing)
    with pytest.raises(OSError):
        _rewrite(users_run)
    monkeypatch.setattr(contract, "_exchange", real)
    assert _tree(users_run) == before
    assert sorted(p.name for p in users_run.parent.iterdir()) == ["runB"]


def test_a_kill_mid_write_gives_the_users_files_back_on_resume(users_run):
    """A kill between moving the user's files into the new run and the exchange leaves them in
    the temporary sibling; clear_cut_short_writes (resume) moves them back."""
    stale = users_run.parent / ".runB.abcd1234"
    stale.mkdir()
    (users_run / "my_notes.txt").rename(stale / "my_notes.txt")
    (stale / "particles.csv").write_text("half\n")
    assert clear_cut_short_writes(users_run) == [stale]
    assert (users_run / "my_notes.txt").read_text() == "notes\n" and not stale.exists()


def test_a_stale_write_whose_files_have_no_place_is_left_alone(users_run):
    stale = users_run.parent / ".runB.abcd1234"
    stale.mkdir()
    (stale / "my_notes.txt").write_text("an older copy\n")  # the run has a my_notes.txt already
    clear_cut_short_writes(users_run)
    assert (stale / "my_notes.txt").read_text() == "an older copy\n"
    assert (users_run / "my_notes.txt").read_text() == "notes\n"


def test_a_symlink_is_written_through_and_stays_a_link(tmp_path):
    (tmp_path / "target").mkdir()
    (tmp_path / "L").symlink_to("target")
    synthetic_heap(tmp_path / "L", base_particles=30, seed=5)
    assert (tmp_path / "L").is_symlink() and (tmp_path / "target" / "run.json").is_file()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["L", "target"]


def test_a_loop_and_the_working_directory_are_refused(tmp_path, monkeypatch):
    (tmp_path / "LOOP").symlink_to("LOOP")
    with pytest.raises(ContractError, match="a symbolic link that loops"):
        contract.real_directory(tmp_path / "LOOP")
    monkeypatch.chdir(tmp_path)
    for out in (".", str(tmp_path), ".."):
        with pytest.raises(ContractError, match="is the working directory"):
            contract.real_directory(out)


def test_a_checkpointer_that_must_stop_stops_at_the_first_failure():
    def write(phase):
        raise OSError(errno.ENOSPC, "No space left on device")
    going_on = Checkpointer(write, 0.0, stream=open("/dev/null", "w"))
    going_on({}, True)
    going_on({}, True)
    assert going_on.failed == 2  # refsolver: warned, the run goes on
    with pytest.raises(OSError, match="the run stops here, its directory keeps the previous checkpoint"):
        Checkpointer(write, 0.0, stop_on_failure=True)({}, True)  # YADE
