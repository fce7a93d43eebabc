"""The layered sequence's rule (heapcore.protocols.layer_widths): every particle goes into a
layer. Until refsolver 0.2.1 the rule assumed a packing that the layer spacing does not give, so
a quarter of the paper's 3400 particles were left over and put on the apex one at a time: a
point-source cap on a layered heap, and 43 s of simulated time instead of 4."""
import json
import math

import numpy as np
import pytest

import heapcore

from refsolver import __version__, run as R
from heapcore.config import RunConfig
from heapcore.particles import generate
from heapcore.progress import Progress
from heapcore.protocols import build_heap, layer_count, layer_widths, plan_release
from heapcore.ensemble import Job


@pytest.mark.parametrize("n, spec", [(3400, "4x4-5.5"), (150, "4x4-5.5"), (20, "4x5")])
def test_the_layers_hold_every_particle_on_the_narrowest_base(n, spec):
    parts = generate(spec, n, 1)
    cfg = RunConfig(protocol="layered", particles=spec, n=n, seed=1)
    spacing = 2.3 * float(parts.circumradius.max())
    widths, record = layer_widths(cfg, parts.mean_diameter, spacing)
    counts = [layer_count(w, spacing) for w in widths]
    assert sum(counts) >= n > sum(counts[:-1])  # all of them, and the top layer is needed
    tan_a = math.tan(math.radians(cfg.layer_angle_deg))
    assert record["W_0_m"] < math.sqrt(4 * n * record["h_m"] * spacing / tan_a) + 2 * spacing
    assert np.allclose(np.diff(widths), -2 * record["h_m"] / tan_a)
    assert record["n_layers"] == len(widths) and record["spacing_m"] == spacing
    # the stack of layers rises at about the layer angle: 45 degrees
    stack = math.degrees(math.atan(len(widths) * record["h_m"] / (0.5 * widths[0])))
    assert stack == pytest.approx(cfg.layer_angle_deg, abs=7)
    if n == 3400:  # under the old rule, 864 came one at a time after 67 layers
        assert len(widths) == 77


def test_a_layered_heap_releases_one_batch_per_layer():
    cfg = RunConfig(protocol="layered", particles="4x4-5.5", n=40, seed=2, drop_height=0.1,
                    settle_max_time=0.1, average_time=0.01, threads=1)
    s = R._setup(cfg)
    events, layers, rate, after = plan_release(s.sim, cfg)
    build_heap(s.sim, cfg, events, Progress(s.sim, cfg.n, rate, after, None))
    t, per_layer = np.unique(np.round(s.sim.t_release, 9), return_counts=True)
    assert s.sim.n_active == cfg.n
    assert len(t) == layers["n_layers"]  # one release time per layer, none left over
    assert list(per_layer) == sorted(per_layer, reverse=True)  # narrower upwards
    assert np.allclose(np.diff(t), cfg.layer_settle_time, atol=0.011)  # each layer settles first


@pytest.mark.parametrize("version, protocol, state", [
    (__version__, "layered", "complete"),
    ("0.3.9", "wedge", "complete"),  # declared the same heaps (SAME_HEAPS, set below)
    ("0.3.9", "layered", "other-version"),  # declared for the wedge alone
    ("0.3.0", "wedge", "other-version"),  # 0.4.0's overlap kernel rounds differently
    ("0.1.0", "wedge", "other-version"),  # the paper's time step: not the same heap either
])
def test_a_sweep_keeps_the_runs_of_earlier_versions_that_are_the_same_heaps(tmp_path, monkeypatch, version,
                                                                            protocol, state):
    monkeypatch.setattr(heapcore, "SAME_HEAPS", {"0.3.9": ("wedge",)})
    cfg = RunConfig(protocol=protocol, out=str(tmp_path / "run"))
    (tmp_path / "run").mkdir()
    (tmp_path / "run" / "run.json").write_text(json.dumps(
        {"status": "complete", "engine": "refsolver", "engine_version": version, "protocol": protocol}))
    assert Job("x", 1, cfg).state() == state
