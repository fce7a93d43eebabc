"""YADE as a heapdip engine: the 2D heap of docs/model.md built from extruded heptagon prisms.

The adapter offers the engine interface of ``heapcore.protocols`` (positions, velocities,
activate, run, ...), so YADE's heaps are released, settled and averaged by the very code that
drives the reference solver. What is YADE's own: the prisms (``polyhedra_utils.polyhedra``), the
leapfrog integrator (NewtonIntegrator), the scene. The contact forces come from one of two
contact engines, called by a PyRunner once a step:

- ``polygon2d`` (the default; ``yade_scripts.polygon2d``): the paper's 2D geometry and law in
  polycontact's compiled kernels (refsolver's too), on the state read from YADE; no collider, no CGAL;
- ``cgal``: YADE's polyhedra geometry (CGAL: overlap volume, centroid, normal) with the paper's
  law per interaction in Python (``yade_scripts.area_law``), the independent check of the
  geometry, at 50 times the cost.

Conversion of the 2D model to prisms of thickness t (recorded in run.json under ``yade``):
rho3D = rho2D / t, so that a prism's mass rho3D A t is the 2D mass rho2D A; forces are the 2D
forces in N (cgal: the overlap area is A = V / t). Mass and moment of inertia about z are set to
the 2D values exactly (YADE's own agree to about 1e-15, see env_check.py). With the x and y
rotations blocked, YADE's integrator reads the moment of inertia from ``inertia[2]``.

Runs inside YADE (``yade -x``); ``O``, ``Vector3`` and the engine classes are YADE's builtins,
passed in as ``yade_globals``.
"""
import math

import numpy as np

from heapcore.errors import EngineError
from heapcore.protocols import Interrupted
from yade_scripts.area_law import YADE_LAW_YOUNG, AreaOverlapLaw

CONTACTS = ("polygon2d", "cgal")


