"""A heap's inner state, measured and written (``heapdip-post stress RUN``; issue 34): the
coarse-grained stress field (stress.py), the contact fabric by region (fabric.py), the major
principal direction along horizontal lines, and their files.

Files, in the run directory (or ``--out``), replaced on every run of the command:
- ``stress.csv``: one row per grid node: x, y (m), density (kg/m^2), sxx, sxy, syx, syy,
  pressure, shear (N/m, compression positive), stress_ratio, major_tilt_deg, inside (1 where the
  coarse-grained density is at least half the heap's bulk density);
- ``stress_lines.csv``: the nodes of a few heights (fractions of h) inside the heap: height_frac,
  x, s = (x - x_c) / R, major_tilt_deg, outward_tilt_deg (the tilt with the sign that makes a lean
  away from the centre line positive: an arch's signature above the centre), stress_ratio,
  syy_norm = sigma_yy / (rho_bulk g h);
- ``fabric.csv``: one row per region: its bounds, n_contacts, the anisotropies and tilts
  (deg) by count and by force;
- ``stress.json``: the kernel, the grid, the heap's x_c, R, h and rho_bulk, and the checks: the
  base line's integral over the weight, the momentum residual's rms inside (over rho_bulk g);
- ``vtk/stress.vtu`` (the field as point data on the grid's quads, for ParaView), and, from
  ``plot``, ``stress.png``.
"""
from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from heapcore.atomic import replacing, write_text
from heapcore.contract import Run
from postprocess.fabric import ContactFabric, anisotropy_and_tilt
from postprocess.repose import AngleOfRepose
from postprocess.stress import CoarseGrainedStress, major_tilt
from postprocess.surface import HeapSurface

LINE_HEIGHTS = (0.2, 0.4, 0.6)  # fractions of the heap's height h
INSIDE_DENSITY = 0.5  # a node is inside the heap where its density is this share of rho_bulk or more


@dataclass
class InnerState:
    run: Run
    stress: CoarseGrainedStress
    fabric: ContactFabric | None
    surface: HeapSurface
    repose: AngleOfRepose

    @property
    def norm(self) -> float:
        """rho_bulk g h, N/m: the scale of the figures."""
        return self.surface.bulk_density * self.run.g * self.surface.height

    @property
    def inside(self) -> np.ndarray:
        return self.stress.density >= INSIDE_DENSITY * self.surface.bulk_density

    def lines(self) -> dict:
        """height fraction -> dict of (k,) arrays along that row inside the heap: x, s, tilt,
        outward (rad), stress_ratio, syy_norm."""
        cg, out = self.stress, {}
        for frac in LINE_HEIGHTS:
            j = cg.row(frac * self.surface.height)
            on = self.inside[j]
            x = cg.x[on]
            tilt = cg.major_tilt[j, on]
            out[frac] = {"x": x, "s": (x - self.surface.centre) / self.repose.radius, "tilt": tilt,
                         "outward": tilt * np.sign(x - self.surface.centre),
                         "stress_ratio": cg.stress_ratio[j, on], "syy_norm": cg.sigma[j, on, 1, 1] / self.norm}
        return out

    def checks(self) -> dict:
        cg = self.stress
        base = float(np.sum(cg.base_line()[1]) * cg.spacing)
        res = cg.momentum_residual()
        deep = self.inside & (cg.y[:, None] > cg.cutoff + 2.0 * float(np.sqrt(np.max(self.run.particles["area"]))))
        rms = float(np.sqrt(np.nanmean(np.sum(res[deep] ** 2, axis=-1)))) if deep.any() else float("nan")
        return {"base_line_over_weight": base / cg.weight,
                "momentum_residual_rms_over_rho_g": rms / (self.surface.bulk_density * self.run.g),
                "momentum_nodes": int(deep.sum()),
                "note": "the residual is a finite-difference estimate: it falls as (spacing / cutoff)^2"}


def measure_inside(run: Run, cutoff: float | None = None, spacing: float | None = None) -> InnerState:
    surface = HeapSurface().compute(run)
    repose = AngleOfRepose().compute(run, surface)
    stress = CoarseGrainedStress(cutoff, spacing).compute(run)
    fabric = ContactFabric().compute(run, surface, repose) if run.contacts is not None else None
    return InnerState(run, stress, fabric, surface, repose)


def _csv(path: Path, header: list[str], columns: list[np.ndarray]):
    rows = np.column_stack([np.asarray(c, dtype=float) for c in columns]) if columns[0].size else np.zeros((0, len(header)))
    with replacing(path) as tmp, open(tmp, "w") as f:
        f.write(",".join(header) + "\n")
        for r in rows:
            f.write(",".join(repr(float(v)) if np.isfinite(v) else "" for v in r) + "\n")
    return path


