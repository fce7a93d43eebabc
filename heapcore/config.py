"""Run configuration: every docs/model.md parameter, its default (the paper's, but for the time step:
``stable_dt``), its check; the time-step rules. No numba here (YADE's scripts use it too).

A configuration comes from defaults, then a TOML file, then command-line flags. ``validate``
checks every value before any work starts and raises ConfigError with one line naming it.
"""
from __future__ import annotations

import math
from types import SimpleNamespace
import os
import tomllib
from dataclasses import asdict, dataclass, fields
from typing import ClassVar
from pathlib import Path

from heapcore.errors import ConfigError  # noqa: F401  (one error type for every bad value)
from heapcore.particles import ParticleSpec


PAPER_DT_FACTOR = 0.1 * math.pi  # the paper's rule (A.6): dt = 0.1 pi sqrt(m_min / Y)
GEAR_DT_FRACTION = 0.5  # Gear's default and limit: this fraction of the paper's rule
LEAPFROG_DT_FRACTION = 1.0  # leapfrog's: the paper's rule itself
# refsolver's integrators, each with the largest fraction of the paper's rule it is stable at,
# which is also its default time step (docs/refsolver.md, "The time step")
DT_LIMIT_FRACTION = {"gear": GEAR_DT_FRACTION, "leapfrog": LEAPFROG_DT_FRACTION}
MIN_SNAPSHOT_EVERY = 0.01  # s: the protocols' safe points come every 1-10 ms; finer would be noise
# Bounds on sizes, so that a typing slip ends in one line instead of a run that allocates for
# minutes or never ends (issue 24). The paper's heaps: 2000-4000 particles of 2-5.5 mm, dt 1e-5 s.
MAX_PARTICLES = 100_000  # 25 times the paper's largest heap: weeks of one core for refsolver
MIN_AXIS = 0.1e-3  # m: a full ellipse axis; below it dt falls under MIN_DT at the paper's Y
MAX_AXIS_OF_DROP = 0.25  # the largest full axis, as a fraction of the drop height (a particle must fall)
MIN_DT = 1e-7  # s: 100 times below the paper's smallest step; a heap would take > 1e8 steps
MAX_DROP_HEIGHT = 10.0  # m: 25 times the paper's 0.4 m (a fall of 1.4 s); higher only waits
# The first step's own scale: a particle reaching the base at the fall's speed moves at most this
# fraction of its smallest full axis in one step (the paper's heaps: 0.007), so that a soft Y, a
# heavy rho2d or a high drop cannot put it through the base or another particle in a step
MAX_STEP_OF_AXIS = 0.5


# The two readings of the contact law (docs/model.md "Two readings of the contact law"), each as
# the values of its switches; a run's own value of a switch (a RunConfig field not None or "")
# overrides its reading's. paper1998: Appendix A as printed. hgm2014: the author's later
# published code, HGM_DEM_2D (Matuttis and Chen, Understanding the Discrete Element Method,
# Wiley 2014; its DEM_findForce, DEM_overlap and wall data).
LAW_READINGS = {
    "paper1998": {"force_point": "chord", "tangential_damping": 1.0, "tangential_cut": "sum",
                  "length_factor": 1.0, "approach_cap": 0.0, "floor_thickness": 0.0},
    "hgm2014": {"force_point": "centroid", "tangential_damping": 0.25, "tangential_cut": "spring",
                "length_factor": 4.0, "approach_cap": 4.0, "floor_thickness": 0.006},
}
LAW_SWITCHES = tuple(LAW_READINGS["paper1998"])
TANGENTIAL_CUTS = ("sum", "spring")
# Gear (two correctors) at the paper's rule itself is stable when the tangential damping is at
# most this prefactor: measured on the caged heap and the 600-particle wedge (docs/refsolver.md,
# "The time step"); the damping ratio of the caged rotation falls from about 0.75 to 0.19
GEAR_RULE_DAMPING = 0.25


def law_switches(cfg: "RunConfig") -> dict:
    """The run's contact law, every switch of LAW_SWITCHES resolved: the run's own value where it
    gives one, else its reading's (cfg.law)."""
    reading = LAW_READINGS[cfg.law]
    return {k: reading[k] if getattr(cfg, k) in (None, "") else getattr(cfg, k) for k in LAW_SWITCHES}


