"""Runs across engines and seeds: one table beside the paper's values.

Runs that share a configuration (engine, protocol, particles without the seed, material, g and
release parameters) form a group; each measure is its mean over the group's seeds with the
standard error std / sqrt(n) (ddof 1; empty for a single run).
"""
from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pandas as pd

from heapcore.configuration import configuration  # noqa: F401  (the studies' key, postprocess's too)
from postprocess.reference import PAPER_PARAMETERS, paper_heap
from postprocess.registry import column_names
from postprocess.summary import Measurement, summary

MEASURES = {  # column -> function of a summary dict
    "angle_deg": lambda s: s["angle_of_repose_deg"]["mean"],
    "p0_over_max_bins": lambda s: s["p0_over_max_bins"],
    "p0_over_max_fit": lambda s: s["p0_over_max_fit"],
    "mass_balance": lambda s: s["mass_balance"],
    "height_m": lambda s: s["height_m"],
    "n_particles": lambda s: s["n_particles"],
    "particles_per_bin": lambda s: s["particles_per_bin"],
    # the strata (postprocess.strata): 0.45 for self-similar growth, about 1 for a carpet
    "S_0.2": lambda s: (s.get("strata") or {}).get("S_0.2", np.nan),
}


def compare(measurements: list[Measurement]) -> tuple[pd.DataFrame, list[dict]]:
    """The comparison table (a row per configuration) and the groups behind it."""
    rows = []
    for m in measurements:
        label, key = configuration(m.run.meta)
        s = summary(m)
        rows.append({"label": label, "key": key, "run": str(m.run.path), "protocol": m.run.meta["protocol"],
                     "spec": m.run.meta["particles"].get("spec"), **parameters(m.run.meta),
                     **{c: f(s) for c, f in MEASURES.items()}, "p0_over_max_bins_own_se": s["p0_over_max_bins_se"]})
    per_run = label_configurations(pd.DataFrame(rows))
    table, groups = table_of(per_run), []
    for row in table.itertuples():
        runs = set(per_run.loc[per_run["label"] == row.configuration, "run"])
        groups.append({"label": row.configuration, "paper": paper_heap(*_paper_key(per_run, row.configuration)),
                       "angle": row.angle_deg, "angle_se": row.angle_deg_se, "p0_over_max_fit": row.p0_over_max_fit,
                       "p0_over_max_fit_se": row.p0_over_max_fit_se,
                       "measurements": [m for m in measurements if str(m.run.path) in runs]})
    return table, groups


# the parameters that runs.csv carries beside the configuration (``parameters``), and how a
# label names one that sets a configuration apart from the others of its label
PARAMETER_COLUMNS = {"drop_height_m": "drop {} m", "release_speed_m_s": "from {} m/s",
                     "release_rate_per_s": "{}/s", "gamma_n": "gamma_n {}", "mu": "mu {}", "Y_N_m": "Y {} N/m",
                     "mu_base": None,  # mu_base, rocking_damping: named by configuration() already
                     "rocking_damping": None}


def parameters(meta: dict) -> dict:
    """The model and release parameters of a run, as runs.csv's columns (PARAMETER_COLUMNS; NaN
    where the run does not say, mu_base where the base has no friction of its own; rocking_damping
    0 where the run has none)."""
    rel, mat = meta.get("release", {}), meta.get("material", {})
    get = lambda d, k: float(d[k]) if isinstance(d.get(k), (int, float)) else np.nan  # noqa: E731
    return {"drop_height_m": get(rel, "drop_height_m"), "release_speed_m_s": get(rel, "release_speed_m_s"),
            "release_rate_per_s": get(rel, "release_rate_per_s"), "gamma_n": get(mat, "gamma_n"),
            "mu": get(mat, "mu"), "Y_N_m": get(mat, "Y"), "mu_base": get(meta.get("base_material") or {}, "mu"),
            # the paper's law has none; so have the runs that do not say
            "rocking_damping": float(mat.get("rocking_damping", 0.0))}


def label_configurations(per_run: pd.DataFrame) -> pd.DataFrame:
    """per_run with its label column made unique per configuration. Configurations that share a
    label are told apart by the parameters (PARAMETER_COLUMNS, where per_run has them) in which
    each differs from the paper's (``reference.PAPER_PARAMETERS``; for any other, the value most
    configurations of per_run have): "..., gamma_n 2". Any still alike get their key appended
    (" #1a2b3c4d")."""
    per_run = per_run.copy()
    named = [c for c, fmt in PARAMETER_COLUMNS.items() if fmt and c in per_run]
    by_key = per_run.groupby("key", sort=False)[named].first() if named else pd.DataFrame()
    usual = {c: PAPER_PARAMETERS[c] if c in PAPER_PARAMETERS else by_key[c].dropna().mode().iloc[0]
             for c in named if by_key[c].notna().any()}
    for label, g in per_run.groupby("label", sort=False):
        keys = list(dict.fromkeys(g["key"]))
        if len(keys) < 2:
            continue
        suffix = {}
        for k in keys:
            suffix[k] = ", ".join(PARAMETER_COLUMNS[c].format(f"{by_key.at[k, c]:g}") for c in usual
                                  if pd.notna(by_key.at[k, c]) and by_key.at[k, c] != usual[c])
        alike = pd.Series(suffix).value_counts()
        for k in keys:
            new = label + (f", {suffix[k]}" if suffix[k] else "")
            if alike[suffix[k]] > 1:
                new += f" #{k}"
            per_run.loc[(per_run["label"] == label) & (per_run["key"] == k), "label"] = new
    return per_run


