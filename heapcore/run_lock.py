"""One process at a time builds a run directory.

Two sweeps over the same runs (two chunk loops, or ``make paper-refsolver`` started twice) would
each find a heap interrupted and resume it, and the two processes would write over each other's
checkpoint. So ``refsolver run`` and ``resume`` hold an advisory lock (``fcntl.flock``) while they
build a heap, and a sweep does not start a heap that is held. The lock is on a hidden file beside
the run directory, ``.<name>.lock``: the directory itself is replaced at every write
(``heapcore.contract.write_run``), and nothing is added to the data contract. The kernel drops
the lock when the process ends, however it ends; the empty file stays.
"""
from __future__ import annotations

import contextlib
import fcntl
import os
from pathlib import Path

from heapcore.config import ConfigError


def lock_file(path) -> Path:
    """The lock file of the run directory ``path``, beside its real path: a symlink to a run
    directory, or a path through one, takes the same lock."""
    path = Path(path).resolve()
    return path.parent / f".{path.name}.lock"


@contextlib.contextmanager
def hold(path):
    """Hold the lock of the run directory ``path`` for the duration of the ``with``; a
    ConfigError if another process holds it."""
    lock = lock_file(path)
    try:
        lock.parent.mkdir(parents=True, exist_ok=True)
        fd = os.open(lock, os.O_RDWR | os.O_CREAT, 0o666)
    except OSError as e:  # a read-only or pseudo file system (/proc), a full disk
        raise ConfigError(f"{path}: cannot write in {lock.parent} ({e.strerror})") from None
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            raise ConfigError(f"{path}: another process is building this heap; wait for it to end, "
                              "or stop it (its checkpoint stays) and resume") from None
        yield Path(path)
    finally:
        os.close(fd)


def is_held(path) -> bool:
    """True while another process builds the run directory ``path``."""
    if not lock_file(path).is_file():
        return False
    try:
        with hold(path):
            return False
    except ConfigError:
        return True
