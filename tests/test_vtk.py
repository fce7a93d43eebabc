"""The VTK files of a run (issue 25): written with meshio, read back with meshio, they hold every
particle, every contact and the forces of the run directory; a run with snapshots gets a time
series ParaView plays; the force-chain figure draws from the same contacts."""
import xml.etree.ElementTree as ET

import meshio
import numpy as np
import pytest

from postprocess import cli
from heapcore.contract import read_run, read_snapshots
from refsolver.cli import main as refsolver


@pytest.fixture(scope="module")
def layered_heap(tmp_path_factory):
    out = tmp_path_factory.mktemp("vtk") / "heap"
    assert refsolver(["run", "--protocol", "layered", "--particles", "4x4-5.5", "--n", "20", "--seed", "2",
                      "--settle-max-time", "0.1", "--average-time", "0.01",
                      "--snapshot-every", "0.05", "--integrator", "leapfrog", "--threads", "1", "--quiet",
                      "--out", str(out)]) == 0
    return read_run(out)


def test_vtk_files_hold_the_particles_contacts_and_forces(layered_heap, tmp_path):
    run = layered_heap
    assert cli.main(["vtk", str(run.path), "--out", str(tmp_path / "vtk")]) == 0
    parts = meshio.read(tmp_path / "vtk" / "particles.vtu")
    n = len(run.particles["id"])
    assert sum(len(block.data) for block in parts.cells) == n
    assert parts.cells[0].type == "polygon" and parts.cells[0].data.shape[1] == 7  # heptagons
    ids = np.concatenate(parts.cell_data["id"])
    assert sorted(ids.tolist()) == sorted(run.particles["id"].tolist())
    k = int(np.flatnonzero(ids == run.particles["id"][0])[0])
    corners = parts.points[parts.cells[0].data[k], :2]
    assert np.allclose(corners.mean(axis=0), (run.particles["x"][0], run.particles["y"][0]), atol=1e-3)
    assert np.concatenate(parts.cell_data["mass"])[k] == pytest.approx(run.particles["mass"][0], rel=1e-12)
    contacts = meshio.read(tmp_path / "vtk" / "contacts.vtu")
    kind = contacts.cell_data["kind"][0]
    fn = contacts.cell_data["fn"][0]
    assert (kind == 0).sum() == len(run.contacts["i"]) > 0
    assert (kind == 1).sum() == len(run.base_contacts["particle_id"])
    assert fn[kind == 0][0] == pytest.approx(run.contacts["fn"][0], rel=1e-12)
    assert fn[kind == 1].sum() == pytest.approx(run.base_contacts["fn"].sum(), rel=1e-12)


def test_a_run_with_snapshots_gets_a_time_series(layered_heap, tmp_path):
    cli.main(["vtk", str(layered_heap.path), "--out", str(tmp_path / "vtk")])
    snaps = [(t, s) for t, s in read_snapshots(layered_heap.path) if len(s["id"])]  # empty ones left out
    sets = ET.parse(tmp_path / "vtk" / "growth.pvd").getroot().findall("./Collection/DataSet")
    assert len(sets) == len(snaps) >= 2
    assert [float(d.get("timestep")) for d in sets] == [t for t, _ in snaps]
    last = meshio.read(tmp_path / "vtk" / sets[-1].get("file"))
    assert np.allclose(np.concatenate(last.cell_data["vx"]), snaps[-1][1]["vx"])
    # every frame reads back with the final frame's arrays; a particle keeps its stratum
    final = meshio.read(tmp_path / "vtk" / "particles.vtu")
    stratum = dict(zip(np.concatenate(final.cell_data["id"]).tolist(), np.concatenate(final.cell_data["stratum"])))
    for d in sets:
        frame = meshio.read(tmp_path / "vtk" / d.get("file"))
        assert set(final.cell_data) <= set(frame.cell_data)
        ids = np.concatenate(frame.cell_data["id"]).tolist()
        assert np.concatenate(frame.cell_data["stratum"]).tolist() == [stratum[i] for i in ids]


def test_a_wedge_whose_first_snapshot_is_empty_reads_back(tmp_path):
    """The wedge's first snapshot (t = 0) holds no particle yet: it is left out of the series,
    and every frame written reads back (meshio once failed on an empty one)."""
    out = tmp_path / "wedge"
    assert refsolver(["run", "--protocol", "wedge", "--n", "12", "--seed", "1", "--settle-max-time", "0.05",
                      "--average-time", "0.01", "--snapshot-every", "0.1", "--integrator", "leapfrog",
                      "--threads", "1", "--quiet", "--out", str(out)]) == 0
    assert len(read_snapshots(out)[0][1]["id"]) == 0
    assert cli.main(["vtk", str(out), "--out", str(tmp_path / "vtk")]) == 0
    sets = ET.parse(tmp_path / "vtk" / "growth.pvd").getroot().findall("./Collection/DataSet")
    assert sets and all(len(meshio.read(tmp_path / "vtk" / d.get("file")).points) > 0 for d in sets)


def test_the_paraview_page_names_the_demos_own_paths():
    """docs/paraview.md's runs/demo/... paths are ones tools/demo.sh writes."""
    import re
    from pathlib import Path
    root = Path(__file__).resolve().parents[1]
    named = set(re.findall(r"runs/demo/([\w.-]+)", (root / "docs" / "paraview.md").read_text()))
    demo = (root / "tools" / "demo.sh").read_text()
    written = set(re.findall(r'\$OUT/([\w.-]+)', demo)) | {m for m in re.findall(r'W="\$OUT/([\w.-]+)"', demo)}
    assert named and named <= written, named - written


def test_force_chains_are_drawn_from_the_contacts(layered_heap, tmp_path):
    assert cli.main(["plot", str(layered_heap.path), "--out", str(tmp_path), "--min-per-bin", "1"]) in (0, 1)
    assert (tmp_path / "heap-force_chains.png").stat().st_size > 10_000
