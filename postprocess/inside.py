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

from heapcore.contract import Run
from postprocess.fabric import ContactFabric
from postprocess.repose import AngleOfRepose
from postprocess.stress import CoarseGrainedStress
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
    with open(path, "w") as f:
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
    with open(out / "fabric.csv", "w") as f:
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
    (out / "stress.json").write_text(json.dumps(meta, indent=1) + "\n")
    written.append(out / "stress.json")
    (out / "vtk").mkdir(exist_ok=True)
    meshio.write(out / "vtk" / "stress.vtu", stress_mesh(cg, state.inside))
    written.append(out / "vtk" / "stress.vtu")
    return written
