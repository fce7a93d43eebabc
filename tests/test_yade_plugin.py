"""The area-overlap law as a YADE plugin for any 2D scene (issue 37, yade_scripts/plugin.py): the
box recipe of docs/yade.md run from outside the repository and read by heapdip-post, a heptagon on
a tilted plane (stays, slides or rolls), a moving wall, and the error for a body the law does not
know. Marker ``yade``; each runs a YADE script in a subprocess, from a temporary directory, with
the repository on PYTHONPATH only (docs/yade.md)."""
import json
import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from heapcore.contract import read_run
from tests.engines import YADE, requires_yade

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples" / "yade"
pytestmark = [pytest.mark.yade, requires_yade]


def _yade(script: Path, *args, cwd: Path, timeout=300):
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    return subprocess.run([YADE, "-n", "-x", str(script), *map(str, args)], cwd=cwd, env=env,
                          capture_output=True, text=True, timeout=timeout)


def _lines(r):
    assert r.returncode == 0, r.stdout[-2000:] + r.stderr[-2000:]
    return [json.loads(ln) for ln in r.stdout.splitlines() if ln.startswith("{")]


def _recipe(name: str) -> str:
    """The code block of docs/yade.md that follows ``<!-- recipe: name -->``."""
    doc = (ROOT / "docs" / "yade.md").read_text()
    m = re.search(rf"<!-- recipe: {name} -->\s*```python\n(.*?)```", doc, re.S)
    assert m, f"docs/yade.md has no recipe {name}"
    return m.group(1)


def test_the_box_recipe_of_the_docs_runs_outside_the_repository_and_heapdip_post_reads_it(tmp_path):
    script = tmp_path / "fill_box.py"
    script.write_text(_recipe("fill_box"))
    assert script.read_text() == (EXAMPLES / "fill_box.py").read_text(), "docs/yade.md and examples/yade differ"
    r = _yade(script, "box", cwd=tmp_path)
    assert r.returncode == 0, r.stdout[-2000:] + r.stderr[-2000:]
    run = read_run(tmp_path / "box")
    x, y = run.particles["x"], run.particles["y"]
    assert len(x) == 50
    assert (np.abs(x) < 0.06).all() and (y > 0).all() and (y < 0.05).all()  # in the box, slumped
    weight = 9.81 * run.particles["mass"].sum()
    floor = run.base_contacts["fn"].sum()
    assert 0.5 * weight < floor < 1.05 * weight  # the side walls carry the rest by friction
    for cmd in ("profile", "vtk"):
        p = subprocess.run([sys.executable, "-m", "postprocess", cmd, str(tmp_path / "box")], cwd=ROOT,
                           capture_output=True, text=True, timeout=120)
        assert p.returncode == 0, p.stderr[-1500:]
    assert (tmp_path / "box" / "summary.json").is_file()
    assert any((tmp_path / "box" / "vtk").iterdir())


def test_a_heptagon_on_a_tilted_plane_stays_slides_or_rolls_as_mu_and_its_shape_say(tmp_path):
    """Sliding at tan(alpha) > mu; a regular heptagon tips over its edge at 180/7 = 25.7 deg."""
    cases = {(8.0, 0.2): "stays", (18.0, 0.2): "slides", (20.0, 0.9): "stays", (32.0, 0.9): "rolls"}
    out = _lines(_yade(EXAMPLES / "tilted_plane.py", *(f"{a}:{m}" for a, m in cases), cwd=tmp_path))
    got = {}
    for rec in out:
        moved, turned = abs(rec["dx_m"]), abs(rec["turn_rad"])
        got[(rec["alpha_deg"], rec["mu"])] = ("rolls" if turned > 2 * np.pi / 7 else
                                             "slides" if moved > 1e-3 else "stays" if moved < 1e-4 else "?")
    assert got == cases


