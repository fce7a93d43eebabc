"""The paper's area-overlap law for any 2D scene of YADE prisms (issue 37; docs/yade.md, "The
law in your own scene").

    from yade_scripts.plugin import AreaOverlap, prism, wall_prism
    law = AreaOverlap(mu=0.6)                        # docs/model.md's material; attributes
    O.engines = [ForceResetter(), law.engine, NewtonIntegrator(damping=0, gravity=(0, -9.81, 0))]
    prism([(0, 0), (4e-3, 0), (2e-3, 3e-3)], x=0.01, y=0.02)   # any convex polygon
    O.dt = law.time_step(); O.run(1000, True)

``law.engine`` is a PyRunner that calls the law once a step, between the ForceResetter and the
NewtonIntegrator. At its first step it takes up every body of the scene: non-fixed prisms
(``prism``, or any polyhedra extruded along z with ``blockedDOFs='zXY'``) are the particles;
fixed prisms (``wall_prism``) are convex polygon walls, moved by YADE at their ``state.vel`` and
``angVel`` (a plate, a RotationEngine); YADE ``Wall`` bodies of axis x or y with ``sense`` +1
or -1 are half-planes; ``law.half_plane(point, normal)`` adds one of any orientation. Any other
body is an error naming it. Gravity, for the energy guard and new particles, is the
NewtonIntegrator's. Bodies added later are taken up at the step after.

Forces: polycontact's kernels (``polycontact.scene.SceneModel``), the very law of refsolver.
Runs inside YADE with Debian's python3-numba; the repository on ``sys.path`` (PYTHONPATH, or the
``heapdip.pth`` that ``make setup`` installs).
"""
from __future__ import annotations

import math
import os
import sys

if "numba" not in sys.modules:  # numba's pool no larger than yade -jN: on one thread a second OpenMP
    try:  # thread made a 50-prism box 10 to 20 times slower (5-15 ms a step against 0.6, measured)
        from yade import O as _O
        os.environ.setdefault("NUMBA_NUM_THREADS", str(max(1, int(_O.numThreads))))
    except ImportError:  # not inside YADE
        pass

import numpy as np

from heapcore.config import LAW_READINGS, check_contact_material, check_guard_values, stable_dt
from heapcore.errors import ConfigError, EngineError
from yade_scripts.polygon2d import turns

_yade = None  # the yade module's builtins, filled on first use


def _g():
    """YADE's builtins (O, Vector3, the engine classes): yade's own __main__ or the yade module."""
    global _yade
    if _yade is None:
        import yade
        _yade = yade
    return _yade


def _vertices(vertices, name):
    from polycontact.scene import convex_ccw
    return convex_ccw(vertices, name)


def _prism_body(vertices, x, y, theta, thickness, material, fixed, mass=None, inertia=None, rho2d=None):
    from heapcore.particles import polygon_properties
    from yade import polyhedra_utils
    Y = _g()
    v = _vertices(vertices, "prism")
    area, c, j = polygon_properties(v)
    v = v - c
    cs, sn = math.cos(theta), math.sin(theta)
    w = [(cs * a - sn * b + x, sn * a + cs * b + y) for a, b in v]
    h = 0.5 * thickness
    mat = material if material is not None else default_material(rho2d or 5000.0, thickness)
    b = polyhedra_utils.polyhedra(mat, v=[Y.Vector3(px, py, z) for z in (-h, h) for px, py in w], fixed=fixed)
    b.state.pos = Y.Vector3(x, y, 0.0)  # the polygon's centroid exactly (CGAL's differs by rounding)
    if not fixed:
        b.state.blockedDOFs = "zXY"
        m = (rho2d or 5000.0) * area if mass is None else float(mass)
        i = m / area * j if inertia is None else float(inertia)
        b.state.mass = m
        b.state.inertia = Y.Vector3(i, i, i)
    return b


def default_material(rho2d=5000.0, thickness=0.005):
    """A PolyhedraMat that YADE's own polyhedra law would leave inert (young 1e-30 Pa), of the 3D
    density rho2d / thickness; appended to O.materials once."""
    Y = _g()
    O = Y.O if hasattr(Y, "O") else None
    key = (float(rho2d), float(thickness))
    cache = _MATERIALS.setdefault(id(O.materials), {})
    if key not in cache:
        m = Y.PolyhedraMat(density=rho2d / thickness, young=1e-30, poisson=0.0, frictionAngle=0.0)
        O.materials.append(m)
        cache[key] = m
    return cache[key]


