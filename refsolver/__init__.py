"""heapdip's reference polygon solver: the model of Matuttis (1998), Appendix A, as MODEL.md states it.

Modules, one physical concept each: ``particles`` (the heptagon generator, numpy only),
``geometry`` (overlap of convex polygons), ``forces`` (the contact law), ``gear`` (the
integrator), ``neighbours`` (Verlet list on a cell grid), ``dynamics`` (the step), ``simulation``
(state and loop), ``protocols`` (wedge and layered), ``config``, ``run``, ``cli``.
Nothing here imports numba at package import time, so the YADE scripts can use
``refsolver.particles`` under Debian's Python.
"""
__version__ = "0.2.0"