def law_label(cfg: "RunConfig") -> str:
    """The reading in words: its name, with the switches set apart from it ("paper1998 +
    tangential_damping 0.25, tangential_cut spring")."""
    reading, law = LAW_READINGS[cfg.law], law_switches(cfg)
    own = [f"{k} {law[k]:g}" if isinstance(law[k], float) else f"{k} {law[k]}"
           for k in LAW_SWITCHES if law[k] != reading[k]]
    return cfg.law + (" + " + ", ".join(own) if own else "")


def kernel_switches(cfg: "RunConfig") -> dict:
    """The law's switches under the names of the kernels' material (polycontact.model.Material),
    but the force point."""
    law = law_switches(cfg)
    return {"damping_t": law["tangential_damping"], "spring_cut": law["tangential_cut"] == "spring",
            "length_factor": law["length_factor"], "approach_cap": law["approach_cap"],
            "floor_thickness": law["floor_thickness"]}


def resolve_law(cfg: "RunConfig") -> "RunConfig":
    """cfg with every switch of its law set (law_switches), so that run.json records them all."""
    for k, v in law_switches(cfg).items():
        setattr(cfg, k, v)
    return cfg


def tangential_stiffness(Y: float) -> float:
    """Y_t = 2/7 Y (N/m), the tangential stiffness of the paper's law (A.5), from the normal Y."""
    return 2.0 / 7.0 * Y


def paper_dt(m_min: float, Y: float) -> float:
    """The paper's time step (A.6): dt = 0.1 pi sqrt(m_min / Y), s (m_min in kg, Y in N/m)."""
    return PAPER_DT_FACTOR * math.sqrt(m_min / Y)


def stable_dt(m_min: float, Y: float, integrator: str = "gear") -> float:
    """refsolver's default time step for the integrator, s: for Gear half the paper's rule,
    dt = 0.05 pi sqrt(m_min / Y); for leapfrog the rule itself.

    At the paper's rule the Gear corrector (two iterations) is unstable for the velocity-damped
    modes of a particle caged by several contacts (its rotation against the tangential springs
    and dampers, damping ratio about 0.75 at omega dt about 0.6): a heap of monodisperse
    heptagons never comes to rest and creeps, flattening by several degrees. At 1/1.5 of the
    rule the same heap comes to rest; half the rule leaves a margin. docs/refsolver.md "The time
    step" has the measurements. Leapfrog, with one force evaluation per step, is stable
    there: at a damping ratio of 0.75 its limit is omega dt of about 1.0."""
    return DT_LIMIT_FRACTION[integrator] * paper_dt(m_min, Y)


def dt_limit_fraction(cfg: "RunConfig") -> float:
    """The largest fraction of the paper's rule at which the run's integrator is stable under its
    law, which is also its default: DT_LIMIT_FRACTION, but Gear at the rule itself (1) when the
    tangential damping is at most GEAR_RULE_DAMPING (docs/refsolver.md, "The time step")."""
    if cfg.integrator == "gear" and law_switches(cfg)["tangential_damping"] <= GEAR_RULE_DAMPING:
        return 1.0
    return DT_LIMIT_FRACTION[cfg.integrator]


def dt_fraction(cfg: "RunConfig") -> float:
    """The run's time step as a fraction of the paper's rule: cfg.dt_fraction if given, else
    the default of its integrator under its law (dt_limit_fraction)."""
    return cfg.dt_fraction if cfg.dt_fraction is not None else dt_limit_fraction(cfg)


def time_step(cfg: "RunConfig", m_min: float) -> float:
    """The run's dt, s: cfg.dt if given, else ``dt_fraction(cfg)`` of the paper's rule."""
    return cfg.dt or dt_fraction(cfg) * paper_dt(m_min, cfg.Y)


def _formula(fraction: float) -> str:
    """The rule at ``fraction`` of the paper's, as text: 'f pi sqrt(m_min / Y)'."""
    return f"{fraction * PAPER_DT_FACTOR / math.pi:g} pi sqrt(m_min / Y)"


def dt_rule(cfg: "RunConfig", m_min: float) -> dict:
    """run.json's record of the time-step rule (postprocess.compare keys configurations on it)."""
    paper, fraction = paper_dt(m_min, cfg.Y), dt_fraction(cfg)
    return {"formula": _formula(fraction), "fraction_of_paper_rule": fraction,
            "paper_rule_s": paper, "value_s": fraction * paper,
            "explicit_dt": cfg.dt is not None, "forced": cfg.force_dt}