_MATERIALS: dict = {}


def prism(vertices, x=None, y=None, theta=0.0, v=(0.0, 0.0), omega=0.0, rho2d=5000.0, thickness=0.005,
          mass=None, inertia=None, material=None, append=True):
    """A particle: the convex polygon ``vertices`` ((k, 2), m, 3 to 16 corners, either winding)
    extruded to a prism of ``thickness`` (m), its centroid at (x, y) (default: where the vertices
    put it) turned by theta (rad), moving at v (m/s) and omega (rad/s), with the 2D mass rho2d A
    and moment of inertia rho2d J (or ``mass``, ``inertia``: kg, kg m^2) and its 2D constraints
    (``blockedDOFs='zXY'``). Appended to O.bodies (``append``); returns the body id (or the
    body)."""
    from heapcore.particles import polygon_properties
    vv = _vertices(vertices, "prism")
    _, c, _ = polygon_properties(vv)
    x = float(c[0]) if x is None else float(x)
    y = float(c[1]) if y is None else float(y)
    b = _prism_body(vv, x, y, float(theta), thickness, material, False, mass, inertia, rho2d)
    Y = _g()
    b.state.vel = Y.Vector3(float(v[0]), float(v[1]), 0.0)
    b.state.angVel = Y.Vector3(0.0, 0.0, float(omega))
    return Y.O.bodies.append(b) if append else b


def wall_prism(vertices, v=(0.0, 0.0), omega=0.0, thickness=0.005, material=None, append=True):
    """A convex polygon wall (vertices (k, 2) in m, where they are): a fixed prism that YADE
    moves at v (m/s) and turns at omega (rad/s) about its centroid. Returns the body id."""
    from heapcore.particles import polygon_properties
    vv = _vertices(vertices, "wall_prism")
    _, c, _ = polygon_properties(vv)
    b = _prism_body(vv, float(c[0]), float(c[1]), 0.0, thickness, material, True)
    Y = _g()
    b.state.vel = Y.Vector3(float(v[0]), float(v[1]), 0.0)
    b.state.angVel = Y.Vector3(0.0, 0.0, float(omega))
    return Y.O.bodies.append(b) if append else b


def heptagons(spec="4x4-5.5", n=50, seed=1):
    """The generator's heptagons (docs/model.md), as a list of (7, 2) vertex arrays (m) about their
    centroids, turned by their drawn orientation."""
    from heapcore.particles import generate
    p = generate(spec, n, seed)
    out = []
    for k in range(n):
        c, s = math.cos(p.theta0[k]), math.sin(p.theta0[k])
        v = p.vertices[k]
        out.append(np.stack([c * v[:, 0] - s * v[:, 1], s * v[:, 0] + c * v[:, 1]], axis=1))
    return out


def _turn(q, q0):
    """The turn about z (rad) of the quaternion q times the conjugate q0 (each (w, x, y, z))."""
    w = q[0] * q0[0] - q[1] * q0[1] - q[2] * q0[2] - q[3] * q0[3]
    z = q[0] * q0[3] + q[1] * q0[2] - q[2] * q0[1] + q[3] * q0[0]
    return 2.0 * math.atan2(z, w)


def _as_float(v):
    """An int as the float the command line would have read (its messages show 11.0 for 11)."""
    return float(v) if isinstance(v, int) and not isinstance(v, bool) else v