def write_inside(state: InnerState, out) -> list[Path]:
    """stress.csv, stress_lines.csv, fabric.csv, stress.json and vtk/stress.vtu into ``out``."""
    from postprocess.vtk_export import stress_mesh
    import meshio
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    cg = state.stress
    X, Y = np.meshgrid(cg.x, cg.y)
    s = cg.sigma
    written = [_csv(out / "stress.csv",
                    ["x", "y", "density", "sxx", "sxy", "syx", "syy", "pressure", "shear", "stress_ratio",
                     "major_tilt_deg", "inside"],
                    [a.ravel() for a in (X, Y, cg.density, s[..., 0, 0], s[..., 0, 1], s[..., 1, 0], s[..., 1, 1],
                                         cg.pressure, cg.shear, cg.stress_ratio, np.degrees(cg.major_tilt),
                                         state.inside.astype(float))])]
    lines = state.lines()
    cols = [np.concatenate([np.full(len(v["x"]), k) for k, v in lines.items()])]
    for key, deg in (("x", False), ("s", False), ("tilt", True), ("outward", True), ("stress_ratio", False),
                     ("syy_norm", False)):
        v = np.concatenate([line[key] for line in lines.values()])
        cols.append(np.degrees(v) if deg else v)
    written.append(_csv(out / "stress_lines.csv", ["height_frac", "x", "s", "major_tilt_deg", "outward_tilt_deg",
                                                   "stress_ratio", "syy_norm"], cols))
    with replacing(out / "fabric.csv") as tmp, open(tmp, "w") as f:
        f.write("region,s_lo,s_hi,height_frac_lo,height_frac_hi,n_contacts,anisotropy_count,tilt_count_deg,"
                "anisotropy_force,tilt_force_deg\n")
        if state.fabric is not None:
            for name, r in state.fabric.regions.items():
                b = state.fabric.region_bounds[name]
                f.write(f"{name},{b[0]},{b[1]},{b[2]},{b[3]},{r['n_contacts']},{r['anisotropy_count']!r},"
                        f"{float(np.degrees(r['tilt_count']))!r},{r['anisotropy_force']!r},{float(np.degrees(r['tilt_force']))!r}\n")
    written.append(out / "fabric.csv")
    meta = {"kernel": "Lucy", "cutoff_m": cg.cutoff, "spacing_m": cg.spacing, "boundary": cg.boundary,
            "grid": [len(cg.x), len(cg.y)], "kinetic_part": cg.kinetic, "centre_x_m": state.surface.centre,
            "radius_m": state.repose.radius, "height_m": state.surface.height,
            "bulk_density_kg_m2": state.surface.bulk_density, "weight_N": cg.weight,
            "fabric": state.fabric is not None, "checks": state.checks()}
    write_text(out / "stress.json", json.dumps(meta, indent=1) + "\n")
    written.append(out / "stress.json")
    (out / "vtk").mkdir(exist_ok=True)
    with replacing(out / "vtk" / "stress.vtu") as tmp:
        meshio.write(tmp, stress_mesh(cg, state.inside))
    written.append(out / "vtk" / "stress.vtu")
    return written


S_GRID = np.round(np.arange(-1.2, 1.2001, 0.05), 10)  # (x - x_c) / R
F_GRID = np.round(np.arange(0.0, 1.0001, 0.05), 10)  # y / h


def _bilinear(x: np.ndarray, y: np.ndarray, field: np.ndarray, xq: np.ndarray, yq: np.ndarray) -> np.ndarray:
    """field (ny, nx, ...) on the regular nodes x (nx,), y (ny,) at the points (xq, yq) (same
    shape); NaN outside the grid."""
    fx = (xq - x[0]) / (x[1] - x[0])
    fy = (yq - y[0]) / (y[1] - y[0])
    out = (fx < 0) | (fy < 0) | (fx > len(x) - 1) | (fy > len(y) - 1)
    i = np.clip(np.floor(fx).astype(int), 0, len(x) - 2)
    j = np.clip(np.floor(fy).astype(int), 0, len(y) - 2)
    tx, ty = np.clip(fx - i, 0, 1), np.clip(fy - j, 0, 1)
    extra = (Ellipsis,) + (None,) * (field.ndim - 2)
    v = ((1 - ty)[extra] * ((1 - tx)[extra] * field[j, i] + tx[extra] * field[j, i + 1])
         + ty[extra] * ((1 - tx)[extra] * field[j + 1, i] + tx[extra] * field[j + 1, i + 1]))
    return np.where(out[extra], np.nan, v)


