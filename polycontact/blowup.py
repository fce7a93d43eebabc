"""Blow-up detection: the states a run must not go on from (issue 6).

Checked by ``Simulation.run`` each time the numba loop hands control back (at every neighbour
rebuild and at the end of each call), O(N) in numpy:
- a position or velocity that is NaN or infinite;
- a particle outside the domain: farther than ``half_width`` from x = 0, more than its
  circumradius below the base, or higher than ``height``;
- an overlap deeper than ``max_overlap`` times the smaller particle's area (with another
  particle or with the base), as after a time step far above the stability rule or two
  particles created inside each other (checked for every particle as it is created, since
  the contact blasts such a pair apart within a step);
- mechanical energy rising without input: the kinetic plus potential energy of the particles
  above ``1 + max_energy_gain`` times what they brought in when created (State.energy_in),
  which a dissipative model (damping, friction) can only lose to, up to the little that the
  non-conservative parts of the law (force point, tangential spring) may give back.
Each raises EngineError with one line naming the step, the time and the particle(s); the run
then ends as ``failed`` (``heapcore.protocols.build_heap``).
"""
from __future__ import annotations

from dataclasses import dataclass

import math

import numpy as np

from polycontact.contact_frame import COL_A
from polycontact.geometry import polygon_overlap
from heapcore.errors import EngineError


def _world(body, x, y, theta):
    c, s = math.cos(theta), math.sin(theta)
    return np.stack([c * body[:, 0] - s * body[:, 1] + x, s * body[:, 0] + c * body[:, 1] + y], axis=1)


@dataclass
class BlowUpGuard:
    half_width: float = 10.0  # m
    height: float = 10.0  # m above the base
    max_overlap: float = 0.5  # fraction of the smaller particle's area
    max_energy_gain: float = 0.1  # fraction of the energy brought in
    box: tuple | None = None  # (xmin, xmax, ymin, ymax), m: a scene's domain instead of the heap's

    def check(self, sim):
        s = sim.state
        n = s.n_active
        if n == 0:
            return
        where = f"at step {s.step}, t = {s.step * sim.dt:.5f} s"
        pos, vel = s.motion[0, :n], s.motion[1, :n]
        bad = ~(np.isfinite(pos).all(axis=1) & np.isfinite(vel).all(axis=1))
        if bad.any():
            raise EngineError(f"blow-up {where}: particle {int(np.argmax(bad))} has a non-finite "
                              f"position or velocity (dt = {sim.dt:.3g} s)")
        x, y, r = pos[:, 0], pos[:, 1], s.radius[:n]
        if self.box is None:
            out = (np.abs(x) > self.half_width) | (y < -r) | (y > self.height)
            domain = f"|x| <= {self.half_width:g}, -r <= y <= {self.height:g}"
        else:
            x0, x1, y0, y1 = self.box
            out = (x < x0) | (x > x1) | (y < y0) | (y > y1)
            domain = f"{x0:g} <= x <= {x1:g}, {y0:g} <= y <= {y1:g}"
        if out.any():
            k = int(np.argmax(out))
            raise EngineError(f"blow-up {where}: particle {k} left the domain at x = {x[k]:.4g} m, "
                              f"y = {y[k]:.4g} m ({domain})")
        energy = sim.mechanical_energy()
        if energy.sum() > (1.0 + self.max_energy_gain) * s.energy_in:
            k = int(np.argmax(energy))
            raise EngineError(f"blow-up {where}: the particles hold {energy.sum():.4g} J, more than the "
                              f"{s.energy_in:.4g} J brought in (+{self.max_energy_gain:.0%} allowed); "
                              f"particle {k} has the most, {energy[k]:.3g} J (dt = {sim.dt:.3g} s)")
        area = sim.particles.area
        deep = sim._out.base_out[:n, COL_A] > self.max_overlap * area[:n]
        if deep.any():
            k = int(np.argmax(deep))
            raise EngineError(f"blow-up {where}: particle {k} overlaps the base by "
                              f"{sim._out.base_out[k, COL_A] / area[k]:.0%} of its area (limit {self.max_overlap:.0%})")
        m = len(s.pi)
        a = sim._out.pair_out[:m, 0]
        deep = a > self.max_overlap * np.minimum(area[s.pi], area[s.pj])
        if deep.any():
            p = int(np.argmax(deep))
            i, j = int(s.pi[p]), int(s.pj[p])
            raise EngineError(f"blow-up {where}: particles {i} and {j} overlap by "
                              f"{a[p] / min(area[i], area[j]):.0%} of the smaller one's area "
                              f"(limit {self.max_overlap:.0%})")

    def check_created(self, sim, k):
        """Particle k, just created: its overlap with every particle within reach."""
        s = sim.state
        pos = s.motion[0]
        area = sim.particles.area
        mine = _world(s.body[k], *pos[k])
        n = s.n_active
        near = np.hypot(pos[:n, 0] - pos[k, 0], pos[:n, 1] - pos[k, 1]) <= s.radius[:n] + s.radius[k]
        near[k] = False
        for j in np.flatnonzero(near):
            a = polygon_overlap(mine, s.n_vert[k], _world(s.body[j], *pos[j]), s.n_vert[j])[0]
            if a > self.max_overlap * min(area[j], area[k]):
                raise EngineError(f"blow-up at step {s.step}, t = {s.step * sim.dt:.5f} s: particle {k} "
                                  f"was created overlapping particle {j} by {a / min(area[j], area[k]):.0%} "
                                  f"of the smaller one's area (limit {self.max_overlap:.0%})")
