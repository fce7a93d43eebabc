"""Do a heap's height, angle and particle count fit one triangle?
(docs/investigations/paper-study.md, "Discussion")

A heap of height h whose flanks stand at theta would, as a triangle, have the cross section
h^2 / tan(theta) (m^2). Its particles cover A_p, the sum of their areas. The ratio

    fill = A_p / (h^2 / tan theta)

is then its solid fraction, about 0.8 for the heptagons here. A heap with a rounded or flat top
holds more particles than the triangle of its height and angle, and its fill comes out higher;
one with a sharp apex and long thin feet, lower. The paper gives h, theta and the number of
particles of each heap (its Tables 3 and 4) but not their shapes, so the fill is the one check
of its numbers against one another: with the particles' mean area (the same generator, the
same size ranges), its heaps' fills can be set beside those of refsolver's heaps, and what the
paper's count implies at refsolver's fill can be set beside what the paper reports.
"""
from __future__ import annotations

import math

import numpy as np
import pandas as pd

from postprocess.reference import paper_heap


def triangle_fill(particle_area: float, height: float, angle_deg: float) -> float:
    """A_p / (h^2 / tan theta): particle area (m^2) over the triangle of that height (m) and
    flank angle (deg)."""
    return particle_area * math.tan(math.radians(angle_deg)) / height ** 2


def heptagon_area(spec: str, n: int, seed: int) -> float:
    """The summed area (m^2) of the n heptagons of spec and seed, as refsolver and YADE build
    them (``heapcore.particles.generate``: the same particles for the same spec and seed)."""
    from heapcore.particles import generate
    return float(generate(spec, int(n), int(seed)).area.sum())


class TriangleCheck:
    """Per configuration of polygon heaps with a heap of the paper beside them (Tables 3, 4):
    the fill of the heaps here (mean and standard error over seeds, ddof 1), the fill of the
    paper's heap from its h, theta and count, and what the paper's count would give at the fill
    here: the height at the paper's angle and the angle at the paper's height.

    ``particle_area(spec, n, seed)`` gives the A_p (m^2) of a row without runs.csv's
    particle_area_m2 (a study written before it); default ``heptagon_area``.
    After ``compute(per_run)`` (a study's runs.csv): ``table``, one row per configuration.
    """

    def __init__(self, particle_area=heptagon_area):
        self.particle_area = particle_area

    @staticmethod
    def _known_area(row) -> bool:
        """Whether a heap's A_p can be had: runs.csv's particle_area_m2, or a spec of heapcore's
        generator to rebuild its particles from (a row of a study written before that column;
        spheres and other particles have specs it does not read)."""
        area = getattr(row, "particle_area_m2", math.nan)
        if area is not None and math.isfinite(float(area)):
            return True
        from heapcore.particles import ParticleSpec
        try:
            ParticleSpec.parse(row.spec)
        except ValueError:
            return False
        return True

    def _area(self, row) -> float:
        """A heap's A_p (m^2): what its run's particles.csv holds (runs.csv's particle_area_m2),
        or, for a row of a study written before that column, its heptagons rebuilt from spec
        and seed (the same particles: heapcore.particles.generate)."""
        area = getattr(row, "particle_area_m2", math.nan)
        if area is not None and math.isfinite(float(area)):
            return float(area)
        return self.particle_area(row.spec, row.n_particles, row.seed)

    def compute(self, per_run: pd.DataFrame) -> "TriangleCheck":
        rows = []
        for label, g in per_run.groupby("configuration", sort=False):
            first = g.iloc[0]
            paper = paper_heap(first["protocol"], first["spec"])
            if paper is None or not all(self._known_area(r) for r in g.itertuples()):
                continue
            area = np.array([self._area(r) for r in g.itertuples()])
            fill = np.array([triangle_fill(a, r.height_m, r.angle_deg) for a, r in zip(area, g.itertuples())])
            paper_area = float(np.mean(area / g["n_particles"].to_numpy())) * paper["n_particles"]
            f = float(fill.mean())
            rows.append({
                "configuration": label, "runs": len(g), "fill": f,
                "fill_se": float(fill.std(ddof=1) / np.sqrt(len(g))) if len(g) > 1 else np.nan,
                "paper_fill": triangle_fill(paper_area, paper["height_m"], paper["angle_deg"]),
                "paper_angle_deg": paper["angle_deg"], "paper_height_m": paper["height_m"],
                "height_at_paper_angle_m": math.sqrt(paper_area * math.tan(math.radians(paper["angle_deg"])) / f),
                "angle_at_paper_height_deg": math.degrees(math.atan(paper["height_m"] ** 2 * f / paper_area))})
        self.table = pd.DataFrame(rows, columns=COLUMNS)
        return self


COLUMNS = ["configuration", "runs", "fill", "fill_se", "paper_fill", "paper_angle_deg", "paper_height_m",
           "height_at_paper_angle_m", "angle_at_paper_height_deg"]


def format_triangle_table(table: pd.DataFrame) -> str:
    """Markdown table of ``TriangleCheck.table``."""
    head = ("| configuration | runs | fill here | paper's fill | paper: angle, height | "
            "paper's count at the fill here: height at its angle | angle at its height |")
    lines = [head, "|" + "---|" * (head.count("|") - 1)]
    for r in table.itertuples():
        fill = f"{r.fill:.3f}" if not np.isfinite(r.fill_se) else f"{r.fill:.3f} ± {r.fill_se:.3f}"
        lines.append(f"| {r.configuration} | {r.runs} | {fill} | {r.paper_fill:.3f} | "
                     f"{r.paper_angle_deg:g} deg, {r.paper_height_m:g} m | {r.height_at_paper_angle_m:.3f} m | "
                     f"{r.angle_at_paper_height_deg:.1f} deg |")
    return "\n".join(lines)
