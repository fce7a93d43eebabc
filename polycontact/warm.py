"""Compile every kernel an engine may call, once, on a scene of three particles: the contact
step with the built-in base and with walls of each kind (fixed and moving), the neighbour list,
and the blow-up guard's overlap of a particle created touching another (``polygon_overlap``,
which only such a creation calls: `make setup`'s old two-prism heap never did, and the first
dense YADE scene after it compiled it for minutes; docs/performance.md).

    python3 -m polycontact.warm      (Debian's python3: YADE's numba; .venv/bin/python: refsolver's)

Prints the cache directory and the seconds it took.
"""
import sys
import time

import numpy as np


def compile_kernels():
    from heapcore.particles import generate
    from polycontact.model import ContactModel, Material
    from polycontact.scene import SceneModel, half_plane, polygon_wall
    parts = generate("4x4-5.5", 3, 1)
    r = float(parts.circumradius.max())
    for m in (ContactModel(parts, Material(), 1e-5, 1e-3),
              SceneModel(parts, Material(), 1e-5, 1e-3, gravity=(1.0, -9.81), base=0,
                         walls=[half_plane((0.0, 0.0), (0.0, 1.0)), half_plane((0.1, 0.0), (-1.0, 0.0), velocity=(0.0, 0.01)),
                                polygon_wall([(-0.1, -0.01), (0.1, -0.01), (0.1, 0.0), (-0.1, 0.0)], omega=0.1)])):
        for k, x in enumerate((0.0, 1.2 * r, 2.4 * r)):  # touching: check_created compiles polygon_overlap
            m.activate(x, 0.9 * r, 0.0, 0.0, 0.0, 0.0, 0.0)
        m.start_averaging()
        for _ in range(3):
            pos = m.positions().copy()
            m.contact_forces(pos, np.zeros_like(pos))
        m.guard.check(m)
        m.base_table()
        m.contact_table()


if __name__ == "__main__":
    t = time.perf_counter()
    import numba
    import polycontact.numba_setup  # noqa: F401
    compile_kernels()
    print(f"polycontact.warm: kernels compiled in {numba.config.CACHE_DIR} ({time.perf_counter() - t:.0f} s)")
    sys.stdout.flush()
