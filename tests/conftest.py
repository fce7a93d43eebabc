"""Shared fixtures: synthetic run directories with known answers."""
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
