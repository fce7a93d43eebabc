"""Shared fixtures: synthetic run directories with known answers, and a small disk of its own."""
import os
import shutil
import subprocess
from pathlib import Path

import pytest

from postprocess.synthetic import synthetic_heap


@pytest.fixture(scope="session")
def dip_heap(tmp_path_factory):
    """The issue's known-answer heap: 25 % dip, 30 degree flanks, mass balance 0.97."""
    return synthetic_heap(tmp_path_factory.mktemp("syn") / "dip25", dip=0.25, angle_deg=30.0,
                          base_particles=300, mass_balance=0.97, seed=3)


@pytest.fixture
def small_heap(tmp_path):
    """A small synthetic heap (about 500 heptagons), fresh for each test that may damage it."""
    return synthetic_heap(tmp_path / "small", base_particles=60, seed=5)


@pytest.fixture(scope="session", autouse=True)
def one_numba_thread():
    """Kernels called inside the test process run on one thread: the tests' systems are small,
    and beside other work OpenMP's spinning threads make them many times slower
    (polycontact/numba_setup.py). The thread tests run refsolver in processes of their own."""
    from polycontact.numba_setup import set_threads
    set_threads(1)


@pytest.fixture
def small_disk(tmp_path):
    """A small file system of its own, a 8 MiB tmpfs at tmp_path/disk, to fill or make read-only
    (root only: skipped otherwise); unmounted afterwards."""
    disk = tmp_path / "disk"
    disk.mkdir()
    if os.geteuid() != 0 or shutil.which("mount") is None:
        pytest.skip("mounting a small tmpfs needs root")
    r = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=8m", "tmpfs", str(disk)], capture_output=True, text=True)
    if r.returncode != 0:
        pytest.skip(f"cannot mount a tmpfs here: {r.stderr.strip()}")
    yield disk
    subprocess.run(["umount", "-l", str(disk)], check=False)


def fill_disk(disk: Path, leave: int):
    """Take all but about ``leave`` bytes of the disk with a ballast file."""
    st = os.statvfs(disk)
    free = st.f_bavail * st.f_frsize
    with open(disk / "ballast", "wb") as fh:
        fh.write(b"\0" * max(0, free - leave))
