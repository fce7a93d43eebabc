"""Sweeps: a grid of configurations and seeds, run as resumable heaps (issue 8).

``python -m refsolver sweep SWEEP.toml`` expands the file into runs, one run directory each;
skips the complete ones, resumes the interrupted ones from their checkpoints, starts the rest;
runs them as ``python -m refsolver run|resume`` processes, on the local cores (default: one
single-thread run per core) or, given ``--scheduler ADDRESS``, on a Dask distributed cluster
that shares the file system. One progress line covers the whole sweep. ``--hours H`` (or Ctrl-C,
or SIGTERM) stops it: every running heap checkpoints and stops, and the next call goes on.

SWEEP.toml::

    [sweep]
    out = "runs/paper"            # run directories: OUT/<config name>[-<key>-<value>...]/seed-<seed>
    seeds = [1, 2, 3, 4, 5]
    measured = "docs/data/paper/runs.csv"   # optional: a study's runs.csv (postprocess.study);
                                  # a heap listed there whose directory is gone is done ("measured")
    [base]                        # RunConfig keys shared by all configurations
    settle_max_time = 5.0
    [grid]                        # optional: every combination, applied to every configuration
    mu = [0.3, 0.6]
    [[config]]                    # one table per configuration: a name and RunConfig keys
    name = "wedge-4x5"
    protocol = "wedge"
    particles = "4x5"
    n = 2600
"""
from __future__ import annotations

import csv
import functools
import itertools
import json
import math
import os
import signal
import subprocess
import sys
import time
from dataclasses import dataclass, fields
from pathlib import Path

from refsolver import __version__, same_heaps
from refsolver.config import ConfigError, RunConfig, read_toml, validate
from refsolver.progress import hms
from refsolver.run_lock import is_held

CHECKPOINT_EVERY = 60.0  # s: sweeps checkpoint often, so that the progress line moves


@dataclass
class Job:
    """One heap of the sweep."""
    name: str  # configuration label, e.g. wedge-4x5 or wedge-4x5-mu-0.3
    seed: int
    cfg: RunConfig
    measured: bool = False  # listed in the sweep's ``measured`` study: built on another machine

    @property
    def out(self) -> Path:
        return Path(self.cfg.out)

    def state(self) -> str:
        """new (no directory, or an empty one), measured (no directory, but the heap is in the
        sweep's committed study), interrupted (a checkpoint to resume from), complete, failed,
        foreign (files that are not a resumable run: left alone), or other-version (a run of
        another refsolver version, whose defaults may differ: left alone)."""
        if not self.out.exists() or not any(self.out.iterdir()):
            return "measured" if self.measured else "new"
        try:
            meta = json.loads((self.out / "run.json").read_text())
            status, version = meta["status"], meta.get("engine_version")
        except (OSError, ValueError, KeyError, TypeError):
            return "foreign"
        if not same_heaps(version, meta.get("protocol")):
            return "other-version"
        if status == "interrupted" and not (self.out / "checkpoint.npz").is_file():
            return "foreign"
        return status if status in ("complete", "failed", "interrupted") else "foreign"

    def command(self, threads: int) -> list[str]:
        py = [sys.executable, "-m", "refsolver"]
        every = ["--checkpoint-every", str(CHECKPOINT_EVERY), "--quiet"]
        if self.state() == "interrupted":
            return [*py, "resume", str(self.out), "--threads", str(threads), *every]
        args = []
        for f in fields(RunConfig):
            v = getattr(self.cfg, f.name)
            if f.name in ("out", "threads", "overwrite") or v is None:
                continue
            args += [f"--{f.name.replace('_', '-')}", str(v).lower() if isinstance(v, bool) else str(v)]
        return [*py, "run", *args, "--threads", str(threads), "--out", str(self.out), *every]

    @functools.cached_property
    def work(self) -> float:
        """Estimated particle-steps of the whole heap: the release (the wedge at its rate; the
        layered sequence at about ten particles a layer), then all of settle_max_time."""
        c = self.cfg
        from refsolver.particles import generate
        from refsolver.config import time_step
        dt = time_step(c, float(generate(c.particles, c.n, c.seed).mass(c.rho2d).min()))
        release = c.n / c.release_rate if c.protocol == "wedge" else c.n * c.layer_settle_time / 10
        return (0.5 * release + c.settle_max_time + c.average_time) / dt * c.n

    def work_done(self) -> float:
        try:
            return float(json.loads((self.out / "run.json").read_text())["performance"]["particle_steps"])
        except (OSError, ValueError, KeyError, TypeError):
            return 0.0


