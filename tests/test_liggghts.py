"""The LIGGGHTS round-particle baseline (issue 5): the slab deck builds a heap that balances its
weight, and the adapter turns the deck's output into a run directory or refuses it in one line;
its sphere-sphere contacts (issue 34) become contacts.csv, each sphere's forces balancing its
weight."""
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from postprocess.balance import MassBalance
from heapcore.contract import ContractError, read_run
from liggghts_adapter.read import convert, read_contacts, read_dump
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
    # the deck's layer rule is heapcore's, to the sphere: the widths of refsolver and YADE
    # (heapcore.protocols.layer_widths), W0 handed to the deck by the adapter, and each layer's
    # count from its width as the core counts it (the deck prints both: HEAPDIP-LAYER)
    import re
    from heapcore.protocols import layer_count
    from liggghts_adapter.heap import LiggghtsHeap
    widths, record = LiggghtsHeap(200, out, 1, {"protocol": "layered"}).layer_plan()
    log = (out.parent / f"{out.name}.liggghts" / "log.lammps").read_text()
    deck = [(float(w), int(f), int(i)) for w, f, i in
            re.findall(r"^HEAPDIP-LAYER L=\d+ W=(\S+) fits=(\d+) inserted=(\d+)", log, re.M)]
    assert run.meta["release"]["W_0_m"] == record["W_0_m"] and "narrowest" in run.meta["release"]["layers"]
    assert deck[0][0] == pytest.approx(record["W_0_m"], rel=1e-9)
    for k, w in enumerate(widths[:len(deck)]):
        assert deck[k][0] == pytest.approx(w, rel=1e-9) and deck[k][1] == layer_count(w, record["spacing_m"])
    # LIGGGHTS' random insertion (insert/pack with its overlap check) places at most that many
    # in a layer, the widest ones a few fewer; the next layers take the rest
    assert all(i <= f for _, f, i in deck) and sum(i for *_, i in deck) == 200
    assert np.unique(t, return_counts=True)[1].tolist() == [i for *_, i in deck if i > 0]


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
    # contacts.csv holds the spheres' contacts only: none with a base sphere, in the raw dump either
    raw = Path(str(out) + ".liggghts")
    atoms, pairs = read_dump(raw / "heap.dump"), read_contacts(raw / "contacts.dump")
    spheres = atoms["id"][atoms["type"] == 1]
    assert np.all(np.isin(pairs["id1"], spheres) & np.isin(pairs["id2"], spheres))
    c = run.contacts
    assert c is not None and len(c["i"]) == len(pairs["id1"]) == run.meta["counts"]["contacts"] > 100
    assert np.all(c["i"] < c["j"]) and np.all(np.isin(c["j"], run.particles["id"]))


# ---------------------------------------------------------------- contacts.csv (issue 34)

def _contact_forces_on_particles(run) -> np.ndarray:
    """Each particle's sum of contact forces, by contacts.csv's convention: force on j = fn n - ft t,
    t = n turned by +90 degrees, and its opposite on i."""
    p, c = run.particles, run.contacts
    on_j = np.stack([c["fn"] * c["nx"] + c["ft"] * c["ny"], c["fn"] * c["ny"] - c["ft"] * c["nx"]], axis=1)
    total = np.zeros((len(p["id"]), 2))
    row = {int(k): n for n, k in enumerate(p["id"])}
    np.add.at(total, [row[int(k)] for k in c["j"]], on_j)
    np.add.at(total, [row[int(k)] for k in c["i"]], -on_j)
    return total


