"""Which engines this machine has, and the skip markers for tests that need them."""
import shutil

import pytest

YADE = shutil.which("yade")
LIGGGHTS = shutil.which("liggghts") or shutil.which("lmp")

requires_yade = pytest.mark.skipif(
    YADE is None, reason="yade binary not found (Debian package yade; `make setup` installs it)")
requires_liggghts = pytest.mark.skipif(
    LIGGGHTS is None, reason="liggghts/lmp binary not found (Debian package liggghts; `make setup` installs it)")


def skip_unless_two_idle_cores():
    """Skip a test that runs kernels on two threads unless two cores are idle: beside other work
    OpenMP's threads wait for a core at every parallel region (docs/performance.md), and a
    seconds-long heap takes minutes."""
    import os
    from polycontact.numba_setup import idle_cores, other_runnable
    busy = other_runnable()
    if idle_cores(busy) < 2:
        pytest.skip(f"{busy:.0f} other tasks running on {os.cpu_count()} cores: two threads would wait "
                    "for a core at every parallel region (docs/performance.md); run it on an idle machine")
