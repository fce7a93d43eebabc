"""A study: many runs, grouped by configuration, reduced to small result files (issue 8).

``Study(...).compute(runs)`` measures every complete run (the others are listed as left out),
groups them by configuration (``postprocess.compare``), and keeps
- ``per_run``: one row per run (configuration, seed, angles, dips, mass balance, height, ...);
- ``profiles``: every run's folded, normalised base-pressure profile (x/R, p / (g rho h));
- ``ensemble``: per configuration, the profiles averaged over seeds on common x/R bins, with
  the standard error over seeds (ddof 1), for figures like the paper's Figs. 6 and 7;
- ``table``: the comparison beside the paper (``compare.format_table``).
``write(out)`` puts them in OUT as CSV and Markdown with a study.json and a PROVENANCE.md, so
that the figures (``postprocess.plot.plot_ensemble``) can be redrawn from these files without the
run directories (``read_study``). These files are also the study's memory: a run directory lives
on one machine, but its row and profile are committed, so ``compute(runs, earlier=read_study(OUT))``
carries the heaps measured before whose directories are not at hand, and the study grows heap by
heap across machines.
"""
from __future__ import annotations

import datetime
import json
import re
from pathlib import Path

import numpy as np
import pandas as pd

from postprocess import __version__
from postprocess.compare import configuration, format_table, label_configurations, table_of
from postprocess.errors import ConfigError
from postprocess.summary import measure, summary


class Study:
    """Parameters: min_per_bin and flank_window of each run's measurement (``summary.measure``);
    s_edges, the x/R bin edges on which the profiles of a configuration are averaged."""

    def __init__(self, min_per_bin: int = 12, flank_window=(0.2, 0.8), s_edges=None):
        self.min_per_bin, self.flank_window = min_per_bin, tuple(flank_window)
        self.s_edges = np.linspace(0.0, 1.2, 13) if s_edges is None else np.asarray(s_edges)

    def compute(self, runs, earlier: dict | None = None) -> "Study":
        """Measure the complete runs among ``runs``. ``earlier``, a written study
        (``read_study``), contributes the rows of its heaps that are not measured here: a heap is
        its configuration key and seed, so a run measured again replaces its earlier row, and a
        run whose directory is gone (a finished heap of an earlier machine) is carried."""
        self.left_out = [(str(r.path), r.status, r.meta.get("status_reason", "")) for r in runs
                         if r.status != "complete"]
        self.measurements = [measure(r, self.min_per_bin, self.flank_window) for r in runs
                             if r.status == "complete"]
        rows, prof = [], []
        for m in self.measurements:
            s, (label, key) = summary(m), configuration(m.run.meta)
            a = s["angle_of_repose_deg"]
            rows.append({"label": label, "key": key, "seed": m.run.meta["particles"].get("seed"),
                         "run": str(m.run.path), "engine": s["engine"], "protocol": s["protocol"],
                         "spec": m.run.meta["particles"].get("spec", m.run.meta["particles"].get("shape")),
                         "n_particles": s["n_particles"], "angle_left_deg": a["left"],
                         "angle_right_deg": a["right"], "angle_deg": a["mean"], "dip_bins": s["dip_ratio_bins"],
                         "dip_fit": s["dip_ratio_fit"], "mass_balance": s["mass_balance"],
                         "height_m": s["height_m"], "radius_m": s["radius_m"],
                         "particles_per_bin": s["particles_per_bin"],
                         "settled": bool(m.run.meta.get("settle", {}).get("reached", False))})
            prof += [{"run": str(m.run.path), "x_over_R": float(x), "p_norm": float(p)}
                     for x, p in zip(m.profile.s, m.profile.p_norm)]
        fresh = pd.DataFrame(rows, columns=["label", *RUN_COLUMNS[1:]])
        prof = pd.DataFrame(prof, columns=["run", "x_over_R", "p_norm"])
        carried, carried_prof = self._carried(earlier, fresh)
        self.carried = carried["run"].tolist()
        per_run = label_configurations(pd.concat([fresh, carried], ignore_index=True) if len(carried) else fresh)
        if per_run.empty:
            self.per_run = self.profiles = self.ensemble = self.table = pd.DataFrame()
            self.groups = []
            return self
        self.per_run = per_run.rename(columns={"label": "configuration"})[RUN_COLUMNS]
        self.table = table_of(per_run)
        by_run = self.per_run.set_index("run")
        prof = pd.concat([prof, carried_prof], ignore_index=True) if len(carried_prof) else prof
        self.profiles = prof.assign(configuration=prof["run"].map(by_run["configuration"]),
                                    seed=prof["run"].map(by_run["seed"]))[PROFILE_COLUMNS]
        self.ensemble = ensemble_profiles(self.profiles, self.s_edges)
        self.groups = [{"label": label, "runs": g, "measurements": [
            m for m in self.measurements if str(m.run.path) in set(g["run"])]}
            for label, g in self.per_run.groupby("configuration", sort=False)]
        return self

    def _carried(self, earlier, fresh):
        """The rows (label, ...) and profiles (run, x_over_R, p_norm) of earlier's heaps that
        fresh does not hold; an error when earlier was measured with other parameters."""
        empty = pd.DataFrame(columns=fresh.columns), pd.DataFrame(columns=["run", "x_over_R", "p_norm"])
        if earlier is None or earlier["runs"].empty:
            return empty
        theirs = earlier["measurement"]
        if (theirs["min_per_bin"], tuple(theirs["flank_window"])) != (self.min_per_bin, self.flank_window):
            raise ConfigError(f"{earlier['path']}: its runs were measured with min_per_bin "
                             f"{theirs['min_per_bin']}, flank window {list(theirs['flank_window'])}, not "
                             f"{self.min_per_bin}, {list(self.flank_window)}: measure with the same, or "
                             "start afresh (--fresh) with every run directory at hand")
        old = earlier["runs"]
        here = set(zip(fresh["key"], fresh["seed"]))
        old = old[[(k, s) not in here for k, s in zip(old["key"], old["seed"])]]
        old = old.assign(label=old["configuration"].str.replace(r" #[0-9a-f]{8}$", "", regex=True))
        p = earlier["profiles"]
        if "run" not in p:  # studies written before 0.2 name a profile by configuration and seed
            run_of = {(c, s): r for c, s, r in zip(old["configuration"], old["seed"], old["run"])}
            p = p.assign(run=[run_of.get((c, s)) for c, s in zip(p["configuration"], p["seed"])])
        return old.drop(columns="configuration"), p[p["run"].isin(set(old["run"]))][["run", "x_over_R", "p_norm"]]

    def write(self, out, command: str = "") -> Path:
        """runs.csv, profiles.csv, ensemble.csv, table.csv, table.md, study.json and
        PROVENANCE.md in out."""
        out = Path(out)
        out.mkdir(parents=True, exist_ok=True)
        self.per_run.to_csv(out / "runs.csv", index=False)
        self.profiles.to_csv(out / "profiles.csv", index=False)
        self.ensemble.to_csv(out / "ensemble.csv", index=False)
        self.table.to_csv(out / "table.csv", index=False)
        (out / "table.md").write_text((format_table(self.table) if len(self.table) else "(no complete run)") + "\n")
        measurement = {"min_per_bin": self.min_per_bin, "flank_window": list(self.flank_window),
                       "s_edges": [round(float(e), 4) for e in self.s_edges]}
        (out / "study.json").write_text(json.dumps({"heapdip_version": __version__, "measurement": measurement,
                                                    "measured_here": [str(m.run.path) for m in self.measurements],
                                                    "carried": self.carried}, indent=1) + "\n")
        lines = [f"# Provenance of {out.name}", "",
                 f"Written {datetime.date.today().isoformat()} by heapdip {__version__}"
                 + (f" with `{command}`" if command else "") + ".",
                 f"Measurement: min_per_bin {self.min_per_bin}, flank window {list(self.flank_window)}; "
                 f"ensemble bins x/R = {json.dumps(measurement['s_edges'])}.", "",
                 f"{len(self.measurements)} complete runs measured from their run directories, "
                 f"{len(self.carried)} carried from the earlier study in this directory (their run "
                 "directories were not at hand; each row is as it was measured then):"]
        lines += [f"- {p}" for p in self.carried] or ["- none"]
        lines += ["", "Left out:"]
        lines += [f"- {p}: {st} ({why})" for p, st, why in self.left_out] or ["- none"]
        (out / "PROVENANCE.md").write_text("\n".join(lines) + "\n")
        return out