# where the outward tilt of the major direction is read (|s| bands, rows y/h): next to the centre
# line, where the fixed-principal-axes picture of an arch (Wittmer, Claudin, Cates and Bouchaud,
# Nature 382, 1996) puts a finite lean at once, against an elastic-like lean that grows from zero
# with the distance from the centre line; and beside it, on the way to the flanks
TILT_BANDS = {"next to the centre": (0.05, 0.2), "beside it": (0.2, 0.5)}
TILT_ROWS = (0.2, 0.6)


class MeanInnerState:
    """The inner states of an ensemble of one configuration, each on the grid scaled by its own
    heap, s = (x - x_c) / R and f = y / h, and averaged: the stress tensor over rho_bulk g h
    (averaged as a tensor; its principal directions follow from the mean), and the fabric of
    each region (the anisotropy and tilt of the mean tensor, their standard errors from the
    heaps' own).

    After ``compute(states)``: ``s``, ``f`` the grids; ``sigma_norm`` (nf, ns, 2, 2), NaN where
    fewer than half the heaps have the node inside; ``n_inside`` (nf, ns); ``major_tilt``,
    ``outward_tilt`` (rad), ``stress_ratio``; ``band_tilts``: band of ``TILT_BANDS`` -> each heap's
    mean outward tilt there (rad; ``band_tilt`` gives their mean and standard error); ``fabric``: region -> dict of mean and se of
    ``anisotropy_count``, ``tilt_count``, ``anisotropy_force``, ``tilt_force``; ``n_runs``.
    """

    def __init__(self, s_grid: np.ndarray = S_GRID, f_grid: np.ndarray = F_GRID):
        self.s, self.f = np.asarray(s_grid, float), np.asarray(f_grid, float)

    def compute(self, states: list[InnerState]) -> "MeanInnerState":
        S, F = np.meshgrid(self.s, self.f)
        total = np.zeros(S.shape + (2, 2))
        count = np.zeros(S.shape)
        self.band_tilts = {band: [] for band in TILT_BANDS}
        for st in states:
            xq = st.surface.centre + S * st.repose.radius
            yq = F * st.surface.height
            sig = _bilinear(st.stress.x, st.stress.y, st.stress.sigma / st.norm, xq, yq)
            ins = _bilinear(st.stress.x, st.stress.y, st.inside.astype(float), xq, yq) >= 0.5
            total += np.where(ins[..., None, None], np.nan_to_num(sig), 0.0)
            count += ins
            outward = major_tilt(np.where(ins[..., None, None], sig, np.nan)) * np.sign(S)
            for band, (s_lo, s_hi) in TILT_BANDS.items():
                on = (np.abs(S) >= s_lo) & (np.abs(S) <= s_hi) & (F >= TILT_ROWS[0]) & (F <= TILT_ROWS[1])
                self.band_tilts[band].append(float(np.nanmean(outward[on])))
        self.n_runs = len(states)
        self.n_inside = count
        enough = count >= max(1, 0.5 * len(states))
        with np.errstate(invalid="ignore", divide="ignore"):
            self.sigma_norm = np.where(enough[..., None, None], total / count[..., None, None], np.nan)
        sxx, syy = self.sigma_norm[..., 0, 0], self.sigma_norm[..., 1, 1]
        sxy = 0.5 * (self.sigma_norm[..., 0, 1] + self.sigma_norm[..., 1, 0])
        self.major_tilt = major_tilt(self.sigma_norm)
        self.outward_tilt = self.major_tilt * np.sign(S)
        with np.errstate(invalid="ignore", divide="ignore"):
            self.stress_ratio = np.hypot(0.5 * (sxx - syy), sxy) / (0.5 * (sxx + syy))
        self.fabric = {}
        with_fabric = [st.fabric for st in states if st.fabric is not None]
        for name in (with_fabric[0].regions if with_fabric else {}):
            row = {"n_runs": len(with_fabric)}
            for weight in ("count", "force"):
                tensors = np.array([fb.regions[name][f"by_{weight}"] for fb in with_fabric])
                a_mean, tilt_mean = anisotropy_and_tilt(np.nanmean(tensors, axis=0))  # of the mean tensor
                a = np.array([fb.regions[name][f"anisotropy_{weight}"] for fb in with_fabric])
                # each heap's tilt as a difference from the mean's, wrapped into [-pi/2, pi/2)
                d = (np.array([fb.regions[name][f"tilt_{weight}"] for fb in with_fabric]) - tilt_mean
                     + 0.5 * np.pi) % np.pi - 0.5 * np.pi
                k = len(with_fabric)
                row[f"anisotropy_{weight}"], row[f"tilt_{weight}"] = a_mean, tilt_mean
                row[f"anisotropy_{weight}_se"] = float(np.std(a, ddof=1) / np.sqrt(k)) if k > 1 else float("nan")
                row[f"tilt_{weight}_se"] = float(np.std(d, ddof=1) / np.sqrt(k)) if k > 1 else float("nan")
            self.fabric[name] = row
        return self

    def band_tilt(self, band: str) -> tuple[float, float]:
        """(mean, standard error) over the heaps of each heap's mean outward tilt (rad) in one
        of ``TILT_BANDS``, at TILT_ROWS[0] <= y/h <= TILT_ROWS[1]."""
        v = np.array(self.band_tilts[band])
        return float(np.mean(v)), float(np.std(v, ddof=1) / np.sqrt(len(v))) if len(v) > 1 else float("nan")