def test_a_moving_wall_carries_the_particles_and_its_work_is_energy_brought_in(tmp_path):
    (rec,) = _lines(_yade(EXAMPLES / "moving_wall.py", cwd=tmp_path))
    assert rec["plate_m"] == pytest.approx([0.002, 0.004], rel=1e-3)  # 0.2 s at (0.01, 0.02) m/s
    for dx, dy in rec["moved_m"]:
        assert dy == pytest.approx(0.004, abs=1e-4)  # carried up with the plate
        assert dx == pytest.approx(0.002, abs=1e-4)  # and along, by friction
    assert rec["wall_work_J"] > 0.0
    assert rec["plate_force_N"][1] < 0.0  # the particles push the plate down


@pytest.mark.parametrize("body, message", [
    ("utils.sphere((0, 0.05, 0), 0.002)", r"body 1 \(Sphere\): the area-overlap law knows"),
    ("utils.wall(0.03, axis=0)", r"body 1 \(Wall, axis 0, sense 0\)"),
])
def test_a_body_the_law_does_not_know_is_an_error_naming_it(tmp_path, body, message):
    script = tmp_path / "bad.py"
    script.write_text("import sys\nfrom yade_scripts.plugin import AreaOverlap, prism\n"
                      "law = AreaOverlap()\n"
                      "O.engines = [ForceResetter(), law.engine, NewtonIntegrator(damping=0.0, gravity=(0, -9.81, 0))]\n"
                      "prism([(0, 0), (0.004, 0), (0.002, 0.003)], y=0.01)\n"
                      f"O.bodies.append({body})\n"
                      "O.dt = 1e-5\n"
                      "O.run(100, True)\nprint('stopped early', O.iter < 100, 'error', law.error is not None)\n"
                      "sys.stdout.flush()\nimport os\nos._exit(0)\n")
    r = _yade(script, cwd=tmp_path, timeout=120)
    assert re.search(message, r.stderr), r.stderr[-1500:]
    assert "stopped early True error True" in r.stdout  # the law paused the run at its first step


def test_a_scene_saved_by_the_law_resumes_to_the_same_positions_bit_for_bit(tmp_path):
    script, ck = EXAMPLES / "resume_box.py", tmp_path / "box.npz"
    (straight,) = _lines(_yade(script, "straight", 200, ck, cwd=tmp_path))
    _lines(_yade(script, "save", 200, ck, cwd=tmp_path))
    (resumed,) = _lines(_yade(script, "resume", 200, ck, cwd=tmp_path))
    assert resumed == straight


def test_particles_appended_while_it_runs_are_taken_up(tmp_path):
    (rec,) = _lines(_yade(EXAMPLES / "pour.py", 6, cwd=tmp_path))
    assert rec["error"] is None and rec["n"] == 6
    assert rec["ymax_m"] < 0.015  # all six came down onto the pile


@pytest.mark.parametrize("given, flag", [("Y=-1e7", ["--Y=-1e7"]), ("mu=11", ["--mu", "11"]),
                                         ("gamma_n=float('nan')", ["--gamma-n", "nan"])])
def test_a_value_out_of_range_gets_the_command_lines_one_line(tmp_path, given, flag):
    """AreaOverlap checks its values with the command line's checks (heapcore.config): the same
    message, one line, status 2, before any step."""
    script = tmp_path / "bad_value.py"
    script.write_text(f"from yade_scripts.plugin import AreaOverlap\nlaw = AreaOverlap({given})\nprint('made')\n")
    r = _yade(script, cwd=tmp_path, timeout=120)
    cli = subprocess.run([sys.executable, "-m", "refsolver", "run", *flag, "--out", str(tmp_path / "r")],
                         cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert cli.returncode == 2 and r.returncode == 2, (cli.stderr, r.stderr[-800:])
    message = cli.stderr.strip().splitlines()[-1].split("error: ", 1)[1]
    errors = [ln for ln in r.stderr.splitlines() if "error" in ln.lower() or "Traceback" in ln]
    assert errors == [f"heapdip: error: {message}"], r.stderr[-800:]
    assert "made" not in r.stdout
