"""One run measured: the compute objects together, profile.csv and summary.json."""
from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from heapcore.atomic import write_text
from postprocess import __version__
from postprocess.balance import MassBalance
from postprocess.fold_axes import FoldAxes
from heapcore.contract import ContractError, Run
from postprocess.pressure import BasePressureProfile
from postprocess.registry import registered
from postprocess.reference import paper_heap
from postprocess.repose import AngleOfRepose
from postprocess.strata import Strata
from postprocess.surface import HeapSurface
from postprocess.defaults import FLANK_WINDOW, MIN_PER_BIN


# A run flatter or lower than this is measured but marked as no heap (a carpet a particle or two
# thick has flanks whose fit and a base profile whose dip mean nothing): summary.json says so,
# the table and the figures say so, and compare leaves it out with the reason.
MIN_HEAP_ANGLE_DEG = 5.0
MIN_HEAP_DIAMETERS = 3.0  # height in mean particle diameters (2 sqrt(area / pi))


@dataclass
class Measurement:
    run: Run
    surface: HeapSurface
    repose: AngleOfRepose
    profile: BasePressureProfile
    balance: MassBalance
    strata: Strata
    axes: FoldAxes | None = None  # the profile folded about x_c, the source and the apex
    extra: dict = field(default_factory=dict)  # the registered measurements' results, by name (postprocess.registry)

    @property
    def not_a_heap(self) -> str | None:
        """Why the run is not a heap (too flat, too low), or None when it is one."""
        diameter = 2.0 * float(np.sqrt(np.mean(self.run.particles["area"]) / np.pi))
        why = []
        if self.repose.mean_deg < MIN_HEAP_ANGLE_DEG:
            why.append(f"flanks at {self.repose.mean_deg:.1f} deg, flatter than {MIN_HEAP_ANGLE_DEG:g}")
        if self.surface.height < MIN_HEAP_DIAMETERS * diameter:
            why.append(f"{self.surface.height / diameter:.1f} particle diameters high, lower than "
                       f"{MIN_HEAP_DIAMETERS:g}")
        return "; ".join(why) or None


def measure(run: Run, min_per_bin: int = MIN_PER_BIN, flank_window=FLANK_WINDOW,
            fewer_if_needed: bool = False) -> Measurement:
    """Every measure of one run; ``fewer_if_needed`` lets a small heap have fewer base particles
    per bin than ``min_per_bin`` (BasePressureProfile)."""
    surface = HeapSurface().compute(run)
    repose = AngleOfRepose(flank_window).compute(run, surface)
    profile = BasePressureProfile(min_per_bin, fewer_if_needed).compute(run, surface, repose)
    axes = FoldAxes(min_per_bin, fewer_if_needed).compute(run, surface, repose, profile)
    m = Measurement(run, surface, repose, profile, MassBalance().compute(run), Strata().compute(run, surface), axes)
    for r in registered():  # then the registered ones, each given what is measured so far
        m.extra[r.name] = r.compute(m)
    return m


def summary(m: Measurement) -> dict:
    """The summary.json of a measured run (keys documented in docs/data_contract.md)."""
    meta, pr = m.run.meta, m.profile
    return {
        "heapdip_version": __version__,
        "contract_version": meta["contract_version"],
        "engine": meta["engine"], "protocol": meta["protocol"], "status": meta["status"],
        "particles": meta["particles"],
        "is_heap": m.not_a_heap is None,
        "not_a_heap_because": m.not_a_heap,
        "p0_over_max_bins": pr.p0_over_max_bins,
        "p0_over_max_bins_se": pr.p0_over_max_bins_se,
        "p0_over_max_fit": pr.p0_over_max_fit,
        "angle_of_repose_deg": {"left": m.repose.left_deg, "right": m.repose.right_deg,
                                "mean": m.repose.mean_deg},
        "mass_balance": m.balance.ratio,
        "weight_N": m.balance.weight,
        "base_force_N": m.balance.base_force,
        "height_m": m.surface.height,
        "radius_m": m.repose.radius,
        "centre_x_m": m.surface.centre,
        "bulk_density_kg_m2": m.surface.bulk_density,
        "n_particles": int(len(m.run.particles["id"])),
        "n_base_contacts": int(len(m.run.base_contacts["x"])),
        "particles_per_bin": pr.particles_per_bin,
        "min_per_bin": pr.min_per_bin,
        "min_per_bin_asked": pr.min_per_bin_asked,
        "n_bins": int(len(pr.p)),
        "fit_coefficients_c0_c2_c4": [float(c) for c in pr.fit_coef],
        "flank_window": list(m.repose.window),
        "strata": strata_summary(m.strata),
        "source_x_m": m.axes.axes.get("source", {}).get("x_m") if m.axes else None,
        "apex_x_m": m.axes.axes["apex"]["x_m"] if m.axes else None,
        "fold_axes": _json_safe(m.axes.axes) if m.axes else None,
        **{r.name: _json_safe(r.summary(m.extra[r.name])) for r in registered() if r.name in m.extra},
    }


