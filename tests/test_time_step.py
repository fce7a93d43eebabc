"""refsolver's time step: for Gear half the paper's rule, because at the rule itself the Gear
corrector is unstable for strongly damped modes; leapfrog is stable at the rule itself
(heapcore.config.stable_dt, docs/refsolver.md "The time step").
"""
import numpy as np
import pytest

from refsolver import run as R
from heapcore.config import GEAR_DT_FRACTION, RunConfig, paper_dt, time_step
from refsolver.gear import correct, predict
from refsolver.leapfrog import kick_drift
from heapcore.progress import Progress
from heapcore.protocols import build_heap, plan_release
from refsolver.stability import amplification, stability_limit


def _damped_oscillator_growth(omega_dt, zeta, steps=2000):
    """Amplitude after/before of x'' = -w^2 x - 2 zeta w x' under the two-iteration Gear
    corrector of refsolver.dynamics (the velocity, like the model's dampers, from r1 / dt)."""
    dt, w = 1.0, omega_dt
    r = np.zeros((6, 1, 3))
    r[0, 0, 0] = 1.0
    pred, corr, acc = np.zeros_like(r), np.zeros_like(r), np.zeros((1, 3))

    def force(s):
        acc[0, 0] = -w * w * s[0, 0, 0] - 2 * zeta * w * s[1, 0, 0] / dt

    for _ in range(steps):
        predict(r, 1, pred)
        force(pred)
        correct(pred, acc, dt, 1, corr)
        force(corr)
        correct(pred, acc, dt, 1, r)
    return np.hypot(r[0, 0, 0], r[1, 0, 0] / w)


def _damped_oscillator_growth_leapfrog(omega_dt, zeta, steps=2000):
    """The same under leapfrog, the damping from the half-step velocity v_{n-1/2} as in
    refsolver.dynamics.advance_leapfrog."""
    dt, w = 1.0, omega_dt
    r = np.zeros((6, 1, 3))
    r[0, 0, 0] = 1.0
    acc = np.zeros((1, 3))
    for _ in range(steps):
        acc[0, 0] = -w * w * r[0, 0, 0] - 2 * zeta * w * r[1, 0, 0] / dt
        kick_drift(r, acc, dt, 1)
    return np.hypot(r[0, 0, 0], r[1, 0, 0] / w)


def test_leapfrog_is_stable_for_that_mode_at_the_papers_rule():
    assert _damped_oscillator_growth_leapfrog(0.6, 0.75) < 1e-50  # decays where Gear grows
    assert _damped_oscillator_growth_leapfrog(0.95, 0.75) < 1e-10  # limit about 1.0 at zeta 0.75
    assert _damped_oscillator_growth_leapfrog(1.1, 0.75) > 1e3
    assert _damped_oscillator_growth_leapfrog(0.6, 0.0) == pytest.approx(1.0, abs=0.2)  # undamped: kept


def test_gear_corrector_is_unstable_for_a_strongly_damped_mode_at_the_papers_rule():
    # a heptagon caged by several contacts turns against their tangential springs and dampers:
    # damping ratio about 0.75 at omega dt about 0.6 at the paper's rule (config.stable_dt)
    assert _damped_oscillator_growth(0.6, 0.75) > 1e3  # grows: at the paper's rule
    assert _damped_oscillator_growth(0.3, 0.75) < 1e-50  # decays: at half of it
    assert _damped_oscillator_growth(0.3, 0.0) == pytest.approx(1.0, abs=1e-2)  # undamped: kept


def test_the_linear_stability_limit_is_where_the_kernels_oscillator_starts_to_grow():
    """refsolver.stability's limit of Gear with two correctors against a direct run of the same
    corrector: a mode of damping ratio 0.75 (the caged rotation under the paper's tangential
    damping) is stable up to w dt = 0.55, one of 0.19 (the later code's damping, a quarter of it)
    up to 1.12; one corrector alone, up to 0.11 and 0.35; leapfrog, up to 1.0 at 0.75."""
    for zeta, limit, one in ((0.75, 0.552, 0.107), (0.19, 1.122, 0.348)):
        w = stability_limit(zeta)
        assert w == pytest.approx(limit, abs=2e-3)
        assert stability_limit(zeta, correctors=1) == pytest.approx(one, abs=2e-3)
        assert _damped_oscillator_growth(0.95 * w, zeta) < 1.0 < _damped_oscillator_growth(1.05 * w, zeta)
    assert stability_limit(0.75, "leapfrog") == pytest.approx(1.0, abs=2e-3)
    assert amplification(0.6, 0.75) > 1.0 > amplification(0.6, 0.19)  # at the paper's rule


