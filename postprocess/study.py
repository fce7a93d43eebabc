"""A study: many runs, grouped by configuration, reduced to small result files (issue 8).

``Study(...).compute(runs)`` measures every complete run (the others are listed as left out),
groups them by configuration (``postprocess.compare``), and keeps
- ``per_run``: one row per run (configuration, seed, angles, dips, mass balance, height, ...);
- ``profiles``: every run's folded, normalised base-pressure profile (x/R, p / (g rho h));
- ``ensemble``: per configuration, the profiles averaged over seeds on common x/R bins, with
  the standard error over seeds (ddof 1), for figures like the paper's Figs. 6 and 7;
- ``table``: the comparison beside the paper (``compare.format_table``).
``write(out)`` puts them in OUT as CSV and Markdown with a PROVENANCE.md, so that the figures
(``postprocess.plot.plot_ensemble``) can be redrawn from these files without the run
directories (``read_study``).
"""
from __future__ import annotations

import datetime
import json
from pathlib import Path

import numpy as np
import pandas as pd

from postprocess import __version__
from postprocess.compare import compare, configuration, format_table
from postprocess.summary import measure, summary


class Study:
    """Parameters: min_per_bin and flank_window of each run's measurement (``summary.measure``);
    s_edges, the x/R bin edges on which the profiles of a configuration are averaged."""

    def __init__(self, min_per_bin: int = 12, flank_window=(0.2, 0.8), s_edges=None):
        self.min_per_bin, self.flank_window = min_per_bin, tuple(flank_window)
        self.s_edges = np.linspace(0.0, 1.2, 13) if s_edges is None else np.asarray(s_edges)

    def compute(self, runs) -> "Study":
        self.left_out = [(str(r.path), r.status, r.meta.get("status_reason", "")) for r in runs
                         if r.status != "complete"]
        self.measurements = [measure(r, self.min_per_bin, self.flank_window) for r in runs
                             if r.status == "complete"]
        if not self.measurements:
            self.per_run = self.profiles = self.ensemble = pd.DataFrame()
            self.table, self.groups = pd.DataFrame(), []
            return self
        self.table, self.groups = compare(self.measurements)
        label_of = {str(m.run.path): g["label"] for g in self.groups for m in g["measurements"]}
        rows, prof = [], []
        for m in self.measurements:
            s = summary(m)
            label = label_of[str(m.run.path)]
            a = s["angle_of_repose_deg"]
            rows.append({"configuration": label, "key": configuration(m.run.meta)[1],
                         "seed": m.run.meta["particles"].get("seed"), "run": str(m.run.path),
                         "engine": s["engine"], "protocol": s["protocol"],
                         "spec": m.run.meta["particles"].get("spec", m.run.meta["particles"].get("shape")),
                         "n_particles": s["n_particles"], "angle_left_deg": a["left"],
                         "angle_right_deg": a["right"], "angle_deg": a["mean"], "dip_bins": s["dip_ratio_bins"],
                         "dip_fit": s["dip_ratio_fit"], "mass_balance": s["mass_balance"],
                         "height_m": s["height_m"], "radius_m": s["radius_m"],
                         "particles_per_bin": s["particles_per_bin"],
                         "settled": bool(m.run.meta.get("settle", {}).get("reached", False))})
            for x, p in zip(m.profile.s, m.profile.p_norm):
                prof.append({"configuration": label, "seed": rows[-1]["seed"], "x_over_R": float(x),
                             "p_norm": float(p)})
        self.per_run, self.profiles = pd.DataFrame(rows), pd.DataFrame(prof)
        self.ensemble = ensemble_profiles(self.profiles, self.s_edges)
        return self

    def write(self, out, command: str = "") -> Path:
        """runs.csv, profiles.csv, ensemble.csv, table.csv, table.md and PROVENANCE.md in out."""
        out = Path(out)
        out.mkdir(parents=True, exist_ok=True)
        self.per_run.to_csv(out / "runs.csv", index=False)
        self.profiles.to_csv(out / "profiles.csv", index=False)
        self.ensemble.to_csv(out / "ensemble.csv", index=False)
        self.table.to_csv(out / "table.csv", index=False)
        (out / "table.md").write_text((format_table(self.table) if len(self.table) else "(no complete run)") + "\n")
        lines = [f"# Provenance of {out.name}", "",
                 f"Written {datetime.date.today().isoformat()} by heapdip {__version__}"
                 + (f" with `{command}`" if command else "") + ".",
                 f"Measurement: min_per_bin {self.min_per_bin}, flank window {list(self.flank_window)}; "
                 f"ensemble bins x/R = {json.dumps([round(float(e), 4) for e in self.s_edges])}.", "",
                 f"{len(self.measurements)} complete runs measured; left out:"]
        lines += [f"- {p}: {st} ({why})" for p, st, why in self.left_out] or ["- none"]
        (out / "PROVENANCE.md").write_text("\n".join(lines) + "\n")
        return out


def ensemble_profiles(profiles: pd.DataFrame, s_edges) -> pd.DataFrame:
    """Mean and standard error over seeds of p_norm in x/R bins, per configuration. Each run's
    profile is first averaged within a bin, so every seed counts once."""
    s_edges = np.asarray(s_edges)
    rows = []
    if profiles.empty:
        return pd.DataFrame(columns=["configuration", "x_lo", "x_hi", "x_over_R", "p_norm_mean",
                                     "p_norm_se", "seeds"])
    df = profiles.assign(bin=np.digitize(profiles["x_over_R"], s_edges) - 1)
    df = df[(df["bin"] >= 0) & (df["bin"] < len(s_edges) - 1)]
    per_seed = df.groupby(["configuration", "seed", "bin"], sort=False)["p_norm"].mean().reset_index()
    for (label, b), g in per_seed.groupby(["configuration", "bin"], sort=False):
        v = g["p_norm"].to_numpy()
        rows.append({"configuration": label, "x_lo": s_edges[b], "x_hi": s_edges[b + 1],
                     "x_over_R": 0.5 * (s_edges[b] + s_edges[b + 1]), "p_norm_mean": float(v.mean()),
                     "p_norm_se": float(v.std(ddof=1) / np.sqrt(len(v))) if len(v) > 1 else np.nan,
                     "seeds": int(len(v))})
    return pd.DataFrame(rows).sort_values(["configuration", "x_over_R"], kind="stable").reset_index(drop=True)


def read_study(path) -> dict:
    """The tables of a written study, for redrawing its figures without the runs."""
    path = Path(path)
    return {name: pd.read_csv(path / f"{name}.csv") for name in ("runs", "profiles", "ensemble", "table")}
