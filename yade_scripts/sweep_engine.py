"""YADE as an engine of the sweep (heapcore.engines): ``yade_scripts/heap.py`` under
tools/yade-repeatable (the same input, the same files); a polygon2d heap checkpoints and resumes,
a cgal heap starts again. Imports no YADE."""
from pathlib import Path

from heapcore.engines import CHECKPOINT_EVERY, SweepEngine, config_flags, heap_work, polygon_config
from yade_scripts.heap_config import YadeHeapConfig, contact_force_point

ROOT = Path(__file__).resolve().parents[1]


class YadeEngine(SweepEngine):
    name = "yade"
    binaries = ("yade",)
    heptagons = True

    def config(self, keys, seed, out):
        return contact_force_point(polygon_config(YadeHeapConfig, keys, seed, out))

    def _yade(self, threads):
        return [str(ROOT / "tools" / "yade-repeatable"), f"-j{threads}", "-n", "-x", str(ROOT / "yade_scripts" / "heap.py")]

    def start(self, job, threads):
        return [*self._yade(threads), *config_flags(job.cfg), "--out", str(job.out), "--overwrite",
                "--checkpoint-every", str(CHECKPOINT_EVERY), "--quiet"]

    def resumes(self, job):
        return job.cfg.contact == "polygon2d"

    def resume(self, job, threads):
        return [*self._yade(threads), "--resume", str(job.out), "--checkpoint-every", str(CHECKPOINT_EVERY),
                "--quiet"]

    def work(self, job):
        return heap_work(job.cfg)

    def configuration_parts(self, meta):
        """polygon2d, YADE's compiled contact engine (issue 22); cgal's runs, and those written
        before the choice, keep their keys. YADE has one integrator, its own leapfrog."""
        if meta.get("yade", {}).get("contact") == "polygon2d":
            return {"contact": "polygon2d"}, ["polygon2d"]
        return {}, []

    def heaps_version(self, meta):
        """A YADE run's recorded heapcore (None for one written before it was recorded)."""
        return (meta.get("code") or {}).get("heapcore")


ENGINE = YadeEngine()
