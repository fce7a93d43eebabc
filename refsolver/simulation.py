"""refsolver's engine: the contact model of ``polycontact`` advanced in time by the paper's Gear
predictor-corrector or by leapfrog (``refsolver.dynamics``).

Everything but the time stepping is the contact model's (``polycontact.model.ContactModel``,
which YADE's polygon2d engine uses too); the numba kernels do the work.
"""
from __future__ import annotations

from dataclasses import replace

import numpy as np

from heapcore.config import stable_dt  # noqa: F401  (re-exported: the time-step rule)
from heapcore.particles import Particles
from polycontact.model import ContactModel, Material, State  # noqa: F401  (re-exported)
from refsolver.dynamics import ADVANCE


class Simulation(ContactModel):
    """Advance a State under the model's forces with time step dt (s), by the integrator named
    (``gear``, the paper's, or ``leapfrog``; refsolver.dynamics)."""

    def __init__(self, particles: Particles, material: Material, dt: float, skin: float,
                 integrator: str = "gear"):
        if integrator not in ADVANCE:
            raise ValueError(f"integrator {integrator!r} is not one of {', '.join(ADVANCE)}")
        self.integrator = integrator
        self._advance = ADVANCE[integrator]
        super().__init__(particles, material, dt, skin)
        self._pred = np.zeros_like(self.state.motion)
        self._corr = np.zeros_like(self.state.motion)

    def _initial_rates(self, i: int, vx: float, vy: float, omega: float):
        """Gear's rows 1 and 2 (dt v and the free fall's dt^2 / 2 a), or leapfrog's dt v_{-1/2}."""
        if self.integrator != "gear":
            return super()._initial_rates(i, vx, vy, omega)
        s, dt = self.state, self.dt
        s.motion[1, i] = (vx * dt, vy * dt, omega * dt)
        s.motion[2, i, 1] = -0.5 * dt ** 2 * self.material.g

    def run(self, n_steps: int):
        """Advance by n_steps steps."""
        s = self.state
        law = self.material.law(self.dt)
        done = 0
        while done < n_steps:
            k = self._advance(n_steps - done, s.motion, self._pred, self._corr, self._vel, s.n_active,
                              self._bodies(), self._pairs(), self._base(), s.ref_x, s.ref_y,
                              (0.5 * self.skin) ** 2, law, self._out, s.stats, s.averaging, self._averages())
            done += k
            s.step += k
            s.particle_steps += k * s.n_active
            if s.averaging:
                s.avg_samples += k
            if self.guard is not None:
                self.guard.check(self)
            if done < n_steps:
                self.rebuild()
        s.time = s.step * self.dt

    def at_time_step(self, dt: float) -> "Simulation":
        """A copy that goes on from this state at time step dt (s): the integrator's scaled
        derivatives rescaled, r_k (dt' / dt)^k, and the contact history copied, so that the
        copy's motion is this one's at the new step (bench/gear_rule.py, tests/test_time_step.py).
        The copy has no blow-up guard."""
        state = self.state
        motion = np.stack([state.motion[k] * (dt / self.dt) ** k for k in range(len(state.motion))])
        moved = Simulation(self.particles, self.material, dt, skin=self.skin, integrator=self.integrator)
        moved.restore(replace(state, motion=motion, hist_area=state.hist_area.copy(), hist_ft=state.hist_ft.copy(),
                              pair_sep=state.pair_sep.copy(), base_area=state.base_area.copy(),
                              base_ft=state.base_ft.copy()))
        moved.guard = None
        return moved
