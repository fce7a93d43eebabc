"""Numba settings shared by every kernel module (import this before any parallel kernel runs).

The OpenMP threading layer: with the default choice here numba fell back to its 'workqueue'
layer, under which a parallel kernel called from inside another compiled loop got slower with
every call (measured: 0.04 s, then 0.07, 0.12, 0.24, 0.39 s per 100 steps of one particle, against
a steady 0.0033 s with OpenMP). NUMBA_THREADING_LAYER in the environment still wins.

OpenMP's threads wait passively (OMP_WAIT_POLICY=PASSIVE, unless the environment says otherwise):
spinning threads on a machine busy with other work made a 20-particle heap on two threads take
more than 120 s instead of 5 s (docs/performance.md).
"""
import os

os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")  # read by libgomp when it loads, below

import numba  # noqa: E402

if "NUMBA_THREADING_LAYER" not in os.environ:
    numba.config.THREADING_LAYER = "omp"


def set_threads(n: int | None):
    """Use n numba threads (None: all cores)."""
    numba.set_num_threads(n or numba.config.NUMBA_NUM_THREADS)
