"""The contact model's state and parameters, and the engine half that every polygon engine shares.

``ContactModel`` holds the particles, their contacts (the Verlet list, the contact history, the
base's contacts, the averaging of the base forces) and computes the contact forces with the
compiled kernels of this package. It does not integrate: refsolver's ``Simulation`` adds its
integrators (``advance``), YADE's polygon2d engine calls ``contact_forces`` once a step and lets
YADE's NewtonIntegrator move the bodies.

Particles are activated in the generator's order, so the active ones are always the first
``n_active`` rows.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from heapcore.config import RunConfig, kernel_switches, law_switches, tangential_stiffness
from heapcore.particles import Particles
from polycontact.blowup import BlowUpGuard
from polycontact.contact_frame import COL_A, COL_FN, COL_FT, COL_NX, COL_NY, COL_SX, COL_SY
from polycontact.forces import (BASE_COLUMNS, FORCE_POINT_CENTROID, FORCE_POINT_CHORD, N_STATS, PAIR_COLUMNS, Base,
                                Bodies, LawParameters, Outputs, Pairs)
from polycontact.geometry import SEP_UNKNOWN
from polycontact.neighbours import build_pairs, carry_history, pair_index
from polycontact.step import Averages, contact_step

_PAPER = RunConfig()  # the paper's parameters, as the run configuration defines them
FORCE_POINTS = {"chord": FORCE_POINT_CHORD, "centroid": FORCE_POINT_CENTROID}  # the config's names


def half_step_back(v, a, dt):
    """r1 of a particle created with velocity v under the constant acceleration a (each (3,)):
    dt v_{-1/2} = dt (v - dt a / 2), so that its free flight under leapfrog is exact, x(t) = x0 +
    v t + a t^2 / 2 at every step, as in Gear."""
    return [dt * (v[d] - 0.5 * dt * a[d]) for d in range(3)]


@dataclass
class Material:
    """The model's material for the kernels; its defaults are the run configuration's (the
    paper's, heapcore.config.RunConfig), so that they are defined once."""
    rho2d: float = _PAPER.rho2d  # kg/m^2
    Y: float = _PAPER.Y  # N/m
    mu: float = _PAPER.mu
    gamma_n: float = _PAPER.gamma_n
    g: float = _PAPER.g  # m/s^2, acting in -y
    force_point: int = FORCE_POINT_CHORD  # FORCE_POINT_CHORD (the paper) or FORCE_POINT_CENTROID
    g_x: float = 0.0  # m/s^2: a horizontal component of gravity (a tilted base, for tests)
    mu_base: float | None = _PAPER.mu_base  # the base's friction coefficient; None: mu
    rocking: float = _PAPER.rocking_damping  # the rocking damping of forces.rocking_couple; 0: the paper's law
    # the reading of the contact law (contact_law, heapcore.config.LAW_READINGS); the paper's by default
    damping_t: float = 1.0  # the prefactor of the tangential damping c_t sqrt(m_t Y_t) v_t
    spring_cut: bool = False  # the tangential spring cut at mu F_n on its own, kept through a slip
    length_factor: float = 1.0  # l = length_factor l1 l2 / (l1 + l2)
    approach_cap: float = 0.0  # the normal damping force on approach at most this times F_el; 0: none
    floor_thickness: float = 0.0  # m: 0, the half-plane base; > 0, a slab of this thickness centred on x = 0

    @classmethod
    def from_config(cls, cfg: RunConfig) -> "Material":
        """The material of a run configuration, its law's reading resolved (law_switches)."""
        return cls(cfg.rho2d, cfg.Y, cfg.mu, cfg.gamma_n, cfg.g, FORCE_POINTS[law_switches(cfg)["force_point"]],
                   mu_base=cfg.mu_base, rocking=cfg.rocking_damping, **kernel_switches(cfg))

    @property
    def base_mu(self) -> float:
        return self.mu if self.mu_base is None else self.mu_base

    @property
    def Yt(self) -> float:
        """The tangential stiffness, N/m: 2/7 Y (paper A.5; the ratio of a disc's rolling)."""
        return tangential_stiffness(self.Y)

    def law(self, dt: float, gravity: bool = True) -> LawParameters:
        """The kernels' record of these parameters at time step dt (s); without ``gravity``
        (an engine that adds it itself) g = g_x = 0."""
        return LawParameters(Y=float(self.Y), Yt=float(self.Yt), mu=float(self.mu),
                             gamma_n=float(self.gamma_n), rocking=float(self.rocking),
                             g=float(self.g) if gravity else 0.0, g_x=float(self.g_x) if gravity else 0.0,
                             dt=float(dt), force_point=int(self.force_point),
                             damping_t=float(self.damping_t), spring_cut=bool(self.spring_cut),
                             length_factor=float(self.length_factor), approach_cap=float(self.approach_cap))


@dataclass
class State:
    """Everything that evolves, as arrays over all N particles (rows >= n_active unused).

    motion (6, N, 3): the integrator's state of x, y, theta: row 0 the positions (m, rad), row 1
    dt times the velocities (at the same time for Gear, half a step earlier for leapfrog), rows
    2-5 Gear's scaled higher derivatives dt^k / k! d^k x / dt^k (zero for leapfrog);
    body (N, K, 2) m; n_vert (N,);
    radius (N,) circumradius m; mass (N,) kg; inertia (N,) kg m^2; t_release (N,) s;
    pi, pj, hist_area, hist_ft (M,): candidate pairs and their committed history (m^2, N);
    pair_sep (M,): what the last evaluation found for each pair (``geometry.SEP_*``: where the
    overlap kernel starts; the results do not depend on it beyond rounding, and it is kept so
    that a resumed run rounds as the first did);
    base_area, base_ft (N,): base contacts' history; ref_x, ref_y (N,): positions at the last
    neighbour build; avg_fn, avg_ft, avg_fnx (N,): sums over the averaging window (summed while
    ``averaging``); energy_in (J): kinetic plus potential energy the particles had when created,
    the only input of energy (polycontact.blowup). A checkpoint is this dataclass, whole.
    """

    motion: np.ndarray
    body: np.ndarray
    n_vert: np.ndarray
    radius: np.ndarray
    mass: np.ndarray
    inertia: np.ndarray
    t_release: np.ndarray
    n_active: int = 0
    time: float = 0.0
    step: int = 0
    pi: np.ndarray = field(default_factory=lambda: np.empty(0, np.int64))
    pj: np.ndarray = field(default_factory=lambda: np.empty(0, np.int64))
    hist_area: np.ndarray = field(default_factory=lambda: np.empty(0))
    hist_ft: np.ndarray = field(default_factory=lambda: np.empty(0))
    pair_sep: np.ndarray = field(default_factory=lambda: np.empty(0, np.int64))
    base_area: np.ndarray = None
    base_ft: np.ndarray = None
    ref_x: np.ndarray = None
    ref_y: np.ndarray = None
    avg_fn: np.ndarray = None
    avg_ft: np.ndarray = None
    avg_fnx: np.ndarray = None
    avg_samples: int = 0
    averaging: bool = False
    energy_in: float = 0.0
    stats: np.ndarray = field(default_factory=lambda: np.zeros(N_STATS, np.int64))
    rebuilds: int = 0
    particle_steps: int = 0  # sum over steps of the active particles: the work done

    @classmethod
    def empty(cls, particles: Particles, rho2d: float) -> "State":
        n = len(particles)
        s = cls(motion=np.zeros((6, n, 3)), body=np.ascontiguousarray(particles.vertices),
                n_vert=np.full(n, particles.vertices.shape[1], np.int64),
                radius=particles.circumradius, mass=particles.mass(rho2d),
                inertia=particles.inertia(rho2d), t_release=np.full(n, np.nan))
        for name in ("base_area", "base_ft", "ref_x", "ref_y", "avg_fn", "avg_ft", "avg_fnx"):
            setattr(s, name, np.zeros(n))
        return s


class ContactModel:
    """The particles and their contacts under the model's forces at time step dt (s), with a
    Verlet list of skin ``skin`` (m); the engine interface of ``heapcore.protocols`` but for
    ``run``, which an engine adds (refsolver.simulation) or replaces (YADE's loop calling
    ``contact_forces``). ``integrator`` names the one that moves the particles: what row 1 of
    ``State.motion`` holds (``_initial_rates``); here leapfrog's dt v_{n-1/2}, as YADE's."""

    integrator = "leapfrog"

    def __init__(self, particles: Particles, material: Material, dt: float, skin: float):
        self.particles = particles
        self.material = material
        self.dt = dt
        self.skin = skin
        self.state = State.empty(particles, material.rho2d)
        n, k = len(particles), particles.vertices.shape[1]
        self._vel = np.zeros((n, 3))
        self._out = Outputs(verts=np.zeros((n, k, 2)), aabb=np.zeros((n, 4)), pair_out=np.zeros((0, PAIR_COLUMNS)),
                            base_out=np.zeros((n, BASE_COLUMNS)), acc=np.zeros((n, 3)))
        self._index_pairs()
        self.guard = BlowUpGuard()  # polycontact.blowup: what stops a run as failed

    # --- the engine interface of heapcore.protocols ----------------------------------------
    @property
    def time(self) -> float:
        """Simulated time, s."""
        return self.state.time

    @property
    def n_active(self) -> int:
        return self.state.n_active

    @property
    def radius(self) -> np.ndarray:
        """(N,) circumradius of every particle, m."""
        return self.state.radius

    @property
    def step(self) -> int:
        return self.state.step

    @property
    def particle_steps(self) -> int:
        """Sum over the steps done of the particles active in them: the work done."""
        return self.state.particle_steps

    @property
    def averaging_samples(self) -> int:
        return self.state.avg_samples

    @property
    def t_release(self) -> np.ndarray:
        """(N,) release time of each particle, s (NaN for those not released yet)."""
        return self.state.t_release

    def positions(self) -> np.ndarray:
        """(n_active, 3) x, y, theta (m, m, rad)."""
        return self.state.motion[0, :self.state.n_active]

    # --- the kernels' records of the state ---------------------------------------------------
    def _bodies(self) -> Bodies:
        s = self.state
        return Bodies(s.body, s.n_vert, s.radius, s.mass, s.inertia)

    def _pairs(self) -> Pairs:
        s = self.state
        return Pairs(s.pi, s.pj, *self._pair_index, s.hist_area, s.hist_ft, s.pair_sep)

    built_in_base = True  # the half-plane y <= 0 (or the slab); a scene of walls has none (scene.SceneModel)

    def _base(self) -> Base:
        m = self.material
        return Base(self.state.base_area, self.state.base_ft, self.built_in_base, float(m.base_mu),
                    -0.5 * float(m.floor_thickness) if m.floor_thickness > 0.0 else np.nan)

    def _averages(self) -> Averages:
        s = self.state
        return Averages(s.avg_fn, s.avg_ft, s.avg_fnx)

    # --- particles -------------------------------------------------------------------------
    def activate(self, x: float, y: float, theta: float, vx: float, vy: float, omega: float,
                 t_release: float) -> int:
        """Bring the next particle in at (x, y, theta) with velocity (vx, vy, omega)."""
        s = self.state
        i = s.n_active
        s.motion[:, i, :] = 0.0
        s.motion[0, i] = (x, y, theta)
        self._initial_rates(i, vx, vy, omega)
        s.base_area[i] = s.base_ft[i] = 0.0
        s.t_release[i] = t_release
        s.n_active += 1
        s.energy_in += float(self.mechanical_energy(i, i + 1).sum())
        self.rebuild()
        if self.guard is not None:
            self.guard.check_created(self, i)
        return i

    def _initial_rates(self, i: int, vx: float, vy: float, omega: float):
        """Row 1 (and up) of motion for particle i created with (vx, vy, omega): leapfrog's, the
        velocity half a step back in free flight."""
        self.state.motion[1, i] = half_step_back((vx, vy, omega), (self.material.g_x, -self.material.g, 0.0), self.dt)

    def restore(self, state: State):
        """Go on from a state saved by heapcore.checkpoint (the same particles and dt)."""
        self.state = state
        self._out = self._out._replace(pair_out=np.zeros((int(1.5 * len(state.pi)) + 16, PAIR_COLUMNS)))
        self._index_pairs()

    # --- neighbours ------------------------------------------------------------------------
    def rebuild(self):
        s = self.state
        n = s.n_active
        x, y = s.motion[0, :, 0].copy(), s.motion[0, :, 1].copy()
        pi, pj = build_pairs(x, y, s.radius, n, self.skin)
        area, ft = np.zeros(len(pi)), np.zeros(len(pi))
        carry_history(s.pi, s.pj, len(s.pi), s.hist_area, s.hist_ft, pi, pj, area, ft)
        s.pi, s.pj, s.hist_area, s.hist_ft = pi, pj, area, ft
        s.pair_sep = np.full(len(pi), SEP_UNKNOWN, np.int64)
        self._index_pairs()
        s.ref_x[:n], s.ref_y[:n] = x[:n], y[:n]
        if len(self._out.pair_out) < len(pi):
            self._out = self._out._replace(pair_out=np.zeros((int(1.5 * len(pi)) + 16, PAIR_COLUMNS)))
        else:  # the last evaluation's per-pair results belong to the old list
            self._out.pair_out[:] = 0.0
        s.rebuilds += 1

    def _index_pairs(self):
        """Where each particle's pairs are in the list (derived from it; forces.evaluate)."""
        s = self.state
        self._pair_index = pair_index(s.pi, s.pj, len(s.pi), len(s.radius))

    # --- the forces of one step, for an engine that integrates by itself --------------------
    def contact_forces(self, pos: np.ndarray, vel: np.ndarray) -> np.ndarray:
        """One step of the model's contact forces for an engine that integrates by itself (YADE's
        NewtonIntegrator, yade_scripts/polygon2d.py): the forces at pos, vel ((n_active, 3):
        x, y, theta in m, rad and leapfrog's half-step rates v_{n-1/2} in m/s, rad/s), the contact
        history committed as a leapfrog step commits it, the step counted. Gravity is the outside
        integrator's. Returns (n_active, 3): the contacts' Fx, Fy (N) and torque (N m) on each
        particle."""
        self._contact_step(pos, vel)
        s = self.state
        n = s.n_active
        acc = self._out.acc[:n]
        return np.stack([acc[:, 0] * s.mass[:n], acc[:, 1] * s.mass[:n], acc[:, 2] * s.inertia[:n]], axis=1)

    def _contact_step(self, pos: np.ndarray, vel: np.ndarray):
        """contact_forces' step: the state taken, the forces into ``_out``, the history
        committed, the step counted."""
        s = self.state
        n = s.n_active
        s.motion[0, :n] = pos
        s.motion[1, :n] = vel * self.dt
        self._vel[:n] = vel
        law = self.material.law(self.dt, gravity=False)
        while not contact_step(s.motion[0], self._vel, n, self._bodies(), self._pairs(), self._base(),
                               s.ref_x, s.ref_y, (0.5 * self.skin) ** 2, law, self._out, s.stats,
                               s.averaging, self._averages()):
            self.rebuild()
            if self.guard is not None:
                self.guard.check(self)
        s.step += 1
        s.particle_steps += n
        if s.averaging:
            s.avg_samples += 1
        s.time = s.step * self.dt

    def start_averaging(self):
        s = self.state
        s.avg_fn[:] = s.avg_ft[:] = s.avg_fnx[:] = 0.0
        s.avg_samples = 0
        s.averaging = True

    # --- measures of the current state ----------------------------------------------------
    def velocities(self) -> np.ndarray:
        """(n_active, 3) vx, vy, omega (m/s, m/s, rad/s); leapfrog's are half a step behind the
        positions, as YADE's and LIGGGHTS' are."""
        return self.state.motion[1, :self.state.n_active] / self.dt

    def kinetic_energy(self, start: int = 0, stop: int | None = None) -> np.ndarray:
        """(stop - start,) translational + rotational kinetic energy of particles start..stop
        (default all active), J."""
        s = self.state
        stop = s.n_active if stop is None else stop
        v = s.motion[1, start:stop] / self.dt
        return 0.5 * s.mass[start:stop] * (v[:, 0] ** 2 + v[:, 1] ** 2) + 0.5 * s.inertia[start:stop] * v[:, 2] ** 2

    def mechanical_energy(self, start: int = 0, stop: int | None = None) -> np.ndarray:
        """(stop - start,) kinetic plus potential energy m (g y - g_x x) of particles
        start..stop (default all active), J; the base y = 0 is the zero of the potential."""
        s, m = self.state, self.material
        stop = s.n_active if stop is None else stop
        x, y = s.motion[0, start:stop, 0], s.motion[0, start:stop, 1]
        return self.kinetic_energy(start, stop) + s.mass[start:stop] * (m.g * y - m.g_x * x)

    def contacts(self):
        """The particle-particle contacts of the last evaluation: (i, j, out (k, PAIR_COLUMNS))."""
        s = self.state
        out = self._out.pair_out[:len(s.pi)]
        on = out[:, COL_A] > 0.0
        return s.pi[on], s.pj[on], out[on]

    def contact_counts(self) -> np.ndarray:
        """(n_active,) contacts of each particle in the last evaluation, the base's included."""
        n = self.state.n_active
        ci, cj, _ = self.contacts()
        ids, _ = self.base_contacts()
        return (np.bincount(ci, minlength=n) + np.bincount(cj, minlength=n)
                + np.bincount(ids, minlength=n))[:n].astype(np.int64)

    def base_forces(self):
        """(n_active,) the base's normal force on each particle in the last evaluation (N, 0
        without a contact) and the x of its force point (m, NaN without one)."""
        n = self.state.n_active
        fn = self._out.base_out[:n, COL_FN].copy()
        return fn, np.where(self._out.base_out[:n, COL_A] > 0.0, self._out.base_out[:n, COL_SX], np.nan)

    def base_contacts(self):
        """The base contacts of the last evaluation: (ids, out (k, BASE_COLUMNS), their rows)."""
        n = self.state.n_active
        on = self._out.base_out[:n, COL_A] > 0.0
        return np.flatnonzero(on), self._out.base_out[:n][on]

    # --- the run directory's tables (docs/data_contract.md) --------------------------------
    def base_table(self) -> dict:
        """base_contacts.csv: averaged over the window, or (stopped before it) the last evaluation."""
        s = self.state
        n = s.n_active
        if s.avg_samples > 0:
            on = np.flatnonzero(s.avg_fn[:n] > 0.0)
            return {"particle_id": on, "x": s.avg_fnx[on] / s.avg_fn[on], "fn": s.avg_fn[on] / s.avg_samples,
                    "ft": s.avg_ft[on] / s.avg_samples}
        on, out_b = self.base_contacts()
        return {"particle_id": on, "x": out_b[:, COL_SX], "fn": out_b[:, COL_FN], "ft": out_b[:, COL_FT]}

    def contact_table(self) -> dict:
        """contacts.csv: the particle contacts of the last evaluation, i < j."""
        ci, cj, co = self.contacts()
        return {"i": ci, "j": cj, "x": co[:, COL_SX], "y": co[:, COL_SY], "nx": co[:, COL_NX], "ny": co[:, COL_NY],
                "fn": co[:, COL_FN], "ft": co[:, COL_FT]}
