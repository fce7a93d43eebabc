"""heapdip's reference polygon solver: the model of Matuttis (1998), Appendix A, as docs/model.md states it.

Modules, one physical concept each: ``particles`` (the heptagon generator, numpy only),
``geometry`` (overlap of convex polygons), ``forces`` (the contact law), ``gear`` and
``leapfrog`` (the integrators), ``neighbours`` (Verlet list on a cell grid), ``dynamics`` (the step), ``simulation``
(state and loop), ``protocols`` (wedge and layered), ``config``, ``run``, ``cli``.
Nothing here imports numba at package import time, so the YADE scripts can use
``refsolver.particles`` under Debian's Python.
"""
__version__ = "0.5.0"

# Earlier versions whose runs of a protocol are the same heaps as this version's, bit for bit.
# 0.5.0 added the rocking damping (off by default, and then the same arithmetic) and the base's
# forces in the snapshots, so 0.4.0's heaps are its own. 0.4.0's overlap kernel (the clip of
# geometry.py) rounds differently from 0.3's, so the same seed grows another heap of the same
# statistics. (0.3.0 built Gear's heaps as 0.2.1 did, and 0.2.1 changed the layered rule alone.)
SAME_HEAPS: dict[str, tuple[str, ...]] = {"0.4.0": ("wedge", "layered")}


def same_heaps(version: str, protocol: str) -> bool:
    """Whether a run (or checkpoint) of ``protocol`` written by refsolver ``version`` is built
    exactly as this version builds it, so that it may be kept, resumed and compared."""
    return version == __version__ or protocol in SAME_HEAPS.get(version, ())
