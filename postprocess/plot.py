"""All of heapdip's figures: pressure profiles (paper Figs. 6-7), heaps shaded by release time
(Fig. 8), force chains, and comparisons across runs."""
from __future__ import annotations

import textwrap
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.collections import PolyCollection  # noqa: E402

from heapcore.atomic import replacing  # noqa: E402
from postprocess.dip_bound import t_quantile  # noqa: E402
from postprocess.summary import Measurement  # noqa: E402


def _label(m: Measurement) -> str:
    meta = m.run.meta
    return f"{meta['engine']} {meta['protocol']} {meta['particles'].get('spec', meta['particles']['shape'])}"


def fit_reach(pr, points: int = 200) -> np.ndarray:
    """Where a profile's quartic may be drawn: s from 0 to the centre of the outermost bin it
    was fitted to, and no farther than the fit stays above zero (a fit drawn beyond its data, or
    below the base, would show what no bin says)."""
    inside = pr.s[pr.s <= pr.fit_extent]
    s = np.linspace(0.0, float(inside.max()) if inside.size else 0.0, points)
    below = np.flatnonzero(pr.fit(s) < 0.0)
    return s[:below[0]] if below.size else s


def flank_segment(repose, side: str, height: float) -> tuple[np.ndarray, np.ndarray]:
    """The flank fit of one side drawn only between the heights it was fitted on (the flank
    window, fractions of h): (x (2,), y (2,)) in m."""
    slope, intercept = repose.fits[side]
    y = np.array(repose.window) * height
    return (y - intercept) / slope, y


def plot_profile(m: Measurement, path: Path) -> Path:
    """p / (g rho h) against x / R, both halves and the folded fit."""
    pr = m.profile
    fig, ax = plt.subplots(figsize=(6.4, 4.0))
    ax.plot(-pr.s, pr.p_left / pr.norm, "o", ms=4, color="tab:blue", label="left half")
    ax.plot(pr.s, pr.p_right / pr.norm, "s", ms=4, color="tab:orange", label="right half")
    ax.plot(pr.s, pr.p_norm, "k.", ms=6, label="folded mean")
    s = fit_reach(pr)
    ax.plot(np.r_[-s[::-1], s], np.r_[pr.fit(s[::-1]), pr.fit(s)], "k-", lw=1.2,
            label=f"4th-order fit (p(0)/max {pr.p0_over_max_fit:.2f})")
    ax.axhline(0, color="0.7", lw=0.5)
    ax.set_xlabel("x / R")
    ax.set_ylabel(r"p / (g $\rho_{bulk}$ h)")
    title = f"{_label(m)}: p(0)/max = {pr.p0_over_max_bins:.2f} (bins)"
    if m.not_a_heap:
        title = f"NOT A HEAP ({m.not_a_heap})\n{title}"
    ax.set_title(title, fontsize=10, color="firebrick" if m.not_a_heap else "k")
    ax.legend(fontsize=8, loc="lower center")
    fig.tight_layout()
    _save(fig, path, 130)
    plt.close(fig)
    return path


def _heap_axes(outlines, width: float = 9.0):
    """A figure ``width`` inches wide whose height fits the heap drawn to scale; (fig, ax, the
    points per metre of the drawing, about)."""
    xy = np.concatenate(outlines)
    x0, x1, y1 = xy[:, 0].min(), xy[:, 0].max(), xy[:, 1].max()
    fig, ax = plt.subplots(figsize=(width, 1.6 + 0.8 * width * max(y1, 1e-9) / max(x1 - x0, 1e-9)))
    return fig, ax, 72.0 * width * 0.85 / max(x1 - x0, 1e-9)


def _base_and_axes(ax):
    """The base line, equal scales, axes in m."""
    ax.axhline(0, color="k", lw=1.0)
    ax.set_aspect("equal")
    ax.autoscale_view()
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")


