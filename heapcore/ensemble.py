"""Ensembles: a grid of configurations and seeds of any engine, run as heaps, resumable (issues 8, 23).

``python -m refsolver sweep SWEEP.toml`` expands the file into heaps, one run directory each,
of refsolver, YADE or LIGGGHTS (each [[config]] names its ``engine``); keeps the ones already
built, resumes the interrupted ones that have a checkpoint, starts the rest; runs each as its
engine's own command, as the engine registered under that name says (``heapcore.engines``:
refsolver's ``python -m refsolver run|resume``, YADE's ``yade -n -x yade_scripts/heap.py
[--resume]``, LIGGGHTS' ``tools/liggghts_heap.sh``); the sweep knows none of them by name.
They run on the local cores (default: one single-thread heap per core) or, given ``--scheduler
ADDRESS``, on a Dask distributed cluster that shares the file system. One progress line covers
the whole sweep. ``--hours H`` (or Ctrl-C, or SIGTERM) stops it: every running heap checkpoints
and stops (a YADE cgal or LIGGGHTS heap, which cannot, starts again next time), and the next
call goes on.

One rule for which heaps are built already, whatever the engine (``Job.state``): a run
directory whose run.json says complete or failed is kept, unless a polygon engine of another
heapcore version wrote it, one that builds other heaps (``heapcore.same_heaps``: left alone, and
said); a heap that the sweep's ``measured`` study lists, whose directory is gone, was built on
another machine and is kept too.

SWEEP.toml::

    [sweep]
    out = "runs/paper"            # run directories: OUT/<config name>[-<key>-<value>...]/seed-<seed>
    seeds = [1, 2, 3, 4, 5]
    measured = "docs/data/paper/runs.csv"   # optional: a study's runs.csv (postprocess.study);
                                  # a heap listed there whose directory is gone is done ("measured")
    [base]                        # RunConfig keys shared by all refsolver and YADE configurations
    settle_max_time = 5.0
    [grid]                        # optional: every combination, applied to every configuration
    mu = [0.3, 0.6]
    [[config]]                    # one table per configuration: a name, its engine, its keys
    name = "wedge-4x5"
    engine = "refsolver"          # the default; keys: RunConfig's
    protocol = "wedge"
    particles = "4x5"
    n = 2600
    [[config]]
    name = "yade-wedge-4x5"
    engine = "yade"               # keys: yade_scripts/heap_config.py's (YADE's defaults, contact, thickness)
    n = 2600
    [[config]]
    name = "lig-wedge"
    engine = "liggghts"           # keys: n, np (MPI ranks) and vars (the deck's variables)
    n = 300
    seeds = [10007, 10009]        # any [[config]] may have seeds of its own (LIGGGHTS: primes > 10000)
    vars = { protocol = "wedge", drop = 0.30, v0 = 1.42, rate = 150 }
"""
from __future__ import annotations

import csv
import functools
import itertools
import json
import math
import os
import shutil
import signal
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

from heapcore import __version__, same_heaps
from heapcore import engines
from heapcore.config import ConfigError, lift_parts, read_toml
from heapcore.engines import CHECKPOINT_EVERY  # noqa: F401  (the sweep's; the engines' commands use it)
from heapcore.flags import number, whole
from heapcore.progress import StatusLine, hms
from heapcore.run_lock import is_held

DEFAULT_ENGINE = "refsolver"  # a [[config]] without an engine key


def heaps_version(meta: dict) -> str | None:
    """The heapcore version whose heaps a run is, as its engine says (``SweepEngine.heaps_version``);
    None where the version does not set the heap, or for an engine not registered here."""
    engine = engines.get(meta.get("engine", ""))
    return engine.heaps_version(meta) if engine is not None else None


def _engine(name: str) -> engines.SweepEngine:
    engine = engines.get(name)
    if engine is None:
        raise ConfigError(f"engine {name!r} is not registered ({', '.join(engines.names()) or 'none'}; "
                          f"make setup registers heapdip's own)")
    return engine


