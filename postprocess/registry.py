"""Measurements that register themselves (issue 44, item 5).

A measurement beyond the built-in ones (surface, repose, profile, balance, strata, fold axes:
``postprocess.summary.measure``) is one module that builds a ``Registered`` and calls
``register`` with it, or names it under the entry-point group ``heapdip.measurements`` (one line
in its package's pyproject.toml). From then on, without another edit:
- ``summary.measure`` computes it for every run, after the built-in ones (its ``compute`` gets
  the ``Measurement`` so far and returns its result; ``Measurement.extra[name]`` keeps it);
- summary.json carries its ``summary`` entries under its name;
- ``heapdip-post profile`` prints its ``line``;
- a study's runs.csv carries its ``columns`` (numbers, one per heap), and the study's table.csv
  their mean and standard error per configuration (``study.run_columns``, ``compare.table_of``).
Heaps carried from a study written before it have NaN there.

The built-in measurements keep their hand-written places in summary.json and runs.csv (the data
contract of docs/data_contract.md); a registered one may not reuse their names.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Callable

from heapcore.errors import ConfigError

ENTRY_POINTS = "heapdip.measurements"


@dataclass(frozen=True)
class Registered:
    """``name``: a key of summary.json (and a prefix of nothing else); ``compute(measurement)``:
    its result from the built-in ones; ``summary(result)``: a JSON-safe value for summary.json;
    ``columns``: {column: function of the result giving a number} for the study's runs.csv and
    table.csv; ``line(result)``: one line for ``heapdip-post profile`` (or None)."""
    name: str
    compute: Callable[[Any], Any]
    summary: Callable[[Any], Any]
    columns: dict = field(default_factory=dict)
    line: Callable[[Any], str] | None = None


REGISTRY: dict[str, Registered] = {}
_loaded = False


def register(measurement: Registered) -> Registered:
    """Add a measurement; a ConfigError for a name that summary.json has already, or a column
    that runs.csv or table.csv has already."""
    from postprocess.compare import MEASURES
    from postprocess.study import RUN_COLUMNS
    from postprocess.summary import BUILT_IN_KEYS
    if not measurement.name.isidentifier() or measurement.name in set(BUILT_IN_KEYS) | set(REGISTRY):
        raise ConfigError(f"measurement {measurement.name!r}: not a name, or one that summary.json has already")
    taken = set(RUN_COLUMNS) | set(MEASURES) | {c for m in REGISTRY.values() for c in m.columns}
    clash = sorted(set(measurement.columns) & taken)
    if clash:
        raise ConfigError(f"measurement {measurement.name!r}: column(s) {', '.join(clash)} taken already")
    REGISTRY[measurement.name] = measurement
    return measurement


def unregister(name: str) -> None:
    REGISTRY.pop(name, None)


def registered() -> list[Registered]:
    """The registered measurements in the order they came, those of the entry points first
    (loaded once)."""
    global _loaded
    if not _loaded:
        _loaded = True
        from importlib.metadata import entry_points
        for ep in entry_points(group=ENTRY_POINTS):
            m = ep.load()
            if m.name not in REGISTRY:
                register(m)
    return list(REGISTRY.values())


def column_names() -> list[str]:
    """The runs.csv (and table.csv) columns of every registered measurement, in order."""
    return [c for m in registered() for c in m.columns]


def column_values(extra: dict) -> dict:
    """One run's registered columns from its results (``Measurement.extra``)."""
    return {c: float(f(extra[m.name])) for m in registered() if m.name in extra for c, f in m.columns.items()}
