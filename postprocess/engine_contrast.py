"""The same heaps in two engines: each measure's mean over seeds per engine, and every engine's
difference from the reference engine in standard errors (docs/investigations/yade-paper-scale.md,
"The same heaps in both engines").

A heap kind is a protocol and a particle spec at one particle count; heaps of one kind built by
different engines at the same parameters are the same experiment, so their measures should agree
within the seed scatter. A difference d = m_engine - m_reference is read against
se = sqrt(se_engine^2 + se_reference^2) (standard errors of the mean over seeds, ddof 1). An
engine with one heap of a kind has no scatter of its own to go by; its heap is then given the
reference engine's scatter from heap to heap (the standard deviation over the reference's seeds),
the spread the same experiment has.

The input is what studies write (``postprocess.study.read_study``): runs.csv (one row per heap,
its ``run``, ``engine``, ``protocol``, ``spec``, ``n_particles`` and measures) and profiles.csv
(each heap's folded profile), so heaps whose run directories are gone still count. Each engine
must bring one configuration of a kind: two parameter sets of one kind are refused.
"""
from __future__ import annotations

import numpy as np
import pandas as pd

from heapcore.errors import AnalysisError
from postprocess.centre_shape import centre_over_next
from postprocess.compare import plus_minus, standard_error

# the measures compared: runs.csv's column -> the table's heading
MEASURES = {"angle_deg": "angle [deg]", "height_m": "height [m]", "p0_over_max_bins": "p(0)/max (bins)",
            "p0_over_max_fit": "p(0)/max (fit)", "centre_over_next": "centre / next bin", "S_0.2": "S_0.2"}
KIND = ["protocol", "spec", "n_particles"]


def kind_label(protocol: str, spec: str, n: int) -> str:
    return f"{protocol} {spec}, {int(n)}"


def _difference_se(v: np.ndarray, ref: np.ndarray) -> float:
    """The standard error of mean(v) - mean(ref); a single heap in v gets ref's scatter per heap."""
    if len(v) > 1:
        se_v = standard_error(v)
    else:  # one heap: the reference's scatter per heap (nan with fewer than two reference heaps)
        se_v = float(np.std(ref, ddof=1)) if len(ref) > 1 else np.nan
    return float(np.hypot(se_v, standard_error(ref)))


class EngineContrast:
    """After ``compute(per_run, profiles)``: ``table``, one row per heap kind and engine, with
    each measure's mean and standard error over its heaps and, for every engine but the
    reference, the difference from the reference and that difference in standard errors
    (``<measure>_diff``, ``<measure>_diff_se``, ``<measure>_in_se``); ``kinds``, the heap kinds
    that at least two engines built (only those are in the table)."""

    def __init__(self, reference: str | None = None):
        self.reference = reference  # None: the engine that built the most heaps (ties: by name)

    def compute(self, per_run: pd.DataFrame, profiles: pd.DataFrame) -> "EngineContrast":
        if self.reference is None and len(per_run):
            counts = per_run["engine"].value_counts()
            self.reference = sorted(counts.index, key=lambda e: (-counts[e], e))[0]
        c = {run: centre_over_next(g["x_over_R"], g["p_norm"]) for run, g in profiles.groupby("run")}
        heaps = per_run.assign(centre_over_next=per_run["run"].map(c))
        for col in MEASURES:  # an older study may lack a measure (S_0.2): it stays empty
            if col not in heaps:
                heaps[col] = np.nan
        rows, kinds = [], []
        groups = sorted(heaps.groupby(KIND), key=lambda kg: (kg[0][0] != "wedge", kg[0][1:]))  # the paper's order
        for key, g in groups:
            engines = sorted(set(g["engine"]), key=lambda e: (e != self.reference, e))
            if len(engines) < 2 or self.reference not in engines:
                continue
            kinds.append(kind_label(*key))
            for engine, e in g.groupby("engine"):
                if e["configuration"].nunique() > 1:  # another parameter set: not the same experiment
                    raise AnalysisError(f"{engine} has {e['configuration'].nunique()} configurations of "
                                        f"{kinds[-1]} ({'; '.join(sorted(set(e['configuration'])))}): "
                                        "give studies of one parameter set each")
            ref = g[g["engine"] == self.reference]
            for engine in engines:
                mine = g[g["engine"] == engine]
                row = {"kind": kinds[-1], "protocol": key[0], "spec": key[1], "n_particles": int(key[2]),
                       "engine": engine, "configuration": mine["configuration"].iloc[0], "runs": len(mine)}
                for col in MEASURES:
                    v, r = mine[col].dropna().to_numpy(float), ref[col].dropna().to_numpy(float)
                    row[col] = float(v.mean()) if len(v) else np.nan
                    row[col + "_se"] = standard_error(v)
                    if engine != self.reference:
                        d = row[col] - (float(r.mean()) if len(r) else np.nan)
                        se = _difference_se(v, r)
                        row[col + "_diff"], row[col + "_diff_se"] = d, se
                        row[col + "_in_se"] = d / se if se > 0 else np.nan
                rows.append(row)
        self.table, self.kinds = pd.DataFrame(rows), kinds
        return self


def _difference_cell(d: float, in_se: float, fmt: str) -> str:
    """'d (+k.k)'; '0' for a difference below the printed precision (two fits both at 1.000)."""
    if not np.isfinite(d):
        return ""
    if fmt % abs(d) == fmt % 0.0:
        return fmt % 0.0
    return f"{fmt % d} ({in_se:+.1f})" if np.isfinite(in_se) else fmt % d


def format_contrast_table(contrast: EngineContrast) -> str:
    """Markdown: a row per heap kind and engine (mean ± se over seeds); below each engine's row
    other than the reference, its difference from the reference with the number of standard
    errors in brackets."""
    head = "| heap | engine | runs | " + " | ".join(MEASURES.values()) + " |"
    lines = [head, "|" + "---|" * (head.count("|") - 1)]
    fmt = {"angle_deg": "%.2f", "height_m": "%.3f", "S_0.2": "%.2f"}
    for r in contrast.table.to_dict("records"):
        cells = [plus_minus(r[c], r[c + "_se"], fmt.get(c, "%.3f")) if np.isfinite(r[c]) else "" for c in MEASURES]
        lines.append(f"| {r['kind']} | {r['engine']} | {r['runs']} | " + " | ".join(cells) + " |")
        if r["engine"] != contrast.reference:
            diffs = [_difference_cell(r[c + "_diff"], r[c + "_in_se"], fmt.get(c, "%.3f")) for c in MEASURES]
            lines.append(f"| | {r['engine']} - {contrast.reference} (in se) | | " + " | ".join(diffs) + " |")
    return "\n".join(lines)