RUN_COLUMNS = ["configuration", "key", "seed", "run", "engine", "protocol", "spec", "n_particles",
               "angle_left_deg", "angle_right_deg", "angle_deg", "dip_bins", "dip_fit", "mass_balance",
               "height_m", "radius_m", "particles_per_bin", "settled"]
PROFILE_COLUMNS = ["configuration", "seed", "run", "x_over_R", "p_norm"]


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
    """The tables of a written study (runs, profiles, ensemble, table as DataFrames), its
    measurement parameters (``measurement``) and its ``path``, for redrawing its figures and for
    carrying its rows into the next study without the runs."""
    path = Path(path)
    study = {name: pd.read_csv(path / f"{name}.csv") for name in ("runs", "profiles", "ensemble", "table")}
    study["path"] = path
    if (path / "study.json").is_file():
        study["measurement"] = json.loads((path / "study.json").read_text())["measurement"]
    else:  # written before study.json: the parameters are in PROVENANCE.md's measurement line
        m = re.search(r"min_per_bin (\d+), flank window \[([\d.]+), ([\d.]+)\]", (path / "PROVENANCE.md").read_text())
        if not m:
            raise ConfigError(f"{path}: neither study.json nor a measurement line in PROVENANCE.md")
        study["measurement"] = {"min_per_bin": int(m[1]), "flank_window": [float(m[2]), float(m[3])]}
    return study


def has_study(path) -> bool:
    return (Path(path) / "runs.csv").is_file()
