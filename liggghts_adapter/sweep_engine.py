"""LIGGGHTS as an engine of the sweep (heapcore.engines): liggghts_inputs/heap.in through the
adapter, ``python -m liggghts_adapter run`` under the sweep's own Python (sys.executable), which
checks N, NP and OUT itself and converts the output into the run directory. A LIGGGHTS heap does
not resume: an unfinished one starts again. Its [[config]] keys are n, np (MPI ranks) and vars
(the deck's variables), checked as the adapter checks them; its seeds are primes above 10000,
which the deck's random streams need."""
import shutil
import sys
from dataclasses import dataclass

from heapcore.engines import SweepEngine
from heapcore.errors import ConfigError
from liggghts_adapter.heap import rank_count, sphere_count

KEYS = ("n", "np", "vars")


def is_liggghts_seed(seed: int) -> bool:
    """LIGGGHTS' random streams take a prime above 10000."""
    return seed > 10000 and all(seed % d for d in range(2, int(seed ** 0.5) + 1))


@dataclass
class LiggghtsHeapConfig:
    """One LIGGGHTS heap of a sweep: the deck's own defaults hold for every variable not in vars."""
    n: int
    seed: int
    out: str
    np: int = 1
    vars: dict | None = None


class LiggghtsEngine(SweepEngine):
    name = "liggghts"
    binaries = ("liggghts", "lmp")
    takes_base = False  # the deck has variables of its own, not RunConfig's keys

    def config(self, keys, seed, out):
        bad = sorted(set(keys) - set(KEYS))
        if bad:
            raise ConfigError(f"unknown LIGGGHTS key(s) {', '.join(bad)} ({', '.join(KEYS)})")
        n, np_ = keys.get("n"), keys.get("np", 1)
        for value in (n, np_):
            if not isinstance(value, int) or isinstance(value, bool):  # a TOML float or text: not a count
                raise ConfigError(f"n = {n!r} and np = {np_!r} must be whole numbers (spheres, MPI ranks)")
        n, np_ = sphere_count(n), rank_count(np_)  # the adapter's own checks
        if not isinstance(keys.get("vars", {}), dict):
            raise ConfigError("vars must be a table of the deck's variables")
        if not is_liggghts_seed(seed):
            raise ConfigError(f"seed {seed} must be a prime above 10000 (LIGGGHTS requires it)")
        return LiggghtsHeapConfig(n=n, seed=seed, out=out, np=np_, vars=dict(keys.get("vars", {})))

    def start(self, job, threads):
        raw = job.out.parent / f"{job.out.name}.liggghts"
        if raw.is_dir() and not (job.out / "run.json").is_file():
            shutil.rmtree(raw)  # the raw output of a run that did not finish is not a result
        c = job.cfg
        variables = [a for k, v in sorted(c.vars.items()) for a in ("-var", k, str(v))]
        return [sys.executable, "-m", "liggghts_adapter", "run", str(c.n), str(job.out.absolute()),
                str(c.np), "-var", "seed", str(c.seed), *variables]

    def work(self, job):
        """N times the deck's steps at its defaults (dt 2e-5 s; the pour at its rate, 2 s of
        settling): a rough weight for the progress line."""
        v = job.cfg.vars
        n, rate, dt = job.cfg.n, float(v.get("rate", 30)), float(v.get("dt", 2e-5))
        return (n / rate + float(v.get("settle_max", 2.0))) / dt * n


ENGINE = LiggghtsEngine()