def inside_table(means: dict) -> str:
    """Markdown: per configuration, the heaps, the outward tilt of the major direction next to
    the centre line and beside it (mean +- standard error over the heaps, ``TILT_BANDS``), and
    the fabric (count-weighted) of the centre and the flanks: anisotropy and tilt."""
    bands = list(TILT_BANDS)
    head = " | ".join(f"outward tilt, {b} ({TILT_BANDS[b][0]:g} <= abs(s) <= {TILT_BANDS[b][1]:g}) [deg]"
                      for b in bands)
    lines = [f"| configuration | heaps | {head} | centre: a | centre: tilt [deg] | flanks: a "
             f"| flanks: outward tilt [deg] |", "|---|---|" + "---|" * len(bands) + "---|---|---|---|"]
    for label, m in means.items():
        tilts = " | ".join("%+.1f +- %.1f" % tuple(np.degrees(m.band_tilt(b))) for b in bands)
        fc, fl, fr = (m.fabric.get(k) for k in ("centre", "left flank", "right flank"))
        if fc:
            flank_a = 0.5 * (fl["anisotropy_count"] + fr["anisotropy_count"])
            flank_t = np.degrees(0.5 * (fr["tilt_count"] - fl["tilt_count"]))
            fab = (f"{fc['anisotropy_count']:.2f} +- {fc['anisotropy_count_se']:.2f} | "
                   f"{np.degrees(fc['tilt_count']):+.0f} +- {np.degrees(fc['tilt_count_se']):.0f} | "
                   f"{flank_a:.2f} | {flank_t:+.0f}")
        else:
            fab = "- | - | - | -"
        lines.append(f"| {label} | {m.n_runs} | {tilts} | {fab} |")
    return "\n".join(lines)


def write_inside_ensemble(means: dict, out) -> list[Path]:
    """inside_mean.csv (label, s, f, n_inside, the mean tensor over rho g h, its tilt and outward
    tilt in deg, stress ratio, to 6 digits; the nodes inside at least one heap),
    inside_fabric.csv and inside.md into ``out``."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    with replacing(out / "inside_mean.csv") as tmp, open(tmp, "w") as f:
        f.write("configuration,s,f,n_inside,sxx_norm,sxy_norm,syx_norm,syy_norm,major_tilt_deg,outward_tilt_deg,"
                "stress_ratio\n")
        for label, m in means.items():
            S, F = np.meshgrid(m.s, m.f)
            for j, i in np.ndindex(S.shape):
                if m.n_inside[j, i] == 0:  # outside every heap of the ensemble
                    continue
                sig = m.sigma_norm[j, i]
                vals = [sig[0, 0], sig[0, 1], sig[1, 0], sig[1, 1], np.degrees(m.major_tilt[j, i]),
                        np.degrees(m.outward_tilt[j, i]), m.stress_ratio[j, i]]
                f.write(f'"{label}",{S[j, i]:.4g},{F[j, i]:.4g},{int(m.n_inside[j, i])},'
                        + ",".join(f"{v:.6g}" if np.isfinite(v) else "" for v in vals) + "\n")
    with replacing(out / "inside_fabric.csv") as tmp, open(tmp, "w") as f:
        f.write("configuration,region,n_runs,anisotropy_count,anisotropy_count_se,tilt_count_deg,tilt_count_se_deg,"
                "anisotropy_force,anisotropy_force_se,tilt_force_deg,tilt_force_se_deg\n")
        for label, m in means.items():
            for region, r in m.fabric.items():
                f.write(f'"{label}",{region},{r["n_runs"]},{r["anisotropy_count"]!r},{r["anisotropy_count_se"]!r},'
                        f'{float(np.degrees(r["tilt_count"]))!r},{float(np.degrees(r["tilt_count_se"]))!r},'
                        f'{r["anisotropy_force"]!r},{r["anisotropy_force_se"]!r},'
                        f'{float(np.degrees(r["tilt_force"]))!r},{float(np.degrees(r["tilt_force_se"]))!r}\n')
    write_text(out / "inside.md", inside_table(means) + "\n")
    return [out / "inside_mean.csv", out / "inside_fabric.csv", out / "inside.md"]
