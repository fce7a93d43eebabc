"""`make setup` is idempotent and fast when everything is already there."""
import os
import signal
import subprocess
import time
from pathlib import Path

import pytest

from tests.engines import LIGGGHTS, YADE

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.skipif(YADE is None or LIGGGHTS is None, reason="engines not installed: setup would install them")
def test_second_setup_does_nothing_and_is_fast():
    t = time.perf_counter()
    r = subprocess.run(["bash", "tools/setup.sh"], cwd=ROOT, capture_output=True, text=True, timeout=600)
    elapsed = time.perf_counter() - t
    assert r.returncode == 0, r.stdout + r.stderr
    assert "Debian packages present" in r.stdout and ".venv up to date" in r.stdout
    assert "installing" not in r.stdout and "compiling" not in r.stdout  # nothing installed or compiled again
    # what is left is checking: dpkg, the .venv's hash, the two kernel caches (2.3 s measured beside
    # two YADE heaps; 13.7 s when a renamed kernel made it warm YADE's cache again, which the line
    # above now names)
    assert elapsed < 10.0


def test_a_second_setup_waits_for_the_first():
    """Two setups at once (make demo beside make test) compiled the same kernels into the same
    caches, and Debian's numba crashed; the second one now waits for the first, and says so."""
    import fcntl
    with open(ROOT / ".setup.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)  # "the first setup"
        p = subprocess.Popen(["bash", "tools/setup.sh"], cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                             text=True, start_new_session=True)
        try:
            out, _ = p.communicate(timeout=3)
        except subprocess.TimeoutExpired:
            os.killpg(p.pid, signal.SIGKILL)  # bash and the flock it waits in
            out, _ = p.communicate()
        else:
            pytest.fail(f"setup ran while another held the lock (exit {p.returncode}): {out}")
    assert out.strip().splitlines() == ["setup: another setup is running in this checkout; waiting for it"]
