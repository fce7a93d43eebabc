"""Blow-up detection (issue 6, item 2): each detector triggered by a crafted case, the run
ending as failed with one line naming the step, the time and the particle."""
import json

import pytest

from heapcore.config import RunConfig, paper_dt, stable_dt
from polycontact.forces import FORCE_POINT_CENTROID
from heapcore.particles import generate
from heapcore.errors import EngineError
from refsolver.run import run
from refsolver.simulation import Material, Simulation


def _sim(n=2):
    parts = generate("4x5", n, 1)
    m = Material(force_point=FORCE_POINT_CENTROID)
    return Simulation(parts, m, stable_dt(parts.mass(m.rho2d).min(), m.Y), skin=0.0014)


def test_particles_created_inside_each_other():
    sim = _sim()
    sim.activate(0.0, 0.05, 0.0, 0.0, 0.0, 0.0, 0.0)
    with pytest.raises(EngineError, match=r"blow-up at step 0, .*particle 1 was created overlapping "
                                          r"particle 0 by 89%"):
        sim.activate(0.0003, 0.05, 0.2, 0.0, 0.0, 0.0, 0.0)


def test_particle_thrown_out_of_the_domain():
    sim = _sim(1)
    sim.activate(0.0, 0.05, 0.0, 2000.0, 0.0, 0.0, 0.0)  # 2 km/s: 10 m in 5 ms
    with pytest.raises(EngineError, match=r"particle 0 left the domain at x = 1\d\.?\d* m"):
        sim.run(2000)


def _run_layered_at(dt_over_rule, out):
    """A layered heap of 20 with a time step dt_over_rule times the paper's rule."""
    parts = generate("4x4-5.5", 20, 1)
    rule = paper_dt(float(parts.mass(5000.0).min()), 1e7)
    cfg = RunConfig(protocol="layered", particles="4x4-5.5", n=20, seed=1, force_point="centroid",
                    dt=dt_over_rule * rule, force_dt=True, settle_max_time=0.5, out=str(out))
    path = run(cfg, progress_stream=None)
    return path, json.loads((path / "run.json").read_text())


def test_time_step_far_above_the_rule_fails_the_run(tmp_path):
    path, meta = _run_layered_at(30, tmp_path / "run")
    assert meta["status"] == "failed"
    assert meta["status_reason"].startswith("blow-up at step ") and "particle" in meta["status_reason"]
    assert "\n" not in meta["status_reason"]


def test_energy_appearing_from_nowhere_is_caught():
    sim = _sim(1)
    sim.activate(0.0, 0.05, 0.0, 0.0, 0.0, 0.0, 0.0)
    sim.run(10)  # falling: potential energy turns into kinetic, the sum stays
    sim.state.motion[1, 0, 0] = 0.5 * sim.dt  # a kick of 0.5 m/s that nothing put in
    with pytest.raises(EngineError, match=r"at step 20, .*the particles hold .* J, more than the "
                                          r".* J brought in \(\+10% allowed\); particle 0 has the most"):
        sim.run(10)


def test_rising_energy_fails_the_run_and_keeps_the_last_good_checkpoint(tmp_path):
    """dt 8 times the paper's rule: the energy grows before any overlap gets deep."""
    path, meta = _run_layered_at(8, tmp_path / "run")
    assert meta["status"] == "failed"
    assert "more than the" in meta["status_reason"] and "brought in" in meta["status_reason"]
    assert (path / "checkpoint.npz").is_file()
    from heapcore.config import ConfigError
    from refsolver.run import resume
    with pytest.raises(ConfigError, match=r"status 'failed' \(its last good checkpoint is kept\)"):
        resume(path, progress_stream=None)