def plot_heap(run, path: Path, m: Measurement | None = None, bands: int = 10, label: str = "") -> Path:
    """Every particle as its polygon (or disc), shaded by release time in ``bands`` strata of
    equal particle count, alternately lighter and darker, so that the strata show as in the
    paper's Fig. 8; with a measurement, the flank fits too (without one, e.g. a run that is not
    a heap, the particles alone). ``label`` names the heap in the title (a study passes its
    configuration's label); by default engine, protocol and particles."""
    t = np.nan_to_num(run.particles["t_release"])
    edges = np.unique(np.quantile(t, np.linspace(0.0, 1.0, bands + 1)))
    band = np.clip(np.searchsorted(edges, t, side="right") - 1, 0, len(edges) - 2)
    base = plt.get_cmap("viridis")(np.linspace(0.0, 1.0, len(edges) - 1))
    shade = np.where((np.arange(len(base)) % 2 == 1)[:, None], 0.55 * base + 0.45, base)  # odd bands lighter
    shade[:, 3] = 1.0
    outlines = run.world_outlines()
    fig, ax, points_per_m = _heap_axes(outlines)
    ax.add_collection(PolyCollection(outlines, facecolors=shade[band], edgecolors="k", linewidths=0.1))
    from matplotlib.colors import BoundaryNorm, ListedColormap
    strata = matplotlib.cm.ScalarMappable(norm=BoundaryNorm(edges, len(edges) - 1), cmap=ListedColormap(shade))
    fig.colorbar(strata, ax=ax, fraction=0.02, pad=0.01).set_label("release time [s] (strata)", fontsize=8)
    if m is not None:
        lo, hi = m.repose.window
        for side, label in (("left", None), ("right", f"flank fits over {lo:g}-{hi:g} h: "
                                                      f"{m.repose.left_deg:.1f} / {m.repose.right_deg:.1f} deg")):
            ax.plot(*flank_segment(m.repose, side, m.surface.height), "r-", lw=1.2, label=label)
        ax.legend(fontsize=8, loc="upper right")
    _base_and_axes(ax)
    meta = run.meta
    label = label or f"{meta['engine']} {meta['protocol']} {meta['particles'].get('spec', '')}"
    if meta["particles"].get("seed") is not None:
        label += f", seed {meta['particles']['seed']}"
    title = (f"{label}: {len(t)} particles, "
             f"{len(edges) - 1} strata of equal count by release time, {edges[0]:.1f}-{edges[-1]:.1f} s")
    if m is not None and m.not_a_heap:
        title = f"NOT A HEAP ({m.not_a_heap})\n{title}"
    ax.set_title(title, fontsize=9, color="firebrick" if m is not None and m.not_a_heap else "k")
    fig.tight_layout()
    _save(fig, path, 150)
    plt.close(fig)
    return path


def plot_force_chains(run, path: Path, label: str = "") -> Path | None:
    """The contact network as in granular papers: a line from centre to centre for every
    particle contact (and to the force point for every base contact), its width proportional to
    the normal force fn, over the particles in light grey. Needs contacts.csv (every engine
    writes it; a synthetic heap has none): without it there are no chains to show, and no
    figure is written (None)."""
    from matplotlib.collections import LineCollection
    p, c = run.particles, run.contacts
    if c is None:
        return None
    segs, fn, _, _ = run.contact_network()
    outlines = run.world_outlines()
    fig, ax, points_per_m = _heap_axes(outlines)
    ax.add_collection(PolyCollection(outlines, facecolors="0.92", edgecolors="0.75", linewidths=0.1))
    mean = float(fn[fn > 0].mean()) if np.any(fn > 0) else 1.0
    # widths in points, scaled to the particles as drawn: a mean force a quarter of a mean
    # particle's diameter, none wider than a particle
    diameter = 2.0 * float(np.sqrt(np.mean(p["area"]) / np.pi))
    d_points = diameter * points_per_m
    ax.add_collection(LineCollection(segs, linewidths=np.clip(0.25 * d_points * fn / mean, 0.0, d_points),
                                     colors="k", capstyle="round"))
    _base_and_axes(ax)
    meta = run.meta
    label = label or f"{meta['engine']} {meta['protocol']} {meta['particles'].get('spec', '')}"
    what = f"{len(c['i'])} contacts"
    ax.set_title(f"{label}: force chains, {what}; line width proportional to fn "
                 f"(mean {mean:.3g} N)", fontsize=9)
    fig.tight_layout()
    _save(fig, path, 150)
    plt.close(fig)
    return path


