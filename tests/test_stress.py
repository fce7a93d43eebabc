"""The coarse-grained stress and the contact fabric (issue 34, item 1-2), unit and integration
tier: a hand-built lattice under a known stress gives that stress; on a real heap at rest
(tests/data/wedge-400-at-rest) the field's base line reads the base pressure and carries the
weight, and the momentum balance holds inside; the fabric of known normals is recovered. Each
check fails on a wrong sign or a missing factor of two."""
import math
from pathlib import Path

import numpy as np
import pytest

from heapcore.contract import Run, read_run
from heapcore.errors import AnalysisError
from postprocess.fabric import ContactFabric, anisotropy_and_tilt, fabric_tensor
from postprocess.stress import (CoarseGrainedStress, kernel_moments_above_base, lucy,
                                lucy_marginal)

AT_REST = Path(__file__).parent / "data" / "wedge-400-at-rest"


@pytest.fixture(scope="module")
def heap():
    return read_run(AT_REST)


def test_lucy_kernel_has_unit_integral_and_its_half_plane_moments():
    c, n = 0.01, 400
    u = (np.arange(-n, n) + 0.5) * (c / n)
    total = sum(lucy(float(a * a + b * b), c) for a in u[::8] for b in u[::8]) * (8 * c / n) ** 2
    assert total == pytest.approx(1.0, abs=2e-3)
    assert np.sum(lucy_marginal(u, c)) * (c / n) == pytest.approx(1.0, abs=1e-4)
    m0, m1, m2 = kernel_moments_above_base(np.array([0.0, 0.5 * c, c, 2 * c]), c)
    assert m0[0] == pytest.approx(0.5, abs=1e-3) and m0[2] == pytest.approx(1.0, abs=1e-6)
    assert m1[0] > 0 and m1[2] == pytest.approx(0.0, abs=1e-9) and np.all(m2 > 0)


def _lattice(S: np.ndarray, n: int = 14, d: float = 0.004) -> Run:
    """n x n square particles of side d (m) lifted off the base, each face loaded by the force
    S n d of a uniform stress S (2x2, N/m, compression positive) at its middle; no base."""
    ix, iy = np.meshgrid(np.arange(n), np.arange(n), indexing="ij")
    ids = (ix * n + iy).ravel()
    x, y = (ix.ravel() + 0.5) * d, (iy.ravel() + 0.5) * d + 0.1
    area = np.full(n * n, d * d)
    particles = {"id": ids, "x": x, "y": y, "theta": np.zeros(n * n), "area": area, "mass": area * 5000.0,
                 "a": np.full(n * n, d), "b": np.full(n * n, d), "radius": np.full(n * n, np.nan),
                 "t_release": np.zeros(n * n)}
    rows = []
    for a in range(n):
        for b in range(n):
            for da, db in ((1, 0), (0, 1)):
                if a + da < n and b + db < n:
                    normal = np.array([da, db], dtype=float)  # from i to j
                    f_on_j = S @ normal * d
                    t = np.array([-normal[1], normal[0]])
                    i, j = a * n + b, (a + da) * n + b + db
                    px, py = (a + 0.5 + 0.5 * da) * d, (b + 0.5 + 0.5 * db) * d + 0.1
                    rows.append((i, j, px, py, *normal, f_on_j @ normal, -(f_on_j @ t)))
    c = {k: np.array(v) for k, v in zip(("i", "j", "x", "y", "nx", "ny", "fn", "ft"), zip(*rows))}
    empty = {"particle_id": np.zeros(0, dtype=np.int64), "x": np.zeros(0), "fn": np.zeros(0), "ft": np.zeros(0)}
    meta = {"g": 9.81, "particles": {"shape": "polygon"}, "material": {"rho2d": 5000.0}}
    return Run(path=Path("lattice"), meta=meta, particles=particles, base_contacts=empty, contacts=c)