def test_default_dt_is_half_the_papers_rule_for_gear_and_the_rule_for_leapfrog():
    cfg = RunConfig()
    assert time_step(cfg, 0.05) == pytest.approx(GEAR_DT_FRACTION * paper_dt(0.05, cfg.Y))
    assert GEAR_DT_FRACTION == 0.5
    assert time_step(RunConfig(integrator="leapfrog"), 0.05) == pytest.approx(paper_dt(0.05, cfg.Y))
    assert paper_dt(0.05, 1e7) == pytest.approx(0.1 * np.pi * np.sqrt(0.05 / 1e7))


def _caged_heap(integrator="gear", **law):
    """A layered heap of 60 monodisperse heptagons (most of them caged), built at the default dt
    of its integrator under the law's switches ``law``."""
    cfg = RunConfig(protocol="layered", particles="4x5", n=60, seed=1, drop_height=0.1,
                    settle_max_time=0.3, threads=1, integrator=integrator, **law)
    s = R._setup(cfg)
    s.sim.guard = None
    events, _, rate, after = plan_release(s.sim, cfg)
    build_heap(s.sim, cfg, events, Progress(s.sim, cfg.n, rate, after, None))
    return s


def _median_turn_deg(setup, fraction, seconds=0.5):
    """Median |rotation| of the particles over ``seconds`` when the built heap goes on at
    ``fraction`` of the paper's rule (the integrator's state rescaled to the new dt)."""
    moved = setup.sim.at_time_step(fraction * paper_dt(setup.m_min, setup.cfg.Y))
    before = moved.positions()[:, 2].copy()
    moved.run(round(seconds / moved.dt))
    return float(np.degrees(np.median(np.abs(moved.positions()[:, 2] - before))))


def test_a_caged_heap_rests_at_the_default_dt_and_keeps_turning_at_the_papers_rule():
    setup = _caged_heap()
    assert _median_turn_deg(setup, GEAR_DT_FRACTION) < 0.02
    assert _median_turn_deg(setup, 1.0) > 0.3


def test_a_caged_heap_rests_under_leapfrog_at_the_papers_rule():
    assert _median_turn_deg(_caged_heap("leapfrog"), 1.0) < 0.02


def test_a_caged_heap_rests_under_gear_at_the_papers_rule_with_the_later_tangential_damping():
    """The paper's own claim, Gear with two correctors at its rule, holds under the author's later
    tangential law (damping x 0.25, the spring cut on its own): the caged rotation's damping ratio
    falls from about 0.75 to 0.19, where the corrector's limit is w dt = 1.12, not 0.55."""
    setup = _caged_heap(tangential_damping=0.25, tangential_cut="spring")
    assert setup.dt == pytest.approx(paper_dt(setup.m_min, setup.cfg.Y))  # its default: the rule
    assert _median_turn_deg(setup, 1.0) < 0.02


def test_progress_eta_follows_the_recent_cost_per_particle_step():
    """The ETA projects the work left at the last window's cost: a heap whose cost per
    particle-step halved an hour in is not projected at the run's average."""
    from types import SimpleNamespace
    sim = SimpleNamespace(time=0.0, dt=1e-5, n_active=1000, step=0, particle_steps=0)
    clock = {"t": 0.0}
    bar = Progress(sim, 2000, 200.0, 5.0, None, window=120.0, clock=lambda: clock["t"])
    for second in range(1, 7201):  # an hour at 10 us per particle-step, then an hour at 5 us
        sim.particle_steps += int(1e5 if second <= 3600 else 2e5)
        clock["t"] = float(second)
        eta = bar.eta(clock["t"])
    assert eta == pytest.approx(bar.particle_steps_left() * 5e-6, rel=0.01)
    early = Progress(sim, 2000, 200.0, 5.0, None, window=120.0, clock=lambda: 7200.0)
    sim.particle_steps += 1000
    assert early.cost(7210.0) == pytest.approx(10.0 / 1000)  # shorter than the window: the run so far


@pytest.mark.parametrize("status, word", [("complete", "done"), ("interrupted", "stopped"), ("failed", "failed")])
def test_progress_ends_with_what_became_of_the_run(status, word):
    """The last line says done only for a complete run (a SIGTERM used to end in "done ... ETA 0")."""
    import io
    from types import SimpleNamespace
    sim = SimpleNamespace(time=1.0, dt=1e-5, n_active=10, step=100, particle_steps=1000)
    out = io.StringIO()
    Progress(sim, 20, 200.0, 5.0, out).close(status)
    last = out.getvalue().strip().split("\r")[-1]
    assert last.startswith(word) and "ETA ~-" in last
