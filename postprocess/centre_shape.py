"""The shape of the base pressure at the centre, by protocol (docs/investigations/paper-study.md,
"Discussion").

p(0)/max (``pressure``) says whether a heap's profile has a minimum at the centre. It is 1 for a
profile that peaks there and for one that is flat there, so it cannot tell a pointed top from a
flat one. The ratio of a heap's innermost bin to the next,

    c = p(bin 1) / p(bin 2),

can: c > 1 where the pressure rises to the centre, c ~ 1 where it is flat, c < 1 where it dips.
One heap's c scatters by about 0.1 (its bins hold about 12 base particles each, the paper's
section 4.2), so it is read as a mean over seeds, and the protocols are compared per engine: the
wedge's heaps (all their particle sizes pooled) against the layered heaps, the difference with
its standard error. The bins sit where each heap's base contacts put them (x/R about 0.1 and
0.3), the same rule for every heap.
"""
from __future__ import annotations

import numpy as np
import pandas as pd

from postprocess.compare import plus_minus, standard_error
from postprocess.pressure import centre_over_next  # noqa: F401 (its home was here)


def _mean_se(c: np.ndarray) -> tuple[float, float]:
    return float(c.mean()), standard_error(c)


class CentreShape:
    """After ``compute(per_run, profiles)`` (a study's runs.csv and profiles.csv):
    ``table``, one row per configuration (c's mean and standard error over its heaps, ddof 1,
    and how many heaps have c < 1); ``contrast``, one row per engine with both protocols (wedge
    minus layered, pooled over configurations, and that difference in standard errors)."""

    def compute(self, per_run: pd.DataFrame, profiles: pd.DataFrame) -> "CentreShape":
        c = pd.Series({run: centre_over_next(g["x_over_R"], g["p_norm"]) for run, g in profiles.groupby("run")},
                      dtype=float)
        heaps = per_run.assign(c=per_run["run"].map(c)).dropna(subset=["c"])
        rows = []
        for label, g in heaps.groupby("configuration", sort=False):
            mean, se = _mean_se(g["c"].to_numpy())
            rows.append({"configuration": label, "engine": g["engine"].iloc[0],
                         "protocol": g["protocol"].iloc[0], "runs": len(g), "centre_over_next": mean,
                         "centre_over_next_se": se, "below_next": int((g["c"] < 1).sum())})
        self.table = pd.DataFrame(rows, columns=COLUMNS)
        contrast = []
        for engine, g in heaps.groupby("engine", sort=True):
            wedge, layered = (g.loc[g["protocol"] == p, "c"].to_numpy() for p in ("wedge", "layered"))
            if len(wedge) < 2 or len(layered) < 2:
                continue
            (mw, sw), (ml, sl) = _mean_se(wedge), _mean_se(layered)
            diff, se = mw - ml, float(np.hypot(sw, sl))
            contrast.append({"engine": engine, "wedge_runs": len(wedge), "wedge": mw, "wedge_se": sw,
                             "layered_runs": len(layered), "layered": ml, "layered_se": sl,
                             "difference": diff, "difference_se": se, "in_se": diff / se})
        self.contrast = pd.DataFrame(contrast, columns=CONTRAST_COLUMNS)
        return self


COLUMNS = ["configuration", "engine", "protocol", "runs", "centre_over_next", "centre_over_next_se",
           "below_next"]
CONTRAST_COLUMNS = ["engine", "wedge_runs", "wedge", "wedge_se", "layered_runs", "layered", "layered_se",
                    "difference", "difference_se", "in_se"]


def format_centre_table(shape: CentreShape) -> str:
    """Markdown: the configurations' c, then the wedge-minus-layered contrast of each engine."""
    lines = ["| configuration | runs | innermost bin / next | heaps with it below 1 |", "|---|---|---|---|"]
    lines += [f"| {r.configuration} | {r.runs} | {plus_minus(r.centre_over_next, r.centre_over_next_se)} | "
              f"{r.below_next} |" for r in shape.table.itertuples()]
    if len(shape.contrast):
        lines += ["", "| engine | wedge (heaps) | layered (heaps) | wedge - layered | in standard errors |",
                  "|---|---|---|---|---|"]
        lines += [f"| {r.engine} | {plus_minus(r.wedge, r.wedge_se)} ({r.wedge_runs}) | "
                  f"{plus_minus(r.layered, r.layered_se)} ({r.layered_runs}) | "
                  f"{plus_minus(r.difference, r.difference_se)} | {r.in_se:.1f} |" for r in shape.contrast.itertuples()]
    return "\n".join(lines)