def test_a_lattice_under_a_known_stress_gives_that_stress():
    S = np.array([[200.0, 50.0], [50.0, 100.0]])  # N/m, compression positive
    d = 0.004
    run = _lattice(S, d=d)
    cg = CoarseGrainedStress(cutoff=3 * d, spacing=d / 2).compute(run)
    X, Y = np.meshgrid(cg.x, cg.y)
    inside = (X > 4 * d) & (X < 10 * d) & (Y > 0.1 + 4 * d) & (Y < 0.1 + 10 * d)  # the kernel wholly inside
    got = cg.sigma[inside]  # (k, 2, 2)
    assert np.abs(got - S).max() < 0.01 * np.abs(S).max(), got.mean(axis=0)
    # the principal stresses of S: (150 +- sqrt(50^2 + 50^2)) N/m; its major direction's tilt
    assert np.allclose(cg.pressure[inside], 150.0, rtol=0.01)
    assert np.allclose(cg.shear[inside], math.hypot(50.0, 50.0), rtol=0.01)
    theta = 0.5 * math.atan2(100.0, 100.0)  # 22.5 deg from +x: the lower end leans to -x
    assert np.allclose(cg.major_tilt[inside], theta - 0.5 * math.pi, atol=0.01)
    assert np.allclose(cg.density[inside], 5000.0, rtol=0.01)


def test_the_major_tilt_is_positive_when_the_lower_end_leans_towards_plus_x():
    e = np.array([math.sin(math.radians(20)), -math.cos(math.radians(20))])  # down and to +x
    S = 300.0 * np.outer(e, e) + 100.0 * np.eye(2)
    run = _lattice(S, n=10)
    cg = CoarseGrainedStress(cutoff=0.012, spacing=0.002).compute(run)
    centre = cg.major_tilt[cg.row(0.1 + 0.02), np.argmin(np.abs(cg.x - 0.02))]
    assert math.degrees(centre) == pytest.approx(20.0, abs=0.5)


def test_the_base_line_of_a_heap_at_rest_reads_its_base_pressure_and_carries_its_weight(heap):
    cg = CoarseGrainedStress().compute(heap)
    x, syy = cg.base_line()
    on_base = float(np.sum(heap.base_contacts["fn"]))
    assert on_base == pytest.approx(cg.weight, rel=1e-3)  # the heap rests on its base
    assert np.sum(syy) * cg.spacing == pytest.approx(cg.weight, rel=0.03)
    smoothed = cg.smoothed_base_pressure(heap)
    assert np.abs(syy - smoothed).max() < 0.1 * smoothed.max()
    # without the boundary kernel the base line reads about half of it
    raw = CoarseGrainedStress(boundary="none").compute(heap)
    assert 0.4 < np.sum(raw.base_line()[1]) * raw.spacing / cg.weight < 0.6


def test_the_momentum_balance_holds_inside_a_heap_at_rest(heap):
    c = 3 * float(np.mean(2.0 * np.sqrt(heap.particles["area"] / np.pi)))
    cg = CoarseGrainedStress(cutoff=c, spacing=c / 12).compute(heap)
    weight_density = cg.density * heap.g
    inside = (cg.y[:, None] > c + 0.006) & (weight_density > 0.5 * weight_density.max())
    assert inside.sum() > 500
    res = cg.momentum_residual()[inside] / weight_density.max()
    assert np.sqrt(np.mean(res ** 2)) < 0.01 and np.abs(res).max() < 0.05, np.abs(res).max()
    # the same sums with the stress's sign flipped leave twice the weight density unbalanced
    cg.sigma = -cg.sigma
    assert np.sqrt(np.mean((cg.momentum_residual()[inside][:, 1] / weight_density.max()) ** 2)) > 1.0


def test_the_grid_and_kernel_refuse_bad_values(heap):
    with pytest.raises(AnalysisError, match="cutoff must be a positive length"):
        CoarseGrainedStress(cutoff=-1.0)
    with pytest.raises(AnalysisError, match="boundary must be one of corrected, none"):
        CoarseGrainedStress(boundary="mirror")
    with pytest.raises(AnalysisError, match="too fine for cutoff"):
        CoarseGrainedStress(cutoff=0.01, spacing=1e-5).compute(heap)