MAX_TOML_BYTES = 1 << 20  # a config or sweep file is a few kB; /dev/zero would be read forever


def read_toml(path) -> dict:
    """The tables of a TOML file; a one-line ConfigError when it cannot be read or decoded, is
    no regular file (a device, a directory, a pipe) or is larger than MAX_TOML_BYTES."""
    p = Path(path)
    if p.exists() and not p.is_file():
        raise ConfigError(f"{path}: cannot read TOML: not a regular file")
    try:
        with open(p, "rb") as fh:
            data = fh.read(MAX_TOML_BYTES + 1)
        if len(data) > MAX_TOML_BYTES:
            raise ConfigError(f"{path}: cannot read TOML: larger than {MAX_TOML_BYTES} bytes (not a config file)")
        return tomllib.loads(data.decode("utf-8"))
    except UnicodeDecodeError:
        raise ConfigError(f"{path}: cannot read TOML: not UTF-8 text") from None
    except (OSError, tomllib.TOMLDecodeError) as e:
        raise ConfigError(f"{path}: cannot read TOML: {e}") from None


@dataclass
class RunConfig:
    protocol: str = "wedge"  # wedge | layered
    particles: str = "4x5"  # full ellipse axes in mm (docs/model.md)
    n: int = 2600
    seed: int = 1
    rho2d: float = 5000.0  # kg/m^2
    Y: float = 1e7  # N/m
    mu: float = 0.6
    mu_base: float | None = None  # the base's friction coefficient; None: mu (the paper has one)
    gamma_n: float = 0.5
    # the normal dashpot spread along the chord, against rocking (forces.rocking_couple): not the
    # paper's law, which has 0
    rocking_damping: float = 0.0
    g: float = 9.81  # m/s^2
    integrator: str = "gear"  # gear (the paper's) | leapfrog (YADE's and LIGGGHTS')
    dt: float | None = None  # s; None: dt_fraction of the paper's rule
    dt_fraction: float | None = None  # of the paper's rule 0.1 pi sqrt(m_min / Y); None: the integrator's
    force_dt: bool = False  # accept a dt above the engine's limit (the paper's own rule, say)
    # the reading of the contact law (LAW_READINGS): paper1998 (Appendix A as printed) | hgm2014
    # (the author's later code); each switch below, when given, overrides the reading's
    law: str = "paper1998"
    force_point: str = ""  # chord (paper1998) | centroid (hgm2014); "": the reading's
    tangential_damping: float | None = None  # prefactor of sqrt(m_t Y_t) v_t: 1 (paper1998), 0.25 (hgm2014)
    tangential_cut: str = ""  # sum (paper1998: only the sum cut) | spring (hgm2014: the spring cut first, kept)
    length_factor: float | None = None  # l = length_factor l1 l2 / (l1 + l2): 1 (paper1998), 4 (hgm2014)
    approach_cap: float | None = None  # normal damping on approach at most this x F_el: 0 = none (paper1998), 4
    floor_thickness: float | None = None  # m: 0 = the half-plane (paper1998), 0.006 = hgm2014's slab
    drop_height: float = 0.40  # m above the base
    release_speed: float = 0.2  # m/s downwards
    release_rate: float = 200.0  # particles per second (wedge); not in the paper
    source_x: float = 0.0  # m
    # wedge: > 0 raises the source with the heap, this far (m) above its top (not the paper's,
    # whose source stays at drop_height; protocols.rising_source); 0: fixed at drop_height
    source_gap: float = 0.0
    ballistic: bool = True  # create falling particles low with the free-fall velocity
    layer_angle_deg: float = 45.0  # layered: flanks of the stack of layer widths
    layer_gap: float = 0.25  # layered: release height above the surface, in mean diameters
    layer_settle_time: float = 0.05  # layered: s of settling allowed per layer before the next
    settle_speed: float = 0.01  # m/s: largest speed below which the heap counts as settled
    settle_ke: float = 1e-8  # J: mean kinetic energy per particle below which it is settled
    settle_max_time: float = 5.0  # s after the last release
    average_time: float = 0.05  # s over which base forces are averaged
    snapshot_every: float = 0.0  # s of simulated time between snapshots of the growing heap; 0: none
    skin: float = 0.3  # neighbour skin in mean diameters
    max_overlap: float = 0.5  # blow-up: an overlap deeper than this fraction of the smaller area
    domain_half_width: float = 10.0  # m: blow-up when a particle goes farther from x = 0
    max_energy_gain: float = 0.1  # blow-up: kinetic + potential energy above (1 + this) x the input
    threads: int = 0  # numba threads; 0 = the idle cores (numba_setup.idle_cores)
    out: str = ""
    overwrite: bool = False

    # the integrators this engine has (a subclass for another engine narrows it)
    INTEGRATORS: ClassVar[tuple] = tuple(DT_LIMIT_FRACTION)

    @classmethod
    def from_toml(cls, path, base: "RunConfig | None" = None) -> "RunConfig":
        """The config of a TOML file over ``base`` (or the defaults): its keys in the tables of
        the parts ([material], [release], ...; ``PARTS``) or, as in files written before the
        parts, at the top level."""
        cfg = base or cls()
        try:
            flat = flatten_parts(read_toml(path), cls)
        except ConfigError as e:  # named by its file once (the reader's own lines name it already)
            raise ConfigError(str(e) if str(e).startswith(f"{path}:") else f"{path}: {e}") from None
        for name, value in flat.items():
            setattr(cfg, name, value)
        return cfg

    def to_dict(self) -> dict:
        return asdict(self)

    def part(self, name: str) -> dict:
        """The values of one part of the config (``PARTS``), by field name."""
        return {f: getattr(self, f) for f in part_fields(type(self), name)}


