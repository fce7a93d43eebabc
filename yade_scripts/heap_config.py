"""YADE's configuration of a heap: RunConfig with YADE's defaults and its own parameters (the
contact engine, the prism thickness). Imports neither YADE nor numba: the sweep reads it too
(yade_scripts/sweep_engine.py)."""
from dataclasses import dataclass
from typing import ClassVar

from heapcore.config import RunConfig


@dataclass
class YadeHeapConfig(RunConfig):
    """RunConfig with YADE's defaults for a small heap (minutes) and its own parameters
    (yade_scripts/heap.py; in a module of its own, so that a sweep knows them without YADE).

    With a few dozen prisms only the layered sequence makes a heap: poured from a point (the
    wedge sequence), they spread into a carpet one particle thick, in YADE as in refsolver
    (docs/yade.md). The wedge defaults below are for runs of a few hundred."""
    protocol: str = "layered"
    n: int = 30
    particles: str = "4x4-5.5"
    contact: str = "polygon2d"  # polygon2d | cgal (yade_scripts/yade_engine.CONTACTS; heap.py checks it)
    force_point: str = ""  # "": the contact engine's own (polygon2d: chord, the paper's; cgal: centroid)
    drop_height: float = 0.10  # m: low, so that a few dozen prisms make a heap, not a carpet
    release_speed: float = 1.0  # m/s: 10 mm apart at the source at 100/s (no collisions in the air)
    release_rate: float = 100.0  # particles per second
    settle_max_time: float = 1.0  # s
    average_time: float = 0.02  # s
    thickness: float = 0.005  # m: prism thickness t (the 2D results do not depend on it)
    # YADE's NewtonIntegrator is a leapfrog; its default time step is the paper's own rule, where
    # leapfrog is stable (heapcore.config.DT_LIMIT_FRACTION; docs/yade.md)
    integrator: str = "leapfrog"
    INTEGRATORS: ClassVar[tuple] = ("leapfrog",)
    out: str = "runs/yade-heap"


def contact_force_point(cfg: YadeHeapConfig) -> YadeHeapConfig:
    """force_point "" is the contact engine's own: the chord's middle for polygon2d (the
    paper's, left to the law's default), the overlap's centroid for cgal (YADE's contact point)."""
    if cfg.force_point == "" and cfg.contact == "cgal":
        cfg.force_point = "centroid"
    return cfg