# summary.json's keys of the built-in measurements (a registered one may not take them)
BUILT_IN_KEYS = ("heapdip_version", "contract_version", "engine", "protocol", "status", "particles", "is_heap",
                 "not_a_heap_because", "p0_over_max_bins", "p0_over_max_bins_se", "p0_over_max_fit",
                 "angle_of_repose_deg", "mass_balance", "weight_N", "base_force_N", "height_m", "radius_m",
                 "centre_x_m", "bulk_density_kg_m2", "n_particles", "n_base_contacts", "particles_per_bin",
                 "min_per_bin", "min_per_bin_asked", "n_bins", "fit_coefficients_c0_c2_c4", "flank_window",
                 "strata", "source_x_m", "apex_x_m", "fold_axes")


def _json_safe(v):
    """NaN as null, for strict JSON readers."""
    if isinstance(v, dict):
        return {k: _json_safe(x) for k, x in v.items()}
    if isinstance(v, float) and not np.isfinite(v):
        return None
    return v


def strata_summary(st: Strata) -> dict | None:
    """summary.json's "strata" (postprocess.strata): S_q for each q ("S_0.1", ...), each
    stratum's spread and median height over h; None for a run without release times."""
    if not st.available:
        return None
    return {**{f"S_{q:g}": st.s_q[q] for q in st.fractions},
            "self_similar": {f"S_{q:g}": st.self_similar[q] for q in st.fractions},
            "stratum_spread": [float(v) for v in st.stratum_spread],
            "stratum_median_height_over_h": [float(v) for v in st.stratum_height],
            "n_strata": st.n_strata, "percentile": st.percentile}


def profile_table(m: Measurement) -> dict:
    pr = m.profile
    return {"r_lo_m": pr.edges[:-1], "r_hi_m": pr.edges[1:], "r_m": pr.r, "x_over_R": pr.s,
            "n_left": pr.n_left, "n_right": pr.n_right, "p_left_N_m": pr.p_left,
            "p_right_N_m": pr.p_right, "p_N_m": pr.p, "p_norm": pr.p_norm,
            "p_norm_rho2d": pr.p_norm_rho2d, "p_norm_fit": pr.fit(pr.s)}


def write_results(m: Measurement) -> tuple[Path, Path]:
    """Write profile.csv and summary.json into the run directory (derived files, replaced)."""
    t = profile_table(m)
    lines = [",".join(t)]
    for row in zip(*t.values()):
        lines.append(",".join(str(int(v)) if isinstance(v, np.integer) else repr(float(v)) for v in row))
    prof, summ = m.run.path / "profile.csv", m.run.path / "summary.json"
    for f in (prof, summ):  # both refused before either is written
        if f.exists() and not f.is_file():
            raise ContractError(f"{f}: is not a file; profile writes its results there (move it away)")
    write_text(prof, "\n".join(lines) + "\n")
    write_text(summ, json.dumps(summary(m), indent=2) + "\n")
    return prof, summ


def _strata_lines(st: Strata) -> list[str]:
    if not st.available:
        return ["strata         no release times in particles.csv"]
    sq = "  ".join(f"S_{q:g} {st.s_q[q]:.2f} ({st.self_similar[q]:.2f})" for q in st.fractions)
    return [f"strata         {sq}   (self-similar growth in brackets)",
            "  by release   spread " + " ".join(f"{v:.2f}" for v in st.stratum_spread),
            "  (deciles)    height " + " ".join(f"{v:.2f}" for v in st.stratum_height)]


