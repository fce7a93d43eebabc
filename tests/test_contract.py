"""The run-directory data contract: round trip, and every malformed input named clearly."""
import json
import shutil

import numpy as np
import pytest

from heapcore.contract import CONTRACT_VERSION, ContractError, read_run, write_run
from postprocess.synthetic import synthetic_heap


def test_round_trip_keeps_every_value(small_heap):
    run = read_run(small_heap)
    assert run.meta["contract_version"] == CONTRACT_VERSION
    assert run.meta["counts"]["particles"] == len(run.particles["id"]) > 400
    copy = write_run(small_heap.parent / "copy", run.meta, run.particles, run.base_contacts,
                     shapes=run.shapes)
    again = read_run(copy)
    for c in run.particles:
        assert np.array_equal(run.particles[c], again.particles[c], equal_nan=True), c
    for c in run.base_contacts:
        assert np.array_equal(run.base_contacts[c], again.base_contacts[c]), c
    assert all(np.array_equal(run.shapes[i], again.shapes[i]) for i in run.shapes)


def test_disc_runs_need_no_shapes(tmp_path):
    run = read_run(synthetic_heap(tmp_path / "discs", base_particles=40, shape="disc"))
    assert run.shape == "disc" and not run.shapes
    assert np.all(np.isnan(run.particles["a"])) and np.all(run.particles["radius"] > 0)
    outline = run.world_outlines(n_disc=16)[0]
    r = np.hypot(outline[:, 0] - run.particles["x"][0], outline[:, 1] - run.particles["y"][0])
    assert np.allclose(r, run.particles["radius"][0])


def test_write_refuses_to_overwrite(small_heap):
    run = read_run(small_heap)
    before = (small_heap / "particles.csv").read_bytes()
    with pytest.raises(ContractError, match="refusing to overwrite"):
        write_run(small_heap, run.meta, run.particles, run.base_contacts, shapes=run.shapes)
    assert (small_heap / "particles.csv").read_bytes() == before
    assert sorted(p.name for p in small_heap.parent.iterdir()) == ["small"]  # no temp left


def _edit_json(path, **changes):
    meta = json.loads((path / "run.json").read_text())
    meta.update(changes)
    (path / "run.json").write_text(json.dumps(meta))


def _truncate(path, name, keep):
    data = (path / name).read_bytes()
    (path / name).write_bytes(data[:keep(len(data))])


def _replace(path, name, old, new):
    text = (path / name).read_text()
    assert old in text
    (path / name).write_text(text.replace(old, new, 1))


def _drop_rows(path, name, n):
    lines = (path / name).read_text().splitlines(keepends=True)
    (path / name).write_text("".join(lines[:-n]))