class YadeHeap:
    """A YADE scene holding the base and the particles released so far.

    particles: heapcore.particles.Particles; cfg: the run's YadeHeapConfig, whole (its material,
    its law's reading, the prism thickness, the contact engine ``CONTACTS``, its force point: ""
    is the contact engine's own, polygon2d's chord, cgal's centroid); dt: time step (s); skin:
    Verlet distance (m); yade_globals: the builtins of the yade binary. The polygon2d engine
    takes the material as refsolver does (``polycontact.model.Material.from_config``); cgal reads
    the same fields (rho2d, Y, mu, mu_base, gamma_n) and has only the paper's law.
    """

    def __init__(self, particles, cfg, dt, skin, yade_globals):
        contact, rho2d, t, g = cfg.contact, cfg.rho2d, cfg.thickness, cfg.g
        from yade import polyhedra_utils, utils
        if contact not in CONTACTS:
            raise ValueError(f"contact {contact!r} is not one of {', '.join(CONTACTS)}")
        self.polyhedra, self.utils = polyhedra_utils.polyhedra, utils
        O = self.O = yade_globals["O"]
        self.Vector3, self.Quaternion = yade_globals["Vector3"], yade_globals["Quaternion"]
        self.particles, self.dt, self.t, self.contact, self.g = particles, dt, t, contact, g
        self.rho2d = rho2d
        self.radius = particles.circumradius
        self.mass_all = particles.mass(rho2d)
        self.inertia_all = particles.inertia(rho2d)
        O.reset()
        self.material = yade_globals["PolyhedraMat"](density=rho2d / t, young=YADE_LAW_YOUNG,
                                                     poisson=0.0, frictionAngle=0.0)
        O.materials.append(self.material)
        # the base: a Wall at y = 0 (cgal's contact partner; for polygon2d only drawn, the kernel
        # has its own half-plane)
        self.base_id = O.bodies.append(utils.wall(0.0, axis=1, sense=0, material=self.material))
        G = yade_globals
        if contact == "cgal":
            from yade import log
            # do_intersect() warns "Unhandled switch case:0" for every new pair (its
            # separating-plane code starts at 0): noise that floods stderr; its errors still show
            log.setLevel("Polyhedra_support.cpp", log.ERROR)
            self.law = AreaOverlapLaw(O, self.Vector3, self.base_id, particles, cfg, dt)
            geometry = [G["InsertionSortCollider"]([G["Bo1_Polyhedra_Aabb"](), G["Bo1_Wall_Aabb"]()], verletDist=skin),
                        G["InteractionLoop"](
                            [G["Ig2_Polyhedra_Polyhedra_PolyhedraGeom"](), G["Ig2_Wall_Polyhedra_PolyhedraGeom"]()],
                            [G["Ip2_PolyhedraMat_PolyhedraMat_PolyhedraPhys"]()],
                            [G["Law2_PolyhedraGeom_PolyhedraPhys_Volumetric"]()])]
        else:
            # imported here: cgal runs never load numba (its start moves YADE's memory layout,
            # and cgal's results follow addresses; docs/yade.md)
            from polycontact.model import Material
            from yade_scripts.polygon2d import Polygon2DContacts
            self.law = Polygon2DContacts(O, particles, self.base_id + 1, Material.from_config(cfg), dt, skin,
                                         O.numThreads)
            geometry = []
        import __main__
        __main__.heapdip_contacts = self.law  # the PyRunner's command runs in __main__
        O.engines = [G["ForceResetter"](), *geometry,
                     G["PyRunner"](command="heapdip_contacts.apply()", iterPeriod=1),
                     G["NewtonIntegrator"](damping=0.0, gravity=(0.0, -g, 0.0))]
        O.dt = dt
        O.timingEnabled = True  # per-engine wall time, for run.json's performance entry
        self.ids = []  # body id of particle k
        self.ori0, self.theta_created, self.t_release = [], [], []
        self.particle_steps = 0

    # --- the engine interface of heapcore.protocols ------------------------------------
    @property
    def time(self) -> float:
        return self.O.time

    @property
    def step(self) -> int:
        return self.O.iter

    @property
    def n_active(self) -> int:
        return len(self.ids)

    @property
    def averaging_samples(self) -> int:
        return self.law.samples

    def activate(self, x, y, theta, vx, vy, omega, t_release):
        """Create prism k = n_active at (x, y) turned by theta, moving with (vx, vy, omega)."""
        k = len(self.ids)
        V3 = self.Vector3
        c, s = math.cos(theta), math.sin(theta)
        v2 = [(c * bx - s * by + x, s * bx + c * by + y) for bx, by in self.particles.vertices[k]]
        h = 0.5 * self.t
        b = self.polyhedra(self.material, v=[V3(px, py, z) for z in (-h, h) for px, py in v2], fixed=False)
        b.state.blockedDOFs = "zXY"
        # at (x, y) exactly: polyhedra() puts the body at the centroid it computes with CGAL,
        # within 1e-18 m of it but rounded differently from one process to the next (the hull's
        # order follows memory addresses), which a chaotic heap amplifies
        b.state.pos = V3(x, y, 0.0)
        b.state.mass = float(self.mass_all[k])
        j = float(self.inertia_all[k])
        b.state.inertia = V3(j, j, j)
        # NewtonIntegrator takes state.vel for the velocity half a step back, v_{-1/2}: created
        # with v - dt a / 2 (a = gravity), a prism's free flight is exact, x(t) = x0 + v t + a t^2
        # / 2, as in refsolver (polycontact.model.half_step_back)
        b.state.vel = V3(vx, vy + 0.5 * self.dt * self.g, 0.0)
        b.state.angVel = V3(0.0, 0.0, omega)
        bid = self.O.bodies.append(b)
        self.ids.append(bid)
        self.ori0.append(b.state.ori.conjugate())
        self.theta_created.append(theta)
        self.law.add_particle(bid, x, y, theta, vx, vy, omega, t_release)
        self.t_release.append(t_release)
        return k

    def restore(self, n: int, saved: dict):
        """Take up the scene O.load has just restored, with its n prisms, and polygon2d's arrays
        ``saved`` (yade_scripts/scene_checkpoint.py)."""
        O, first = self.O, self.base_id + 1
        self.material = O.materials[0]
        O.timingEnabled = True
        self.ids = list(range(first, first + n))
        Q = self.Quaternion
        self.ori0 = [Q(*map(float, q)) for q in saved["ori0"]]  # (w, x, y, z): the conjugates at creation
        self.theta_created = [float(t) for t in saved["theta0"]]
        self.t_release = self.law.sim.state.t_release[:n].tolist()
        self.particle_steps = int(saved["particle_steps"])
        self.law.restore(n, saved)

    def run(self, n_steps):
        n_steps = int(n_steps)
        if n_steps <= 0:
            return
        it0 = self.O.iter
        # O.run in YADE's loop thread, not O.step() n times here: a 1000-prism heap cost 20 us per
        # particle-step by O.step() against 3 by O.run (measured side by side)
        try:
            self.O.run(n_steps, True)
        except Interrupted:  # Ctrl-C or SIGTERM without a safe point (cgal without snapshots)
            raise
        except Exception as e:  # YADE reports errors in the loop (CGAL, a PyRunner) as one exception
            raise EngineError("YADE: " + " ".join(str(e).split())[:300]) from None
        done = self.O.iter - it0
        self.particle_steps += done * self.n_active
        if self.law.error:
            raise EngineError(self.law.error)
        self.law.check()
        if done < n_steps:
            raise EngineError(f"YADE stopped after {done} of {n_steps} steps")

    def positions(self):
        out = np.empty((self.n_active, 3))
        for k, bid in enumerate(self.ids):
            st = self.O.bodies[bid].state
            q = st.ori * self.ori0[k]  # the rotation since creation: about z only
            rot = q.toRotationMatrix()
            out[k] = (st.pos[0], st.pos[1], self.theta_created[k] + math.atan2(rot[1, 0], rot[0, 0]))
        return out

    def velocities(self):
        out = np.empty((self.n_active, 3))
        for k, bid in enumerate(self.ids):
            st = self.O.bodies[bid].state
            out[k] = (st.vel[0], st.vel[1], st.angVel[2])
        return out

    def kinetic_energy(self):
        v = self.velocities()
        n = self.n_active
        return 0.5 * self.mass_all[:n] * (v[:, 0] ** 2 + v[:, 1] ** 2) + 0.5 * self.inertia_all[:n] * v[:, 2] ** 2

    def start_averaging(self):
        self.law.start_averaging()

    # --- results -----------------------------------------------------------------------------
    def engine_shares(self):
        """Per cent of the engines' time spent in each (yade.timing): where the time goes."""
        ns = {type(e).__name__: e.execTime for e in self.O.engines}
        total = sum(ns.values()) or 1
        return {name: round(100.0 * v / total, 2) for name, v in ns.items()}

    def contact_counts(self):
        """(n_active,) contacts of each particle in the last step, the base's included."""
        return self.law.contact_counts()

    def base_forces(self):
        """(n_active,) the base's normal force on each particle in the last step (N, 0 without a
        contact) and the x of its force point (m, NaN without one)."""
        return self.law.base_forces()

    def base_table(self):
        """base_contacts.csv: averaged over the window if there was one, else the last step."""
        return self.law.base_table()

    def contact_table(self):
        """contacts.csv: the particle contacts of the last step, i < j."""
        return self.law.contact_table()
