"""refsolver as an engine of the sweep (heapcore.engines): ``python -m refsolver run|resume``,
every heap checkpointed and resumable."""
import sys

from heapcore.config import RunConfig
from heapcore.engines import CHECKPOINT_EVERY, SweepEngine, config_flags, heap_work, polygon_config


class RefsolverEngine(SweepEngine):
    name = "refsolver"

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

    def heaps_version(self, meta):
        return meta.get("engine_version")


ENGINE = RefsolverEngine()
