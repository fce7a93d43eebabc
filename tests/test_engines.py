"""The engines as installed by `make setup`: each runs from the repository root and
reproduces a number it must get right. Skipped, with the reason, where an engine is absent."""
import json
import subprocess
from pathlib import Path

import pytest

from tests.engines import LIGGGHTS, YADE, requires_liggghts, requires_yade

ROOT = Path(__file__).resolve().parents[1]


def _last_line(stdout: str, tag: str) -> str:
    lines = [line for line in stdout.splitlines() if line.startswith(tag)]
    assert lines, f"no {tag} line in the engine's output:\n{stdout[-2000:]}"
    return lines[-1][len(tag):].strip()


@pytest.mark.yade
@requires_yade
def test_yade_builds_the_shared_heptagons_as_prisms():
    """Under Debian's own Python, without PYTHONPATH: YADE's prism volume, mass and moment of
    inertia about z equal the 2D generator's A t, rho2D A and rho3D t J."""
    r = subprocess.run([YADE, "-n", "-x", "yade_scripts/env_check.py", "--spec", "2-5.5x2-5.5", "--n", "6"],
                       cwd=ROOT, capture_output=True, text=True, timeout=300,
                       env={"PATH": "/usr/bin:/bin", "HOME": "/tmp"})
    assert r.returncode == 0, r.stderr[-2000:]
    rep = json.loads(_last_line(r.stdout, "HEAPDIP-ENV"))
    assert rep["n"] == 6
    assert rep["max_volume_rel_err"] < 1e-9
    assert rep["max_mass_rel_err"] < 1e-9
    assert rep["max_inertia_z_rel_err"] < 1e-9


@pytest.mark.liggghts
@requires_liggghts
def test_liggghts_sphere_comes_to_rest_on_the_plane():
    d = 0.005
    r = subprocess.run([LIGGGHTS, "-in", "liggghts_inputs/env_check.in", "-log", "none",
                        "-var", "diameter", str(d)], cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stdout[-2000:] + r.stderr[-2000:]
    fields = dict(kv.split("=") for kv in _last_line(r.stdout, "HEAPDIP-ENV").split())
    z, vz = float(fields["z"]), float(fields["vz"])
    assert 0.98 * d / 2 < z < d / 2  # resting on the plane, with a small Hertz overlap
    assert abs(vz) < 1e-6
