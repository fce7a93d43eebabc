"""heapdip's reference polygon solver: the model of Matuttis (1998), Appendix A, as MODEL.md states it.

Only the numpy-only particle generator (:mod:`refsolver.particles`) exists so far; the solver
itself (contact geometry, forces, Gear integration, protocols) is the next step of the project.
Nothing here imports numba at package import time, so the YADE scripts can use
``refsolver.particles`` under Debian's Python.
"""
