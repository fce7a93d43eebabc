"""A fourth engine, from the test directory alone (issue 36): it builds a "heap" by writing a
synthetic run directory (``heapdip-post synthetic``), and registers itself with the sweep
without any change to heapcore or postprocess (tests/test_engines_registry.py)."""
import sys
from dataclasses import dataclass

from heapcore.engines import SweepEngine
from heapcore.errors import ConfigError


@dataclass
class ToyConfig:
    seed: int
    out: str
    angle: float = 30.0  # degrees: the flanks' angle
    base_particles: int = 60


class ToyEngine(SweepEngine):
    name = "toy"
    takes_base = False

    def config(self, keys, seed, out):
        bad = sorted(set(keys) - {"angle", "base_particles"})
        if bad:
            raise ConfigError(f"unknown toy key(s) {', '.join(bad)}")
        cfg = ToyConfig(seed=seed, out=out, **keys)
        if not 5.0 <= cfg.angle <= 60.0:
            raise ConfigError(f"angle = {cfg.angle!r} must be from 5 to 60 degrees")
        return cfg

    def start(self, job, threads):
        c = job.cfg
        return [sys.executable, "-m", "postprocess", "synthetic", str(job.out), "--angle", str(c.angle),
                "--base-particles", str(c.base_particles), "--seed", str(c.seed), "--dip", "0", "--overwrite"]

    def work(self, job):
        return float(job.cfg.base_particles)


ENGINE = ToyEngine()
