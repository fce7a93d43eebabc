"""The engines a sweep can run, registered by name (issue 36): the core knows none of them.

Each engine describes itself in its own package, as an ASE calculator does: refsolver in
``refsolver/sweep_engine.py``, YADE in ``yade_scripts/sweep_engine.py``, LIGGGHTS in
``liggghts_adapter/sweep_engine.py``. Each is a ``SweepEngine``: its configuration of one heap from
a sweep file's keys (validated, with the engine's own defaults), the command that builds it,
whether an unfinished one resumes and the command that does, the binaries it needs and a
work estimate for the progress line.

They are found through the entry-point group ``heapdip.engines`` (pyproject.toml names the
three; ``make setup`` installs them; a checkout's own pyproject.toml is read too, for YADE's
Python, which cannot see the install), and any package can add one there. A script or a test
adds one with ``register`` (tests/toy_engine.py does).
"""
from __future__ import annotations

from importlib import import_module
from importlib.metadata import entry_points
from pathlib import Path

GROUP = "heapdip.engines"
_REGISTRY: dict[str, "SweepEngine"] = {}
_LOADED = False


class SweepEngine:
    """How a sweep builds the heaps of one engine. ``name`` is the [[config]]'s ``engine``;
    ``binaries``: one of them must be on PATH for the engine to run (empty: Python alone);
    ``takes_base``: whether the sweep's [base] and [grid] keys apply to its configurations;
    ``heptagons``: whether its particles are heapcore.particles' heptagons of the run's spec and
    seed under the polygon law (a run written before the law's reading was recorded is then
    the paper's).
    A job (``heapcore.ensemble.Job``) carries its ``cfg`` (from ``config``), ``seed``, ``keys``
    (the [[config]] table as written) and ``out`` (its run directory)."""

    name = ""
    binaries: tuple[str, ...] = ()
    takes_base = True  # whether the sweep's [base] and [grid] (RunConfig keys) apply to its heaps
    heptagons = False  # whether its particles are heapcore.particles' (and its law the polygon law)

    def config(self, keys: dict, seed: int, out: str):
        """The validated configuration of one heap from its [[config]] keys (without name,
        engine and seeds), or a one-line ConfigError. It has at least ``out`` and ``seed``."""
        raise NotImplementedError

    def start(self, job, threads: int) -> list[str]:
        """The command that builds the heap from nothing, from the repository's root."""
        raise NotImplementedError

    def resumes(self, job) -> bool:
        """Whether an interrupted heap goes on from its checkpoint (else it starts again)."""
        return False

    def resume(self, job, threads: int) -> list[str]:
        raise NotImplementedError

    def work(self, job) -> float:
        """Estimated particle-steps of the whole heap (only the ratios between heaps matter)."""
        return 1.0

    def configuration_parts(self, meta: dict) -> tuple[dict, list[str]]:
        """What sets a run of this engine apart beyond what every run.json says: (entries of
        the configuration's key, words added to its label; heapcore.configuration). Runs of
        the engine's default choices, and runs written before a choice existed, add nothing,
        so that the keys of the heaps measured before still match."""
        return {}, []

    def heaps_version(self, meta: dict) -> str | None:
        """The heapcore version whose heaps a run of this engine is (``heapcore.same_heaps``
        decides whether a sweep keeps it), or None where the version does not set the heap."""
        return None


def register(engine: SweepEngine) -> SweepEngine:
    """Add (or replace) an engine under its name; returns it."""
    if not engine.name:
        raise ValueError("an engine needs a name")
    _REGISTRY[engine.name] = engine
    return engine


def _declared() -> dict[str, str]:
    """name -> "module:attribute" of the engines declared for ``GROUP``: the installed entry
    points, and the checkout's own pyproject.toml (read when heapdip runs from a checkout that pip
    did not install, or under another Python, such as YADE's, that cannot see the install)."""
    found = {ep.name: ep.value for ep in entry_points(group=GROUP)}
    pyproject = Path(__file__).resolve().parents[1] / "pyproject.toml"
    if pyproject.is_file():
        import tomllib
        with open(pyproject, "rb") as fh:
            declared = tomllib.load(fh).get("project", {}).get("entry-points", {}).get(GROUP, {})
        for name, value in declared.items():
            found.setdefault(name, value)
    return found


def _load():
    global _LOADED
    if _LOADED:
        return
    _LOADED = True
    for name, value in _declared().items():
        if name not in _REGISTRY:  # one registered by hand wins
            module, _, attribute = value.partition(":")
            register(getattr(import_module(module), attribute))


def names() -> list[str]:
    _load()
    return sorted(_REGISTRY)


def get(name: str) -> SweepEngine | None:
    """The engine registered as ``name``, or None."""
    _load()
    return _REGISTRY.get(name)


# -- what the polygon engines (refsolver, YADE) share: their configuration is a RunConfig ---------

CHECKPOINT_EVERY = 60.0  # s: sweeps checkpoint often, so that the progress line moves


def polygon_config(config_class, keys: dict, seed: int, out: str):
    """A RunConfig (or subclass) from a [[config]]'s keys, validated and its law resolved; a
    one-line ConfigError for an unknown key or a value out of range."""
    from dataclasses import fields
    from heapcore.config import ConfigError, resolve_law, validate
    names = {f.name for f in fields(config_class)} - {"out", "seed", "overwrite", "threads"}
    bad = sorted(k for k in keys if k.replace("-", "_") not in names)
    if bad:
        raise ConfigError(f"unknown key(s) {', '.join(bad)}")
    cfg = config_class(**{k.replace("-", "_"): v for k, v in keys.items()})
    cfg.seed, cfg.out = seed, out
    validate(cfg)
    return resolve_law(cfg)


def config_flags(cfg) -> list[str]:
    """A RunConfig as command-line flags (heapcore.flags), but for out, threads and overwrite."""
    from dataclasses import fields
    args = []
    for f in fields(cfg):
        v = getattr(cfg, f.name)
        if f.name in ("out", "threads", "overwrite") or v is None:
            continue
        args += [f"--{f.name.replace('_', '-')}", str(v).lower() if isinstance(v, bool) else str(v)]
    return args


def heap_work(cfg) -> float:
    """Estimated particle-steps of a polygon heap: the release (the wedge at its rate; the
    layered sequence at about ten particles a layer), then all of settle_max_time."""
    from heapcore.config import time_step
    from heapcore.particles import generate
    c = cfg
    dt = time_step(c, float(generate(c.particles, c.n, c.seed).mass(c.rho2d).min()))
    release = c.n / c.release_rate if c.protocol == "wedge" else c.n * c.layer_settle_time / 10
    return (0.5 * release + c.settle_max_time + c.average_time) / dt * c.n