def test_fabric_of_normals_with_a_known_anisotropy_and_direction():
    rng = np.random.default_rng(3)
    a, tilt = 0.4, math.radians(15.0)  # 1 + a cos 2(phi - phi_a), the line 15 deg from vertical
    phi_a = tilt - 0.5 * math.pi  # its angle from +x (lower end towards +x)
    phi = rng.uniform(0, 2 * np.pi, 400_000)
    keep = rng.uniform(0, 1 + a, phi.size) < 1 + a * np.cos(2 * (phi - phi_a))
    nx, ny = np.cos(phi[keep]), np.sin(phi[keep])
    got_a, got_tilt = anisotropy_and_tilt(fabric_tensor(nx, ny))
    assert got_a == pytest.approx(a, abs=0.01) and math.degrees(got_tilt) == pytest.approx(15.0, abs=0.5)
    # weighting by force: forces twice as large on the normals near the major line raise a
    w = np.where(np.cos(2 * (phi[keep] - phi_a)) > 0, 2.0, 1.0)
    assert anisotropy_and_tilt(fabric_tensor(nx, ny, w))[0] > a + 0.1


def test_fabric_by_region_of_a_heap(heap):
    fab = ContactFabric().compute(heap)
    assert set(fab.regions) == {"left flank", "centre", "right flank"}
    total = sum(r["n_contacts"] for r in fab.regions.values())
    assert 0 < total <= len(heap.contacts["i"])
    for r in fab.regions.values():
        F = r["by_count"]
        assert np.trace(F) == pytest.approx(1.0) and F[0, 1] == pytest.approx(F[1, 0])
        assert 0.0 <= r["anisotropy_count"] <= 1.0
    with pytest.raises(AnalysisError, match="bounds"):
        ContactFabric(regions={"bad": (0.5, 0.1, 0.0, 1.0)})


STRESS_FILES = ("stress.csv", "stress_lines.csv", "fabric.csv", "stress.json", "stress.png", "vtk/stress.vtu")


def stress_of(run_dir, out) -> dict:
    """`heapdip-post stress RUN --out OUT` on any engine's run directory: its files exist, the
    VTK file reads back with the CSV's nodes; returns stress.json."""
    import json

    import meshio

    from postprocess.cli import main
    assert main(["stress", str(run_dir), "--out", str(out)]) == 0
    for name in STRESS_FILES:
        assert (out / name).is_file(), name
    table = np.genfromtxt(out / "stress.csv", delimiter=",", names=True)
    mesh = meshio.read(out / "vtk" / "stress.vtu")
    assert len(mesh.points) == len(table) and np.allclose(mesh.point_data["syy"], table["syy"])
    return json.loads((out / "stress.json").read_text())


def test_stress_command_writes_csv_vtk_and_figure_that_read_back(tmp_path, capsys):
    import shutil

    import meshio

    from postprocess.cli import main
    run = tmp_path / "heap"
    shutil.copytree(AT_REST, run)
    before = {p.name: p.read_bytes() for p in run.iterdir() if p.is_file()}
    assert main(["stress", str(run)]) == 0
    assert "base line carries" in capsys.readouterr().out
    for name in ("stress.csv", "stress_lines.csv", "fabric.csv", "stress.json", "stress.png", "vtk/stress.vtu"):
        assert (run / name).is_file(), name
    assert all((run / n).read_bytes() == b for n, b in before.items())  # the run's own files untouched
    import json
    meta = json.loads((run / "stress.json").read_text())
    assert abs(meta["checks"]["base_line_over_weight"] - 1.0) < 0.03
    table = np.genfromtxt(run / "stress.csv", delimiter=",", names=True)
    mesh = meshio.read(run / "vtk" / "stress.vtu")
    assert len(mesh.points) == len(table)
    assert np.allclose(mesh.point_data["syy"], table["syy"]) and np.allclose(mesh.points[:, 0], table["x"])
    fabric = np.genfromtxt(run / "fabric.csv", delimiter=",", names=True, dtype=None, encoding="utf-8")
    assert list(fabric["region"]) == ["left flank", "centre", "right flank"]
    assert main(["stress", str(run), "--cutoff", "-1"]) == 2
    assert capsys.readouterr().err.strip().count("\n") == 0  # one line
