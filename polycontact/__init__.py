"""The paper's contact model of two polygons, compiled with numba (Matuttis 1998, Appendix A;
docs/model.md): shared by refsolver and YADE's polygon2d contact engine.

- ``geometry``: the overlap of two convex polygons and of a polygon with the base;
- ``contact_law``: the law of one contact and its kinematics (plain Python: compiled here,
  called as it is by YADE's cgal path);
- ``forces``: every contact force at one state; ``step``: the forces of a step for an engine
  that integrates by itself, their history committed;
- ``neighbours``: the Verlet list on a cell grid; ``model``: the contact model's state and
  parameters (``Material``, ``State``, ``ContactModel``); ``blowup``: the states a run must not
  go on from; ``numba_setup``: the threading layer and the kernel cache.

Nothing here imports numba at package import time.
"""