@pytest.mark.liggghts
@requires_liggghts
def test_slab_heap_contacts_read_back_between_particles(slab_heap):
    """contacts.csv: read back by read_run, i < j particle ids, unit normals from i's centre to
    j's, the force point on the line of centres at the radius-weighted position, fn > 0."""
    run = read_run(slab_heap)
    p, c = run.particles, run.contacts
    assert c is not None and run.meta["counts"]["contacts"] == len(c["i"]) > len(p["id"])  # about 1.5 each
    assert np.all(c["i"] < c["j"]) and np.all(np.isin(c["i"], p["id"])) and np.all(np.isin(c["j"], p["id"]))
    row = {int(k): n for n, k in enumerate(p["id"])}
    i, j = [np.array([row[int(k)] for k in c[e]]) for e in ("i", "j")]
    d = np.stack([p["x"][j] - p["x"][i], p["y"][j] - p["y"][i]], axis=1)
    dist = np.hypot(d[:, 0], d[:, 1])
    n = np.stack([c["nx"], c["ny"]], axis=1)
    assert np.allclose(np.hypot(c["nx"], c["ny"]), 1.0, atol=1e-12)
    assert np.allclose(n, d / dist[:, None], atol=1e-9)  # from i towards j
    r = p["radius"]
    assert np.all(dist < r[i] + r[j])  # touching (the plane's distance is at most the 3D one)
    to_point = np.stack([c["x"] - p["x"][i], c["y"] - p["y"][i]], axis=1)
    along = np.sum(to_point * n, axis=1)
    across = to_point[:, 0] * n[:, 1] - to_point[:, 1] * n[:, 0]
    assert np.allclose(along, dist * r[i] / (r[i] + r[j]), atol=1e-6)  # the dump's 6 digits: 1e-7 m
    assert np.max(np.abs(across)) < 1e-6
    assert np.all(c["fn"] > 0) and np.all(np.abs(c["ft"]) <= run.meta["material"]["mu"] * c["fn"] * (1 + 1e-3))
    assert "contact point" in run.meta["liggghts"]["contacts"]


# sum over the spheres of |contacts + base force - weight|, over the total weight: 0.0140 measured on
# the 200-sphere fixture heap (2026-12-19). It is the heap's own remaining vibration and the averaging
# window, not the conversion: the contacts are of the last step, the base forces averaged over
# 0.05 s. With the last step's base forces instead, the residual is LIGGGHTS' own total force on
# each sphere (m a, 0.0079 of the weight) to 8e-6 of the weight (the dump's 6 digits).
BALANCE_TOLERANCE = 0.03


@pytest.mark.liggghts
@requires_liggghts
def test_slab_heap_contact_forces_balance_each_spheres_weight(slab_heap):
    run = read_run(slab_heap)
    p, b = run.particles, run.base_contacts
    g = run.meta["g"]
    total = _contact_forces_on_particles(run)
    total[:, 1] -= p["mass"] * g
    row = {int(k): n for n, k in enumerate(p["id"])}
    np.add.at(total, [row[int(k)] for k in b["particle_id"]], np.stack([b["ft"], b["fn"]], axis=1))
    weight = float(np.sum(p["mass"]) * g)
    residual = float(np.sum(np.hypot(total[:, 0], total[:, 1]))) / weight
    assert residual < BALANCE_TOLERANCE, f"sum |residual| / weight = {residual:.4f}"
    assert np.abs(total.sum(axis=0)).max() / weight < 0.01  # the contacts cancel in the sum: base = weight


