"""The pooled answer: every distinct committed heap once, its centre against its surroundings,
pooled, by random effects over configurations, and by subgroup with a correction for the number
of subgroups (issue 43; docs/measurements.md, "The pooled answer").

Per heap (its folded profile, s = x/R, on the study grid as ``study.seed_curves`` puts it):
- ``centre_over_ring``: the innermost bin's value over the mean of the profile at the grid
  points of the ring ``ring`` (default 0.2 <= s <= 0.5). 1 is flat, above 1 a centre that carries
  more than its surroundings, below 1 a dip;
- ``centre_over_next``: the innermost bin over the next (``pressure.centre_over_next``).
A heap is its configuration key and seed: one that several studies carry counts once, from the
first study (in the order given) that holds it.

``pooled``: per scope (a set of heaps: all, each engine and protocol, and the ``focus``, the engine
and protocol with the most heaps unless given, of 2000 particles or more and settled) and measure, the plain mean over heaps with its standard error, and the
random-effects mean over configurations (DerSimonian and Laird: each configuration of two heaps
or more its mean and squared standard error, the between-configuration variance tau^2 from
Cochran's Q) with its standard error and tau.

``subgroups``: for the heaps of the focus (in the committed studies refsolver's wedges), every value of every
factor (law, particles, count, ..., study, configuration) that holds two heaps or more; its
mean, standard error, t = (mean - 1) / se, the one-sided p of "below 1" (Student, heaps - 1
degrees of freedom), that p after Holm's correction over all subgroups of the measure, and
whether the mean lies below 1 by more than 2 standard errors.
"""
from __future__ import annotations

import numpy as np
import pandas as pd

from postprocess.compare import standard_error
from postprocess.pressure import centre_over_next
from postprocess.stats import holm, t_cdf
from postprocess.study import seed_curves

GRID = np.round(np.arange(0.0, 1.201, 0.05), 4)
MEASURES = ("centre_over_ring", "centre_over_next")
FACTORS = ("law", "spec", "n_particles", "gamma_n", "mu", "mu_base", "Y_N_m", "drop_height_m", "release_rate_per_s",
           "rocking_damping", "integrator", "settled", "study", "configuration")


def integrator_of(label: str) -> str:
    """A refsolver heap's integrator from its configuration label: "leapfrog" where the label names
    it, else refsolver's default, Gear."""
    return "leapfrog" if "leapfrog" in label else "gear"


class PooledCentre:
    """Parameters: the ``ring`` (s from, to) of centre_over_ring, the ``s_grid``, the ``focus``
    (engine, protocol) whose heaps are split into subgroups (None: the pair with the most heaps).
    After ``compute(studies)`` (``study.read_study`` dicts, each with its ``path``): ``heaps``,
    ``pooled``, ``subgroups`` as the module says, and ``focus``."""

    def __init__(self, ring=(0.2, 0.5), s_grid=GRID, focus: tuple[str, str] | None = None):
        self.ring, self.s_grid, self.focus = tuple(ring), np.asarray(s_grid, float), focus

    def compute(self, studies: list[dict]) -> "PooledCentre":
        self.heaps = self._heaps(studies)
        if self.focus is None:
            self.focus = tuple(self.heaps.groupby(["engine", "protocol"]).size().idxmax())
        focus = ((self.heaps["engine"] == self.focus[0]) & (self.heaps["protocol"] == self.focus[1])).to_numpy()
        self.pooled = pd.DataFrame([row for scope, mask in self._scopes(self.heaps, focus, " ".join(self.focus))
                                    for row in self._pool(scope, self.heaps[mask])])
        self.subgroups = self._subgroups(self.heaps[focus])
        return self

    def _heaps(self, studies) -> pd.DataFrame:
        rows, seen = [], set()
        ring = (self.s_grid >= self.ring[0] - 1e-9) & (self.s_grid <= self.ring[1] + 1e-9)
        for study in studies:
            runs, profiles = study["runs"], study["profiles"]
            for _, run in runs.iterrows():
                ident = (run["key"], run["seed"])
                if ident in seen:
                    continue
                prof = profiles[profiles["run"] == run["run"]]
                if len(prof) < 2:
                    continue
                seen.add(ident)
                one = prof.assign(configuration="heap", seed=0)
                curve = seed_curves(one, self.s_grid)["heap"][0]
                rows.append({"study": study["path"].name, "configuration": run["configuration"], "key": run["key"],
                             "seed": run["seed"], "engine": run["engine"], "protocol": run["protocol"],
                             "law": run.get("law", ""), "spec": run["spec"], "n_particles": run["n_particles"],
                             **{c: run.get(c, np.nan) for c in FACTORS[3:10] if c != "integrator"},
                             "integrator": integrator_of(str(run["configuration"])),
                             "settled": bool(run["settled"]) if pd.notna(run.get("settled")) else False,
                             "centre_over_ring": float(curve[0] / np.nanmean(curve[ring])),
                             "centre_over_next": float(centre_over_next(prof["x_over_R"], prof["p_norm"]))})
        heaps = pd.DataFrame(rows)
        heaps["law"] = heaps["law"].fillna("").replace("", "(none: spheres)")
        return heaps

    @staticmethod
    def _scopes(heaps, focus, name):
        yield "all heaps", np.ones(len(heaps), bool)
        for engine, protocol in heaps.groupby(["engine", "protocol"], sort=True).groups:
            yield f"{engine} {protocol}", ((heaps["engine"] == engine) & (heaps["protocol"] == protocol)).to_numpy()
        yield f"{name}, 2000 particles or more", focus & (heaps["n_particles"] >= 2000).to_numpy()
        yield f"{name}, settled", focus & heaps["settled"].to_numpy(bool)

    @staticmethod
    def _pool(scope, heaps):
        for measure in MEASURES:
            v = heaps[measure].dropna()
            re_mean, re_se, tau, groups = random_effects(heaps.dropna(subset=[measure]), measure)
            yield {"scope": scope, "measure": measure, "heaps": len(v), "configurations": heaps["key"].nunique(),
                   "mean": float(v.mean()) if len(v) else np.nan, "se": standard_error(v),
                   "below_1": int((v < 1).sum()),
                   "re_configurations": groups, "re_mean": re_mean, "re_se": re_se, "re_tau": tau}

    @staticmethod
    def _subgroups(heaps) -> pd.DataFrame:
        rows = []
        for measure in MEASURES:
            block = []
            for factor in FACTORS:
                for value, g in heaps.groupby(heaps[factor].astype(str), sort=True):
                    v = g[measure].dropna().to_numpy(float)
                    if len(v) < 2 or g[factor].isna().all():
                        continue
                    mean, se = float(v.mean()), standard_error(v)
                    t = (mean - 1.0) / se if se > 0 else np.nan
                    block.append({"measure": measure, "factor": factor, "value": value, "heaps": len(v),
                                  "mean": mean, "se": se, "t": t,
                                  "p_below_1": t_cdf(t, len(v) - 1) if np.isfinite(t) else np.nan,
                                  "below_1_at_2se": bool(mean + 2.0 * se < 1.0)})
            p = holm([r["p_below_1"] for r in block])
            rows += [{**r, "p_below_1_holm": q} for r, q in zip(block, p)]
        return pd.DataFrame(rows)


