"""A run directory as files that ParaView and OVITO open (VTK's XML unstructured grids, written by
meshio), for any engine: what a DEM user looks at first.

- ``particles.vtu``: every particle as its polygon (a disc as a 24-gon) in the plane z = 0, with
  per-particle id, mass (kg), area (m^2), release time t_release (s, NaN where unknown) and the
  release stratum (0-9, deciles of release order: the paper's Fig. 8 layering).
- ``contacts.vtu``: the contact network as lines, particle centre to particle centre for the
  particle contacts (from contacts.csv, where the engine wrote it) and centre to the force point
  on the base for the base contacts, with fn and ft (N) and kind (0 particle, 1 base). Coloured
  or scaled by fn these are the force chains.
- ``base.vtu``: the base, a line under the heap.
- ``stress.vtu`` (written by ``heapdip-post stress``, postprocess/inside.py): the coarse-grained
  stress field on its grid as quads with point data: density (kg/m^2), the stress components
  sxx, sxy, syx, syy, pressure, shear (N/m, compression positive), stress_ratio,
  major_tilt_deg, inside (1 inside the heap) and the major principal direction as a vector
  scaled by the shear (``major``).
- For a run with snapshots (``--snapshot-every``): ``growth/particles_NNNN.vtu`` (the arrays of
  particles.vtu, the final heap's strata included, with velocity vx, vy in m/s, omega in rad/s
  and n_contacts) and ``growth.pvd``, the time series ParaView plays; a snapshot with no
  particle in play yet is left out.
"""
from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import meshio
import numpy as np

from heapcore.atomic import replacing
from heapcore.contract import Run, read_snapshots

STRATA = 10
DISC_SIDES = 24


def _polygons(outlines: list[np.ndarray], cell_data: dict) -> meshio.Mesh:
    """Polygons in the plane z = 0, grouped by corner count (meshio's blocks), with per-cell data."""
    if not outlines:  # a snapshot before the first release
        return meshio.Mesh(np.zeros((0, 3)), [])
    sizes = np.array([len(o) for o in outlines])
    points, cells, data = [], [], {k: [] for k in cell_data}
    start = 0
    for k in np.unique(sizes):
        rows = np.flatnonzero(sizes == k)
        xy = np.concatenate([outlines[i] for i in rows])
        points.append(np.column_stack([xy, np.zeros(len(xy))]))
        cells.append(("polygon", start + np.arange(len(xy)).reshape(len(rows), k)))
        start += len(xy)
        for name, values in cell_data.items():
            data[name].append(np.asarray(values)[rows])
    return meshio.Mesh(np.concatenate(points), cells, cell_data=data)


def strata(t_release: np.ndarray, n: int = STRATA) -> np.ndarray:
    """Each particle's release stratum 0..n-1 (equal counts in release order; ties by id)."""
    order = np.argsort(np.nan_to_num(t_release, nan=np.inf), kind="stable")
    rank = np.empty(len(order), dtype=np.int64)
    rank[order] = np.arange(len(order))
    return rank * n // max(len(order), 1)


def particles_mesh(run: Run) -> meshio.Mesh:
    p = run.particles
    return _polygons(run.world_outlines(DISC_SIDES), {"id": p["id"], "mass": p["mass"], "area": p["area"],
                                                      "t_release": p["t_release"], "stratum": strata(p["t_release"])})


def contacts_mesh(run: Run) -> meshio.Mesh:
    """Lines from centre to centre (particle contacts) and from centre to the base's force point."""
    segs, fn, ft, kind = run.contact_network()
    points = np.column_stack([segs.reshape(-1, 2), np.zeros(2 * len(segs))])
    lines = np.arange(2 * len(segs)).reshape(-1, 2)
    return meshio.Mesh(points, [("line", lines)], cell_data={"fn": [fn], "ft": [ft], "kind": [kind]})


def base_mesh(run: Run, margin: float = 0.05) -> meshio.Mesh:
    x = np.concatenate([o[:, 0] for o in run.world_outlines()])
    span = x.max() - x.min()
    x0, x1 = x.min() - margin * span, x.max() + margin * span
    return meshio.Mesh(np.array([[x0, 0.0, 0.0], [x1, 0.0, 0.0]]), [("line", np.array([[0, 1]]))])


