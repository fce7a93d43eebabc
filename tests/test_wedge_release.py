"""The ballistic shortcut of the wedge release: where a particle of the stream is created."""
import numpy as np
import pytest

from heapcore import protocols as P
from heapcore.config import RunConfig


class _Column:
    """The part of the engine interface the release rule reads: active particles at given
    positions and velocities, each of circumradius r."""

    def __init__(self, xy, v, r=0.0025, n_total=10):
        self.n_active, self.time = len(xy), 1.0
        self._x = np.array([[x, y, 0.0] for x, y in xy])
        self._v = np.array([[vx, vy, 0.0] for vx, vy in v])
        self.radius = np.full(n_total, r)

    def positions(self):
        return self._x

    def velocities(self):
        return self._v


def test_a_slowed_stream_particle_is_left_out_of_the_heap_top_but_not_out_of_the_stream_top():
    # a resting heap particle at 0.05 m and, above it in the column, a stream particle that has
    # hit the pile and still moves down at 1.1 m/s (the case of wedge 4x5 seed 2 at t = 10.27 s)
    col = _Column([(0.0, 0.05), (0.001, 0.11)], [(0.0, 0.0), (-0.2, -1.1)])
    assert P.heap_top(col, 9.81) == pytest.approx(0.0525)
    assert P.stream_top(col, 0.0, 0.12, 2.3, 0.01) == pytest.approx(0.1125)
    # nothing of the stream below a point under it, nor outside the column
    assert P.stream_top(col, 0.0, 0.10, 2.3, 0.01) == 0.0
    assert P.stream_top(col, 0.05, 0.12, 2.3, 0.01) == 0.0
    # nor when the point behind falls slower: the stream in free fall only draws apart
    assert P.stream_top(col, 0.0, 0.12, 1.05, 0.01) == 0.0


def test_a_creation_touching_another_names_the_particle_in_the_way():
    col = _Column([(0.0, 0.05), (0.001, 0.11)], [(0.0, 0.0), (-0.2, -1.1)])
    cfg = RunConfig(n=10, source_x=0.0)
    with pytest.raises(P.ReleaseError, match=r"touching particle 1 \(at x = 0.0010 m, y = 0.1100 m, "
                                             r"moving -0.20, -1.10 m/s"):
        P._create(col, cfg, 2, 0.113, 2.3, 0.01, np.zeros(10))


def test_a_creation_touching_another_names_the_particle_whose_rise_set_its_height():
    # particle 0 kicked up from the heap at 2.7 m/s will rise to about 0.38 m: the stream is
    # created above it, where at 200/s its particles fall closer together than they can be made
    col = _Column([(0.001, 0.01), (0.0, 0.36)], [(0.6, 2.7), (0.0, -0.9)])
    cfg = RunConfig(n=10, source_x=0.0)
    top = 0.01 + 0.0025 + 2.7 ** 2 / (2 * 9.81)
    assert P.highest_reach(col, 9.81) == (pytest.approx(top), 0)
    with pytest.raises(P.ReleaseError, match=r"touching particle 1 .*; particle 0, at x = 0.0010 m, "
                                             r"y = 0.0100 m and rising at 2.70 m/s, will reach "
                                             + f"{top:.4f}"):
        P._create(col, cfg, 2, 0.363, 0.85, 0.01, np.zeros(10))


def test_no_rising_particle_no_reach_note():
    col = _Column([(0.0, 0.05), (0.001, 0.11)], [(0.0, 0.0), (-0.2, -1.1)])
    assert P._reach_note(col, 9.81) == ""
