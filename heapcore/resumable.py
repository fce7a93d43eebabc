"""A heap built with checkpoints: the orchestration that refsolver's runs and YADE's polygon2d
runs share (issues 6 and 22).

The run directory exists from the first step on, marked ``interrupted`` with a checkpoint,
renewed every ``checkpoint_every`` seconds of wall time and at Ctrl-C or SIGTERM, until the run
ends: ``complete`` (the checkpoint goes), ``failed`` (the last good checkpoint stays) or
``interrupted`` (resume it). What a checkpoint holds is the engine's business (``save``); this
module only decides when one is written and what the run directory says meanwhile.

No numba here: YADE's cgal runs (which must not load numba, docs/yade.md) use it too, without
checkpoints.
"""
from __future__ import annotations

import contextlib
import json
import sys
import time
from dataclasses import fields
from pathlib import Path

from heapcore.config import ConfigError
from heapcore.contract import ContractError, real_directory
from heapcore.protocols import StopSignals, build_heap, plan_release
from heapcore.progress import Progress
from heapcore.record import write_heap
from heapcore.snapshots import SnapshotRecorder

NAME = "checkpoint.npz"  # the checkpoint's file in the run directory, whatever the engine


class Checkpointer:
    """The ``safe_point`` of ``build_heap``: calls ``write(phase)`` every ``every_s`` seconds of
    wall time, and at once when a signal asks to stop. A write that fails (a full disk) leaves
    the previous checkpoint in place: one line on ``stream`` (default stderr) says so, and the
    run goes on; with ``stop_on_failure`` (YADE, whose scene cannot be saved again after a
    failed save) the run stops there instead, with an OSError saying so."""

    def __init__(self, write, every_s: float, stream=None, stop_on_failure: bool = False):
        self.write, self.every_s, self.stream = write, every_s, stream
        self.stop_on_failure = stop_on_failure
        self.last = time.perf_counter()
        self.written = self.failed = 0

    def __call__(self, phase: dict, stop: bool):
        now = time.perf_counter()
        if stop or now - self.last >= self.every_s:
            try:
                self.write(phase)
                self.written += 1
            except OSError as e:
                self.failed += 1
                if self.stop_on_failure:
                    raise OSError(e.errno, f"checkpoint not written ({e.strerror or e}); the run stops here, "
                                           f"its directory keeps the previous checkpoint to resume from") from None
                print(f"\nheapdip: warning: checkpoint not written ({e}); the previous one is kept",
                      file=self.stream or sys.stderr)
            self.last = time.perf_counter()


def interrupted_config(path: Path, engine: str, config_class):
    """The config (a ``config_class``) of the interrupted run of ``engine`` in the run directory
    path, as the run recorded it (its own ``out`` and ``overwrite`` too, so that the resumed
    run.json's config is the uninterrupted one's; the caller writes to path); one-line
    ConfigErrors when it is not one."""
    try:
        real_directory(path)  # a loop, or the working directory, which a write could not replace
    except ContractError as e:
        raise ConfigError(str(e)) from None
    try:
        meta = json.loads((path / "run.json").read_text())
    except (OSError, ValueError) as e:
        raise ConfigError(f"{path / 'run.json'}: cannot read it ({type(e).__name__}: {e})") from None
    if meta.get("engine") != engine:
        raise ConfigError(f"{path}: a run of {meta.get('engine')!r}, not of {engine}")
    if meta.get("status") != "interrupted":
        kept = " (its last good checkpoint is kept)" if (path / NAME).is_file() else ""
        raise ConfigError(f"{path}: status {meta.get('status')!r}{kept}; only an interrupted run resumes")
    names = {f.name for f in fields(config_class)}
    unknown = sorted(set(meta.get("config", {})) - names)
    if unknown or "config" not in meta:
        raise ConfigError(f"{path / 'run.json'}: config from an unknown version of heapdip "
                          f"(unknown key(s) {', '.join(unknown) or 'config missing'})")
    return config_class(**meta["config"])


def build_resumable(engine, cfg, out: Path, phase, t_wall: float, progress_stream, checkpoint_every: float,
                    metadata, save, resume_hint: str, first: bool = False, note: str | None = None,
                    stop_on_failed_checkpoint: bool = False) -> Path:
    """Run the protocol on ``engine`` from ``phase`` (None: from the start) and write the run
    directory ``out``: at the start (``first``), at each checkpoint and at the end.

    metadata(layers, result) -> run.json's dict; save(path, phase, wall_time_s) writes the
    engine's checkpoint (None: the engine has none, and the run directory is written at the end
    only); resume_hint: the command that goes on from a checkpoint; t_wall: perf_counter() at
    the run's start (a resumed run's moved back by the wall time spent before); note: one line
    printed before the progress line; stop_on_failed_checkpoint: ``Checkpointer``'s
    stop_on_failure. Returns the run directory's path."""
    events, layers, rate, after = plan_release(engine, cfg)
    snapshots = SnapshotRecorder(cfg.snapshot_every)
    if phase is not None:  # resumed: the snapshots taken before the checkpoint
        snapshots.reload(out, engine.time)

    def write(result: dict, phase_now: dict | None = None, keep=(), overwrite=True) -> Path:
        files = {"keep_files": keep, "extra_files": snapshots.files()}
        if phase_now is not None:
            wall = time.perf_counter() - t_wall
            files["extra_files"][NAME] = lambda p: save(p, phase_now, wall)
        return write_heap(out, cfg, engine, metadata(layers, result), engine.base_table(),
                          engine.contact_table(), engine.t_release, t_wall, overwrite=overwrite, **files)

    def write_so_far(phase_now: dict, overwrite=True):
        write({"status": "interrupted", "settle": phase_now.get("settle", {"reached": False}),
               "averaging_window": None,
               "status_reason": f"running, or stopped without a word, at step {engine.step}, t = "
                                f"{engine.time:.4f} s, {engine.n_active}/{cfg.n} particles released; "
                                f"{resume_hint}"}, phase_now, overwrite=overwrite)

    checkpointer = Checkpointer(write_so_far, checkpoint_every, stop_on_failure=stop_on_failed_checkpoint) \
        if save is not None else None

    def safe_point(phase_now: dict, stop: bool):
        snapshots(engine)
        if checkpointer is not None:
            checkpointer(phase_now, stop)

    deferred = checkpointer is not None or snapshots.on  # signals wait for a safe point
    # from before the first checkpoint on: a signal after it has been written, before the build
    # begins, stops the run at its first safe point (it used to kill the process)
    with StopSignals(deferred) if deferred else contextlib.nullcontext() as signals:
        if first and save is not None:  # the run directory exists, resumable, from the first step on
            write_so_far({"name": "release"}, overwrite=cfg.overwrite)
        if note and progress_stream is not None:
            print(note, file=progress_stream)
        bar = Progress(engine, cfg.n, rate, after, progress_stream)
        result = build_heap(engine, cfg, events, bar, phase, safe_point if deferred else None, signals=signals)
    if result["status"] == "interrupted" and save is not None:
        result["status_reason"] += f"; {resume_hint}"
    keep = () if result["status"] == "complete" or save is None else (NAME,)
    return write(result, keep=keep, overwrite=True if save is not None else cfg.overwrite)