@dataclass
class Job:
    """One heap of the sweep."""
    name: str  # configuration label, e.g. wedge-4x5 or wedge-4x5-mu-0.3
    seed: int
    cfg: object  # its configuration, as its engine made it (SweepEngine.config): has out and seed
    engine: str = "refsolver"  # DEFAULT_ENGINE
    keys: dict = field(default_factory=dict)  # the [[config]] keys as written (the engine's own included)
    measured: bool = False  # listed in the sweep's ``measured`` study: built on another machine

    @property
    def out(self) -> Path:
        return Path(self.cfg.out)

    def state(self) -> str:
        """new (no directory, or an empty one), measured (no directory, but the heap is in the
        sweep's committed study), interrupted (a checkpoint to resume from, or an engine that
        starts it again), complete, failed, foreign (files that are not a run: left alone), or
        other-version (a polygon heap of another heapcore version, whose defaults may differ:
        left alone)."""
        if not self.out.exists() or not any(self.out.iterdir()):
            return "measured" if self.measured else "new"
        try:
            meta = json.loads((self.out / "run.json").read_text())
            status = meta["status"]
        except (OSError, ValueError, KeyError, TypeError):
            return "foreign"
        version = heaps_version(meta)
        if version is not None and not same_heaps(version, meta.get("protocol")):
            return "other-version"
        if status == "interrupted" and not (self.out / "checkpoint.npz").is_file() \
                and _engine(self.engine).resumes(self):
            return "foreign"
        return status if status in ("complete", "failed", "interrupted") else "foreign"

    def command(self, threads: int) -> list[str]:
        engine = _engine(self.engine)
        if self.state() == "interrupted" and engine.resumes(self):
            return engine.resume(self, threads)
        return engine.start(self, threads)

    @functools.cached_property
    def work(self) -> float:
        return _engine(self.engine).work(self)

    def work_done(self) -> float:
        try:
            return float(json.loads((self.out / "run.json").read_text())["performance"]["particle_steps"])
        except (OSError, ValueError, KeyError, TypeError):
            return 0.0


def _job_config(path, label: str, engine: str, keys: dict, seed: int, out: str):
    """The validated config of one heap, made by its engine (``SweepEngine.config``), or a
    one-line ConfigError naming the sweep file and the configuration."""
    try:
        return _engine(engine).config(keys, seed, out)
    except ConfigError as e:
        raise ConfigError(f"{path}: config {label!r}: {e}") from None