# The configuration's parts: each field in one, each part checked by its own function below
# (``PART_CHECKS``), a TOML file's tables named after them. A field of an engine's own subclass
# (YADE's contact, thickness) is in the part "own".
PARTS = {
    "heap": ("the heap: protocol, particles (docs/model.md), their number and seed",
             ("protocol", "particles", "n", "seed")),
    "material": ("the material of docs/model.md: density, stiffness, friction, damping, gravity",
                 ("rho2d", "Y", "mu", "mu_base", "gamma_n", "rocking_damping", "g")),
    "law": ("the reading of the contact law and its switches (docs/model.md, 'Two readings')",
            ("law", "force_point", "tangential_damping", "tangential_cut", "length_factor", "approach_cap",
             "floor_thickness")),
    "release": ("how the particles come: the wedge's source, the layered sequence's layers",
                ("drop_height", "release_speed", "release_rate", "source_x", "source_gap", "ballistic",
                 "layer_angle_deg", "layer_gap", "layer_settle_time")),
    "settle": ("when the heap is at rest, and the window of the base forces' average",
               ("settle_speed", "settle_ke", "settle_max_time", "average_time")),
    "numerics": ("the integrator, its time step, the neighbour skin, the threads",
                 ("integrator", "dt", "dt_fraction", "force_dt", "skin", "threads")),
    "guard": ("the blow-up guard: when a run that has gone wrong is stopped as failed",
              ("max_overlap", "domain_half_width", "max_energy_gain")),
    "output": ("what is written where: snapshots, the run directory",
               ("snapshot_every", "out", "overwrite")),
}
ENGINE_PART = "own"  # not "engine": a [[config]] names its engine with that key


def part_fields(config_class, name: str) -> tuple:
    """The fields of a part; the part "own" holds those of config_class in no other part."""
    if name == ENGINE_PART:
        listed = {f for _, names in PARTS.values() for f in names}
        return tuple(f.name for f in fields(config_class) if f.name not in listed)
    return PARTS[name][1]


def part_of(name: str) -> str:
    """The part a field belongs to."""
    return next((part for part, (_, names) in PARTS.items() if name in names), ENGINE_PART)


def lift_parts(data: dict) -> dict:
    """A TOML table whose keys sit in the tables of their parts ([material] mu = 0.3), at the top
    level (configs written before the parts), or both, as one flat table (dashes as
    underscores). A key in the wrong part, or given twice, is refused in one line; whether a
    key exists at all is the config class's to say (``flatten_parts``)."""
    flat = {}

    def put(key, value, part=None):
        name = key.replace("-", "_")
        if part is not None and part_of(name) != part:
            where = part_of(name)
            raise ConfigError(f"key {key!r} belongs in [{where}], not [{part}]" if where != ENGINE_PART
                              else f"unknown key {key!r} in [{part}]")
        if name in flat:
            raise ConfigError(f"key {key!r} given twice (at the top level and in [{part_of(name)}])")
        flat[name] = value
    for key, value in data.items():
        if isinstance(value, dict) and (key in PARTS or key == ENGINE_PART):
            for k, v in value.items():
                put(k, v, key)
        else:
            put(key, value)
    return flat


