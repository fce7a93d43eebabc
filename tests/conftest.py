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


@pytest.fixture(scope="session", autouse=True)
def one_numba_thread():
    """Kernels called inside the test process run on one thread: the tests' systems are small,
    and beside other work OpenMP's spinning threads make them many times slower
    (polycontact/numba_setup.py). The thread tests run refsolver in processes of their own."""
    from polycontact.numba_setup import set_threads
    set_threads(1)