def expand(path, only: list[str] | None = None) -> list[Job]:
    """The jobs of a sweep file, every configuration and grid point, each seed; with ``only``,
    those of the named [[config]] tables alone."""
    data = read_toml(path)
    unknown = sorted(set(data) - {"sweep", "base", "grid", "config"})
    if unknown:
        raise ConfigError(f"{path}: unknown table(s) {', '.join(unknown)} (sweep, base, grid, config)")
    sweep = data.get("sweep", {})
    out, seeds = sweep.get("out"), sweep.get("seeds")
    if not isinstance(out, str) or not out:
        raise ConfigError(f"{path}: [sweep] needs out = \"a directory\"")
    if not (isinstance(seeds, list) and seeds and all(isinstance(s, int) and s >= 0 for s in seeds)):
        raise ConfigError(f"{path}: [sweep] needs seeds = [non-negative integers]")
    configs = data.get("config", [])
    if not configs:
        raise ConfigError(f"{path}: no [[config]] table")
    grid = data.get("grid", {})
    for key, values in grid.items():
        if not (isinstance(values, list) and values):
            raise ConfigError(f"{path}: [grid] {key} must be a non-empty list")
    names = {f.name for f in fields(RunConfig)} - {"out", "seed", "overwrite", "threads"}
    points = []  # (label, keys) of every configuration and grid point
    names_seen = []
    for config in configs:
        config = dict(config)
        name = config.pop("name", None)
        if not isinstance(name, str) or not name or "/" in name:
            raise ConfigError(f"{path}: every [[config]] needs a name (no '/')")
        names_seen.append(name)
        if only and name not in only:
            continue
        for point in itertools.product(*grid.values()) if grid else [()]:
            keys = {**data.get("base", {}), **config, **dict(zip(grid, point))}
            bad = sorted(k for k in keys if k.replace("-", "_") not in names)
            if bad:
                raise ConfigError(f"{path}: config {name!r}: unknown key(s) {', '.join(bad)}")
            points.append((name + "".join(f"-{k.replace('_', '-')}-{v}" for k, v in zip(grid, point)), keys))
    unknown = sorted(set(only or ()) - set(names_seen))
    if unknown:
        raise ConfigError(f"{path}: no [[config]] named {', '.join(map(repr, unknown))} "
                          f"(there are {', '.join(names_seen)})")
    measured = _measured_runs(path, sweep.get("measured"))
    jobs = []
    for seed in seeds:  # seed by seed: every configuration has a first heap early on
        for label, keys in points:
            cfg = RunConfig(**{k.replace("-", "_"): v for k, v in keys.items()})
            cfg.seed, cfg.out = seed, str(Path(out) / label / f"seed-{seed}")
            try:
                validate(cfg)
            except ConfigError as e:
                raise ConfigError(f"{path}: config {label!r}: {e}") from None
            jobs.append(Job(label, seed, cfg, measured=str(Path(cfg.out)) in measured))
    return jobs


def _measured_runs(path, study_csv) -> set[str]:
    """The run directories that the study table ``study_csv`` (a runs.csv) lists, less those
    that a refsolver version named in its engine_version column built otherwise than this one
    (``refsolver.same_heaps``; rows without a version, written before it was recorded, count)."""
    if study_csv is None:
        return set()
    if not isinstance(study_csv, str):
        raise ConfigError(f"{path}: [sweep] measured must be the path of a study's runs.csv")
    try:
        with open(study_csv, newline="") as f:
            rows = csv.DictReader(f)
            if "run" not in (rows.fieldnames or ()):
                raise csv.Error("no column 'run'")
            return {str(Path(row["run"])) for row in rows
                    if row.get("engine") != "refsolver" or not row.get("engine_version")
                    or same_heaps(row["engine_version"], row.get("protocol"))}
    except (OSError, csv.Error) as e:
        raise ConfigError(f"{path}: [sweep] measured = {study_csv!r}: not a study's runs.csv ({e})") from None


def run_sweep(path, workers: int | None = None, threads: int = 1, hours: float | None = None,
              scheduler: str | None = None, stream=sys.stderr, poll: float = 2.0,
              only: list[str] | None = None) -> dict:
    """Run every job of the sweep (of the configurations ``only`` names, if given) that is not
    complete; return the count of each final state."""
    jobs = expand(path, only)
    todo = [j for j in jobs if j.state() in ("new", "interrupted")]
    for j in jobs:
        if j.state() == "failed":
            print(f"sweep: skipping {j.out} (failed: {_reason(j)})", file=sys.stderr)
        elif j.state() == "foreign":
            print(f"sweep: skipping {j.out}: it holds files that are not a resumable run "
                  f"(move them away to run it)", file=sys.stderr)
        elif j.state() == "other-version":
            print(f"sweep: skipping {j.out}: a run of another refsolver version than {__version__} "
                  f"(move it away to run it)", file=sys.stderr)
    total = sum(j.work for j in jobs)
    done_before = sum(j.work if j.state() in ("complete", "measured") else j.work_done() for j in jobs)
    deadline = time.monotonic() + 3600 * hours if hours else math.inf
    executor = _DaskPool(scheduler) if scheduler else _LocalPool(workers or os.cpu_count() or 1)
    stop = {"why": None}

    def on_signal(signum, frame):
        stop["why"] = signal.Signals(signum).name
    old = {s: signal.signal(s, on_signal) for s in (signal.SIGINT, signal.SIGTERM)}
    t0 = time.monotonic()
    try:
        pending = list(todo)
        while pending or executor.running():
            if stop["why"] is None and time.monotonic() > deadline:
                stop["why"] = f"the {hours:g} h limit"
            if stop["why"] is not None:
                executor.stop_all()
                pending = []
            while pending and executor.has_room():
                job = pending.pop(0)
                if job.state() in ("new", "interrupted") and not is_held(job.out):
                    executor.start(job, threads)
                else:  # another sweep took it up since this one began
                    print(f"sweep: skipping {job.out}: another process builds it or has built it", file=sys.stderr)
            executor.reap()
            _progress(stream, jobs, total, done_before, t0, executor)
            time.sleep(poll)
    finally:
        for s, h in old.items():
            signal.signal(s, h)
        if stream is not None:
            stream.write("\n")
    counts = {}
    for j in jobs:
        counts[j.state()] = counts.get(j.state(), 0) + 1
    if stop["why"]:
        counts["stopped_by"] = stop["why"]
    return counts