def snapshot_mesh(run: Run, table: dict) -> meshio.Mesh:
    """A snapshot's particles (those released by then) with every array the final frame has
    (id, mass, area, t_release, stratum: the final heap's strata, so a particle keeps its colour
    through the series) and their velocities and contact counts."""
    p = run.particles
    row = {int(i): k for k, i in enumerate(p["id"])}
    rows = np.array([row[int(i)] for i in table["id"]], dtype=np.int64)
    final_strata = strata(p["t_release"])
    data = {"id": table["id"], "mass": p["mass"][rows], "area": p["area"][rows],
            "t_release": p["t_release"][rows], "stratum": final_strata[rows],
            "vx": table["vx"], "vy": table["vy"], "omega": table["omega"], "n_contacts": table["n_contacts"]}
    return _polygons(run.world_outlines(DISC_SIDES, poses=table), data)


def _pvd(entries: list[tuple[float, str]], path: Path) -> Path:
    """ParaView's collection file: one dataset per time step."""
    root = ET.Element("VTKFile", type="Collection", version="0.1")
    coll = ET.SubElement(root, "Collection")
    for t, name in entries:
        ET.SubElement(coll, "DataSet", timestep=repr(t), part="0", file=name)
    with replacing(path) as tmp:
        ET.ElementTree(root).write(tmp, xml_declaration=True, encoding="utf-8")
    return path


def stress_mesh(cg, inside: np.ndarray) -> meshio.Mesh:
    """The grid of a ``CoarseGrainedStress`` as quads in the plane z = 0 with point data."""
    ny, nx = cg.density.shape
    X, Y = np.meshgrid(cg.x, cg.y)
    points = np.column_stack([X.ravel(), Y.ravel(), np.zeros(nx * ny)])
    node = np.arange(nx * ny).reshape(ny, nx)
    quads = np.stack([node[:-1, :-1], node[:-1, 1:], node[1:, 1:], node[1:, :-1]], axis=-1).reshape(-1, 4)
    tilt = cg.major_tilt
    # the major direction's unit vector, lower end towards +x for a positive tilt, scaled by the shear
    major = np.stack([np.sin(tilt), -np.cos(tilt), np.zeros_like(tilt)], axis=-1) * cg.shear[..., None]
    s = cg.sigma
    data = {"density": cg.density, "sxx": s[..., 0, 0], "sxy": s[..., 0, 1], "syx": s[..., 1, 0],
            "syy": s[..., 1, 1], "pressure": cg.pressure, "shear": cg.shear,
            "stress_ratio": np.nan_to_num(cg.stress_ratio), "major_tilt_deg": np.degrees(tilt),
            "inside": inside.astype(float)}
    point_data = {k: np.ascontiguousarray(v, dtype=float).ravel() for k, v in data.items()}
    point_data["major"] = major.reshape(-1, 3)
    return meshio.Mesh(points, [("quad", quads)], point_data=point_data)


def write_vtk(run: Run, out) -> list[Path]:
    """Write the run's VTK files into ``out`` (created); return their paths."""
    out = Path(out)
    snaps = read_snapshots(run.path, set(run.particles["id"].tolist()))  # refused before any file is written
    out.mkdir(parents=True, exist_ok=True)
    written = []
    for name, mesh in (("particles.vtu", particles_mesh(run)), ("contacts.vtu", contacts_mesh(run)),
                       ("base.vtu", base_mesh(run))):
        with replacing(out / name) as tmp:
            meshio.write(tmp, mesh)
        written.append(out / name)
    if snaps:
        (out / "growth").mkdir(exist_ok=True)
        entries = []
        for k, (t, table) in enumerate(snaps, start=1):
            if len(table["id"]) == 0:  # before the first particle is in play: a frame nothing could read
                continue
            name = f"growth/particles_{k:04d}.vtu"
            with replacing(out / name) as tmp:
                meshio.write(tmp, snapshot_mesh(run, table))
            entries.append((t, name))
        written.append(_pvd(entries, out / "growth.pvd"))
    return written
