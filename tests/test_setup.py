"""`make setup` is idempotent and fast when everything is already there."""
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