def expand(path, only: list[str] | None = None) -> list[Job]:
    """The jobs of a sweep file, every configuration and grid point, each seed; with ``only``,
    those of the named [[config]] tables alone."""
    data = read_toml(path)
    unknown = sorted(set(data) - {"sweep", "base", "grid", "config"})
    if unknown:
        raise ConfigError(f"{path}: unknown table(s) {', '.join(unknown)} (sweep, base, grid, config)")
    sweep = data.get("sweep", {})
    unknown = sorted(set(sweep) - {"out", "seeds", "measured"}) if isinstance(sweep, dict) else ["(not a table)"]
    if unknown:
        raise ConfigError(f"{path}: [sweep] unknown key(s) {', '.join(unknown)} (out, seeds, measured)")
    out, seeds = sweep.get("out"), sweep.get("seeds")
    if not isinstance(out, str) or not out:
        raise ConfigError(f"{path}: [sweep] needs out = \"a directory\"")
    if Path(out).exists() and not Path(out).is_dir():
        raise ConfigError(f"{path}: [sweep] out = {out!r} is a file, not a directory")

    def check_seeds(seeds, where):
        if not (isinstance(seeds, list) and seeds and all(isinstance(s, int) and not isinstance(s, bool)
                                                          and s >= 0 for s in seeds)):
            raise ConfigError(f"{path}: {where} needs seeds = [non-negative integers]")
        twice = sorted({s for s in seeds if seeds.count(s) > 1})
        if twice:
            raise ConfigError(f"{path}: {where} lists seed {twice[0]} twice (it would count one heap as two)")
        return seeds
    configs = data.get("config", [])
    if not configs:
        raise ConfigError(f"{path}: no [[config]] table")
    grid = data.get("grid", {})
    for key, values in grid.items():
        if not (isinstance(values, list) and values):
            raise ConfigError(f"{path}: [grid] {key} must be a non-empty list")
    points = []  # (label, engine, keys, seeds) of every configuration and grid point
    names_seen = []
    for config in configs:
        config = dict(config)
        name = config.pop("name", None)
        engine = config.pop("engine", DEFAULT_ENGINE)
        if not isinstance(name, str) or not name or "/" in name:
            raise ConfigError(f"{path}: every [[config]] needs a name (no '/')")
        if not isinstance(engine, str) or engines.get(engine) is None:
            raise ConfigError(f"{path}: config {name!r}: engine {engine!r} is not one of {', '.join(engines.names())}")
        own_seeds = check_seeds(config.pop("seeds"), f"config {name!r}") if "seeds" in config else None
        if name in names_seen:
            raise ConfigError(f"{path}: two [[config]] tables named {name!r} (they would share one run "
                              f"directory per seed); give each its own name")
        names_seen.append(name)
        if only and name not in only:
            continue
        shared = engines.get(engine).takes_base  # [base] and [grid] are RunConfig keys, in its parts' tables
        try:
            base = lift_parts(data.get("base", {})) if shared else {}
            if shared:
                config = lift_parts(config)
        except ConfigError as e:
            raise ConfigError(f"{path}: config {name!r}: {e}") from None
        for point in itertools.product(*grid.values()) if grid and shared else [()]:
            keys = {**base, **config, **dict(zip(grid, point))}
            label = name + "".join(f"-{k.replace('_', '-')}-{v}" for k, v in zip(grid, point))
            points.append((label, engine, keys, own_seeds))
    unknown = sorted(set(only or ()) - set(names_seen))
    if unknown:
        raise ConfigError(f"{path}: no [[config]] named {', '.join(map(repr, unknown))} "
                          f"(there are {', '.join(names_seen)})")
    if seeds is not None or any(own is None for *_, own in points):
        seeds = check_seeds(seeds, "[sweep]")
    else:  # every configuration has seeds of its own
        seeds = []
    order = list(seeds)
    for *_, own in points:
        order += [s for s in own or () if s not in order]
    measured = _measured_runs(path, sweep.get("measured"))
    jobs = []
    for seed in order:  # seed by seed: every configuration has a first heap early on
        for label, engine, keys, own in points:
            if seed not in (own or seeds):
                continue
            run_dir = str(Path(out) / label / f"seed-{seed}")
            cfg = _job_config(path, label, engine, keys, seed, run_dir)
            jobs.append(Job(label, seed, cfg, engine, keys, measured=run_dir in measured))
    return jobs


def _measured_runs(path, study_csv) -> set[str]:
    """The run directories that the study table ``study_csv`` (a runs.csv) lists, less the
    refsolver heaps that a version named in its engine_version column built otherwise than this
    one (``heapcore.same_heaps``; rows without a version, written before it was recorded, count)."""
    if study_csv is None:
        return set()
    if not isinstance(study_csv, str):
        raise ConfigError(f"{path}: [sweep] measured must be the path of a study's runs.csv")
    try:
        with open(study_csv, newline="") as f:
            rows = csv.DictReader(f)
            if "run" not in (rows.fieldnames or ()):
                raise csv.Error("no column 'run'")
            return {str(Path(row["run"])) for row in rows if _same_heaps_row(row)}
    except (OSError, csv.Error) as e:
        raise ConfigError(f"{path}: [sweep] measured = {study_csv!r}: not a study's runs.csv ({e})") from None


def _same_heaps_row(row: dict) -> bool:
    """Whether a study's row is a heap this version builds the same way, as its engine reads the
    row's engine_version (``heaps_version``); a row without a version counts."""
    version = heaps_version({"engine": row.get("engine"), "engine_version": row.get("engine_version")})
    return not version or same_heaps(version, row.get("protocol"))