def _strata_line(st: Strata) -> list[str]:
    """One line: where the first fifth of the particles ended up (docs/measurements.md, "Strata")."""
    if not st.available:
        return []
    q = 0.2 if 0.2 in st.s_q else st.fractions[0]
    return [f"strata         S_{q:g} {st.s_q[q]:.2f}: the spread of the first {q:g} of the particles released over "
            f"that of all (self-similar growth: {st.self_similar[q]:.2f}; --verbose: every stratum)"]


def _axes_lines(m: Measurement) -> list[str]:
    """The profile folded about each axis (postprocess.fold_axes), one line."""
    if m.axes is None:
        return []
    parts = [f"{name} {a['x_m'] * 1e3:+.1f} mm: {a['p0_over_max_bins']:.3f} / {a['p0_over_max_fit']:.3f} / "
             f"{a['centre_over_next']:.2f}" for name, a in m.axes.axes.items()]
    return ["folded about   " + ";  ".join(parts) + "   (bins / fit / centre over next)"]


def _paper_line(h: dict) -> str:
    return (f"{h['protocol']} {h['spec']}: {h['angle_deg']:g} deg, {h['height_m']:g} m high, "
            f"{h['n_particles']} particles, dip {h['dip']} (Tables 3-4)")


def format_summary(m: Measurement, verbose: bool = False) -> str:
    """What ``heapdip-post profile`` prints: each line says what it measures; the strata by
    tenth of the release order and the profile folded about the source and the apex only with
    ``verbose``."""
    s, pr = summary(m), m.profile
    a = s["angle_of_repose_deg"]
    # the paper's heap of this kind; a synthetic heap is made up, so it has none
    paper = None if s["engine"] == "synthetic" else paper_heap(s["protocol"], s["particles"].get("spec"))
    head = [
        f"run            {m.run.path}  ({s['engine']}, {s['protocol']}, {s['status']})",
        *([f"NOT A HEAP     {m.not_a_heap}: its angle and dip below mean little"] if m.not_a_heap else []),
        f"particles      {s['n_particles']}  ({s['n_base_contacts']} on the base, "
        f"{s['particles_per_bin']:.1f} per bin and half, {s['n_bins']} bins)",
        *([f"note           {s['n_base_contacts']} base contacts are too few for "
           f"{pr.min_per_bin_asked} per bin and half: binned with {pr.min_per_bin}"]
          if pr.min_per_bin != pr.min_per_bin_asked else []),
        f"height h       {s['height_m']:.4g} m     radius R {s['radius_m']:.4g} m",
        f"repose angle   left {a['left']:.2f}  right {a['right']:.2f}  mean {a['mean']:.2f} deg",
        *([f"the paper's    {_paper_line(paper)}"] if paper else []),
        f"dip p(0)/max   bins {s['p0_over_max_bins']:.3f} ± {s['p0_over_max_bins_se']:.3f}   fit {s['p0_over_max_fit']:.3f}"
        f"   (the centre's pressure over the highest: 1.0 = no dip; ± from the scatter of the base forces"
        f" in the bins; the fit: an even quartic, as the paper draws, blind to dips narrower than 0.3 R)",
        *(_axes_lines(m) if verbose else []),
        f"mass balance   {s['mass_balance']:.6f}  (base {s['base_force_N']:.6g} N / weight {s['weight_N']:.6g} N)",
        *(_strata_lines(m.strata) if verbose else _strata_line(m.strata)),
        *(f"{r.name:<14} {r.line(m.extra[r.name])}" for r in registered() if r.line and r.name in m.extra),
        "",
        f"{'x/R':>7} {'n_L':>4} {'n_R':>4} {'p [N/m]':>11} {'p/(g rho h)':>12} {'fit':>7}",
    ]
    rows = [f"{x:7.3f} {nl:4d} {nr:4d} {p:11.4g} {pn:12.4f} " + ("" if np.isnan(f) else f"{f:7.4f}")
            for x, nl, nr, p, pn, f in zip(pr.s, pr.n_left, pr.n_right, pr.p, pr.p_norm, pr.fit(pr.s))]
    return "\n".join(head + rows)