CASES = {
    "no run.json": (lambda p: (p / "run.json").unlink(), "run.json: missing"),
    "run.json cut": (lambda p: _truncate(p, "run.json", lambda n: n // 2), "not valid JSON"),
    "unknown version": (lambda p: _edit_json(p, contract_version="9.9"), "unknown contract_version '9.9'"),
    "no version": (lambda p: _edit_json(p, contract_version=None), "unknown contract_version None"),
    "bad status": (lambda p: _edit_json(p, status="done"), "status 'done'"),
    "bad protocol": (lambda p: _edit_json(p, protocol="pile"), "protocol 'pile'"),
    "mm units": (lambda p: _edit_json(p, units={"length": "mm"}), "are not the contract's SI units"),
    "negative g": (lambda p: _edit_json(p, g=-9.81), "g = -9.81 is not a positive number"),
    "no particles.csv": (lambda p: (p / "particles.csv").unlink(), "particles.csv: missing"),
    "base cut mid-line": (lambda p: _truncate(p, "base_contacts.csv", lambda n: n - 7),
                          "base_contacts.csv: last line is incomplete"),
    "base cut at a row": (lambda p: _drop_rows(p, "base_contacts.csv", 3),
                          "base_contacts.csv: holds"),
    "missing column": (lambda p: _replace(p, "base_contacts.csv", "particle_id,x,fn", "particle_id,x,fz"),
                       "missing column(s) fn"),
    "NaN force": (lambda p: _replace_field(p, "base_contacts.csv", "fn", "nan"), "column fn: nan (NaN"),
    "infinite force": (lambda p: _replace_field(p, "base_contacts.csv", "fn", "inf"), "(NaN or infinite)"),
    "non-integer id": (lambda p: _replace_field(p, "base_contacts.csv", "particle_id", "1.5"),
                       "'1.5' is not an integer"),
    "NaN mass": (lambda p: _replace_field(p, "particles.csv", "mass", "nan"), "(NaN or infinite)"),
    "empty x": (lambda p: _replace_field(p, "particles.csv", "x", ""), "column x: empty value"),
    "text in y": (lambda p: _replace_field(p, "particles.csv", "y", "abc"), "'abc' is not a number"),
    "shapes in mm": (lambda p: _scale_shapes(p, 1000.0), "differs from particles.csv area"),
    "unknown base particle": (lambda p: _replace_field(p, "base_contacts.csv", "particle_id", "999999"),
                              "particle_id 999999 is not in particles.csv"),
    "pulling base": (lambda p: _replace_field(p, "base_contacts.csv", "fn", "-1.0"), "negative normal force"),
    # issue 35: what the reader let through
    "duplicated column": (lambda p: _replace(p, "particles.csv", "id,x,y,theta", "id,x,y,x"),
                          "line 1: column 'x' appears twice in the header"),
    "version as a number": (lambda p: _edit_json(p, contract_version=1.0), "contract_version 1.0, not a string"),
    "a count as text": (lambda p: _edit_json(p, counts={"particles": "60"}),
                        "counts.particles = '60' is not a whole number of rows"),
    "vertices of no particle": (lambda p: _append(p, "shapes.csv", "999999,0,0.0,0.0\n"),
                                "vertices of particle 999999, which is not in particles.csv"),
    "contact to a missing particle": (lambda p: _contacts(p, "0,999999,0.0,0.0,1.0,0.0,1.0,0.0"),
                                      "line 2, column j: particle 999999 is not in particles.csv"),
    "contact i > j": (lambda p: _contacts(p, "2,1,0.0,0.0,1.0,0.0,1.0,0.0"), "line 2: i = 2 is not below j = 1"),
    "pulling contact": (lambda p: _contacts(p, "1,2,0.0,0.0,1.0,0.0,-1.0,0.0"), "column fn: -1.0 is negative"),
    "contact normal not unit": (lambda p: _contacts(p, "1,2,0.0,0.0,2.0,0.0,1.0,0.0"), "not a unit normal"),
}


def _append(path, name, text):
    with open(path / name, "a") as fh:
        fh.write(text)
    meta = json.loads((path / "run.json").read_text())
    meta["counts"].pop("shape_vertices", None)
    (path / "run.json").write_text(json.dumps(meta))


def _contacts(path, row):
    (path / "contacts.csv").write_text("i,j,x,y,nx,ny,fn,ft\n" + row + "\n")


def _replace_field(path, name, column, value):
    lines = (path / name).read_text().splitlines()
    header = lines[0].split(",")
    row = lines[1].split(",")
    row[header.index(column)] = value
    lines[1] = ",".join(row)
    (path / name).write_text("\n".join(lines) + "\n")


def _scale_shapes(path, factor):
    lines = (path / "shapes.csv").read_text().splitlines()
    out = [lines[0]]
    for line in lines[1:]:
        i, k, x, y = line.split(",")
        out.append(f"{i},{k},{float(x) * factor!r},{float(y) * factor!r}")
    (path / "shapes.csv").write_text("\n".join(out) + "\n")


@pytest.mark.parametrize("case", sorted(CASES))
def test_malformed_run_is_rejected_with_a_clear_message(small_heap, case):
    damage, message = CASES[case]
    damage(small_heap)
    with pytest.raises(ContractError) as err:
        read_run(small_heap)
    text = str(err.value)
    assert message in text
    assert "\n" not in text and str(small_heap) in text


def test_not_a_directory(tmp_path):
    with pytest.raises(ContractError, match="no such run directory"):
        read_run(tmp_path / "nothing")


def test_damaged_copy_leaves_the_original_intact(small_heap, tmp_path):
    copy = tmp_path / "copy"
    shutil.copytree(small_heap, copy)
    _truncate(copy, "base_contacts.csv", lambda n: n - 3)
    with pytest.raises(ContractError):
        read_run(copy)
    assert read_run(small_heap).meta["status"] == "complete"


def test_base_element_id_is_accepted(small_heap, tmp_path):
    """particle_id -1: a force on a fixed element of a rough base (LIGGGHTS base spheres)."""
    p = tmp_path / "run"
    shutil.copytree(small_heap, p)
    _replace_field(p, "base_contacts.csv", "particle_id", "-1")
    assert int(read_run(p).base_contacts["particle_id"][0]) == -1
    _replace_field(p, "base_contacts.csv", "particle_id", "-2")
    with pytest.raises(ContractError, match="particle_id -2 is not in particles.csv"):
        read_run(p)


def _snapshots(path, damage=None):
    """Two snapshots of the run's first ten particles written into it, then damaged."""
    from heapcore.contract import write_snapshots
    run = read_run(path)
    table = {c: run.particles[c][:10] for c in ("id", "x", "y", "theta")}
    table.update({c: np.zeros(10) for c in ("vx", "vy", "omega")}, n_contacts=np.zeros(10, dtype=int))
    write_snapshots(path / "snapshots", [(0.1, table), (0.2, table)])
    if damage:
        damage(path / "snapshots")


def _positions_field(folder, column, value):
    _replace_field(folder.parent, "snapshots/positions.csv", column, value)


SNAPSHOT_CASES = {  # issue 35: the six broken snapshot folders `check` called ok
    "no index": (lambda s: (s / "index.csv").unlink(), "snapshots/index.csv: missing"),
    "positions cut mid-line": (lambda s: _truncate(s, "positions.csv", lambda n: n - 3), "last line is incomplete"),
    "a row fewer": (lambda s: _drop_rows(s, "positions.csv", 1), "holds 19 rows but run.json counts 20"),
    "a particle not in the run": (lambda s: _positions_field(s, "id", "999999"),
                                  "particle 999999 of snapshot 1 is not in particles.csv"),
    "a particle twice": (lambda s: _positions_field(s, "id", "1"), "snapshot 1 holds a particle twice"),
    "times out of order": (lambda s: _replace(s, "index.csv", "0.2", "0.05"), "snapshot times do not increase"),
    "numbered from 2": (lambda s: _replace(s, "index.csv", "\n1,", "\n3,"), "not numbered 1, 2, ..."),
}


@pytest.mark.parametrize("case", sorted(SNAPSHOT_CASES))
def test_check_reads_the_snapshots_too(small_heap, case):
    """check_run (heapdip-post check) reads what vtk and the growth figures read: a broken
    snapshot folder is one line naming it, though read_run alone does not look at it."""
    from heapcore.contract import check_run
    damage, message = SNAPSHOT_CASES[case]
    _snapshots(small_heap, damage)
    read_run(small_heap)  # the tables themselves are fine
    with pytest.raises(ContractError) as err:
        check_run(small_heap)
    assert message in str(err.value) and "\n" not in str(err.value), str(err.value)


def test_check_passes_good_snapshots(small_heap):
    from heapcore.contract import check_run
    _snapshots(small_heap)
    assert [t for t, _ in check_run(small_heap).snapshots] == [0.1, 0.2]