def plot_compare(groups: list[dict], path: Path) -> Path:
    """Profiles, angles of repose and dips of groups of runs, beside the paper's angles.

    groups: dicts with ``label``, ``measurements`` (list of Measurement), ``angle`` and
    ``angle_se``, ``p0_over_max_fit`` and ``p0_over_max_fit_se``, ``paper`` (a PAPER_HEAPS entry or None).
    """
    fig, (a0, a1, a2) = plt.subplots(1, 3, figsize=(13.0, 4.0))
    s = np.linspace(0.0, 1.0, 200)
    ticks = np.arange(len(groups))
    for k, g in enumerate(groups):
        color = f"C{k % 10}"
        for m in g["measurements"]:
            a0.plot(m.profile.s, m.profile.p_norm, ".", color=color, alpha=0.7, ms=5)
        if len(g["measurements"]) < 2:  # one heap is no mean: its bins alone, and the legend says so
            a0.plot([], [], ".", color=color, label=f"{g['label']} (1 run: no mean drawn)")
        else:
            coef = np.mean([m.profile.fit_coef for m in g["measurements"]], axis=0)
            reach = s[s <= min(fit_reach(m.profile).max() for m in g["measurements"])]  # only over the fitted bins
            a0.plot(reach, coef[0] + coef[1] * reach ** 2 + coef[2] * reach ** 4, "-", color=color,
                    label=f"{g['label']} ({len(g['measurements'])} runs)")
        a1.errorbar(k, g["angle"], yerr=np.nan_to_num(g["angle_se"]), fmt="o", color=color, capsize=3)
        if g["paper"]:
            a1.plot(k, g["paper"]["angle_deg"], "k*", ms=9)
        a2.errorbar(k, g["p0_over_max_fit"], yerr=np.nan_to_num(g["p0_over_max_fit_se"]), fmt="o", color=color, capsize=3)
    a0.set_xlabel("x / R"); a0.set_ylabel(r"p / (g $\rho_{bulk}$ h)"); a0.set_xlim(0, 1.2)
    a0.set_ylim(bottom=min(0.0, a0.get_ylim()[0]))
    a0.legend(fontsize=7)
    a0.set_title("base pressure: dots the runs' bins, lines the mean even-quartic fit", fontsize=9)
    a1.set_ylabel("angle of repose [deg]  (* = paper)")
    a1.set_title("angle of repose (mean +- s.e. over seeds)", fontsize=9)
    a2.set_ylabel("p(0) / max (fit)"); a2.axhline(1.0, color="0.7", lw=0.5)
    a2.set_title("dip: p(0)/max < 1 (mean +- s.e. over seeds)", fontsize=9)
    for ax in (a1, a2):
        ax.set_xticks(ticks)
        ax.set_xticklabels([g["label"] for g in groups], rotation=30, ha="right", fontsize=7)
    fig.tight_layout()
    _save(fig, path, 130)
    plt.close(fig)
    return path


def _profile_band(ax, g, color, label: str, seeds: int, confidence95: bool = False):
    """One ensemble profile (rows of ensemble.csv) as its mean line and a band of +- its standard
    error, or with ``confidence95`` its two-sided 95 % confidence band (Student's t for each
    point's seeds)."""
    x, y, se = g["x_over_R"].to_numpy(), g["p_norm_mean"].to_numpy(), np.nan_to_num(g["p_norm_se"].to_numpy())
    if confidence95:
        se = se * np.array([t_quantile(0.975, int(n) - 1) if n > 1 else 0.0 for n in g["seeds"]])
    text = textwrap.fill(f"{label} ({seeds} seed{'s' if seeds > 1 else ''})", 52, subsequent_indent="  ")
    ax.plot(x, y, "-", color=color, lw=1.5, label=text)  # a long label wrapped, to stay inside the axes
    ax.fill_between(x, y - se, y + se, color=color, alpha=0.25, lw=0)


def _profile_axes(ax, legend_size: int):
    ax.set_xlabel("x / R")
    ax.set_xlim(0.0, 1.2)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=legend_size, loc="lower left")


