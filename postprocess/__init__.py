"""heapdip post-processing: reads run directories of the data contract and measures them.

Layers (docs/ARCHITECTURE.md): :mod:`heapcore.contract` reads and writes run directories
(stdlib + numpy only, importable under YADE's Python); the compute objects
(:mod:`.surface`, :mod:`.repose`, :mod:`.pressure`, :mod:`.balance`) measure a run;
:mod:`.summary` and :mod:`.compare` combine them; :mod:`.plot` draws; :mod:`.cli` is the command line.
"""
from heapcore import __version__  # noqa: E402,F401  (heapdip has one version: heapcore's)
from postprocess.defaults import FLANK_WINDOW, MIN_PER_BIN


def load(path):
    """The run directory at ``path``, read and checked against the data contract (a
    :class:`heapcore.contract.Run`; ``ContractError`` names what is wrong)."""
    from heapcore.contract import read_run
    return read_run(path)


def measure(run, min_per_bin: int | None = None, flank_window=None):
    """Every measure of a run (a Run or a path), measured as ``heapdip-post profile`` measured it:
    what is not given is taken from the run's ``summary.json`` when the run has one (the bins and
    the flank window it was profiled with), so the API and the command line give one answer;
    otherwise the command line's defaults (12 base particles per bin and half, or fewer when a
    small heap has too few; flanks over 0.2-0.8 h). A number given is kept as given. Returns a
    :class:`postprocess.summary.Measurement` (``.profile``, ``.repose``, ``.balance``,
    ``.strata``, ``.surface``, ``.not_a_heap``)."""
    import json
    from postprocess.summary import measure as _measure
    run = load(run) if not hasattr(run, "particles") else run
    profiled = {}
    try:
        profiled = json.loads((run.path / "summary.json").read_text())
    except (OSError, ValueError):
        pass
    if min_per_bin is None and "min_per_bin" in profiled:
        min_per_bin = int(profiled["min_per_bin"])
    if flank_window is None:
        flank_window = tuple(profiled.get("flank_window", FLANK_WINDOW))
    return _measure(run, MIN_PER_BIN if min_per_bin is None else min_per_bin, tuple(flank_window),
                    fewer_if_needed=min_per_bin is None)
