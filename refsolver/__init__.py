"""heapdip's reference polygon solver: the model of Matuttis (1998), Appendix A, as docs/model.md
states it, integrated by the paper's Gear predictor-corrector or by leapfrog.

refsolver is the numba engine alone: ``gear`` and ``leapfrog`` (the integrators), ``dynamics``
(their steps, compiled), ``simulation`` (the engine: the contact model of ``polycontact``
advanced in time), ``run`` and ``cli``. The contact model itself (geometry, law, neighbour list)
lives in ``polycontact``, shared with YADE's polygon2d engine; the configuration, the protocols
and the run record in ``heapcore``.
"""
from heapcore import __version__  # noqa: F401  (refsolver's heaps are the core's version)
