"""Mass balance: the base's normal forces against the heap's weight (docs/model.md; paper Table 2)."""
from __future__ import annotations

import numpy as np

from heapcore.contract import Run


class MassBalance:
    """After ``compute(run)``: ``weight`` (g times the sum of particle masses, N),
    ``base_force`` (sum of the base contacts' normal forces, N) and ``ratio`` (their quotient;
    1 for a settled heap on a flat base without side walls)."""

    def compute(self, run: Run) -> "MassBalance":
        self.weight = run.g * run.total_mass
        self.base_force = float(np.sum(run.base_contacts["fn"]))
        self.ratio = self.base_force / self.weight
        return self
