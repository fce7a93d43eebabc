"""Writes that leave nothing half-written (issue 35): a file heapdip writes appears whole or not at
all, and a failed write (a full disk, a read-only directory, a kill) leaves the old file as it
was. Each file is written to a hidden temporary beside it and renamed over it at the end, one
``rename(2)``, which needs no space and cannot be seen half done. ``staged`` does the same for a
folder of outputs that belong together (a study's tables): they replace the old ones together,
after every one of them was written.

The run directory itself is written the same way, as a whole, by ``heapcore.contract.write_run``.
"""
from __future__ import annotations

import os
import shutil
import tempfile
from contextlib import contextmanager
from pathlib import Path


def _publish(tmp: str, path: Path):
    """Give the temporary the mode a plain open() would have (mkstemp's 0600 would hide the
    results from the group), then rename it over path."""
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(tmp, 0o666 & ~umask)
    os.replace(tmp, path)


@contextmanager
def replacing(path):
    """Yield a temporary path beside ``path`` with the same suffix (so that matplotlib and meshio
    still know the format from the name). When the block ends normally the temporary replaces
    ``path``; when it raises, the temporary is removed and ``path`` is as it was."""
    path = Path(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=path.suffix, dir=path.parent)
    os.close(fd)
    try:
        yield Path(tmp)
        with open(tmp, "rb+") as fh:  # on disk before the rename: a crash leaves old or new, never empty
            os.fsync(fh.fileno())
        _publish(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def write_text(path, text: str) -> Path:
    """Write text to path whole or not at all; returns path."""
    with replacing(path) as tmp:
        tmp.write_text(text, encoding="utf-8")
    return Path(path)


@contextmanager
def staged(folder):
    """Yield a hidden staging folder inside ``folder`` (created); the files written there, in
    subfolders too, replace those of ``folder`` by rename when the block ends normally. When it
    raises, the staging folder goes and ``folder`` keeps every file it had, unchanged."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    stage = Path(tempfile.mkdtemp(prefix=".staged.", dir=folder))
    try:
        yield stage
        for src in sorted(p for p in stage.rglob("*") if p.is_file()):
            dst = folder / src.relative_to(stage)
            dst.parent.mkdir(parents=True, exist_ok=True)
            _publish(str(src), dst)
    finally:
        shutil.rmtree(stage, ignore_errors=True)

