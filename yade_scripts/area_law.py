"""The paper's area-overlap contact law on top of YADE's polyhedra geometry.

YADE (2023.02a) computes, for every interaction of two prisms or of a prism and the base wall,
the overlap volume V, its centroid and a normal (``PolyhedraGeom``). This module turns them into
the forces of the paper's 2D model (docs/model.md "Contact between two polygons"; paper A.3-A.5),
per interaction and from Python, and adds them to YADE's force container:

- the overlap area A = V / t of prisms of thickness t; the force point S = the overlap's
  centroid; l1, l2 = the in-plane distances of S from the centres of mass; n = YADE's normal
  projected into the x-y plane (equal end faces tilt it out of the plane a little);
- F_n, F_t by ``polycontact.contact_law`` (the very function the reference solver compiles):
  F_el = Y A / l, the dA/dt damping with its cut-off, the incremental tangential spring
  Y_t = 2/7 Y with its damping and the Coulomb limit mu F_n;
- the history (A and the elastic F_t of the last step) is kept per interaction, keyed by the
  two body ids, and dropped as soon as the interaction has no overlap.

Why not YADE's own law: ``Law2_PolyhedraGeom_PolyhedraPhys_Volumetric`` keeps the shear force
in a member of the functor, not of the interaction, so the friction history of one contact
leaks into every other. It stays in the engine list because the interaction loop needs a law,
with a material of negligible stiffness (young = 1e-30 Pa: forces below 1e-35 N) and no friction.

Runs inside YADE (``yade -x``): uses YADE's builtins ``O`` and ``Vector3`` through the adapter.
"""
import math

import numpy as np

from polycontact.contact_law import (PAPER_SWITCHES, base_kinematics, contact_law, force_on_j, pair_kinematics,
                                     torque)
from heapcore.config import base_friction, tangential_stiffness
from heapcore.errors import EngineError
from yade_scripts.contact_engine import PyRunnerContacts

YADE_LAW_YOUNG = 1e-30  # Pa: YADE's own volumetric law is left with nothing to do
CENTROID_SLACK = 1.0 + 1e-9  # a centroid beyond the circumcircle (times this) is a failure


