"""Which engines this machine has, and the skip markers for tests that need them."""
import shutil

import pytest

YADE = shutil.which("yade")
LIGGGHTS = shutil.which("liggghts") or shutil.which("lmp")

requires_yade = pytest.mark.skipif(
    YADE is None, reason="yade binary not found (Debian package yade; `make setup` installs it)")
requires_liggghts = pytest.mark.skipif(
    LIGGGHTS is None, reason="liggghts/lmp binary not found (Debian package liggghts; `make setup` installs it)")
