"""The paper's 2D contact model as a compiled contact engine inside YADE's loop (``--contact
polygon2d``, the default of ``heap.py``).

YADE keeps the bodies (prisms: mass, inertia, the GUI, its export) and integrates them with its
NewtonIntegrator; a PyRunner between the ForceResetter and the integrator calls ``apply`` once a
step, which
1. reads the state of every prism from YADE: x, y from ``_utils.coordsAndDisplacements`` (one
   C++ loop over the bodies), the turn about z from each ``state.ori``, and the velocities as
   leapfrog differences (x_n - x_{n-1}) / dt, which are YADE's v_{n-1/2} (a prism's first step
   uses the velocity it was created with);
2. computes every contact force with polycontact's compiled kernels, the very geometry and law of
   the reference solver: the overlap polygon of two heptagons, the base as the half-plane
   y <= 0, the paper's law with its history per contact, a Verlet list on a cell grid
   (``polycontact.model.ContactModel.contact_forces``);
3. adds each prism's force and torque to ``O.forces``.
So no YADE collider, interaction loop or CGAL runs, and the force point can be the paper's
(the chord's middle) as well as the overlap's centroid. Gravity is the integrator's.

What costs: step 1 and 3 are Python loops over the bodies (about 1 us each per prism), step 2
a compiled O(N) kernel (docs/yade.md, "Speed").

Runs inside YADE (``yade -x``), with Debian's python3-numba. ``O`` is YADE's Omega.
"""
import math

import numba
import numpy as np
from numba import njit

from heapcore.errors import EngineError
from yade_scripts.contact_engine import PyRunnerContacts
from polycontact.model import ContactModel

@njit(cache=True, error_model="numpy")
def turns(q, p, theta0, out):
    """out[k] = theta0[k] + the turn about z of q[k] p[k] (rad): q (n, 4) the prisms'
    orientations now, p (n, 4) the conjugates of those at creation, as (w, x, y, z). Compiled,
    not numpy: numpy's arctan2 takes a SIMD path for some elements and libm's for the rest,
    chosen by the array's address, so that the same state read twice could round differently."""
    for k in range(q.shape[0]):
        w = q[k, 0] * p[k, 0] - q[k, 1] * p[k, 1] - q[k, 2] * p[k, 2] - q[k, 3] * p[k, 3]
        z = q[k, 0] * p[k, 3] + q[k, 1] * p[k, 2] - q[k, 2] * p[k, 1] + q[k, 3] * p[k, 0]
        out[k] = theta0[k] + 2.0 * math.atan2(z, w)