def _write_raw(raw: Path, contacts: bool = True) -> Path:
    """A hand-written output of the deck (rough base): spheres 3, 7, 11 and base sphere 9; the pair
    dump holds (7, 3) with the force on 7, (3, 11) with the force on 3, and (11, 9) with the base."""
    raw.mkdir()
    (raw / "run.txt").write_text(
        "protocol=wedge base=rough nprocs=1 layer_angle=45 layer_time=0.05 N_requested=3 atoms=3 settled=yes "
        "t_release_end=0.1 t_settle=0.2 t_end=0.25 steps=12500 dt=2e-5 rate=30 drop=0.10 v0=0.2 gap=0.004818 "
        "dmin=0.00373 dmax=0.00438 rho2d=5000 Y=5e9 nu=0.3 e=0.66 mu=0.6 mu_side=0.0 mu_roll=0.3 seed=10007 "
        "average=0.05 vmax=0.0001 ke_mean=1e-11 \n")
    atoms = [  # id type x y z radius mass vx vz f_avg[1] f_avg[2] f_trel
        "9 3 0.006 0.0024 -0.0029 0.0020 0.06 0 0 0.1 -1.5 -1",
        "7 1 0.000 0.0026 0.0020 0.0026 0.106186 0 0 0 0 -1",  # each disc's mass rho2D pi r^2, rho2D 5000
        "3 1 0.003 0.0024 0.0060 0.0025 0.0981748 0 0 0 0 -1",
        "11 1 0.006 0.0023 0.0020 0.0026 0.106186 0 0 0 0 -1",
    ]
    (raw / "heap.dump").write_text(
        "ITEM: TIMESTEP\n12500\nITEM: NUMBER OF ATOMS\n4\nITEM: BOX BOUNDS ff ff ff\n-0.5 0.5\n-0.001 0.005818\n"
        "-0.005 0.15\nITEM: ATOMS id type x y z radius mass vx vz f_avg[1] f_avg[2] f_trel \n"
        + "\n".join(atoms) + "\n")
    if contacts:
        # pos (both centres), id1 id2 periodic, force on id1, contact point; the slab's y anything.
        # (7, 3): i = 3 (particle 0), j = 7 (particle 1), n = (-0.6, -0.8), t = (0.8, -0.6); fn 2, ft 0.5:
        #   force on j = 7 = fn n - ft t = (-1.6, -1.3)
        # (3, 11): i = 3 (particle 0), j = 11 (particle 2), n = (0.6, -0.8), t = (0.8, 0.6); fn 1, ft -0.25:
        #   force on j = (0.8, -0.65), on id1 = 3 = (-0.8, 0.65)
        pairs = [
            "0 0.0026 0.002 0.003 0.0024 0.006 7 3 0 -1.6 0.01 -1.3 0.0015 0.0025 0.004",
            "0.003 0.0024 0.006 0.006 0.0023 0.002 3 11 0 -0.8 -0.02 0.65 0.0045 0.0023 0.004",
            "0.006 0.0023 0.002 0.006 0.0024 -0.0029 11 9 0 0.1 0 1.5 0.006 0.0024 -0.0002",
        ]
        cols = " ".join(f"c_pairs[{k}]" for k in range(1, 16))
        (raw / "contacts.dump").write_text(
            "ITEM: TIMESTEP\n12500\nITEM: NUMBER OF ENTRIES\n3\nITEM: BOX BOUNDS ff ff ff\n-0.5 0.5\n"
            f"-0.001 0.005818\n-0.005 0.15\nITEM: ENTRIES {cols} \n" + "\n".join(pairs) + "\n")
    return raw


def test_contact_conversion_on_a_hand_written_dump(tmp_path):
    """The known answer: i < j in particles.csv's ids whichever atom LIGGGHTS names first, n from
    i to j, fn and ft signed by force on j = fn n - ft t (t = n turned by +90 degrees), the force
    point LIGGGHTS's contact point in the plane, the pair with the base sphere left out."""
    run = read_run(convert(_write_raw(tmp_path / "raw"), tmp_path / "run"))
    p, c = run.particles, run.contacts
    assert p["x"].tolist() == [0.003, 0.0, 0.006] and p["y"].tolist() == [0.006, 0.002, 0.002]  # ids 3, 7, 11
    assert run.meta["counts"]["contacts"] == 2 and c["i"].tolist() == [0, 0] and c["j"].tolist() == [1, 2]
    assert np.allclose(c["nx"], [-0.6, 0.6]) and np.allclose(c["ny"], [-0.8, -0.8])
    assert np.allclose(c["fn"], [2.0, 1.0]) and np.allclose(c["ft"], [0.5, -0.25])
    assert np.allclose(c["x"], [0.0015, 0.0045]) and np.allclose(c["y"], [0.004, 0.004])
    on = _contact_forces_on_particles(run)
    assert np.allclose(on, [[1.6 - 0.8, 1.3 + 0.65], [-1.6, -1.3], [0.8, -0.65]])
    assert run.base_contacts["particle_id"].tolist() == [-1] and np.allclose(run.base_contacts["fn"], 1.5)