class AreaOverlapLaw(PyRunnerContacts):
    """The contact law, applied by a PyRunner between YADE's InteractionLoop and its integrator.

    O, Vector3: YADE's Omega and vector type; base_id: the body id of the base wall; particles:
    heapcore.particles.Particles (particle k is the k-th body added); cfg: the run's config
    (its material, rho2d, Y, mu, mu_base, gamma_n, and the prism thickness); dt: time step (s).
    """

    def __init__(self, O, Vector3, base_id, particles, cfg, dt):
        self.O, self.Vector3, self.base_id = O, Vector3, base_id
        self.t, self.mu, self.gamma_n, self.dt = cfg.thickness, cfg.mu, cfg.gamma_n, dt
        self.Y, self.Yt = cfg.Y, tangential_stiffness(cfg.Y)
        self.mu_base = base_friction(cfg)
        self.particles = particles
        self.mass_all, self.inertia_all = particles.mass(cfg.rho2d), particles.inertia(cfg.rho2d)
        self.index, self.states = {}, {}
        self.mass, self.inertia, self.volume, self.r_in, self.r_out = [], [], [], [], []
        self.history = {}  # (id1, id2) -> (A, elastic F_t) of the last step
        self.averaging = False
        self.avg_fn, self.avg_ft, self.avg_fnx = {}, {}, {}  # particle index -> sums
        self.samples = 0
        self.pairs = []  # the last step's particle contacts: (i, j, Sx, Sy, nx, ny, F_n, F_t)
        self.base = []  # the last step's base contacts: (i, Sx, F_n, F_t)
        self.error = None

    def add_particle(self, body_id, x, y, theta, vx, vy, omega, t_release):
        """Particle k, the k-th added, is YADE's body ``body_id`` (its state is YADE's)."""
        k = len(self.mass)
        self.index[body_id] = k
        self.states[body_id] = self.O.bodies[body_id].state
        p = self.particles
        for lst, v in ((self.mass, self.mass_all[k]), (self.inertia, self.inertia_all[k]),
                       (self.volume, p.area[k] * self.t), (self.r_in, p.inradius[k]),
                       (self.r_out, p.circumradius[k])):
            lst.append(float(v))

    def check(self):
        """Nothing between steps: ``apply`` checks every overlap as it meets it."""

    def start_averaging(self):
        self.avg_fn, self.avg_ft, self.avg_fnx, self.samples = {}, {}, {}, 0
        self.averaging = True

    def _apply(self):
        history, new_history = self.history, {}
        pairs, base = [], []
        for I in self.O.interactions:
            if not I.isReal:
                continue
            id1, id2 = I.id1, I.id2
            g = I.geom
            # YADE marks "no overlap this step" by equivalentPenetrationDepth = 0 and leaves the
            # volume and centroid of the last overlap in place (Ig2_*_Polyhedra_PolyhedraGeom)
            vol = g.penetrationVolume if g.equivalentPenetrationDepth > 0.0 else 0.0
            wall = id1 == self.base_id or id2 == self.base_id
            if not vol > 0.0:  # no overlap (or NaN), unless the bodies must overlap
                self._check_no_overlap(id1, id2, wall)
                continue
            a_prev, ft_prev = history.get((id1, id2), (0.0, 0.0))
            if wall:
                A, ft_el = self._base_contact(id2 if id1 == self.base_id else id1, vol, g, a_prev, ft_prev, base)
            else:
                A, ft_el = self._pair_contact(id1, id2, vol, g, a_prev, ft_prev, pairs)
            new_history[(id1, id2)] = (A, ft_el)
        self.history = new_history
        self.pairs, self.base = pairs, base
        if self.averaging:
            self.samples += 1

    def _base_contact(self, pid, vol, g, a_prev, ft_prev, base):
        """Body pid on the base (n = (0, 1), from the base into it), at YADE's contact point: its
        force and torque added to O.forces, (k, Sx, F_n, F_t) to ``base``. Returns the history (A,
        elastic F_t)."""
        cp = g.contactPoint
        sx, sy = cp[0], cp[1]
        k = self.index[pid]
        st = self.states[pid]
        self._check_overlap(vol, sx, sy, (k,), (st,), pid, None)
        rx, ry = sx - st.pos[0], sy - st.pos[1]
        m = self.mass[k]
        l1, vt, m_t = base_kinematics(rx, ry, st.vel[0], st.angVel[2], m, self.inertia[k])
        A = vol / self.t
        fn, ft, ft_el = contact_law(A, a_prev, ft_prev, l1, math.inf, m, m_t, vt,
                                    self.Y, self.Yt, self.gamma_n, self.mu_base, self.dt, *PAPER_SWITCHES)
        fx, fy = ft, fn  # F_n n - F_t t
        self.O.forces.addF(pid, self.Vector3(fx, fy, 0.0))
        self.O.forces.addT(pid, self.Vector3(0.0, 0.0, torque(rx, ry, fx, fy)))
        base.append((k, sx, fn, ft))
        if self.averaging:
            self.avg_fn[k] = self.avg_fn.get(k, 0.0) + fn
            self.avg_ft[k] = self.avg_ft.get(k, 0.0) + ft
            self.avg_fnx[k] = self.avg_fnx.get(k, 0.0) + fn * sx
        return A, ft_el

    def _pair_contact(self, id1, id2, vol, g, a_prev, ft_prev, pairs):
        """Bodies id1 and id2 at YADE's contact point and normal (turned to point from id1 to id2):
        the force on each added to O.forces, (i, j, Sx, Sy, nx, ny, F_n, F_t) to ``pairs``. Returns
        the history (A, elastic F_t)."""
        O, V3 = self.O, self.Vector3
        cp = g.contactPoint
        sx, sy = cp[0], cp[1]
        i, j = self.index[id1], self.index[id2]
        si, sj = self.states[id1], self.states[id2]
        self._check_overlap(vol, sx, sy, (i, j), (si, sj), id1, id2)
        norm = math.hypot(g.normal[0], g.normal[1])
        if norm == 0.0:
            raise EngineError(f"YADE gave interaction {id1}-{id2} a normal along z (t = {O.time:.5f} s)")
        nx, ny = g.normal[0] / norm, g.normal[1] / norm
        pi_, pj_ = si.pos, sj.pos
        if nx * (pj_[0] - pi_[0]) + ny * (pj_[1] - pi_[1]) < 0.0:  # from i to j
            nx, ny = -nx, -ny
        rix, riy = sx - pi_[0], sy - pi_[1]
        rjx, rjy = sx - pj_[0], sy - pj_[1]
        vi, vj = si.vel, sj.vel
        l1, l2, vt, m_red, m_t = pair_kinematics(rix, riy, rjx, rjy, vi[0], vi[1], si.angVel[2],
                                                 vj[0], vj[1], sj.angVel[2], nx, ny, self.mass[i],
                                                 self.mass[j], self.inertia[i], self.inertia[j])
        A = vol / self.t
        fn, ft, ft_el = contact_law(A, a_prev, ft_prev, l1, l2, m_red, m_t, vt,
                                    self.Y, self.Yt, self.gamma_n, self.mu, self.dt, *PAPER_SWITCHES)
        fx, fy = force_on_j(fn, ft, nx, ny)
        O.forces.addF(id2, V3(fx, fy, 0.0))
        O.forces.addT(id2, V3(0.0, 0.0, torque(rjx, rjy, fx, fy)))
        O.forces.addF(id1, V3(-fx, -fy, 0.0))
        O.forces.addT(id1, V3(0.0, 0.0, -torque(rix, riy, fx, fy)))
        pairs.append((i, j, sx, sy, nx, ny, fn, ft))
        return A, ft_el

    def _check_overlap(self, vol, sx, sy, ks, states, id1, id2):
        """The failures YADE's law would pass over silently (zero force): an overlap larger than
        the smaller body, or a centroid outside one of the bodies."""
        what = f"{id1}-{id2}" if id2 is not None else f"{id1}-base"
        if vol > min(self.volume[k] for k in ks):
            raise EngineError(f"YADE overlap of interaction {what} is larger than the smaller body "
                              f"(V = {vol:.3g} m^3, t = {self.O.time:.5f} s)")
        for k, st in zip(ks, states):
            d = math.hypot(sx - st.pos[0], sy - st.pos[1])
            if d > CENTROID_SLACK * self.r_out[k]:
                raise EngineError(f"YADE overlap centroid of interaction {what} lies {d * 1e3:.3f} mm "
                                  f"from the centre of a body of circumradius {self.r_out[k] * 1e3:.3f} "
                                  f"mm (V = {vol:.3g} m^3, t = {self.O.time:.5f} s)")

    def _check_no_overlap(self, id1, id2, wall):
        """YADE reports no overlap (NaN or 0): fail when the bodies' inscribed circles overlap."""
        if wall:
            pid = id2 if id1 == self.base_id else id1
            k = self.index[pid]
            if self.states[pid].pos[1] < self.r_in[k]:
                raise EngineError(f"YADE found no overlap of body {pid} with the base, whose inscribed "
                                  f"circle reaches below it (t = {self.O.time:.5f} s)")
            return
        si, sj = self.states[id1], self.states[id2]
        i, j = self.index[id1], self.index[id2]
        if math.hypot(sj.pos[0] - si.pos[0], sj.pos[1] - si.pos[1]) < self.r_in[i] + self.r_in[j]:
            raise EngineError(f"YADE found no overlap of bodies {id1} and {id2}, whose inscribed "
                              f"circles overlap (t = {self.O.time:.5f} s)")

    # --- results -----------------------------------------------------------------------------
    def contact_counts(self):
        """(n,) contacts of each particle in the last step, the base's included."""
        counts = np.zeros(len(self.mass), np.int64)
        for i, j, *_, fn, ft in self.pairs:
            if fn > 0.0:
                counts[i] += 1
                counts[j] += 1
        for k, _, fn, _ in self.base:
            if fn > 0.0:
                counts[k] += 1
        return counts

    def base_forces(self):
        """(n,) the base's normal force on each particle in the last step (N, 0 without a
        contact) and the x of its force point (m, NaN without one)."""
        n = len(self.mass)
        fn, x = np.zeros(n), np.full(n, np.nan)
        for k, sx, f, _ in self.base:
            if f > 0.0:
                fn[k], x[k] = f, sx
        return fn, x

    def base_table(self):
        """base_contacts.csv: averaged over the window if there was one, else the last step."""
        if self.samples > 0:
            ids = sorted(k for k, f in self.avg_fn.items() if f > 0.0)
            fn = np.array([self.avg_fn[k] for k in ids]) / self.samples
            x = np.array([self.avg_fnx[k] / self.avg_fn[k] for k in ids])
            ft = np.array([self.avg_ft[k] for k in ids]) / self.samples
            return {"particle_id": np.array(ids, dtype=np.int64), "x": x, "fn": fn, "ft": ft}
        rows = sorted(b for b in self.base if b[2] > 0.0)
        return {"particle_id": np.array([r[0] for r in rows], dtype=np.int64),
                "x": np.array([r[1] for r in rows]), "fn": np.array([r[2] for r in rows]),
                "ft": np.array([r[3] for r in rows])}

    def contact_table(self):
        """contacts.csv: the particle contacts of the last step, i < j."""
        rows = []
        for i, j, sx, sy, nx, ny, fn, ft in self.pairs:
            if fn <= 0.0:
                continue
            if i > j:  # keep i < j: n and t flip with the order, F_n and F_t stay
                i, j, nx, ny = j, i, -nx, -ny
            rows.append((i, j, sx, sy, nx, ny, fn, ft))
        rows.sort()
        cols = ("i", "j", "x", "y", "nx", "ny", "fn", "ft")
        out = {c: np.array([r[m] for r in rows]) for m, c in enumerate(cols)}
        out["i"] = out["i"].astype(np.int64) if rows else np.zeros(0, np.int64)
        out["j"] = out["j"].astype(np.int64) if rows else np.zeros(0, np.int64)
        return out

    def describe(self) -> dict:
        """run.json's account of the contact engine (under ``yade``)."""
        return {"contact": "cgal", "contact_point": "centroid of the overlap (YADE)",
                "normal": "YADE's normal projected into the x-y plane",
                "overlap_area": "A = V / t",
                "base": "Wall at y = 0 (Ig2_Wall_Polyhedra_PolyhedraGeom)",
                "law": "yade_scripts/area_law.py (polycontact.contact_law per interaction)",
                "yade_law_young_Pa": YADE_LAW_YOUNG}