class Polygon2DContacts(PyRunnerContacts):
    """The contact engine of one YADE scene (called by a PyRunner as ``apply()``).

    O: YADE's Omega; particles: heapcore.particles.Particles (the generator's, in its order);
    first_id: the body id of particle 0 (particle k is body first_id + k, created in order);
    rho2d (kg/m^2), Y (N/m), mu, gamma_n, g (m/s^2), mu_base, rocking, force_point ("chord" |
    "centroid"): the model's parameters; dt: time step (s); skin: Verlet distance (m);
    threads: numba threads of the kernels (yade -jN); law: the other switches of the law's
    reading (heapcore.config.kernel_switches; None: the paper's).
    """

    def __init__(self, O, particles, first_id, material, dt, skin, threads=1):
        from yade import _utils
        self.O, self._coords, self.first_id, self.dt = O, _utils.coordsAndDisplacements, first_id, dt
        self.sim = ContactModel(particles, material, dt, skin)  # leapfrog's rates, as YADE's integrator
        self.forces = O.forces
        self.states, self.body_ids = [], []
        n = len(particles)
        self.ori0 = np.zeros((n, 4))  # (w, x, y, z) of each prism's conjugate orientation at creation
        self.theta0 = np.zeros(n)  # its turn at creation (rad)
        self.last = np.zeros((n, 3))  # the state read at the last step (m, rad)
        self.fresh = np.zeros(n, bool)  # created since the last step: its velocity is v0
        self.v0 = np.zeros((n, 3))
        self._theta = np.zeros(n)
        self.error = None
        self.threads = threads

    @property
    def n(self) -> int:
        return len(self.body_ids)

    @property
    def samples(self) -> int:
        return self.sim.averaging_samples

    def add_particle(self, body_id, x, y, theta, vx, vy, omega, t_release):
        """Particle k = n, just created in YADE as body ``body_id`` at (x, y) turned by theta,
        moving with (vx, vy, omega)."""
        k = self.n
        if body_id != self.first_id + k:
            raise EngineError(f"polygon2d: particle {k} is body {body_id}, not {self.first_id + k}: the "
                              f"prisms must be YADE's bodies first_id, first_id + 1, ... in order")
        st = self.O.bodies[body_id].state
        w, qx, qy, qz = st.ori.__getinitargs__()
        self.ori0[k] = (w, -qx, -qy, -qz)
        self.theta0[k] = theta
        self.states.append(st)
        self.body_ids.append(body_id)
        self.fresh[k] = True
        self.v0[k] = (st.vel[0], st.vel[1], st.angVel[2])  # YADE's v_{-1/2} (yade_engine.activate)
        self.sim.activate(x, y, theta, vx, vy, omega, t_release)

    def start_averaging(self):
        self.sim.start_averaging()

    def restore(self, n: int, saved: dict):
        """Take up the n prisms of a scene O.load has just restored, with the arrays a
        checkpoint saved (yade_scripts/scene_checkpoint.py); the kernel's state is restored
        already."""
        self.forces = self.O.forces  # the loaded scene's
        self.body_ids = list(range(self.first_id, self.first_id + n))
        self.states = [self.O.bodies[bid].state for bid in self.body_ids]
        for name in ("ori0", "theta0", "last", "fresh", "v0"):
            getattr(self, name)[:n] = saved[name]

    # --- one step --------------------------------------------------------------------------
    def read_positions(self) -> np.ndarray:
        """(n, 3) x, y, theta of every prism now (m, m, rad); theta within pi of the creation's."""
        n = self.n
        lo, hi = self.first_id, self.first_id + n
        out = np.empty((n, 3))
        out[:, 0] = self._coords(0)[0][lo:hi]
        out[:, 1] = self._coords(1)[0][lo:hi]
        q = np.fromiter((c for st in self.states for c in st.ori.__getinitargs__()), float, 4 * n).reshape(n, 4)
        # the rotation since creation, ori * ori0^-1: about z alone (x and y rotations blocked)
        turns(q, self.ori0[:n], self.theta0[:n], self._theta[:n])
        out[:, 2] = self._theta[:n]
        return out

    def _apply(self):
        n = self.n
        if n == 0:
            return
        if numba.get_num_threads() != self.threads:
            # numba's thread count is per calling thread, and YADE runs its loop (this PyRunner) in
            # a thread it starts afresh at every O.run: left at numba's default (all cores), OpenMP
            # threads wait for each other at every step, and on a core shared with other work that
            # cost 12 ms per step (a 12-prism heap beside a refsolver heap: 1170 us per
            # particle-step). Checked at every step, not once per thread id: a new thread can get
            # the id of the one before, with numba's default again.
            numba.set_num_threads(self.threads)
        pos = self.read_positions()
        vel = (pos - self.last[:n]) / self.dt
        # a turn read as theta + 2 pi k: the step's rotation is far below pi
        vel[:, 2] = np.remainder(pos[:, 2] - self.last[:n, 2] + math.pi, 2.0 * math.pi) - math.pi
        vel[:, 2] /= self.dt
        fresh = self.fresh[:n]
        if fresh.any():
            vel[fresh] = self.v0[:n][fresh]
            fresh[:] = False
        self.last[:n] = pos
        f = self.sim.contact_forces(pos, vel)
        add_f, add_t = self.forces.addF, self.forces.addT
        for bid, (fx, fy, tz) in zip(self.body_ids, f.tolist()):
            add_f(bid, (fx, fy, 0.0))
            add_t(bid, (0.0, 0.0, tz))

    def check(self):
        """The reference solver's blow-up checks on the last step's state (polycontact.blowup)."""
        if self.sim.guard is not None:
            self.sim.guard.check(self.sim)

    # --- results (the last step's contacts; the base's averaged over the window) ------------
    def contact_counts(self):
        return self.sim.contact_counts()

    def base_forces(self):
        return self.sim.base_forces()

    def base_table(self):
        return self.sim.base_table()

    def contact_table(self):
        return self.sim.contact_table()

    def describe(self) -> dict:
        """run.json's account of the contact engine (under ``yade``)."""
        s = self.sim.state
        return {"contact": "polygon2d", "contact_point": ("middle of the chord (the paper)"
                if self.sim.material.force_point == 0 else "centroid of the overlap"),
                "normal": "perpendicular to the chord (the paper)",
                "base": ("the half-plane y <= 0 (polycontact's kernel)" if not self.sim.material.floor_thickness
                         else f"a slab {self.sim.material.floor_thickness:g} m thick under y = 0 (polycontact's kernel)"),
                "law": "polycontact.forces.evaluate, called once a step by a PyRunner",
                "neighbour_rebuilds": s.rebuilds}
