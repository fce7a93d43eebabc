"""A study: many runs, grouped by configuration, reduced to small result files (issue 8).

``Study(...).compute(runs)`` measures every complete run (the others are listed as left out),
groups them by configuration (``postprocess.compare``), and keeps
- ``per_run``: one row per run (configuration, seed, angles, dips, mass balance, height, ...);
- ``profiles``: every run's folded, normalised base-pressure profile (x/R, p / (g rho h));
- ``ensemble``: per configuration, the profiles averaged over seeds at common x/R points, with
  the standard error over seeds (ddof 1), for figures like the paper's Figs. 6 and 7;
- ``table``: the comparison beside the paper (``compare.format_table``);
- ``triangle``: whether the heaps' and the paper's heights, angles and counts fit triangles
  (``heap_shape.TriangleCheck``);
- ``centre``: the profiles' innermost bin over the next, per configuration and per protocol
  (``centre_shape.CentreShape``);
- ``dip_bound``: per configuration, the dip of the mean profile and the smallest dip the
  ensemble excludes at 95 % (``dip_bound.DipBound``).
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
from pathlib import Path

import numpy as np
import pandas as pd

from postprocess import __version__
from heapcore.atomic import staged
from heapcore.provenance import commit
from postprocess.strata import S_Q_FRACTIONS
from postprocess.compare import (PARAMETER_COLUMNS, configuration, format_table, label_configurations, parameters,
                                 plus_minus, standard_error, table_of)
from heapcore.errors import ConfigError
from postprocess.centre_shape import CentreShape
from postprocess.dip_bound import COLUMNS as DIP_COLUMNS, DipBound
from postprocess.fold_axes import AXES
from postprocess.registry import column_names, column_values
from postprocess.heap_shape import TriangleCheck
from postprocess.summary import measure, summary
from postprocess.defaults import FLANK_WINDOW, MIN_PER_BIN


class Study:
    """Parameters: min_per_bin and flank_window of each run's measurement (``summary.measure``);
    s_grid, the x/R points at which the profiles of a configuration are averaged."""

    def __init__(self, min_per_bin: int = MIN_PER_BIN, flank_window=FLANK_WINDOW, s_grid=None):
        self.min_per_bin, self.flank_window = min_per_bin, tuple(flank_window)
        self.s_grid = np.round(np.arange(0.0, 1.201, 0.05), 4) if s_grid is None else np.asarray(s_grid)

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
                         **parameters(m.run.meta),
                         "n_particles": s["n_particles"],
                         "particle_area_m2": float(np.sum(m.run.particles["area"])),  # from the run itself
                         "angle_left_deg": a["left"],
                         "angle_right_deg": a["right"], "angle_deg": a["mean"], "p0_over_max_bins": s["p0_over_max_bins"],
                         "p0_over_max_bins_own_se": s["p0_over_max_bins_se"],
                         "p0_over_max_fit": s["p0_over_max_fit"], "mass_balance": s["mass_balance"],
                         "height_m": s["height_m"], "radius_m": s["radius_m"],
                         "particles_per_bin": s["particles_per_bin"],
                         **{c: (m.strata.s_q[q] if m.strata.available else np.nan) for q, c in STRATA_COLUMNS},
                         "settled": bool(m.run.meta.get("settle", {}).get("reached", False)),
                         # the end state of the settling, how far from rest a heap that did not settle is
                         "max_speed_m_s": _number(m.run.meta.get("settle", {}).get("max_speed_m_s")),
                         "mean_ke_J": _number(m.run.meta.get("settle", {}).get("mean_ke_J")),
                         "law": law_of(m.run.meta),
                         **_axis_columns(m),
                         "engine_version": m.run.meta.get("engine_version"),
                         "commit": m.run.meta.get("code", {}).get("commit", ""),
                         **column_values(m.extra)})
            prof += [{"run": str(m.run.path), "x_over_R": float(x), "p_norm": float(p)}
                     for x, p in zip(m.profile.s, m.profile.p_norm)]
        fresh = pd.DataFrame(rows, columns=["label", *run_columns()[1:]])
        prof = pd.DataFrame(prof, columns=["run", "x_over_R", "p_norm"])
        carried, carried_prof = self._carried(earlier, fresh)
        self.carried = carried["run"].tolist()
        given = {str(r.path) for r in runs}  # a heap that failed before and is not here again stays on record
        self.left_out += [tuple(f) for f in (earlier or {}).get("failed", []) if f[0] not in given | set(self.carried)]
        per_run = label_configurations(pd.concat([fresh, carried], ignore_index=True) if len(carried) else fresh)
        per_run = per_run.sort_values(["label", "seed"], kind="stable", ignore_index=True)  # a stable order
        if per_run.empty:
            self.per_run = self.profiles = self.ensemble = self.table = self.triangle = pd.DataFrame()
            self.dip_bound = pd.DataFrame(columns=DIP_COLUMNS)
            self.axes = pd.DataFrame()
            self.centre = CentreShape().compute(pd.DataFrame(columns=RUN_COLUMNS), pd.DataFrame(columns=PROFILE_COLUMNS))
            self.groups = []
            return self
        self.per_run = per_run.rename(columns={"label": "configuration"}).reindex(columns=run_columns())
        self.table = table_of(per_run)
        self.triangle = TriangleCheck().compute(self.per_run).table
        by_run = self.per_run.set_index("run")
        prof = (pd.concat([prof, carried_prof], ignore_index=True) if len(carried_prof) else prof).astype(
            {"x_over_R": float, "p_norm": float})
        self.profiles = prof.assign(configuration=prof["run"].map(by_run["configuration"]),
                                    seed=prof["run"].map(by_run["seed"]))[PROFILE_COLUMNS]
        self.centre = CentreShape().compute(self.per_run, self.profiles)
        protocol = self.per_run.groupby("configuration")["protocol"].first()
        ensemble = ensemble_profiles(self.profiles, self.s_grid)
        self.ensemble = ensemble.assign(protocol=ensemble["configuration"].map(protocol))
        self.dip_bound = DipBound().compute(self.ensemble, seed_curves(self.profiles, self.s_grid), self.s_grid).table
        # each row with the smallest centre dip its seeds exclude at 95 % (postprocess.dip_bound)
        excluded = self.dip_bound.set_index("configuration")["dip_depth_excluded_95"]
        self.table = self.table.assign(dip_depth_excluded_95=self.table["configuration"].map(excluded))
        self.axes = fold_axes_table(self.per_run)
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
        if theirs is None:
            raise ConfigError(f"{earlier['path']}: a study written before study.json, whose rows cannot be "
                             "carried: rebuild it (--fresh) with every run directory at hand")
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
        return old.drop(columns="configuration"), p[p["run"].isin(set(old["run"]))][["run", "x_over_R", "p_norm"]]

    def write(self, out, command: str = "") -> Path:
        """runs.csv, profiles.csv, ensemble.csv, table.csv, table.md, triangle.csv, centre.csv,
        centre_contrast.csv, dip_bound.csv (postprocess.dip_bound), fold_axes.csv (the dips folded
        about each axis, ``fold_axes_table``), study.json and PROVENANCE.md in out."""
        out = Path(out)
        earlier = _earlier_writes(out / "PROVENANCE.md")
        with staged(out) as stage:  # the tables replace the old ones together, or not at all
            self._write_files(stage, out.name, command, earlier)
        return out

    def _write_files(self, out: Path, name: str, command: str, earlier: list[str]):
        self.per_run.to_csv(out / "runs.csv", index=False)
        self.profiles.to_csv(out / "profiles.csv", index=False)
        self.ensemble.to_csv(out / "ensemble.csv", index=False)
        self.table.to_csv(out / "table.csv", index=False)
        self.triangle.to_csv(out / "triangle.csv", index=False)
        self.centre.table.to_csv(out / "centre.csv", index=False)
        self.centre.contrast.to_csv(out / "centre_contrast.csv", index=False)
        self.dip_bound.to_csv(out / "dip_bound.csv", index=False)
        self.axes.to_csv(out / "fold_axes.csv", index=False)
        (out / "table.md").write_text((format_table(self.table) if len(self.table) else "(no complete run)") + "\n")
        measurement = {"min_per_bin": self.min_per_bin, "flank_window": list(self.flank_window),
                       "s_grid": [round(float(e), 4) for e in self.s_grid]}
        (out / "study.json").write_text(json.dumps({"heapdip_version": __version__, "commit": commit(),
                                                    "measurement": measurement,
                                                    "measured_here": [str(m.run.path) for m in self.measurements],
                                                    "carried": self.carried,
                                                    "failed": [list(f) for f in self.left_out if f[1] == "failed"]},
                                                   indent=1) + "\n")
        lines = [f"# Provenance of {name}", "",
                 f"Written {datetime.date.today().isoformat()} by heapdip {__version__} (commit {commit()})"
                 + (f" with `{command}`" if command else "") + ".",
                 f"Measurement: min_per_bin {self.min_per_bin}, flank window {list(self.flank_window)}; "
                 f"ensemble: each run's profile interpolated linearly at x/R = "
                 f"{json.dumps(measurement['s_grid'])}, then averaged over seeds.", "",
                 f"{len(self.measurements)} complete runs measured from their run directories, "
                 f"{len(self.carried)} carried from the earlier study in this directory (their run "
                 "directories were not at hand; each row is as it was measured then):"]
        lines += [f"- {p}" for p in self.carried] or ["- none"]
        lines += ["", "Left out:"]
        lines += [f"- {p}: {st} ({why})" for p, st, why in self.left_out] or ["- none"]
        if earlier:  # how the study was written before, newest first: where its carried rows came from
            lines += ["", "## Earlier writes", *(f"- {w}" for w in earlier)]
        (out / "PROVENANCE.md").write_text("\n".join(lines) + "\n")


def _earlier_writes(provenance: Path) -> list[str]:
    """The "Written ..." lines of a study's PROVENANCE.md (its own and its earlier writes), newest
    first; none for a study not written before."""
    try:
        text = provenance.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError):
        return []
    return [line.removeprefix("- ") for line in text.splitlines() if line.removeprefix("- ").startswith("Written ")]


def fold_axes_table(per_run: pd.DataFrame) -> pd.DataFrame:
    """Per configuration: the mean and standard error over its heaps of each fold axis's
    offset from x_c (m) and of the three dip measures folded about it (postprocess.fold_axes);
    NaN where no heap of it has the axis (a row carried from before the axes, a run without a
    recorded source)."""
    rows = []
    for label, g in per_run.groupby("configuration", sort=False):
        row = {"configuration": label, "runs": len(g)}
        for axis in AXES:
            x = pd.to_numeric(g[f"{axis}_x_m"], errors="coerce") - pd.to_numeric(g["centre_x_m"], errors="coerce")
            row[f"{axis}_offset_m"], row[f"{axis}_offset_m_se"] = x.mean(), standard_error(x.dropna())
            for measure in ("p0_over_max_bins", "p0_over_max_fit", "centre_next"):
                v = pd.to_numeric(g[f"{measure}_{axis}"], errors="coerce").dropna()
                row[f"{measure}_{axis}"], row[f"{measure}_{axis}_se"] = (v.mean() if len(v) else np.nan,
                                                                         standard_error(v))
        rows.append(row)
    return pd.DataFrame(rows)


def format_fold_axes_table(table: pd.DataFrame) -> str:
    """Markdown: per configuration and axis, its offset from x_c and the dips folded about it."""
    lines = ["| configuration | runs | folded about | offset from x_c [mm] | p(0)/max (bins) | p(0)/max (quartic drawing) | centre over next |",
             "|---|---|---|---|---|---|---|"]
    for r in table.to_dict("records"):
        for axis in AXES:
            if not np.isfinite(r[f"p0_over_max_bins_{axis}"]):
                continue
            offset, se = 1e3 * r[f"{axis}_offset_m"], 1e3 * r[f"{axis}_offset_m_se"]
            lines.append(f"| {r['configuration']} | {r['runs']} | {axis} | "
                         + (f"{offset:+.1f}" + (f" ± {se:.1f}" if np.isfinite(se) else "")) + " | "
                         + " | ".join(plus_minus(r[f"{m}_{axis}"], r[f"{m}_{axis}_se"], "%.3f")
                                      for m in ("p0_over_max_bins", "p0_over_max_fit", "centre_next")) + " |")
    return "\n".join(lines)


def _axis_columns(m) -> dict:
    """runs.csv's fold-axis columns of one measurement: each axis's x and its three measures."""
    out = {"centre_x_m": m.surface.centre, "source_x_m": np.nan, "apex_x_m": np.nan}
    out.update({c: np.nan for c in AXIS_COLUMNS})
    for axis, row in m.axes.axes.items():
        out[f"{axis}_x_m"] = row["x_m"]
        out[f"p0_over_max_bins_{axis}"], out[f"p0_over_max_fit_{axis}"] = row["p0_over_max_bins"], row["p0_over_max_fit"]
        out[f"centre_next_{axis}"] = row["centre_over_next"]
    return out


def _number(v) -> float:
    return float(v) if isinstance(v, (int, float)) and not isinstance(v, bool) else np.nan


def law_of(meta: dict) -> str:
    """The contact law of a run in words, from its run.json alone: its reading and the switches
    set apart from it (contact_law); "paper1998" for polygons built before the readings were
    recorded (the printed law was then the only one); "" for particles without the polygon law
    (LIGGGHTS' spheres) and for a known-answer heap (``heapdip-post synthetic``), which has none."""
    recorded = meta.get("contact_law") or meta.get("material", {}).get("law")
    if recorded:
        return recorded["label"]
    polygons = meta.get("particles", {}).get("shape") == "polygon"
    return "paper1998" if polygons and "synthetic" not in meta else ""


STRATA_COLUMNS = tuple((q, f"S_{q:g}") for q in S_Q_FRACTIONS)  # postprocess.strata
AXIS_COLUMNS = [f"{measure}_{axis}" for axis in AXES for measure in ("p0_over_max_bins", "p0_over_max_fit", "centre_next")]
RUN_COLUMNS = ["configuration", "key", "seed", "run", "engine", "protocol", "spec", *PARAMETER_COLUMNS,
               "n_particles", "particle_area_m2",
               "angle_left_deg", "angle_right_deg", "angle_deg", "p0_over_max_bins", "p0_over_max_bins_own_se",
               "p0_over_max_fit", "mass_balance",
               "height_m", "radius_m", "particles_per_bin", *(c for _, c in STRATA_COLUMNS), "settled",
               "max_speed_m_s", "mean_ke_J", "law",
               # the profile folded about each axis (postprocess.fold_axes); empty in rows carried from before
               "centre_x_m", "source_x_m", "apex_x_m", *AXIS_COLUMNS,
               "engine_version", "commit"]  # commit: of the code that made the run ("" before run.json kept it)
PROFILE_COLUMNS = ["configuration", "seed", "run", "x_over_R", "p_norm"]


def run_columns() -> list[str]:
    """runs.csv's columns: the built-in RUN_COLUMNS, then the registered measurements'
    (postprocess.registry; NaN for a heap carried from a study written before one was)."""
    return RUN_COLUMNS + [c for c in column_names() if c not in RUN_COLUMNS]


MAX_GAP = 0.3  # x/R: the widest step between two bins of a run that the ensemble interpolates across


def seed_curves(profiles: pd.DataFrame, s_grid) -> dict[str, np.ndarray]:
    """Per configuration, each run's binned profile at the points s_grid (x/R): an array (seeds,
    points) of p_norm, NaN where the run does not reach. Each run is interpolated linearly at the
    points within its range and held at its innermost bin's value nearer the centre, so that
    every seed counts once at every point it reaches. (Averaging the bins as they fall would mix
    different subsets of seeds in neighbouring points, and draw a zigzag.) Two bins more than
    MAX_GAP apart (the wide outermost bin of a heap's sparse foot) are not bridged. The rows keep
    the seeds paired across points, which the paired dip bound needs (``dip_bound``)."""
    s_grid = np.asarray(s_grid, float)
    out = {}
    for label, conf in profiles.groupby("configuration", sort=False):
        curves = []
        for _, run in conf.groupby("seed", sort=False):
            run = run.sort_values("x_over_R")
            x, p = run["x_over_R"].to_numpy(float), run["p_norm"].to_numpy(float)
            hi = np.clip(np.searchsorted(x, s_grid), 1, max(len(x) - 1, 1))
            gap = x[hi] - x[hi - 1] if len(x) > 1 else np.zeros_like(s_grid)
            reached = (s_grid <= x[-1]) & ((s_grid <= x[0]) | (gap <= MAX_GAP))
            curves.append(np.where(reached, np.interp(s_grid, x, p), np.nan))
        out[label] = np.array(curves).reshape(len(curves), len(s_grid))
    return out


def ensemble_profiles(profiles: pd.DataFrame, s_grid) -> pd.DataFrame:
    """Mean and standard error over seeds (ddof 1) of p_norm at the points s_grid (x/R), per
    configuration, from ``seed_curves``; ``seeds`` says how many seeds reach each point."""
    s_grid = np.asarray(s_grid, float)
    columns = ["configuration", "x_over_R", "p_norm_mean", "p_norm_se", "seeds"]
    rows = []
    for label, curves in seed_curves(profiles, s_grid).items():
        for k, x in enumerate(s_grid):
            v = curves[:, k][np.isfinite(curves[:, k])]
            if len(v):
                rows.append({"configuration": label, "x_over_R": float(x), "p_norm_mean": float(v.mean()),
                             "p_norm_se": float(v.std(ddof=1) / np.sqrt(len(v))) if len(v) > 1 else np.nan,
                             "seeds": int(len(v))})
    return pd.DataFrame(rows, columns=columns)


def read_study(path) -> dict:
    """The tables of a written study (runs, profiles, ensemble, table as DataFrames), its
    measurement parameters (``measurement``, from study.json; None for a study written before
    it) and its ``path``, for redrawing its figures and for
    carrying its rows into the next study without the runs."""
    path = Path(path)
    study = {name: read_study_table(path / f"{name}.csv") for name in ("runs", "profiles", "ensemble", "table")}
    study["path"] = path
    meta = path / "study.json"
    written = json.loads(meta.read_text()) if meta.is_file() else {}
    study["measurement"] = written.get("measurement")
    study["failed"] = written.get("failed", _failed_in_provenance(path / "PROVENANCE.md"))
    return study


def _failed_in_provenance(provenance: Path) -> list[tuple[str, str, str]]:
    """The failed heaps (run, "failed", why) of a study written before study.json listed them,
    from its PROVENANCE.md's "Left out:" lines ("- RUN: failed (WHY)"). A failed heap is a result
    (the law or the protocol could not build it); an unfinished one is not carried."""
    try:
        lines = provenance.read_text(encoding="utf-8").splitlines()
    except (OSError, UnicodeDecodeError):
        return []
    found = []
    for line in lines[lines.index("Left out:") + 1:] if "Left out:" in lines else []:
        if not line.startswith("- "):
            break
        run, sep, rest = line[2:].partition(": failed (")
        if sep and rest.endswith(")"):
            found.append((run, "failed", rest[:-1]))
    return found


# what a study's tables must hold, and which of their columns, where there, must be finite numbers
STUDY_COLUMNS = {
    "runs.csv": (("configuration", "run", "engine", "protocol"),
                 ("seed", "n_particles", "angle_deg", "p0_over_max_bins", "p0_over_max_fit", "mass_balance")),
    "profiles.csv": (("run", "x_over_R", "p_norm"), ("seed", "x_over_R", "p_norm")),
    "ensemble.csv": (("configuration", "x_over_R", "p_norm_mean"), ("x_over_R", "p_norm_mean")),
    "table.csv": (("configuration",), ("runs",)),
}


# a study written before the names were one (issue 38): its columns read under today's names
OLD_COLUMN_NAMES = {"dip_bins": "p0_over_max_bins", "dip_fit": "p0_over_max_fit",
                    "dip_of_mean": "dip_depth_of_mean", "dip_excluded_95": "dip_depth_excluded_95"}


def renamed(header: list[str]) -> list[str]:
    """Today's name of each column (old ones, also with a suffix such as _se or _centre, renamed)."""
    def today(c):
        old = next((o for o in OLD_COLUMN_NAMES if c == o or c.startswith(o + "_")), None)
        return c if old is None else OLD_COLUMN_NAMES[old] + c[len(old):]
    return [today(c) for c in header]


def read_study_table(f: Path) -> pd.DataFrame:
    """One table of a written study, checked as the contract checks a run's (one ContractError line
    naming the file, the line and the column): present, UTF-8, not cut mid-row, its header without a
    duplicated or missing column, every row as wide as the header, the columns that must be numbers
    finite, and (runs.csv) no run listed twice."""
    import csv
    import io
    from heapcore.errors import ContractError
    columns, finite = STUDY_COLUMNS[f.name]
    try:
        raw = f.read_bytes()
    except OSError as e:
        raise ContractError(f"{f}: cannot read ({e.strerror})") from None
    if not raw.strip():
        raise ContractError(f"{f}: empty (truncated?)")
    if not raw.endswith(b"\n"):
        raise ContractError(f"{f}: last line is incomplete (file truncated)")
    try:
        rows = list(csv.reader(io.StringIO(raw.decode("utf-8"), newline="")))
    except (UnicodeDecodeError, csv.Error) as e:
        raise ContractError(f"{f}: is not a UTF-8 CSV table ({type(e).__name__})") from None
    header = renamed(rows[0])
    twice = next((c for k, c in enumerate(header) if c in header[:k]), None)
    if twice is not None:
        raise ContractError(f"{f}: line 1: column {twice!r} appears twice in the header")
    absent = [c for c in columns if c not in header]
    if absent:
        raise ContractError(f"{f}: missing column(s) {', '.join(absent)} (not a study table?)")
    short = next((k for k, row in enumerate(rows[1:], start=2) if len(row) != len(header)), None)
    if short is not None:
        raise ContractError(f"{f}: line {short} has {len(rows[short - 1])} fields, expected {len(header)} "
                            f"(truncated or malformed)")
    table = pd.read_csv(io.StringIO(raw.decode("utf-8")))
    table.columns = header
    for c in (c for c in finite if c in table):
        values = pd.to_numeric(table[c], errors="coerce").to_numpy(dtype=float)
        bad = np.flatnonzero(~np.isfinite(values))
        if bad.size:
            raise ContractError(f"{f}: line {bad[0] + 2}, column {c}: {table[c].iloc[bad[0]]} is not a finite number")
    if f.name == "runs.csv":
        again = table["run"].duplicated()
        if again.any():
            k = int(np.flatnonzero(again.to_numpy())[0])
            raise ContractError(f"{f}: line {k + 2}: run {table['run'].iloc[k]} is listed twice")
    return table


def has_study(path) -> bool:
    return (Path(path) / "runs.csv").is_file()