def test_a_pulling_pair_is_left_out_and_counted(tmp_path):
    """A pair whose dashpot pulls (fn < 0: the (3, 11) pair's force reversed) is no contact of the
    contract's (fn >= 0): left out of contacts.csv, counted with its pull in run.json."""
    raw = _write_raw(tmp_path / "raw")
    text = (raw / "contacts.dump").read_text().replace("3 11 0 -0.8 -0.02 0.65", "3 11 0 0.8 -0.02 -0.65")
    (raw / "contacts.dump").write_text(text)
    run = read_run(convert(raw, tmp_path / "run"))
    assert run.contacts["j"].tolist() == [1] and run.meta["counts"]["contacts"] == 1
    assert "1 pairs whose dashpot pulled (fn < 0, at most 1 N)" in run.meta["liggghts"]["contacts"]


def test_raw_output_without_contacts_converts_as_before(tmp_path):
    """Output of the deck before it dumped contacts: the same run directory, without contacts.csv."""
    with_c = read_run(convert(_write_raw(tmp_path / "raw"), tmp_path / "run"))
    without = read_run(convert(_write_raw(tmp_path / "old", contacts=False), tmp_path / "old-run"))
    assert without.contacts is None and not (tmp_path / "old-run" / "contacts.csv").exists()
    assert "contacts" not in without.meta["counts"] and "no contacts.dump" in without.meta["liggghts"]["contacts"]
    for k in with_c.particles:
        assert np.array_equal(with_c.particles[k], without.particles[k], equal_nan=True)
    for k in with_c.base_contacts:
        assert np.array_equal(with_c.base_contacts[k], without.base_contacts[k])


def test_truncated_contacts_dump_is_refused_in_one_line(tmp_path):
    raw = _write_raw(tmp_path / "raw")
    lines = (raw / "contacts.dump").read_text().splitlines()
    (raw / "contacts.dump").write_text("\n".join(lines[:-2]) + "\n")
    with pytest.raises(ContractError, match="contacts.dump: truncated dump: 3 entries announced, 1 rows found"):
        convert(raw, tmp_path / "run")
    assert not (tmp_path / "run").exists()


@pytest.mark.liggghts
@requires_liggghts
def test_slab_heaps_stress_field_carries_its_weight(slab_heap, tmp_path):
    """`heapdip-post stress` on a LIGGGHTS run (issue 34): its files, and the base line of the
    field from the converted contacts carries the weight (measured 1.017)."""
    from tests.test_stress import stress_of
    meta = stress_of(slab_heap, tmp_path / "stress")
    assert meta["fabric"] and abs(meta["checks"]["base_line_over_weight"] - 1.0) < 0.05



@pytest.mark.parametrize("n, np_, message", [
    ("0", "1", "N = 0 must be a whole number of spheres from 1 to 100000"),
    ("100001", "1", "N = 100001 must be"),
    ("3e2", "1", "N = 3e2 must be"),
    ("٣", "1", "N = ٣ must be"),  # a digit, but not ASCII
    ("30", "0", "NP = 0 must be a whole number of MPI ranks from 1"),
    ("30", "999", "NP = 999 must be"),
])
def test_the_adapter_checks_n_and_np_itself(tmp_path, n, np_, message):
    """The adapter refuses N and NP out of range whoever calls it (the wrapper calls the same
    functions), before any file is written."""
    from heapcore.errors import ConfigError
    from liggghts_adapter.heap import LiggghtsHeap
    with pytest.raises(ConfigError, match=message):
        LiggghtsHeap(n, tmp_path / "r", np_)
    assert list(tmp_path.iterdir()) == []
    assert LiggghtsHeap("30", tmp_path / "r", "1").n == 30