def flatten_parts(data: dict, config_class=None) -> dict:
    """``lift_parts``, and every key one of config_class's (RunConfig's by default)."""
    flat = lift_parts(data)
    names = {f.name for f in fields(config_class or RunConfig)}
    unknown = [k for k in flat if k not in names]
    if unknown:
        raise ConfigError(f"unknown key {unknown[0]!r}")
    return flat


# the parameters that one protocol uses and the other does not look at (heapcore.protocols)
PROTOCOL_ONLY = {"wedge": ("release_rate", "source_gap", "ballistic"),
                 "layered": ("layer_angle_deg", "layer_gap", "layer_settle_time")}


def unused_settings(cfg: RunConfig) -> str | None:
    """One line naming the parameters set apart from their defaults that cfg's protocol does not
    use (a --release-rate of a layered heap, say), or None: a command warns with it."""
    default = type(cfg)()
    unused = [f"{name} = {getattr(cfg, name)!r}" for protocol, names in PROTOCOL_ONLY.items()
              if protocol != cfg.protocol for name in names if getattr(cfg, name) != getattr(default, name)]
    if not unused:
        return None
    return f"the {cfg.protocol} protocol does not use {', '.join(unused)}: no effect on this heap"


def base_friction(cfg: RunConfig) -> float:
    """The base's friction coefficient: mu_base if given, else the particles' mu."""
    return cfg.mu if cfg.mu_base is None else cfg.mu_base


def _need(ok, what):
    if not ok:
        raise ConfigError(what)


def _positive(cfg, *names):
    for name in names:
        v = getattr(cfg, name)
        _need(isinstance(v, (int, float)) and math.isfinite(v) and v > 0, f"{name} = {v!r} must be a positive number")


def _check_types(cfg):
    """Types first: a TOML file can hold anything."""
    for f in fields(cfg):
        v = getattr(cfg, f.name)
        kind = f.type if isinstance(f.type, str) else getattr(f.type, "__name__", str(f.type))
        if kind.startswith("float"):
            _need((v is None and "None" in kind) or (isinstance(v, (int, float)) and not isinstance(v, bool)),
                  f"{f.name} = {v!r} must be a number")
            _need(v is None or math.isfinite(v), f"{f.name} = {v!r} must be a finite number")
        elif kind == "int":
            _need(isinstance(v, int) and not isinstance(v, bool), f"{f.name} = {v!r} must be an integer")
        elif kind == "bool":
            _need(isinstance(v, bool), f"{f.name} = {v!r} must be true or false")
        elif kind == "str":
            _need(isinstance(v, str), f"{f.name} = {v!r} must be a string")


def _spec(cfg) -> ParticleSpec:
    try:
        return ParticleSpec.parse(cfg.particles)
    except ValueError as e:
        raise ConfigError(str(e)) from None


def _axes(cfg) -> tuple[float, float]:
    """The smallest and the largest full axis of the particles (m)."""
    spec = _spec(cfg)
    return min(spec.a_range[0], spec.b_range[0]), max(spec.a_range[1], spec.b_range[1])


def check_heap(cfg):
    _need(cfg.protocol in ("wedge", "layered"), f"protocol {cfg.protocol!r} is not wedge or layered")
    _spec(cfg)
    _need(isinstance(cfg.n, int) and cfg.n >= 1, f"n = {cfg.n!r} must be a positive integer")
    _need(cfg.n <= MAX_PARTICLES, f"n = {cfg.n} exceeds the bound of {MAX_PARTICLES} particles")
    _need(isinstance(cfg.seed, int) and cfg.seed >= 0, f"seed = {cfg.seed!r} must be a non-negative integer")
    smallest = _axes(cfg)[0]
    _need(smallest >= MIN_AXIS, f"particles {cfg.particles!r}: an axis of {smallest * 1e3:g} mm is below "
          f"the bound of {MIN_AXIS * 1e3:g} mm")