def plot_ensemble(ensemble, path: Path, title: str = "") -> Path:
    """Base-pressure profiles averaged over seeds, one band (the mean's 95 % confidence band) per
    configuration, against x/R: the paper's Fig. 6 (wedge sequence) and Fig. 7 (layered) side by
    side, one panel per protocol when ``ensemble`` (``postprocess.study.ensemble_profiles``) has
    a protocol column."""
    order = {"wedge": 0, "layered": 1}
    panels = (sorted(dict.fromkeys(ensemble["protocol"]), key=lambda p: order.get(p, 2))
              if "protocol" in ensemble else [None])
    fig, axes = plt.subplots(1, len(panels), figsize=(5.2 * len(panels) + 1.0, 4.4), sharey=True, squeeze=False)
    colors = {label: f"C{k % 10}" for k, label in enumerate(dict.fromkeys(ensemble["configuration"]))}
    figure_of = {"wedge": "wedge sequence (the paper's Fig. 6)", "layered": "layered sequence (Fig. 7)"}
    for ax, protocol in zip(axes[0], panels):
        part = ensemble if protocol is None else ensemble[ensemble["protocol"] == protocol]
        for label, g in part.groupby("configuration", sort=False):
            _profile_band(ax, g, colors[label], label, int(g["seeds"].max()), confidence95=True)
        _profile_axes(ax, legend_size=7)
        ax.text(0.98, 0.98, "bands: 95 % confidence of the mean", transform=ax.transAxes, ha="right", va="top",
                fontsize=7, color="0.3")
        if protocol is not None:
            ax.set_title(figure_of.get(protocol, protocol), fontsize=10)
    axes[0][0].set_ylabel(r"p / (g $\rho_{bulk}$ h)")
    top = (ensemble["p_norm_mean"] + 4.0 * ensemble["p_norm_se"].fillna(0.0)).max()
    axes[0][0].set_ylim(0.0, 1.08 * top)
    return _finish(fig, path, title, dpi=130)


def plot_engine_contrast(contrast, ensemble, path: Path, title: str = "") -> Path:
    """The same heap kinds in two or more engines (``postprocess.engine_contrast``): one panel
    per kind, each engine's base-pressure profile averaged over its seeds (a band of mean +-
    standard error; ``ensemble`` holds the studies' ensemble.csv rows)."""
    kinds = contrast.kinds
    fig, axes = plt.subplots(1, len(kinds), figsize=(4.6 * len(kinds) + 0.8, 4.2), sharey=True, squeeze=False)
    colors = {e: f"C{k}" for k, e in enumerate(dict.fromkeys(contrast.table["engine"]))}
    for ax, kind in zip(axes[0], kinds):
        for r in contrast.table[contrast.table["kind"] == kind].itertuples():
            _profile_band(ax, ensemble[ensemble["configuration"] == r.configuration], colors[r.engine], r.engine, r.runs)
        ax.set_title(kind, fontsize=10)
        _profile_axes(ax, legend_size=8)
    axes[0][0].set_ylabel(r"p / (g $\rho_{bulk}$ h)")
    axes[0][0].set_ylim(0.0, None)
    return _finish(fig, path, title, dpi=130)