def run_sweep(path, workers: int | None = None, threads: int = 1, hours: float | None = None,
              scheduler: str | None = None, stream=sys.stderr, poll: float = 2.0,
              only: list[str] | None = None) -> dict:
    """Run every job of the sweep (of the configurations ``only`` names, if given) that is not
    complete; return the count of each final state."""
    jobs = expand(path, only)
    todo = [j for j in jobs if j.state() in ("new", "interrupted")]
    for name in sorted({j.engine for j in todo}):
        binaries = _engine(name).binaries
        if binaries and not any(shutil.which(b) for b in binaries):
            raise ConfigError(f"{path}: {name} heaps to build, but this machine has no {' or '.join(binaries)} "
                              f"binary (make setup installs it)")
    for j in jobs:
        if j.state() == "failed":
            print(f"sweep: skipping {j.out} (failed: {_reason(j)})", file=sys.stderr)
        elif j.state() == "foreign":
            print(f"sweep: skipping {j.out}: it holds files that are not a resumable run "
                  f"(move them away to run it)", file=sys.stderr)
        elif j.state() == "other-version":
            print(f"sweep: skipping {j.out}: a heap of another heapcore version than {__version__} "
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
    line = StatusLine(stream)  # \r on a terminal; in a log a line every LOG_EVERY s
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
            _progress(line, jobs, total, done_before, t0, executor)
            time.sleep(poll)
    finally:
        for s, h in old.items():
            signal.signal(s, h)
        line.end()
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


def _progress(line, jobs, total, done_before, t0, executor):
    """The sweep's status on ``line`` (a heapcore.progress.StatusLine)."""
    if line.stream is None:
        return
    states = [j.state() for j in jobs]
    done = sum(j.work if s in ("complete", "measured") else j.work_done() for j, s in zip(jobs, states))
    rate = (done - done_before) / max(time.monotonic() - t0, 1e-9)  # particle-steps per second
    eta = (total - done) / rate if rate > 0 else math.nan
    eta_txt = hms(eta)
    finished = states.count("complete") + states.count("measured")
    line.show(f"sweep: {finished}/{len(jobs)} complete, {states.count('failed')} failed, "
              f"{executor.running()} running; {100 * min(done / total, 1):5.1f} % of the estimated work, "
              f"ETA ~{eta_txt}")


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
        except (OSError, TimeoutError, ValueError, TypeError) as e:  # ValueError: not an address at all
            raise ConfigError(f"cannot reach the Dask scheduler at {address!r}: {e}") from None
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


# ----------------------------------------------------------------------------- the command line

def add_sweep_arguments(p):
    """The sweep command's arguments, on an argparse (sub)parser."""
    p.add_argument("file", help="the sweep's TOML file (heapcore/ensemble.py)")
    p.add_argument("--workers", type=whole, default=None, help="heaps at a time on this machine (default: cores)")
    p.add_argument("--threads", type=whole, default=1, help="numba threads per heap (default 1)")
    p.add_argument("--hours", type=number, default=None, help="stop (checkpointed) after this wall time")
    p.add_argument("--scheduler", default=None, help="address of a Dask distributed scheduler")
    p.add_argument("--only", action="append", metavar="NAME", default=None,
                   help="only the [[config]] of this name (repeatable)")
    p.add_argument("--list", action="store_true", help="list the heaps and their states, run nothing")
    p.add_argument("--quiet", action="store_true", help="no progress line")


def sweep_command(args) -> int:
    """The sweep command (``python -m heapcore sweep``, ``python -m refsolver sweep``). Exit status: 0
    all built, 1 heaps left undone (failed, foreign, other-version), 130 stopped; a ConfigError
    for bad input."""
    if args.list:
        for job in expand(args.file, args.only):
            print(f"{job.state():<12} {job.out}")
        return 0
    for name in ("workers", "threads"):
        v = getattr(args, name)
        if v is not None and v < 1:
            raise ConfigError(f"{name} = {v} must be a positive integer")
    if args.threads is not None and args.threads > (os.cpu_count() or 1):
        raise ConfigError(f"threads = {args.threads} exceeds this machine's {os.cpu_count()} cores")
    if args.hours is not None and not args.hours > 0:
        raise ConfigError(f"hours = {args.hours!r} must be a positive number")
    counts = run_sweep(args.file, args.workers, args.threads, args.hours, args.scheduler,
                       None if args.quiet else sys.stderr, only=args.only)
    print("sweep: " + ", ".join(f"{k} {v}" for k, v in counts.items()))
    if "stopped_by" in counts:
        return 130
    undone = ("failed", "foreign", "other-version")
    return 1 if any(counts.get(k) for k in undone) else 0  # heaps left undone