def check_material(cfg):
    _positive(cfg, "g")
    check_contact_material(cfg.rho2d, cfg.Y, cfg.mu, cfg.mu_base, cfg.gamma_n, cfg.rocking_damping)


def check_contact_material(rho2d, Y, mu, mu_base, gamma_n, rocking_damping):
    """The material of the area-overlap law, wherever it is set (a run's material part, YADE's
    ``AreaOverlap``): one ConfigError line for the first value out of range."""
    for name, v in (("rho2d", rho2d), ("Y", Y), ("mu", mu), ("mu_base", mu_base), ("gamma_n", gamma_n),
                    ("rocking_damping", rocking_damping)):
        _need(not _number(v) or math.isfinite(v), f"{name} = {v!r} must be a finite number")
    values = SimpleNamespace(rho2d=rho2d, Y=Y)
    _positive(values, "rho2d", "Y")
    _need(_number(mu) and 0 <= mu <= 10, f"mu = {mu!r} must lie in [0, 10]")
    _need(mu_base is None or _number(mu_base) and 0 <= mu_base <= 10, f"mu_base = {mu_base!r} must lie in [0, 10]")
    _need(_number(gamma_n) and 0 <= gamma_n <= 10, f"gamma_n = {gamma_n!r} must lie in [0, 10]")
    _need(_number(rocking_damping) and 0 <= rocking_damping <= 100,
          f"rocking_damping = {rocking_damping!r} must lie in [0, 100]")