def table_of(per_run: pd.DataFrame) -> pd.DataFrame:
    """The comparison table from one row per run (columns label, protocol, spec and MEASURES):
    per configuration, each measure's mean over the runs and its standard error, beside the
    paper's values."""
    table = []
    for label, g in per_run.groupby("label", sort=False):
        paper = paper_heap(*_paper_key(per_run, label))
        row = {"configuration": label, "runs": len(g)}
        for c in MEASURES:
            row[c] = g[c].mean()
            row[c + "_se"] = standard_error(g[c])
        for c in (c for c in column_names() if c in g):  # the registered measurements' (postprocess.registry)
            v = pd.to_numeric(g[c], errors="coerce").dropna()  # NaN: a heap carried from before it
            row[c], row[c + "_se"] = (v.mean() if len(v) else np.nan), standard_error(v)
        if len(g) == 1 and "p0_over_max_bins_own_se" in g:  # one heap: its bins' own uncertainty
            row["p0_over_max_bins_se"] = float(g["p0_over_max_bins_own_se"].iloc[0])
        if "settled" in g:  # a study's rows: how many heaps met the settling criteria, how far the rest were
            row["settled_runs"] = int(g["settled"].astype(bool).sum())
            row["max_speed_m_s"] = g["max_speed_m_s"].max() if "max_speed_m_s" in g else np.nan
        row.update({"paper_angle_deg": paper["angle_deg"] if paper else np.nan,
                    "paper_height_m": paper["height_m"] if paper else np.nan,
                    "paper_n_particles": paper["n_particles"] if paper else np.nan,
                    "paper_particles_per_bin": paper["particles_per_bin"] if paper else np.nan,
                    "paper_dip": paper["dip"] if paper else ""})
        table.append(row)
    return pd.DataFrame(table)


def _paper_key(per_run: pd.DataFrame, label: str) -> tuple[str, str | None]:
    first = per_run.loc[per_run["label"] == label].iloc[0]
    spec = first["spec"]
    return first["protocol"], (None if pd.isna(spec) else spec)


def standard_error(values) -> float:
    """Standard error of the mean over runs (ddof 1); nan for fewer than two."""
    values = np.asarray(values, dtype=float)
    return float(values.std(ddof=1) / np.sqrt(len(values))) if len(values) > 1 else np.nan


def plus_minus(v, se, fmt="%.3f") -> str:
    """'v ± se' in fmt, or v alone when se is not finite (one run); "" when v is not finite
    (a measure the runs do not have)."""
    if not np.isfinite(v):
        return ""
    return (fmt % v) if not np.isfinite(se) else f"{fmt % v} ± {fmt % se}"


def format_table(table: pd.DataFrame) -> str:
    """Markdown table of the comparison."""
    limit = "dip_depth_excluded_95" in table  # a study's table: each row's detection limit (postprocess.dip_bound)
    head = ("| configuration | runs | angle [deg] | paper angle | p(0)/max (bins) | p(0)/max (quartic drawing) | paper's dip "
            + ("| dip depths excluded at 95 % " if limit else "")
            + "| mass balance | height [m] | paper height | particles | per bin | S_0.2 | settled |")
    lines = [head, "|" + "---|" * (head.count("|") - 1)]
    for r in (SimpleNamespace(**row) for row in table.to_dict("records")):  # "S_0.2" is no identifier
        lines.append("| " + " | ".join([
            r.configuration, str(r.runs), plus_minus(r.angle_deg, r.angle_deg_se, "%.2f"),
            "" if np.isnan(r.paper_angle_deg) else f"{r.paper_angle_deg:g}",
            _bins(r), plus_minus(r.p0_over_max_fit, r.p0_over_max_fit_se, "%.3f"), r.paper_dip,
            *([_excluded(r.dip_depth_excluded_95)] if limit else []),
            plus_minus(r.mass_balance, r.mass_balance_se, "%.4f"), plus_minus(r.height_m, r.height_m_se, "%.3f"),
            "" if np.isnan(r.paper_height_m) else f"{r.paper_height_m:g}",
            f"{r.n_particles:.0f}", f"{r.particles_per_bin:.1f}",
            plus_minus(getattr(r, "S_0.2", np.nan), getattr(r, "S_0.2_se", np.nan), "%.2f"), _settled(r)]) + " |")
    return "\n".join(lines)


def _bins(r) -> str:
    """p(0)/max from the bins with its uncertainty: over seeds, or a single heap's own (the scatter
    of its bins' base forces); a single heap measured before that was recorded says so."""
    if r.runs == 1 and np.isfinite(r.p0_over_max_bins) and not np.isfinite(r.p0_over_max_bins_se):
        return f"{r.p0_over_max_bins:.3f} (one heap, no ±)"
    return plus_minus(r.p0_over_max_bins, r.p0_over_max_bins_se, "%.3f")


def _excluded(v) -> str:
    """'> 4.5 %': the centre dips its seeds exclude at 95 % (postprocess.dip_bound, paired); "any"
    where the centre lies above every point the maximum may be at, "none" where nothing is
    excluded."""
    if v is None or not np.isfinite(v):
        return "(one seed)"
    return "none" if v >= 1.0 else "any" if v <= 0.0 else f"> {100 * v:.1f} %"


def _settled(r) -> str:
    """'4/5' heaps that met the settling criteria, with the largest end speed of any where known."""
    runs = getattr(r, "settled_runs", None)
    if runs is None or (isinstance(runs, float) and np.isnan(runs)):
        return ""
    speed = getattr(r, "max_speed_m_s", np.nan)
    return f"{int(runs)}/{r.runs}" + (f", largest speed {1e3 * speed:.1f} mm/s" if np.isfinite(speed) else "")