def random_effects(heaps: pd.DataFrame, measure: str) -> tuple[float, float, float, int]:
    """DerSimonian-Laird over the configurations (key) of two heaps or more: the mean, its
    standard error, tau (the between-configuration standard deviation) and the number of
    configurations; NaN for fewer than two."""
    y, v = [], []
    for _, g in heaps.groupby("key", sort=False):
        x = g[measure].to_numpy(float)
        if len(x) >= 2 and x.std(ddof=1) > 0:
            y.append(x.mean())
            v.append(x.var(ddof=1) / len(x))
    y, v = np.array(y), np.array(v)
    if len(y) < 2:
        return np.nan, np.nan, np.nan, len(y)
    w = 1.0 / v
    fixed = np.sum(w * y) / w.sum()
    q = np.sum(w * (y - fixed) ** 2)
    tau2 = max(0.0, (q - (len(y) - 1)) / (w.sum() - np.sum(w ** 2) / w.sum()))
    w_re = 1.0 / (v + tau2)
    return float(np.sum(w_re * y) / w_re.sum()), float(np.sqrt(1.0 / w_re.sum())), float(np.sqrt(tau2)), len(y)


def format_pooled(pooled: pd.DataFrame) -> str:
    lines = ["| heaps of | measure | heaps | configurations | below 1 | mean ± se | random effects (configurations) | tau |",
             "|---|---|---|---|---|---|---|---|"]
    for r in pooled.to_dict("records"):
        re = f"{r['re_mean']:.3f} ± {r['re_se']:.3f} ({r['re_configurations']})" if np.isfinite(r["re_mean"]) else "-"
        tau = f"{r['re_tau']:.3f}" if np.isfinite(r["re_tau"]) else "-"
        mean = f"{r['mean']:.3f} ± {r['se']:.3f}" if np.isfinite(r["se"]) else f"{r['mean']:.3f}"
        lines.append(f"| {r['scope']} | {r['measure'].replace('_', ' ')} | {r['heaps']} | {r['configurations']} "
                     f"| {r['below_1']} | {mean} | {re} | {tau} |")
    return "\n".join(lines)


def format_subgroups(subgroups: pd.DataFrame, only_below: bool = False) -> str:
    lines = ["| measure | factor | value | heaps | mean ± se | t | p (below 1) | p after Holm |",
             "|---|---|---|---|---|---|---|---|"]
    for r in subgroups.to_dict("records"):
        if only_below and not r["below_1_at_2se"]:
            continue
        lines.append(f"| {r['measure'].replace('_', ' ')} | {r['factor']} | {r['value']} | {r['heaps']} "
                     f"| {r['mean']:.3f} ± {r['se']:.3f} | {r['t']:+.1f} | {r['p_below_1']:.3g} "
                     f"| {r['p_below_1_holm']:.3g} |")
    return "\n".join(lines)