def _number(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def check_law(cfg):
    _need(cfg.law in LAW_READINGS, f"law {cfg.law!r} is not one of the readings: {', '.join(LAW_READINGS)}")
    _need(cfg.force_point in ("", "chord", "centroid"), f"force_point {cfg.force_point!r} is not chord or centroid")
    _need(cfg.tangential_cut in ("",) + TANGENTIAL_CUTS,
          f"tangential_cut {cfg.tangential_cut!r} is not {' or '.join(TANGENTIAL_CUTS)}")
    _need(cfg.tangential_damping is None or 0 <= cfg.tangential_damping <= 10,
          f"tangential_damping = {cfg.tangential_damping!r} must lie in [0, 10]")
    _need(cfg.length_factor is None or 0.1 <= cfg.length_factor <= 10,
          f"length_factor = {cfg.length_factor!r} must lie in [0.1, 10]")
    _need(cfg.approach_cap is None or 0 <= cfg.approach_cap <= 1000,
          f"approach_cap = {cfg.approach_cap!r} must lie in [0, 1000] (0: no cap)")
    _need(cfg.floor_thickness is None or 0 <= cfg.floor_thickness <= 1,
          f"floor_thickness = {cfg.floor_thickness!r} m must lie in [0, 1] (0: the half-plane)")


def check_release(cfg):
    _positive(cfg, "drop_height", "release_rate", "layer_settle_time", "layer_gap")
    largest = _axes(cfg)[1]
    _need(largest <= MAX_AXIS_OF_DROP * cfg.drop_height,
          f"particles {cfg.particles!r}: an axis of {largest * 1e3:g} mm exceeds {MAX_AXIS_OF_DROP:g} of the "
          f"drop height {cfg.drop_height:g} m")
    _need(cfg.drop_height <= MAX_DROP_HEIGHT,
          f"drop_height = {cfg.drop_height:g} m exceeds the bound of {MAX_DROP_HEIGHT:g} m")
    _need(cfg.release_speed >= 0, f"release_speed = {cfg.release_speed!r} must be >= 0 (downwards)")
    _need(0 <= cfg.source_gap <= 1, f"source_gap = {cfg.source_gap!r} m must lie in [0, 1]")
    _need(0 < cfg.layer_angle_deg < 90, f"layer_angle_deg = {cfg.layer_angle_deg!r} must lie in (0, 90)")


def check_settle(cfg):
    _positive(cfg, "settle_speed", "settle_ke", "settle_max_time", "average_time")


def check_numerics(cfg):
    """The integrator and its step (its limit under the run's law: heapcore.config.dt_limit_fraction),
    the skin, the threads. The step's bound from the particles' masses is ``check_first_step``'s."""
    _positive(cfg, "skin")
    _need(isinstance(cfg.threads, int) and cfg.threads >= 0, f"threads = {cfg.threads!r} must be >= 0")
    cores = os.cpu_count() or 1
    _need(cfg.threads <= cores, f"threads = {cfg.threads} exceeds this machine's {cores} cores")
    _need(cfg.integrator in cfg.INTEGRATORS,
          f"integrator {cfg.integrator!r} is not one of this engine's: {', '.join(cfg.INTEGRATORS)}")
    _need(cfg.dt_fraction is None or cfg.dt_fraction > 0, f"dt_fraction = {cfg.dt_fraction!r} must be a positive number")
    limit = dt_limit_fraction(cfg)
    _need(cfg.force_dt or cfg.dt is not None or dt_fraction(cfg) <= limit * (1 + 1e-12),
          f"dt_fraction = {dt_fraction(cfg):g} of the paper's rule exceeds the stability rule of the "
          f"{cfg.integrator} integrator under this law, {limit:g} of it (use --force-dt to run anyway)")
    if cfg.dt is not None:
        _need(isinstance(cfg.dt, (int, float)) and cfg.dt > 0, f"dt = {cfg.dt!r} must be a positive number")
        _need(cfg.dt >= MIN_DT, f"dt = {cfg.dt:g} s is below the bound of {MIN_DT:g} s")


def check_guard(cfg):
    check_guard_values(cfg.max_overlap, cfg.max_energy_gain)
    _need(cfg.domain_half_width > 0, f"domain_half_width = {cfg.domain_half_width!r} must be a positive number")


def check_guard_values(max_overlap, max_energy_gain):
    """The blow-up guard's bounds, wherever they are set (a run's guard part, ``AreaOverlap``)."""
    _need(_number(max_overlap) and 0 < max_overlap <= 1, f"max_overlap = {max_overlap!r} must lie in (0, 1]")
    _need(_number(max_energy_gain) and 0 < max_energy_gain <= 100,
          f"max_energy_gain = {max_energy_gain!r} must lie in (0, 100]")


def check_output(cfg):
    _need(cfg.snapshot_every == 0 or MIN_SNAPSHOT_EVERY <= cfg.snapshot_every,
          f"snapshot_every = {cfg.snapshot_every!r} s must be 0 (none) or at least {MIN_SNAPSHOT_EVERY:g} s")


PART_CHECKS = {"heap": check_heap, "material": check_material, "law": check_law, "release": check_release,
               "settle": check_settle, "numerics": check_numerics, "guard": check_guard, "output": check_output}


def check_first_step(cfg, m_min: float):
    """Across the parts, with the lightest particle's mass m_min (kg/m): the time step within
    the integrator's limit and above MIN_DT, and a first step that resolves the fall onto the base."""
    limit = dt_limit_fraction(cfg)
    if cfg.dt is not None and not cfg.force_dt:
        most = limit * paper_dt(m_min, cfg.Y)
        _need(cfg.dt <= most * (1 + 1e-12), f"dt = {cfg.dt:g} s exceeds the stability rule "
              f"{_formula(limit)} = {most:.4g} s of the {cfg.integrator} integrator (use --force-dt to run anyway)")
    dt = time_step(cfg, m_min)
    _need(dt >= MIN_DT, f"the time step {dt:.3g} s (from the particles, Y and the dt rule) is below the "
          f"bound of {MIN_DT:g} s")
    smallest = _axes(cfg)[0]
    speed = math.sqrt(cfg.release_speed ** 2 + 2.0 * cfg.g * cfg.drop_height)  # at the base
    _need(speed * dt <= MAX_STEP_OF_AXIS * smallest,
          f"the first step does not resolve the fall: at {speed:.3g} m/s (from drop_height, g and release_speed) "
          f"a particle moves {speed * dt:.3g} m in one step of dt = {dt:.3g} s (from the particles, rho2d, Y "
          f"and the dt rule), more than {MAX_STEP_OF_AXIS:g} of its smallest axis, {smallest * 1e3:g} mm")


def validate(cfg: RunConfig, m_min: float | None = None):
    """Check every value, the types first, then each part by its own check (``PART_CHECKS``),
    then, given the lightest particle's mass m_min, the first step (``check_first_step``);
    raise ConfigError naming the first bad one."""
    _check_types(cfg)
    for check in PART_CHECKS.values():
        check(cfg)
    if m_min is not None:
        check_first_step(cfg, m_min)