def plot_growth(growth, path: Path, title: str = "") -> Path:
    """How the heaps grew (``postprocess.growth``; growth: a DataFrame of configuration, seed,
    time_s, height_m, radius_m, mean_deg, and p0_over_max_fit where the snapshots held base forces): the
    heap's height, its foot radius, its mean flank angle and (where known) its dip against
    time, the mean over seeds per configuration."""
    labels = list(dict.fromkeys(growth["configuration"]))
    panels = [("height_m", "height h [m]", "height"),
              ("radius_m", "foot radius R [m]", "foot radius (flank fits, 0.2-0.8 h)"),
              ("mean_deg", "mean flank angle [deg]", "angle of repose (nothing drawn: no two flanks yet)")]
    if "p0_over_max_fit" in growth and growth["p0_over_max_fit"].notna().any():
        panels.append(("p0_over_max_fit", "p(0)/max (fit), one step's base forces", "p(0)/max (1: no dip; dashed: release ends)"))
    cols = [c for c, _, _ in panels]
    fig, axes = plt.subplots(1, len(panels), figsize=(5.0 * len(panels), 4.4 + 0.25 * ((len(labels) + 3) // 4)))
    cmap = plt.get_cmap("tab20")
    for k, label in enumerate(labels):
        g = growth[growth["configuration"] == label]
        # the seeds' snapshots fall at slightly different times (the protocols' safe points): each
        # is averaged at the nearest multiple of the configuration's snapshot interval
        step = float(g.groupby("run")["time_s"].diff().median())
        t = (g["time_s"] / step).round() * step if step > 0 else g["time_s"]
        mean = g.groupby(t.rename("t"), sort=True)[cols].mean()
        seeds = g["seed"].nunique()
        for ax, col in zip(axes, cols):
            ax.plot(mean.index, mean[col], "-", color=cmap(k % 20), lw=1.2,
                    label=f"{label} ({seeds} seed{'s' if seeds > 1 else ''})")
        if "p0_over_max_fit" in cols and "release_end_s" in g:
            axes[-1].axvline(float(g["release_end_s"].mean()), color=cmap(k % 20), ls="--", lw=0.8)
    for ax, (_, name, head) in zip(axes, panels):
        ax.set_xlabel("time [s]")
        ax.set_ylabel(name)
        ax.set_title(head, fontsize=10)
        ax.grid(True, alpha=0.3)
    handles, names = axes[0].get_legend_handles_labels()
    fig.legend(handles, names, fontsize=7, loc="lower center", ncol=4, frameon=False)
    return _finish(fig, path, title, dpi=120, rect=(0, 0.04 + 0.035 * ((len(labels) + 3) // 4), 1, 1))


def plot_phase(per_run, path: Path, parameters: dict, title: str = "") -> Path:
    """The one-at-a-time sweep (issue 21): for each parameter that the runs vary, S_0.2 and the
    dip p(0)/max (fit) against it, mean and standard error over seeds; every panel holds the
    configurations that differ from the reference (the most common value of every parameter)
    in that parameter alone, and the reference. ``parameters``: column -> axis name."""
    ref = {c: per_run[c].mode(dropna=False).iloc[0] for c in (*parameters, "spec") if c in per_run}

    def differs(row, c):
        v = row[c]
        return not (_isna(v) and _isna(ref.get(c))) and v != ref.get(c)

    panels = []
    for c in parameters:
        if c not in ref or per_run[c].nunique(dropna=False) < 2:
            continue
        only = per_run[[differs(r, c) and not any(differs(r, o) for o in ref if o != c)
                        or not any(differs(r, o) for o in ref) for _, r in per_run.iterrows()]]
        if only[c].nunique(dropna=False) >= 2:
            panels.append((c, only))
    if not panels:
        raise ValueError("no parameter varies alone among these runs")
    fig, axes = plt.subplots(2, len(panels), figsize=(2.6 * len(panels) + 0.8, 6.0), squeeze=False)
    for k, (c, part) in enumerate(panels):
        for row, (col, name, self_similar) in enumerate((("S_0.2", "S_0.2", np.sqrt(0.2)),
                                                         ("p0_over_max_fit", "p(0)/max (fit)", 1.0))):
            ax = axes[row][k]
            # the base without a friction of its own has the particles' mu
            at = part[c].fillna(part["mu"]) if c == "mu_base" else part[c]
            g = part.groupby(at)[col]
            x, y = np.array(g.mean().index, float), g.mean().to_numpy()
            se = (g.std(ddof=1) / np.sqrt(g.count())).fillna(0.0).to_numpy()
            ax.errorbar(x, y, yerr=se, fmt="o-", ms=4, lw=1, capsize=2)
            ax.axhline(self_similar, color="0.5", ls="--", lw=0.8)
            if c == "Y_N_m":
                ax.set_xscale("log")
            ax.set_xlabel(parameters[c])
            ax.grid(True, alpha=0.3)
            if k == 0:
                ax.set_ylabel(name + ("  (dashed: self-similar 0.45)" if row == 0 else "  (dashed: no dip)"),
                              fontsize=8)
    return _finish(fig, path, title, dpi=120)


def _save(fig, path: Path, dpi: int):
    """The figure to path whole or not at all (heapcore.atomic): a full disk leaves the old one."""
    with replacing(path) as tmp:
        fig.savefig(tmp, dpi=dpi)


def _isna(v) -> bool:
    return v is None or (isinstance(v, float) and np.isnan(v))


def _finish(fig, path: Path, title: str = "", dpi: int = 120, rect=(0, 0, 1, 1)) -> Path:
    """The suptitle (when given), the layout, the file; the figure closed."""
    if title:
        fig.suptitle(title, fontsize=10)
    fig.tight_layout(rect=rect)
    _save(fig, path, dpi)
    plt.close(fig)
    return path


def plot_stress(state, path: Path, label: str = "") -> Path:
    """A heap's inner state (postprocess/inside.py): sigma_yy / (rho_bulk g h) inside the heap
    with the major principal direction as short bars; below, the fabric roses of contact normals
    in the centre and on the flanks, and the major direction's outward tilt along rows at a few
    heights (positive: leaning away from the centre line on its way down, as under an arch)."""
    cg, surface, run = state.stress, state.surface, state.run
    inside = state.inside
    field = np.where(inside, cg.sigma[..., 1, 1] / state.norm, np.nan)
    span_x = min(cg.x[-1] - cg.x[0], 2.3 * state.repose.radius + 2 * cg.cutoff)
    span_y = min(cg.y[-1], 1.15 * surface.height + cg.cutoff)
    width = 10.0
    map_h = max(1.5, 0.9 * width * span_y / span_x)
    fig = plt.figure(figsize=(width, map_h + 3.6))
    gs = fig.add_gridspec(2, 4, height_ratios=[map_h, 3.0])
    ax = fig.add_subplot(gs[0, :])
    h = cg.spacing
    im = ax.imshow(field, origin="lower", extent=(cg.x[0] - h / 2, cg.x[-1] + h / 2, -h / 2, cg.y[-1] + h / 2),
                   cmap="magma_r", vmin=0.0, vmax=np.nanmax(field) if np.isfinite(field).any() else 1.0,
                   interpolation="nearest")
    fig.colorbar(im, ax=ax, fraction=0.03, pad=0.01).set_label(r"$\sigma_{yy}$ / ($\rho_{bulk}$ g h)")
    step = max(1, int(round(cg.cutoff / h)))  # one bar a cutoff apart
    J, I = np.meshgrid(np.arange(0, len(cg.y), step), np.arange(0, len(cg.x), step), indexing="ij")
    keep = inside[J, I]
    tilt = cg.major_tilt[J, I][keep]
    half = 0.4 * cg.cutoff
    xc, yc = cg.x[I][keep], cg.y[J][keep]
    from matplotlib.collections import LineCollection
    dx, dy = half * np.sin(tilt), -half * np.cos(tilt)
    ax.add_collection(LineCollection(np.stack([np.column_stack([xc - dx, yc - dy]),
                                               np.column_stack([xc + dx, yc + dy])], axis=1),
                                     colors="tab:cyan", linewidths=1.0))
    ax.axvline(surface.centre, color="0.5", lw=0.6, ls=":")
    ax.axhline(0, color="k", lw=1.0)
    ax.set_aspect("equal")
    reach = 1.15 * state.repose.radius + cg.cutoff  # the heap, not the strays rolled off it
    ax.set_xlim(max(cg.x[0], surface.centre - reach), min(cg.x[-1], surface.centre + reach))
    ax.set_ylim(-h / 2, min(cg.y[-1], 1.15 * surface.height + cg.cutoff))
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    meta = run.meta
    label = label or f"{meta['engine']} {meta['protocol']} {meta['particles'].get('spec', '')}"
    if meta["particles"].get("seed") is not None:
        label += f", seed {meta['particles']['seed']}"
    syy = r"$\sigma_{yy}$"
    ax.set_title(f"{label}: coarse-grained {syy} (Lucy kernel, cutoff {cg.cutoff * 1e3:.1f} mm) "
                 f"and major principal directions", fontsize=9)
    names = ("left flank", "centre", "right flank")
    for k, name in enumerate(names):
        axr = fig.add_subplot(gs[1, k], projection="polar")
        if state.fabric is None:
            axr.set_title(f"{name}: no contacts.csv", fontsize=8)
            continue
        r = state.fabric.regions[name]
        angles = np.r_[r["angles"], r["angles"] + np.pi]
        hist, edges = np.histogram(angles, bins=36, range=(0.0, 2 * np.pi))
        axr.bar(0.5 * (edges[:-1] + edges[1:]), hist / max(1, hist.max()), width=edges[1] - edges[0],
                color="tab:blue", alpha=0.7)
        axr.set_yticklabels([])
        axr.set_xticks(np.radians([0, 90, 180, 270]))
        axr.tick_params(labelsize=7)
        axr.set_title(f"{name}: {r['n_contacts']} contacts\na = {r['anisotropy_count']:.2f}, "
                      f"tilt {np.degrees(r['tilt_count']):+.0f} deg", fontsize=8)
    axl = fig.add_subplot(gs[1, 3])
    for frac, line in state.lines().items():
        order = np.argsort(line["s"])
        axl.plot(line["s"][order], np.degrees(line["outward"][order]), ".-", ms=3, lw=0.8, label=f"y = {frac:.1f} h")
    axl.axhline(0, color="0.6", lw=0.6)
    axl.set_xlabel("(x - x_c) / R")
    axl.set_ylabel("outward tilt of the major direction [deg]", fontsize=8)
    axl.legend(fontsize=7)
    axl.tick_params(labelsize=7)
    return _finish(fig, path, dpi=130)


def plot_inside_ensemble(means: dict, path: Path, title: str = "") -> Path:
    """One row per configuration (label -> ``MeanInnerState``): the ensemble's mean
    sigma_yy / (rho_bulk g h) on the heap-scaled grid with the mean tensor's major directions as
    bars, and the outward tilt of that direction along rows at a few heights."""
    from matplotlib.collections import LineCollection
    n = len(means)
    fig, axes = plt.subplots(n, 2, figsize=(11.0, 2.9 * n), squeeze=False,
                             gridspec_kw={"width_ratios": [2.6, 1.0]})
    vmax = max(float(np.nanmax(m.sigma_norm[..., 1, 1])) for m in means.values())
    for row, (label, m) in enumerate(means.items()):
        ax, axl = axes[row]
        ds, df = m.s[1] - m.s[0], m.f[1] - m.f[0]
        im = ax.imshow(m.sigma_norm[..., 1, 1], origin="lower", cmap="magma_r", vmin=0.0, vmax=vmax,
                       extent=(m.s[0] - ds / 2, m.s[-1] + ds / 2, m.f[0] - df / 2, m.f[-1] + df / 2),
                       aspect="auto", interpolation="nearest")
        S, F = np.meshgrid(m.s, m.f)
        keep = np.isfinite(m.major_tilt) & (np.arange(len(m.s))[None, :] % 2 == 0)
        t = m.major_tilt[keep]
        # bars drawn in the (s, f) axes: a length of 0.8 of a node in each axis's own units
        dx, dy = 0.8 * ds * np.sin(t), -0.8 * df * np.cos(t)
        xs, ys = S[keep], F[keep]
        ax.add_collection(LineCollection(np.stack([np.column_stack([xs - dx, ys - dy]),
                                                   np.column_stack([xs + dx, ys + dy])], axis=1),
                                         colors="tab:cyan", linewidths=1.0))
        ax.set_title(textwrap.fill(f"{label} ({m.n_runs} heaps): mean {r'sigma_yy'} / (rho g h), "
                                   f"major directions", 90), fontsize=8)
        ax.set_xlabel("(x - x_c) / R", fontsize=8)
        ax.set_ylabel("y / h", fontsize=8)
        fig.colorbar(im, ax=ax, fraction=0.025, pad=0.01)
        for j in (m.f.searchsorted(0.2), m.f.searchsorted(0.4), m.f.searchsorted(0.6)):
            if j < len(m.f):
                axl.plot(m.s, np.degrees(m.outward_tilt[j]), ".-", ms=3, lw=0.8, label=f"y = {m.f[j]:.1f} h")
        axl.axhline(0, color="0.6", lw=0.6)
        axl.set_xlabel("(x - x_c) / R", fontsize=8)
        axl.set_ylabel("outward tilt [deg]", fontsize=8)
        axl.legend(fontsize=7)
        axl.tick_params(labelsize=7)
        ax.tick_params(labelsize=7)
    return _finish(fig, path, title, dpi=120)