def _reason(job) -> str:
    try:
        return json.loads((job.out / "run.json").read_text())["status_reason"]
    except (OSError, ValueError, KeyError):
        return "?"


def _progress(stream, jobs, total, done_before, t0, executor):
    if stream is None:
        return
    states = [j.state() for j in jobs]
    done = sum(j.work if s in ("complete", "measured") else j.work_done() for j, s in zip(jobs, states))
    rate = (done - done_before) / max(time.monotonic() - t0, 1e-9)  # particle-steps per second
    eta = (total - done) / rate if rate > 0 else math.nan
    eta_txt = hms(eta)
    finished = states.count("complete") + states.count("measured")
    stream.write(f"\rsweep: {finished}/{len(jobs)} complete, {states.count('failed')} failed, "
                 f"{executor.running()} running; {100 * min(done / total, 1):5.1f} % of the estimated work, "
                 f"ETA ~{eta_txt}   ")
    stream.flush()


class _Pool:
    """At most ``size`` heaps in flight, held in ``running_now``; subclasses start, reap, stop."""

    def __init__(self, size: int):
        self.size, self.running_now = size, []

    def has_room(self) -> bool:
        return len(self.running_now) < self.size

    def running(self) -> int:
        return len(self.running_now)


class _LocalPool(_Pool):
    """Heaps as child processes on this machine: running_now holds (process, log file)."""

    def start(self, job: Job, threads: int):
        job.out.parent.mkdir(parents=True, exist_ok=True)
        log = open(_log_file(job.out), "a")
        self.running_now.append((subprocess.Popen(job.command(threads), stdout=log,
                                                  stderr=subprocess.STDOUT, start_new_session=True), log))

    def reap(self):
        still = []
        for p, log in self.running_now:
            if p.poll() is None:
                still.append((p, log))
            else:
                log.close()
        self.running_now = still

    def stop_all(self):
        """SIGTERM: each heap checkpoints at its next safe point and stops (exit 130)."""
        for p, _ in self.running_now:
            if p.poll() is None:
                p.send_signal(signal.SIGTERM)
        for p, log in self.running_now:
            p.wait()
            log.close()
        self.running_now = []


class _DaskPool(_Pool):
    """Heaps as tasks of a Dask distributed cluster (``dask.distributed``); each task runs the
    heap's command on a worker, which must see the same file system (see ``execute``).
    running_now holds (future, run directory)."""

    def __init__(self, address: str):
        try:
            from dask.distributed import Client
        except ImportError:
            raise ConfigError("--scheduler needs dask.distributed (pip install distributed)") from None
        try:
            self.client = Client(address, timeout="10s")
        except (OSError, TimeoutError) as e:
            raise ConfigError(f"cannot reach the Dask scheduler at {address}: {e}") from None
        super().__init__(max(sum(self.client.nthreads().values()), 1))

    def start(self, job: Job, threads: int):
        job.out.parent.mkdir(parents=True, exist_ok=True)
        _stop_file(job.out).unlink(missing_ok=True)
        self.running_now.append((self.client.submit(execute, job.command(threads), str(job.out),
                                                    pure=False), job.out))

    def reap(self):
        self.running_now = [(f, out) for f, out in self.running_now if not f.done()]

    def stop_all(self):
        """Ask every remote heap to checkpoint and stop (a stop file beside its run), then wait."""
        for _, out in self.running_now:
            _stop_file(out).touch()
        for f, _ in self.running_now:
            f.result()
        self.running_now = []


def _stop_file(out: Path) -> Path:
    return out.parent / f"{out.name}.stop"


def _log_file(out: Path) -> Path:
    return out.parent / f"{out.name}.log"


def execute(command: list[str], out: str) -> int:
    """Run one heap's command (on a Dask worker), its output in OUT.log beside the run; a file
    OUT.stop appearing asks it to checkpoint and stop (SIGTERM)."""
    out = Path(out)
    with open(_log_file(out), "a") as log:
        p = subprocess.Popen(command, stdout=log, stderr=subprocess.STDOUT)
        asked = False
        while True:
            try:
                return p.wait(timeout=1.0)
            except subprocess.TimeoutExpired:
                if not asked and _stop_file(out).exists():  # once: a second signal stops at once
                    p.send_signal(signal.SIGTERM)
                    asked = True
