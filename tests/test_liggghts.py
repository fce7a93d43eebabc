"""The LIGGGHTS round-particle baseline (issue 5): the slab deck builds a heap that balances its
weight, and the adapter turns the deck's output into a run directory or refuses it in one line."""
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from postprocess.balance import MassBalance
from heapcore.contract import ContractError, read_run
from liggghts_adapter.read import convert
from postprocess.repose import AngleOfRepose
from tests.engines import requires_liggghts

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def slab_heap(tmp_path_factory):
    """200 spheres through `make liggghts-heap`'s script (deck + adapter), about 10 s."""
    if shutil.which("liggghts") is None and shutil.which("lmp") is None:
        pytest.skip("liggghts/lmp binary not found (Debian package liggghts; `make setup` installs it)")
    out = tmp_path_factory.mktemp("lig") / "lig-200"
    r = subprocess.run(["bash", "tools/liggghts_heap.sh", "200", str(out), "1"], cwd=ROOT,
                       capture_output=True, text=True, timeout=900)
    assert r.returncode == 0, r.stdout[-2000:] + r.stderr[-2000:]
    return out


@pytest.mark.liggghts
@requires_liggghts
def test_slab_heap_is_a_heap_that_balances_its_weight(slab_heap):
    run = read_run(slab_heap)
    assert run.meta["engine"] == "liggghts" and run.meta["status"] == "complete"
    assert len(run.particles["id"]) == 200 and run.meta["particles"]["shape"] == "disc"
    assert MassBalance().compute(run).ratio == pytest.approx(1.0, abs=0.01)
    repose = AngleOfRepose().compute(run)
    assert repose.left_deg > 15 and repose.right_deg > 15  # a heap, not a carpet


@pytest.mark.liggghts
@requires_liggghts
def test_the_cards_command_in_an_empty_directory(tmp_path):
    """`liggghts -in liggghts_inputs/heap.in` run where nothing is, its output two levels deep,
    then `heapdip-post liggghts` on what it wrote: a run directory, and no stray entry beside it."""
    binary = shutil.which("liggghts") or shutil.which("lmp")
    r = subprocess.run([binary, "-in", str(ROOT / "liggghts_inputs" / "heap.in"), "-var", "N", "40",
                        "-var", "out", "raw/deck"], cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0 and "HEAPDIP-LIGGGHTS atoms=40" in r.stdout, r.stdout[-2000:]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["log.liggghts", "raw"]
    r = subprocess.run([sys.executable, "-m", "postprocess", "liggghts", "raw/deck", "run"], cwd=tmp_path,
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    run = read_run(tmp_path / "run")
    assert run.meta["engine"] == "liggghts" and len(run.particles["id"]) == 40
    assert MassBalance().compute(run).ratio == pytest.approx(1.0, abs=0.01)


def _raw_copy(src: Path, dst: Path) -> Path:
    shutil.copytree(src, dst)
    return dst


@pytest.mark.liggghts
@requires_liggghts
def test_truncated_dump_is_refused_in_one_line(slab_heap, tmp_path):
    raw = _raw_copy(Path(str(slab_heap) + ".liggghts"), tmp_path / "raw")
    lines = (raw / "heap.dump").read_text().splitlines()
    (raw / "heap.dump").write_text("\n".join(lines[:-5]) + "\n")
    with pytest.raises(ContractError, match="truncated dump: 200 atoms announced, 195 rows"):
        convert(raw, tmp_path / "run")
    r = subprocess.run([sys.executable, "-m", "liggghts_adapter", "convert", str(raw), str(tmp_path / "run2")],
                       cwd=ROOT, capture_output=True, text=True)
    assert r.returncode == 1
    assert r.stderr.strip().count("\n") == 0 and "truncated dump" in r.stderr
    assert not (tmp_path / "run2").exists()


@pytest.mark.liggghts
@requires_liggghts
def test_layered_slab_heap(tmp_path):
    out = tmp_path / "lig-layered"
    r = subprocess.run(["bash", "tools/liggghts_heap.sh", "200", str(out), "1", "-var", "protocol", "layered"],
                       cwd=ROOT, capture_output=True, text=True, timeout=900)
    assert r.returncode == 0, r.stdout[-2000:] + r.stderr[-2000:]
    run = read_run(out)
    assert run.meta["protocol"] == "layered" and run.meta["status"] == "complete"
    assert MassBalance().compute(run).ratio == pytest.approx(1.0, abs=0.01)
    t = run.particles["t_release"]
    assert len(np.unique(t)) > 5 and np.all(np.diff(t) >= 0)  # layer by layer, in id order
    assert AngleOfRepose().compute(run).left_deg > 15


@pytest.mark.liggghts
@requires_liggghts
def test_rough_base_carries_the_weight_on_its_spheres(tmp_path):
    """With a row of fixed base spheres the base forces are measured on them (particle_id -1)
    and still add up to the weight."""
    out = tmp_path / "lig-rough"
    r = subprocess.run(["bash", "tools/liggghts_heap.sh", "150", str(out), "1", "-var", "base", "rough"],
                       cwd=ROOT, capture_output=True, text=True, timeout=900)
    assert r.returncode == 0, r.stdout[-2000:] + r.stderr[-2000:]
    run = read_run(out)
    assert len(run.particles["id"]) == 150
    assert np.all(run.base_contacts["particle_id"] == -1)
    assert MassBalance().compute(run).ratio == pytest.approx(1.0, abs=0.01)
