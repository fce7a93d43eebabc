"""A 2D scene of convex polygons and walls under the paper's law, for an engine that integrates
by itself (YADE's NewtonIntegrator: yade_scripts/plugin.py): ``ContactModel`` without the
built-in base y <= 0, with any number of walls (``polycontact.walls``: half-planes of any
orientation and convex polygons, fixed or moving) and gravity in any direction.

Engine-neutral: numpy and the kernels only. What the scene adds to ``ContactModel``:
- ``Wall``: one wall (``half_plane``, ``polygon_wall``), its pose and velocity updated by the
  engine (``set_wall``) or moving by itself at a constant velocity (``moves=True``);
- the energy guard reads the gravity vector (potential -m g . r) and counts the work that moving
  walls do on the particles as energy brought in (``State.energy_in``);
- one wall may be the scene's base (``base``): its contacts are the run directory's
  ``base_contacts.csv`` (averaged over the window as the built-in base's are);
- particles of any convex polygons (``particles_from_polygons``), and more of them later
  (``extended``).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, fields, replace

import numpy as np

from heapcore.errors import EngineError
from heapcore.particles import Particles, ParticleSpec, interior_angles, polygon_properties
from polycontact.blowup import BlowUpGuard
from polycontact.geometry import MAX_VERT
from polycontact.model import ContactModel, Material, State
from polycontact.walls import WALL_COLUMNS, WALL_HALF_PLANE, WALL_POLYGON, Walls, wall_forces


@dataclass
class Wall:
    """One wall: ``kind`` (walls.WALL_HALF_PLANE or WALL_POLYGON), ``vertices`` (k, 2) about its
    origin (m; none for a half-plane), ``pose`` (x, y, theta) and ``vel`` (vx, vy, omega) now,
    ``mu`` (None: the material's base friction), ``name`` (for messages), ``moves``: whether the
    scene moves it itself at ``vel`` from ``pose`` at time 0 (an engine that moves its own wall
    bodies sets ``set_wall`` instead)."""
    kind: int
    vertices: np.ndarray
    pose: tuple
    vel: tuple = (0.0, 0.0, 0.0)
    mu: float | None = None
    name: str = "wall"
    moves: bool = False


def half_plane(point, normal, velocity=(0.0, 0.0), mu=None, name="half-plane") -> Wall:
    """The half-plane behind the line through ``point`` (m) with the unit ``normal`` pointing into
    the free side: particles stay where (r - point) . normal > 0. ``velocity`` (m/s) moves it
    (a plate); it does not turn."""
    nx, ny = (float(v) for v in normal)
    norm = math.hypot(nx, ny)
    if not norm > 0.0:
        raise ValueError(f"{name}: normal {tuple(normal)} has no direction")
    theta = math.atan2(-nx / norm, ny / norm)  # n = (-sin theta, cos theta)
    vx, vy = (float(v) for v in velocity)
    return Wall(WALL_HALF_PLANE, np.zeros((0, 2)), (float(point[0]), float(point[1]), theta), (vx, vy, 0.0),
                mu, name, moves=(vx, vy) != (0.0, 0.0))


def convex_ccw(vertices, name: str) -> np.ndarray:
    """vertices (k, 2) as a counter-clockwise convex polygon (reversed when clockwise); a
    ValueError naming ``name`` when they are not one polygon of 3 to MAX_VERT corners."""
    v = np.asarray(vertices, float)
    if v.ndim != 2 or v.shape[1] != 2 or not 3 <= len(v) <= MAX_VERT:
        raise ValueError(f"{name}: vertices must be 3 to {MAX_VERT} (x, y) points, got shape {v.shape}")
    if not np.isfinite(v).all():
        raise ValueError(f"{name}: vertices must be finite numbers")
    area, _, _ = polygon_properties(v)
    if area < 0.0:
        v = v[::-1].copy()
    e = np.roll(v, -1, axis=0) - v
    cross = e[:, 0] * np.roll(e, -1, axis=0)[:, 1] - e[:, 1] * np.roll(e, -1, axis=0)[:, 0]
    if not (cross > 0.0).all():
        raise ValueError(f"{name}: the polygon {v.tolist()} is not convex (or has repeated corners)")
    return v


def polygon_wall(vertices, velocity=(0.0, 0.0), omega=0.0, mu=None, name="polygon wall") -> Wall:
    """A fixed convex polygon (vertices (k, 2) in m, world frame now), moving at ``velocity`` (m/s)
    and turning at ``omega`` (rad/s) about its centroid when given."""
    v = convex_ccw(vertices, name)
    _, c, _ = polygon_properties(v)
    vx, vy = (float(u) for u in velocity)
    return Wall(WALL_POLYGON, v - c, (float(c[0]), float(c[1]), 0.0), (vx, vy, float(omega)), mu, name,
                moves=(vx, vy, float(omega)) != (0.0, 0.0, 0.0))


def particles_from_polygons(polygons) -> Particles:
    """heapcore's Particles of convex polygons given as (k, 2) vertices (m), each about its own
    centroid afterwards; rows of fewer corners are padded with their first corner (the model's
    ``n_vert`` says how many count: ``corners``)."""
    polys = [convex_ccw(p, f"polygon {k}") for k, p in enumerate(polygons)]
    n, k_max = len(polys), max(len(p) for p in polys)
    verts = np.empty((n, k_max, 2))
    area, inertia, a, b = (np.empty(n) for _ in range(4))
    for i, p in enumerate(polys):
        ar, c, j = polygon_properties(p)
        q = p - c
        verts[i, :len(q)] = q
        verts[i, len(q):] = q[0]
        area[i], inertia[i] = ar, j
        a[i], b[i] = np.ptp(q[:, 0]), np.ptp(q[:, 1])
    spec = ParticleSpec((float(a.min()), float(a.max())), (float(b.min()), float(b.max())), k_max)
    return Particles(spec, -1, verts, a, b, np.zeros(n), np.zeros(n), area, inertia, 0)


def corners(polygons) -> np.ndarray:
    """(N,) the corners of each polygon."""
    return np.array([len(p) for p in polygons], np.int64)


def min_interior_angle_deg(vertices) -> float:
    """The smallest interior angle of a convex polygon (deg): the paper's fast overlap routine
    assumes at least 90 (docs/model.md); smaller ones work, with more crossings counted."""
    return float(np.degrees(interior_angles(np.asarray(vertices, float)).min()))


class SceneGuard(BlowUpGuard):
    """polycontact.blowup's checks in a scene's box, and deep overlaps with its walls."""

    def check(self, sim):
        super().check(sim)
        n = sim.state.n_active
        if n == 0 or not sim.walls:
            return
        area = sim.particles.area[:n]
        a = sim.wall_out[:n, :, 0]
        deep = a > self.max_overlap * area[:, None]
        if deep.any():
            i, w = np.unravel_index(int(np.argmax(deep)), deep.shape)
            s = sim.state
            raise EngineError(f"blow-up at step {s.step}, t = {s.step * sim.dt:.5f} s: particle {i} overlaps "
                              f"{sim.walls[w].name} by {a[i, w] / area[i]:.0%} of its area "
                              f"(limit {self.max_overlap:.0%})")


class SceneModel(ContactModel):
    """ContactModel of a scene: ``walls`` (list of ``Wall``) instead of the base y <= 0, gravity
    (gx, gy) in m/s^2 (for the energy guard and a new particle's half-step velocity; the outside
    integrator applies it), ``base``: the index of the wall whose contacts are base_contacts.csv
    (None: no base table). ``material.floor_thickness`` > 0 (the later code's reading) gives
    polygon walls a finite l2 (``walls.Walls.finite_l2``)."""

    def __init__(self, particles: Particles, material: Material, dt: float, skin: float, walls=(),
                 gravity=(0.0, -9.81), base: int | None = None, n_vert=None):
        self.finite_l2 = material.floor_thickness > 0.0
        self.built_in_base = False  # the scene's walls are its base
        material = replace(material, g=-float(gravity[1]), g_x=float(gravity[0]))
        super().__init__(particles, material, dt, skin)
        if n_vert is not None:
            self.state.n_vert[:] = n_vert
        self.gravity = (float(gravity[0]), float(gravity[1]))
        self.walls = list(walls)
        self.base = base
        self.guard = SceneGuard()
        self.wall_work = 0.0  # J: the work the moving walls did on the particles
        self._pack_walls()

    def _pack_walls(self):
        n, w = len(self.particles), len(self.walls)
        k = max([len(x.vertices) for x in self.walls] + [1])
        body = np.zeros((w, k, 2))
        for i, x in enumerate(self.walls):
            body[i, :len(x.vertices)] = x.vertices
        mu = self.material.base_mu
        self._walls = Walls(
            kind=np.array([x.kind for x in self.walls], np.int64), body=body,
            n_vert=np.array([len(x.vertices) for x in self.walls], np.int64),
            pose=np.array([x.pose for x in self.walls], float).reshape(w, 3),
            vel=np.array([x.vel for x in self.walls], float).reshape(w, 3),
            radius=np.array([np.hypot(*x.vertices.T).max() if len(x.vertices) else 0.0 for x in self.walls]),
            mu=np.array([mu if x.mu is None else x.mu for x in self.walls], float),
            finite_l2=np.array([self.finite_l2 and x.kind == WALL_POLYGON for x in self.walls], np.bool_))
        self._pose0 = self._walls.pose.copy()
        self.wall_hist_area = np.zeros((n, w))
        self.wall_hist_ft = np.zeros((n, w))
        self.wall_out = np.zeros((n, w, WALL_COLUMNS))
        self._force = np.zeros((n, 3))
        self._moving = np.array([x.moves for x in self.walls], bool)

    def set_wall(self, w: int, pose, vel):
        """Wall w's pose (x, y, theta) and velocity (vx, vy, omega) now (an engine that moves it)."""
        self._walls.pose[w] = pose
        self._walls.vel[w] = vel
        self._moving[w] = bool(np.any(self._walls.vel[w]))

    def contact_forces(self, pos: np.ndarray, vel: np.ndarray) -> np.ndarray:
        """ContactModel.contact_forces with the walls: (n_active, 3) Fx, Fy (N), torque (N m)."""
        s = self.state
        n = s.n_active
        t = s.step * self.dt  # the time of this state
        for w, x in enumerate(self.walls):
            if x.moves:
                self._walls.pose[w] = self._pose0[w] + t * self._walls.vel[w]
        self._contact_step(pos, vel)
        wall_forces(s.motion[0], self._vel, n, self._bodies(), self._out.verts, self._walls, self.wall_hist_area,
                    self.wall_hist_ft, self.material.law(self.dt, gravity=False), self._out.acc, self.wall_out,
                    self._force)
        out = self.wall_out[:n]
        if self._moving.any():
            self._count_wall_work(out)
        if self.base is not None and s.averaging:
            b = out[:, self.base]
            s.avg_fn[:n] += b[:, 2]
            s.avg_ft[:n] += b[:, 3]
            s.avg_fnx[:n] += b[:, 2] * b[:, 4]
        return self._force[:n]

    def _count_wall_work(self, out):
        """The work of one step dt that the moving walls did on the particles: F . u(S) dt."""
        m = np.flatnonzero(self._moving)
        pose, vel = self._walls.pose[m], self._walls.vel[m]
        o = out[:, m]
        ux = vel[:, 0] - vel[:, 2] * (o[..., 5] - pose[:, 1])
        uy = vel[:, 1] + vel[:, 2] * (o[..., 4] - pose[:, 0])
        work = float((o[..., 8] * ux + o[..., 9] * uy).sum()) * self.dt
        self.wall_work += work
        self.state.energy_in += work

    # --- measures ------------------------------------------------------------------------
    def wall_force(self, w: int) -> tuple[float, float]:
        """The particles' force (N) on wall w in the last step."""
        o = self.wall_out[:self.state.n_active, w]
        return -float(o[:, 8].sum()), -float(o[:, 9].sum())

    def contact_counts(self) -> np.ndarray:
        n = self.state.n_active
        return super().contact_counts() + (self.wall_out[:n, :, 0] > 0.0).sum(axis=1)

    def base_forces(self):
        n = self.state.n_active
        if self.base is None:
            return np.zeros(n), np.full(n, np.nan)
        b = self.wall_out[:n, self.base]
        return b[:, 2].copy(), np.where(b[:, 0] > 0.0, b[:, 4], np.nan)

    def base_contacts(self):
        n = self.state.n_active
        if self.base is None:
            return np.empty(0, np.int64), np.zeros((0, 6))
        b = self.wall_out[:n, self.base]
        on = b[:, 0] > 0.0
        return np.flatnonzero(on), b[on, :6]

    def wall_table(self) -> dict:
        """Every particle-wall contact of the last step: wall, particle, S, n, fn, ft."""
        n = self.state.n_active
        i, w = np.nonzero(self.wall_out[:n, :, 0] > 0.0)
        o = self.wall_out[i, w]
        return {"wall": w, "particle_id": i, "x": o[:, 4], "y": o[:, 5], "nx": o[:, 6], "ny": o[:, 7],
                "fn": o[:, 2], "ft": o[:, 3]}

    # --- more particles ----------------------------------------------------------------------
    def extended(self, particles: Particles, n_vert) -> "SceneModel":
        """This scene with ``particles`` (these first, then more) and all its state: for particles
        added while it runs."""
        old = self.state
        m = SceneModel.__new__(SceneModel)
        m.__dict__.update(self.__dict__)
        ContactModel.__init__(m, particles, self.material, self.dt, self.skin)
        m.guard = self.guard
        m.state.n_vert[:] = n_vert
        n0 = len(self.particles)
        for f in fields(State):
            v, new = getattr(old, f.name), getattr(m.state, f.name)
            if f.name in ("body", "n_vert", "radius", "mass", "inertia"):
                continue
            if f.name == "motion":
                new[:, :n0] = v
            elif isinstance(v, np.ndarray) and new is not None and v.ndim == 1 and len(v) == n0 and len(new) == len(particles):
                new[:n0] = v
            else:
                setattr(m.state, f.name, v)
        m.state.mass[:n0], m.state.inertia[:n0] = old.mass, old.inertia
        hist_a, hist_f = self.wall_hist_area, self.wall_hist_ft
        m._pack_walls_keep(self._walls, self._pose0, self._moving)
        m.wall_hist_area[:n0], m.wall_hist_ft[:n0] = hist_a, hist_f
        m.rebuild()
        return m

    def _pack_walls_keep(self, walls, pose0, moving):
        n, w = len(self.particles), len(self.walls)
        self._walls, self._pose0, self._moving = walls, pose0, moving
        self.wall_hist_area = np.zeros((n, w))
        self.wall_hist_ft = np.zeros((n, w))
        self.wall_out = np.zeros((n, w, WALL_COLUMNS))
        self._force = np.zeros((n, 3))
