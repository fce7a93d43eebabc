"""A measurement added in one file (issue 44): the heap's aspect, its height over its foot's
radius, h / R. It registers itself with ``postprocess.registry.register(TOY)`` (one line) and then
appears in summary.json, in ``heapdip-post profile``'s lines, and in a study's runs.csv and
table.csv (tests/test_registry.py)."""
from postprocess.registry import Registered


def aspect(m) -> float:
    """h / R of a measured heap (dimensionless): tan of the angle for a triangle."""
    return m.surface.height / m.repose.radius


TOY = Registered(name="toy_aspect", compute=aspect, summary=lambda a: {"h_over_R": a},
                 columns={"toy_h_over_R": lambda a: a}, line=lambda a: f"h/R {a:.3f}")
