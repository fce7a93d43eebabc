"""refsolver as an engine of the sweep (heapcore.engines): ``python -m refsolver run|resume``,
every heap checkpointed and resumable."""
import sys

from heapcore.config import RunConfig
from heapcore.engines import CHECKPOINT_EVERY, SweepEngine, config_flags, heap_work, polygon_config


class RefsolverEngine(SweepEngine):
    name = "refsolver"
    heptagons = True

    def config(self, keys, seed, out):
        return polygon_config(RunConfig, keys, seed, out)

    def start(self, job, threads):
        return [sys.executable, "-m", "refsolver", "run", *config_flags(job.cfg), "--threads", str(threads),
                "--out", str(job.out), "--checkpoint-every", str(CHECKPOINT_EVERY), "--quiet"]

    def resumes(self, job):
        return True

    def resume(self, job, threads):
        return [sys.executable, "-m", "refsolver", "resume", str(job.out), "--threads", str(threads),
                "--checkpoint-every", str(CHECKPOINT_EVERY), "--quiet"]

    def work(self, job):
        return heap_work(job.cfg)

    def configuration_parts(self, meta):
        """The integrator when it is not the paper's Gear (refsolver 0.3 and later choose one),
        and a time step other than the integrator's default, which 0.3 and later record as
        dt_fraction only then."""
        chosen = meta.get("config", {})
        parts, words = {}, []
        integrator = chosen.get("integrator", "gear")
        if integrator != "gear":
            parts["integrator"] = integrator
            words.append(integrator)
        if "integrator" in chosen and chosen.get("dt_fraction") is not None:
            words.append(f"dt {chosen['dt_fraction']:g} x the paper's rule")
        return parts, words

    def heaps_version(self, meta):
        return meta.get("engine_version")


ENGINE = RefsolverEngine()