class AreaOverlap:
    """The paper's law as a YADE engine for the bodies of a scene (module docstring).

    Attributes (set before the first step; docs/model.md): rho2d (kg/m^2, for time_step only:
    a body's mass is its own), Y (N/m), mu, gamma_n, mu_wall (None: mu), law ("paper1998" or
    "hgm2014"), force_point (None: the reading's; "chord" or "centroid"), rocking (0: the
    paper's law), skin (m; None: 0.3 mean diameters), threads (numba's; None: yade -jN),
    box ((xmin, xmax, ymin, ymax), m: the domain the blow-up guard allows; None: 10 m about the
    particles at start), max_overlap, max_energy_gain (the guard's), base (the body id, or
    ``half_plane``'s index as "h0", "h1", ..., of the wall whose contacts are the run
    directory's base_contacts.csv; None: the lowest wall).
    """

    _count = 0

    def __init__(self, **params):
        self.rho2d, self.Y, self.mu, self.gamma_n = 5000.0, 1e7, 0.6, 0.5
        self.mu_wall, self.law, self.force_point, self.rocking = None, "paper1998", None, 0.0
        self.skin, self.threads, self.box, self.base = None, None, None, None
        self.max_overlap, self.max_energy_gain = 0.5, 0.1
        for k, v in params.items():
            if not hasattr(self, k):
                raise TypeError(f"AreaOverlap: no parameter {k!r}")
            setattr(self, k, v)
        try:
            self.check()
        except ConfigError as e:  # the command line's one line and status (in IPython: SystemExit shown)
            print(f"heapdip: error: {e}", file=sys.stderr)
            sys.stderr.flush()
            raise SystemExit(2) from None
        AreaOverlap._count += 1
        self.name = f"heapdip_law_{AreaOverlap._count}"
        import __main__
        setattr(__main__, self.name, self)  # the PyRunner's command runs in __main__
        self.model = None
        self.ids, self.wall_ids = [], []  # body ids of the particles, of the wall bodies
        self.half_planes = []
        self.error = None
        self._engine = None

    def check(self):
        """The values against the ranges of the command line's (heapcore.config's material and
        guard checks, the same messages): a ConfigError naming the first one out of range. Run
        when the law is made and again before its first step (attributes may change between)."""
        try:
            f = _as_float
            check_contact_material(f(self.rho2d), f(self.Y), f(self.mu), f(self.mu_wall), f(self.gamma_n),
                                   f(self.rocking))
            check_guard_values(f(self.max_overlap), f(self.max_energy_gain))
        except ConfigError as e:  # the command line's message, under this class's names where they differ
            raise ConfigError(str(e).replace("mu_base = ", "mu_wall = ").replace("rocking_damping = ", "rocking = "))

        if self.skin is not None and not (isinstance(self.skin, (int, float)) and math.isfinite(self.skin)
                                          and self.skin > 0):
            raise ConfigError(f"skin = {self.skin!r} must be a positive number")

    # --- the scene ------------------------------------------------------------------------------
    @property
    def engine(self):
        """The PyRunner to put in O.engines between ForceResetter and NewtonIntegrator."""
        if self._engine is None:
            self._engine = _g().PyRunner(command=f"{self.name}.apply()", iterPeriod=1, label=self.name)
        return self._engine

    def half_plane(self, point, normal, v=(0.0, 0.0), mu=None):
        """A fixed (or, at v in m/s, moving) half-plane of any orientation: particles stay where
        (r - point) . normal > 0. Returns its name for ``base``, "h0", "h1", ..."""
        from polycontact.scene import half_plane
        name = f"h{len(self.half_planes)}"
        self.half_planes.append(half_plane(point, normal, v, mu, name=f"half-plane {name}"))
        if self.model is not None:
            raise EngineError("half_plane: add the walls before the first step")
        return name

    def time_step(self, fraction=1.0):
        """The paper's rule 0.1 pi sqrt(m_min / Y) for the particles in O.bodies now (s)."""
        m = [b.state.mass for b in _g().O.bodies if b is not None and b.dynamic]
        if not m:
            raise EngineError("time_step: no particles in O.bodies yet")
        return fraction * stable_dt(min(m), self.Y, "leapfrog")

    # --- the engine ---------------------------------------------------------------------------
    def apply(self):
        """One step (the PyRunner's command): the contact forces added to O.forces."""
        try:
            if self.model is None:
                self._start()
            elif len(self._O.bodies) != self._n_bodies:
                self._take_up_new()
            self._step()
        except EngineError as e:
            self.error = str(e)
            print(f"heapdip: error: {e}", file=sys.stderr)
            sys.stderr.flush()
            _g().O.pause()  # not raised: an exception out of a PyRunner crashes yade at exit

    def _material(self):
        from polycontact.model import FORCE_POINTS, Material
        if self.law not in LAW_READINGS:
            raise EngineError(f"law {self.law!r} is not one of {', '.join(LAW_READINGS)}")
        r = LAW_READINGS[self.law]
        fp = self.force_point or r["force_point"]
        if fp not in FORCE_POINTS:
            raise EngineError(f"force_point {fp!r} is not one of {', '.join(FORCE_POINTS)}")
        return Material(rho2d=self.rho2d, Y=self.Y, mu=self.mu, gamma_n=self.gamma_n, mu_base=self.mu_wall,
                        rocking=self.rocking, force_point=FORCE_POINTS[fp], damping_t=r["tangential_damping"],
                        spring_cut=r["tangential_cut"] == "spring", length_factor=r["length_factor"],
                        approach_cap=r["approach_cap"], floor_thickness=r["floor_thickness"])

    def _start(self):
        """Take up the scene: engines, gravity, bodies, walls; check what the law cannot run."""
        try:
            self.check()
        except ConfigError as e:
            raise EngineError(str(e)) from None
        Y = _g()
        O = self._O = Y.O
        names = [type(e).__name__ for e in O.engines]
        me = [k for k, e in enumerate(O.engines) if getattr(e, "label", "") == self.name]
        newton = [e for e in O.engines if type(e).__name__ == "NewtonIntegrator"]
        if not newton or "ForceResetter" not in names or not me \
                or not names.index("ForceResetter") < me[0] < names.index("NewtonIntegrator"):
            raise EngineError(f"O.engines {names}: the law's engine must stand between ForceResetter and "
                              f"NewtonIntegrator")
        if newton[0].damping != 0.0:
            raise EngineError(f"NewtonIntegrator damping = {newton[0].damping:g}: the paper's law damps by itself; "
                              f"give NewtonIntegrator(damping=0)")
        g = newton[0].gravity
        if abs(g[2]) > 0.0:
            raise EngineError(f"gravity {tuple(g)} has a z component: the scene is the x-y plane")
        self.gravity = (float(g[0]), float(g[1]))
        if "InteractionLoop" in names:
            raise EngineError("O.engines has an InteractionLoop: the law computes every contact itself; "
                              "leave out the collider and the interaction loop")
        self.dt = float(O.dt)
        polys, walls, self.wall_bodies = [], list(self.half_planes), []
        self._polys = []
        for b in O.bodies:
            self._classify(b, polys, walls)
        if not polys:
            raise EngineError("no particles: add prisms (yade_scripts.plugin.prism) before the first step")
        self._walls = walls
        self._build(polys, walls)

    def _classify(self, b, polys, walls):
        """Body b as a particle (into polys) or a wall (into walls), or an error naming it."""
        from polycontact.scene import Wall, half_plane, polygon_wall
        from polycontact.walls import WALL_POLYGON
        if b is None:
            return
        shape = type(b.shape).__name__
        if shape == "Polyhedra":
            xy, q0 = self._polygon_of(b)
            if b.dynamic:
                blocked = b.state.blockedDOFs
                if not all(c in blocked for c in "zXY"):
                    raise EngineError(f"body {b.id} (Polyhedra): a 2D particle needs blockedDOFs='zXY', "
                                      f"it has {blocked!r}")
                polys.append((b.id, xy, q0))
            else:
                w = polygon_wall(xy + np.array([b.state.pos[0], b.state.pos[1]]), name=f"body {b.id}")
                # the wall's frame is the body's: pose = (pos, turn since now), vertices about pos
                w = Wall(WALL_POLYGON, xy, (float(b.state.pos[0]), float(b.state.pos[1]), 0.0), (0.0, 0.0, 0.0),
                         w.mu, w.name)
                walls.append(w)
                self.wall_bodies.append((len(walls) - 1, b.id, q0))
        elif shape == "Wall":
            axis, sense = int(b.shape.axis), int(b.shape.sense)
            if axis not in (0, 1) or sense not in (-1, 1):
                raise EngineError(f"body {b.id} (Wall, axis {axis}, sense {sense}): the law takes walls of "
                                  f"axis 0 or 1 with sense +1 (particles on the + side) or -1")
            p = [float(b.state.pos[0]), float(b.state.pos[1])]
            normal = [0.0, 0.0]
            normal[axis] = float(sense)
            walls.append(half_plane(p, normal, name=f"body {b.id}"))
            self.wall_bodies.append((len(walls) - 1, b.id, None))
        else:
            raise EngineError(f"body {b.id} ({shape}): the area-overlap law knows prisms (Polyhedra "
                              f"extruded along z), fixed prisms and Wall bodies; give it one of those, or take "
                              f"the body out of the scene")

    def _polygon_of(self, b):
        """The 2D polygon of prism b about its position (m), and its orientation's conjugate."""
        q = b.state.ori
        w, x, y, z = q.__getinitargs__() if hasattr(q, "__getinitargs__") else (q[3], q[0], q[1], q[2])
        pts = [q * v for v in b.shape.v]
        zs = sorted({round(p[2], 12) for p in pts})
        if len(zs) != 2:
            raise EngineError(f"body {b.id} (Polyhedra): not a prism extruded along z (its vertices lie at "
                              f"{len(zs)} heights)")
        low = [(p[0], p[1]) for p in pts if round(p[2], 12) == zs[0]]
        xy = _vertices(_hull(low), f"body {b.id}")
        return xy, (w, -x, -y, -z)

    def _build(self, polys, walls):
        from polycontact.scene import SceneModel, particles_from_polygons
        from polycontact.walls import WALL_HALF_PLANE
        parts = particles_from_polygons([p[1] for p in polys])
        nv = np.array([len(p[1]) for p in polys], np.int64)
        skin = self.skin if self.skin is not None else 0.3 * parts.mean_diameter
        base = self._base_index(walls)
        m = SceneModel(parts, self._material(), self.dt, skin, walls, self.gravity, base, nv)
        m.guard.max_overlap, m.guard.max_energy_gain = self.max_overlap, self.max_energy_gain
        self.model = m
        self.threads = self.threads or max(1, int(self._O.numThreads))
        self._activate(polys, 0)
        if self.box is None:
            pos = m.positions()
            self.box = (float(pos[:, 0].min()) - 10.0, float(pos[:, 0].max()) + 10.0,
                        float(pos[:, 1].min()) - 10.0, float(pos[:, 1].max()) + 10.0)
        m.guard.box = tuple(self.box)
        self.walls_kind = [w.kind == WALL_HALF_PLANE for w in walls]

    def _base_index(self, walls):
        if self.base is None:  # the lowest wall: the one whose lowest point is lowest
            if not walls:
                return None
            low = [w.pose[1] + (w.vertices[:, 1].min() if len(w.vertices) else 0.0) for w in walls]
            return int(np.argmin(low))
        names = [w.name for w in walls]
        key = f"half-plane {self.base}" if isinstance(self.base, str) else f"body {self.base}"
        if key not in names:
            raise EngineError(f"base = {self.base!r} is not one of the walls ({', '.join(names)})")
        return names.index(key)

    def _activate(self, polys, k0):
        """Particles k0, k0 + 1, ... of polys (id, xy, q0) into the model, at rest or moving as
        YADE has them (their v_{-1/2})."""
        m, O = self.model, self._O
        for k, (bid, xy, q0) in enumerate(polys[k0:], start=k0):
            st = O.bodies[bid].state
            m.state.mass[k] = st.mass
            m.state.inertia[k] = st.inertia[2]
            self.ids.append(bid)
            self._polys.append((bid, xy, q0))
            # YADE's state.vel is v_{-1/2}; ContactModel.activate takes v at t and steps it back
            vx, vy, w = st.vel[0], st.vel[1], st.angVel[2]
            gx, gy = self.gravity
            m.activate(float(st.pos[0]), float(st.pos[1]), 0.0, vx + 0.5 * self.dt * gx, vy + 0.5 * self.dt * gy,
                       w, float(O.time))
        n = len(self.ids)
        self._ids = np.array(self.ids)
        self._ori0 = np.array([p[2] for p in self._polys])
        self._theta0 = np.zeros(n)
        self._theta = np.zeros(n)
        self._last = np.full((n, 3), np.nan)
        self._fresh = np.ones(n, bool) if k0 == 0 else np.r_[self._fresh[:k0], np.ones(n - k0, bool)]
        self._v0 = np.array([m.velocities()[k] for k in range(n)])
        self._states = [O.bodies[b].state for b in self.ids]
        self._n_bodies = len(O.bodies)

    def _take_up_new(self):
        """Bodies appended since the last step: particles join the model (walls must come first)."""
        from polycontact.scene import corners
        O = self._O
        known = set(self.ids) | {b for _, b, _ in self.wall_bodies}
        polys, walls = [], []
        for b in O.bodies:
            if b is not None and b.id not in known:
                self._classify(b, polys, walls)
        if walls:
            raise EngineError(f"{walls[0].name}: walls must be in the scene before the first step")
        if polys:
            from polycontact.scene import particles_from_polygons
            allp = self._polys + polys
            n0 = len(self._polys)
            last, fresh = self._last, self._fresh
            m = self.model.extended(particles_from_polygons([p[1] for p in allp]), corners([p[1] for p in allp]))
            self.model = m
            self._fresh = fresh
            self._polys = self._polys[:n0]
            self.ids = self.ids[:n0]
            self._activate(allp, n0)
            self._last[:n0] = last
        self._n_bodies = len(O.bodies)

    def _read(self):
        """(n, 3) x, y, theta of the particles now, from YADE."""
        from yade import _utils
        n = len(self.ids)
        pos = np.empty((n, 3))
        pos[:, 0] = np.asarray(_utils.coordsAndDisplacements(0)[0])[self._ids]
        pos[:, 1] = np.asarray(_utils.coordsAndDisplacements(1)[0])[self._ids]
        q = np.fromiter((c for st in self._states for c in st.ori.__getinitargs__()), float, 4 * n).reshape(n, 4)
        turns(q, self._ori0, self._theta0, self._theta)  # compiled: numpy's arctan2 rounds by address
        pos[:, 2] = self._theta
        return pos

    def _move_walls(self):
        O, m = self._O, self.model
        for w, bid, q0 in self.wall_bodies:
            st = O.bodies[bid].state
            theta = 0.0 if q0 is None else _turn(st.ori.__getinitargs__(), q0)
            m.set_wall(w, (st.pos[0], st.pos[1], m._walls.pose[w, 2] if q0 is None else theta),
                       (st.vel[0], st.vel[1], st.angVel[2]))

    def _step(self):
        import numba
        m = self.model
        if numba.get_num_threads() != self.threads:  # per calling thread: YADE's loop thread (polygon2d.py)
            numba.set_num_threads(self.threads)
        if self.wall_bodies:
            self._move_walls()
        pos = self._read()
        vel = (pos - self._last) / self.dt
        vel[:, 2] = (np.remainder(pos[:, 2] - self._last[:, 2] + math.pi, 2.0 * math.pi) - math.pi) / self.dt
        if self._fresh.any():
            vel[self._fresh] = self._v0[self._fresh]
            self._fresh[:] = False
        self._last = pos
        f = m.contact_forces(pos, vel)
        if m.state.step % 64 == 0:
            m.guard.check(m)
        F = self._O.forces
        add_f, add_t = F.addF, F.addT
        for bid, (fx, fy, tz) in zip(self.ids, f.tolist()):
            add_f(bid, (fx, fy, 0.0))
            add_t(bid, (0.0, 0.0, tz))

    # --- results ----------------------------------------------------------------------------
    def wall_force(self, body_or_name):
        """The particles' force (N) on a wall (its body id, or a half-plane's name) in the last step."""
        names = [w.name for w in self._walls]
        key = f"half-plane {body_or_name}" if isinstance(body_or_name, str) else f"body {body_or_name}"
        return self.model.wall_force(names.index(key))

    def kinetic_energy(self) -> float:
        """J: the particles' kinetic energy (their leapfrog velocities)."""
        return float(self.model.kinetic_energy().sum())

    def start_averaging(self):
        """Sum the base wall's forces from now on, for base_contacts.csv."""
        self.model.start_averaging()

    # --- checkpoints ------------------------------------------------------------------------
    PARAMS = ("rho2d", "Y", "mu", "gamma_n", "mu_wall", "law", "force_point", "rocking", "skin", "threads", "box",
              "base", "max_overlap", "max_energy_gain")

    def save(self, path):
        """A checkpoint of the scene at path (call it between two O.run, not from inside a step):
        O.save's scene (bodies, states, engines, time) and the law's whole state (the contact
        history of every pair and wall contact, the Verlet list, the state velocities are
        differenced from). ``AreaOverlap.resume(path)`` goes on from it bit for bit."""
        import json
        import os
        import tempfile
        from heapcore import checkpoint
        if self.model is None:
            raise EngineError("save: the scene has not run a step yet (O.save alone keeps it)")
        O, m = self._O, self.model
        with tempfile.TemporaryDirectory() as d:
            scene = os.path.join(d, "scene.yade.gz")
            O.save(scene)
            with open(scene, "rb") as fh:
                scene_bytes = np.frombuffer(fh.read(), np.uint8)
        k = max(len(p[1]) for p in self._polys)
        verts = np.zeros((len(self._polys), k, 2))
        for i, p in enumerate(self._polys):
            verts[i, :len(p[1])] = p[1]
        head = {"name": self.name, "params": {k: getattr(self, k) for k in self.PARAMS}, "gravity": self.gravity,
                "dt": self.dt, "n_bodies": self._n_bodies, "base_index": m.base, "wall_work": m.wall_work,
                "walls": [{"kind": w.kind, "pose": list(w.pose), "vel": list(w.vel), "mu": w.mu, "name": w.name,
                           "moves": w.moves, "vertices": np.asarray(w.vertices).tolist()} for w in self._walls],
                "wall_bodies": [[w, b, None if q is None else list(q)] for w, b, q in self.wall_bodies]}
        extra = {"plugin": np.array(json.dumps(head)), "scene": scene_bytes, "ids": np.array(self.ids),
                 "verts": verts, "corners": np.array([len(p[1]) for p in self._polys]), "q0": self._ori0,
                 "theta0": self._theta0, "last": self._last, "fresh": self._fresh, "v0": self._v0,
                 "wall_pose": m._walls.pose, "wall_vel": m._walls.vel, "wall_pose0": m._pose0,
                 "wall_moving": m._moving, "wall_hist_area": m.wall_hist_area, "wall_hist_ft": m.wall_hist_ft}
        tmp = f"{path}.part"
        checkpoint.save(tmp, m, {"scene": "yade_scripts.plugin"}, 0.0, extra=extra)
        os.replace(tmp, path)

    @classmethod
    def resume(cls, path):
        """The scene and its law from a checkpoint of ``save``, loaded into O: go on with O.run."""
        import json
        import os
        import tempfile
        from heapcore import checkpoint
        from polycontact.scene import SceneModel, Wall, particles_from_polygons
        extra = checkpoint.read_extra(path)
        head = json.loads(str(extra["plugin"]))
        law = cls.__new__(cls)
        AreaOverlap.__init__(law, **head["params"])
        import __main__
        delattr(__main__, law.name)
        law.name = head["name"]  # the PyRunner's command in the saved scene names it
        setattr(__main__, law.name, law)
        O = law._O = _g().O
        with tempfile.TemporaryDirectory() as d:
            scene = os.path.join(d, "scene.yade.gz")
            with open(scene, "wb") as fh:
                fh.write(extra["scene"].tobytes())
            O.load(scene)
        law.gravity, law.dt = tuple(head["gravity"]), head["dt"]
        law._walls = [Wall(w["kind"], np.array(w["vertices"], float).reshape(-1, 2), tuple(w["pose"]), tuple(w["vel"]),
                           w["mu"], w["name"], w["moves"]) for w in head["walls"]]
        law.wall_bodies = [(w, b, None if q is None else tuple(q)) for w, b, q in head["wall_bodies"]]
        corners = extra["corners"]
        law._polys = [(int(b), extra["verts"][k, :corners[k]].copy(), tuple(extra["q0"][k]))
                      for k, b in enumerate(extra["ids"])]
        law.ids = [int(b) for b in extra["ids"]]
        parts = particles_from_polygons([p[1] for p in law._polys])
        skin = law.skin if law.skin is not None else 0.3 * parts.mean_diameter
        m = SceneModel(parts, law._material(), law.dt, skin, law._walls, law.gravity, head["base_index"], corners)
        m.guard.max_overlap, m.guard.max_energy_gain, m.guard.box = law.max_overlap, law.max_energy_gain, tuple(law.box)
        checkpoint.load(path, m, "layered")
        for name in ("pose", "vel"):
            getattr(m._walls, name)[:] = extra["wall_" + name]
        m._pose0[:] = extra["wall_pose0"]
        m._moving[:] = extra["wall_moving"]
        m.wall_hist_area[:], m.wall_hist_ft[:] = extra["wall_hist_area"], extra["wall_hist_ft"]
        m.wall_work = head["wall_work"]
        law.model = m
        law._ids = np.array(law.ids)
        law._ori0, law._theta0 = np.array(extra["q0"]), np.array(extra["theta0"])
        law._theta = np.zeros(len(law.ids))
        law._last, law._fresh, law._v0 = np.array(extra["last"]), np.array(extra["fresh"]), np.array(extra["v0"])
        law._states = [O.bodies[b].state for b in law.ids]
        law._n_bodies = head["n_bodies"]
        law._engine = [e for e in O.engines if getattr(e, "label", "") == law.name][0]
        return law

    def write_run(self, out, protocol="layered", note="", overwrite=False, status="complete"):
        """A run directory of the data contract (docs/data_contract.md) of the scene now: the
        particles, their shapes, the base wall's contacts (averaged since start_averaging, else
        the last step's), the particle contacts. protocol: the contract's "layered" or "wedge"
        (what the scene's filling was most like). Returns the path."""
        from heapcore.contract import write_run
        m, O = self.model, self._O
        s, n = m.state, m.state.n_active
        pos = self._read()
        parts = m.particles
        shapes = {k: self._polys[k][1] for k in range(n)}
        table = {"id": np.arange(n), "x": pos[:, 0], "y": pos[:, 1], "theta": pos[:, 2], "area": parts.area[:n],
                 "mass": s.mass[:n], "a": parts.a[:n], "b": parts.b[:n], "radius": np.full(n, np.nan),
                 "t_release": s.t_release[:n]}
        r = self._material()
        meta = {"engine": "yade", "engine_version": _yade_version(), "protocol": protocol,
                "particles": {"shape": "polygon", "spec": "user polygons (yade_scripts.plugin)", "seed": None,
                              "n_corners": int(s.n_vert[:n].max())},
                "material": {"rho2d": self.rho2d, "Y": self.Y, "mu": self.mu, "gamma_n": self.gamma_n},
                "contact_law": {"reading": self.law, "force_point": self.force_point or LAW_READINGS[self.law]["force_point"]},
                "g": math.hypot(*self.gravity), "gravity_m_s2": list(self.gravity), "dt": self.dt,
                "integrator": "YADE NewtonIntegrator (leapfrog), damping 0",
                "release": {"scene": note or "a user's YADE scene (yade_scripts.plugin)"},
                "settle": {}, "averaging_window": ({"samples": s.avg_samples} if s.avg_samples else None),
                "walls": [w.name for w in self._walls], "base_wall": (self._walls[m.base].name if m.base is not None else None),
                "wall_time_s": 0.0, "status": status, "status_reason": "",
                "yade": {"contact": "polygon2d (yade_scripts.plugin)", "threads": int(O.numThreads),
                         "steps": int(s.step), "time_s": float(O.time)}}
        del r
        return write_run(out, meta, table, m.base_table(), shapes=shapes, contacts=m.contact_table(),
                         overwrite=overwrite)


def _yade_version() -> str:
    try:
        from yade import config
        return str(config.version)
    except (ImportError, AttributeError):
        return "unknown"


def _hull(points):
    """The convex hull of 2D points, counter-clockwise (Andrew's monotone chain)."""
    pts = sorted(set((round(x, 15), round(y, 15)) for x, y in points))
    if len(pts) < 3:
        return pts

    def cross(o, a, b):
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
    lower, upper = [], []
    for p in pts:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], p) <= 0:
            lower.pop()
        lower.append(p)
    for p in reversed(pts):
        while len(upper) >= 2 and cross(upper[-2], upper[-1], p) <= 0:
            upper.pop()
        upper.append(p)
    return lower[:-1] + upper[:-1]
