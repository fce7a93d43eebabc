"""How a heap grew: its shape in every snapshot taken while it was built (issue 21).

A run written with ``--snapshot-every SECONDS`` holds the particles' positions at those times
(``snapshots/`` of the data contract). Each snapshot is measured as the final heap is, with the
same compute objects: the height h and centre from ``HeapSurface``, the two flank angles and the
foot radius R from ``AngleOfRepose``. A heap grows self-similarly when its angles stay put while
h and R grow together as sqrt(N); a carpet shows a foot that is wide from the start and angles
far below the final ones; a cap, angles that rise while the foot stays put.

A snapshot's heap is its particles that touch something (another particle or the base) and
move slower than ``max_speed`` (default 0.5 m/s): the falling stream and the bouncing particles
are not part of it yet. (The final heap is measured whole: it has come to rest.)

A snapshot too small to have two flanks (fewer than three surface columns on a side, or flanks
that do not slope down) gets NaN for the angles and the foot.

Where the snapshots hold the base's forces (refsolver 0.5 and later), each snapshot taken
after the release ended gets the dip too: p(0)/max from the bins and from the fit of
``BasePressureProfile`` on that one step's base forces (not averaged over a window, as the
final heap's are), with ``min_per_bin`` contacts per bin and half or fewer where the heap has
too few. It says how the dip changes while the heap settles. (Before the release ends the
stream's impacts are in the base's forces, and the first snapshots are no heap to bin.) The
other snapshots, and those without base forces, get NaN.
"""
from __future__ import annotations

import numpy as np

from heapcore.contract import Run, read_snapshots
from heapcore.errors import AnalysisError
from postprocess.pressure import BasePressureProfile
from postprocess.repose import AngleOfRepose
from postprocess.surface import HeapSurface
from postprocess.defaults import FLANK_WINDOW, MIN_PER_BIN

COLUMNS = ("time_s", "n_particles", "n_in_heap", "height_m", "centre_x_m", "radius_m", "left_deg", "right_deg",
           "mean_deg", "p0_over_max_bins", "p0_over_max_fit")


def snapshot_run(run: Run, table: dict) -> Run:
    """The run as it stood in one snapshot: its particles' positions with the run's areas,
    masses and shapes, and the base's forces on them where the snapshot has them."""
    ids = np.asarray(table["id"], dtype=np.int64)
    row = {int(i): k for k, i in enumerate(run.particles["id"])}
    take = np.array([row[int(i)] for i in ids], dtype=np.int64)
    particles = {c: np.asarray(v)[take] for c, v in run.particles.items()}
    particles.update(x=np.asarray(table["x"], float), y=np.asarray(table["y"], float),
                     theta=np.asarray(table["theta"], float))
    base = {"particle_id": np.empty(0, np.int64), "x": np.empty(0), "fn": np.empty(0), "ft": np.empty(0)}
    if "base_fn" in table:
        on = np.asarray(table["base_fn"], float) > 0.0
        base = {"particle_id": ids[on], "x": np.asarray(table["base_x"], float)[on],
                "fn": np.asarray(table["base_fn"], float)[on], "ft": np.full(int(on.sum()), np.nan)}
    return Run(path=run.path, meta=run.meta, particles=particles, base_contacts=base,
               shapes={int(i): run.shapes[int(i)] for i in ids} if run.shapes else {})


class GrowthHistory:
    """The heap's shape in each snapshot (module docstring), with ``flank_window`` as the final
    measure's, and its dip where the snapshots hold base forces (``min_per_bin`` as the final
    measure's, fewer where a snapshot's heap has too few contacts).

    After ``compute(run)``: ``table`` (dict of COLUMNS -> arrays, one row per snapshot;
    n_in_heap: the particles touching something and slower than max_speed, on which the shape
    is measured),
    ``available`` (False for a run without snapshots), ``release_end_s`` (the last release time,
    s, NaN when unknown).
    """

    def __init__(self, flank_window=FLANK_WINDOW, max_speed: float = 0.5, min_per_bin: int = MIN_PER_BIN):
        if not max_speed > 0:
            raise AnalysisError(f"max_speed must be a positive speed in m/s, got {max_speed}")
        self.flank_window, self.max_speed = flank_window, float(max_speed)
        self.profile = BasePressureProfile(min_per_bin, fewer_if_needed=True)

    def compute(self, run: Run) -> "GrowthHistory":
        snaps = read_snapshots(run.path, set(run.particles["id"].tolist()))
        self.available = bool(snaps)
        released = np.asarray(run.particles.get("t_release", []), float)
        self.release_end_s = (float(np.nanmax(released)) if len(released) and np.isfinite(released).any()
                              else float("nan"))
        rows = {c: [] for c in COLUMNS}
        for t, table in snaps:
            rows["time_s"].append(t)
            rows["n_particles"].append(len(table["id"]))
            held = (np.hypot(table["vx"], table["vy"]) <= self.max_speed) & (np.asarray(table["n_contacts"]) > 0)
            whole = table
            table = {c: np.asarray(v)[held] for c, v in table.items()}
            rows["n_in_heap"].append(int(held.sum()))
            nan = dict(height_m=np.nan, centre_x_m=np.nan, radius_m=np.nan, left_deg=np.nan,
                       right_deg=np.nan, mean_deg=np.nan, p0_over_max_bins=np.nan, p0_over_max_fit=np.nan)
            if len(table["id"]) >= 2:
                snap = snapshot_run(run, table)
                surface = HeapSurface().compute(snap)
                nan.update(height_m=surface.height, centre_x_m=surface.centre)
                try:
                    rep = AngleOfRepose(self.flank_window).compute(snap, surface)
                    nan.update(radius_m=rep.radius, left_deg=rep.left_deg, right_deg=rep.right_deg,
                               mean_deg=rep.mean_deg)
                    if "base_fn" in whole and t >= self.release_end_s:  # every base contact carries load
                        p = self.profile.compute(snapshot_run(run, whole), surface, rep)
                        nan.update(p0_over_max_bins=p.p0_over_max_bins, p0_over_max_fit=p.p0_over_max_fit)
                except AnalysisError:
                    pass
            for c, v in nan.items():
                rows[c].append(v)
        self.table = {c: np.asarray(v, dtype=np.int64 if c.startswith("n_") else float) for c, v in rows.items()}
        return self
