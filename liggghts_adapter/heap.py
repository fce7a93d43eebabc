"""One LIGGGHTS heap: the deck's variables in, LIGGGHTS run, its output read into a run directory."""
from __future__ import annotations

import os
import re
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

from heapcore.contract import refuse_unwritable
from heapcore.errors import ConfigError, ContractError, EngineError
from heapcore.progress import hms
from liggghts_adapter.read import convert

ROOT = Path(__file__).resolve().parents[1]
DECK = ROOT / "liggghts_inputs" / "heap.in"
PROGRESS_EVERY = 10.0  # s of wall time between progress lines
DECK_SPACING = 1.15  # the deck's insertion spacing of a layer, in d_max (its variable sp)
DECK_VARIABLE = re.compile(r"^variable\s+(\w+)\s+index\s+(\S+)", re.M)
THERMO = re.compile(rb"^ *(\d+) +([0-9.eE+-]+) +(\d+) ", re.M)  # the deck's thermo: step, time, atoms, ...


MAX_SPHERES = 100000


def sphere_count(n: int | str) -> int:
    """N as given (a number or its text), checked: a whole number from 1 to MAX_SPHERES."""
    return _count(n, MAX_SPHERES, f"N = {n} must be a whole number of spheres from 1 to {MAX_SPHERES}")


def rank_count(np_: int | str) -> int:
    """NP as given, checked: a whole number of MPI ranks from 1 to this machine's cores."""
    cores = os.cpu_count() or 1
    return _count(np_, cores, f"NP = {np_} must be a whole number of MPI ranks from 1 to this machine's "
                              f"{cores} cores")


def _count(value: int | str, most: int, message: str) -> int:
    """value as a whole number from 1 to most, written in ASCII digits without a leading zero (as
    the wrapper's shell checks had it); else a ConfigError with message."""
    text = str(value)
    if not (re.fullmatch(r"[1-9][0-9]*", text) and int(text) <= most):
        raise ConfigError(message)
    return int(text)


class LiggghtsHeap:
    """A heap of n spheres by ``liggghts_inputs/heap.in``: ``variables`` are the deck's (-var NAME
    VALUE; its defaults otherwise), ``ranks`` MPI ranks; the deck's own output goes to
    OUT.liggghts/, the run directory to ``out``."""

    def __init__(self, n: int | str, out, ranks: int | str = 1, variables: dict | None = None):
        self.n, self.ranks = sphere_count(n), rank_count(ranks)
        self.out = Path(out)
        self.variables = dict(variables or {})
        self.raw = self.out.parent / f"{self.out.name}.liggghts"

    def refuse_unwritable(self, overwrite: bool = False):
        """A ConfigError, before LIGGGHTS runs, when the run directory could not be written
        (a file, someone's files, a symlink loop): heapcore.contract.refuse_unwritable."""
        try:
            refuse_unwritable(self.out, overwrite)
        except ContractError as e:
            raise ConfigError(str(e)) from None

    def command(self) -> list[str]:
        """The LIGGGHTS command line: the binary (under mpirun for more than one rank), the deck,
        its variables."""
        exe = shutil.which("liggghts") or shutil.which("lmp")
        if exe is None:
            raise ConfigError("no liggghts or lmp binary (make setup installs Debian's liggghts)")
        run = ["stdbuf", "-o0", exe]  # stdbuf: without it LIGGGHTS loses its error messages when redirected
        if self.ranks > 1:
            run = ["mpirun", "--allow-run-as-root", "-np", str(self.ranks), *run]
        variables = {**self.variables, "out": str(self.raw), "N": str(self.n), "nprocs": str(self.ranks)}
        if self.deck_value("protocol") == "layered" and "W0" not in self.variables:
            variables["W0"] = repr(self.layer_plan()[1]["W_0_m"])  # heapcore's rule, not the deck's own
        return [*run, "-in", str(DECK), *[a for k, v in variables.items() for a in ("-var", k, str(v))],
                "-log", str(self.raw / "log.lammps")]

    def deck_value(self, name: str) -> str:
        """A variable of the deck as this heap runs it: given, or the deck's own default."""
        return str(self.variables.get(name, deck_defaults()[name]))

    def layer_plan(self) -> tuple[list[float], dict]:
        """The layered sequence's widths (m) and their record, by heapcore's rule
        (``heapcore.protocols.layer_widths``, refsolver's and YADE's) for the deck's spheres: the
        mean diameter of its five sizes, the insertion spacing 1.15 d_max and the layer angle."""
        from heapcore.config import RunConfig
        from heapcore.protocols import layer_widths
        dmin, dmax = float(self.deck_value("dmin")), float(self.deck_value("dmax"))
        cfg = RunConfig(protocol="layered", n=self.n, layer_angle_deg=float(self.deck_value("layer_angle")))
        return layer_widths(cfg, 0.5 * (dmin + dmax), DECK_SPACING * dmax)

    def execute(self, stream=sys.stderr):
        """Run LIGGGHTS (output in OUT.liggghts/screen.txt) with a progress line every 10 s: spheres
        in, an ETA of the pour from its pace so far, then the settling. Ctrl-C or SIGTERM stops it
        (exit 130: LIGGGHTS heaps do not resume). A failure raises EngineError naming LIGGGHTS'
        first ERROR line."""
        self.raw.mkdir(parents=True, exist_ok=True)
        screen = self.raw / "screen.txt"
        with open(screen, "wb") as fh:
            p = subprocess.Popen(self.command(), cwd=ROOT, stdout=fh, stderr=subprocess.STDOUT)
        stop = {}
        old = {s: signal.signal(s, lambda signum, frame: stop.setdefault("why", signum))
               for s in (signal.SIGINT, signal.SIGTERM)}
        t0 = time.monotonic()
        try:
            while p.poll() is None:
                deadline = time.monotonic() + PROGRESS_EVERY
                while p.poll() is None and time.monotonic() < deadline and not stop:
                    time.sleep(0.2)
                if stop:
                    p.terminate()
                    p.wait()
                    print("liggghts-heap: interrupted (LIGGGHTS runs do not resume: run it again)", file=stream)
                    raise SystemExit(130)
                self._progress(screen, time.monotonic() - t0, stream)
        finally:
            for s, h in old.items():
                signal.signal(s, h)
        text = screen.read_text(errors="replace")
        if p.returncode != 0 or "\nHEAPDIP-LIGGGHTS" not in "\n" + text:
            lines = text.splitlines()
            msg = next((ln for ln in lines if "ERROR" in ln), lines[-1] if lines else "no output")
            raise EngineError(f"LIGGGHTS failed (exit {p.returncode}): {msg} (full output: {screen})")
        for line in text.splitlines():
            if line.startswith("HEAPDIP-LIGGGHTS"):
                print(line, file=stream)

    def _progress(self, screen: Path, wall: float, stream):
        found = THERMO.findall(screen.read_bytes())
        if not found or stream is None:
            return
        step, t, atoms = int(found[-1][0]), float(found[-1][1]), int(found[-1][2])
        eta = f"pour ETA ~{hms(wall * (self.n - atoms) / atoms)}" if 0 < atoms < self.n else "all in: settling"
        print(f"liggghts-heap: step {step}, t = {t:.2f} s, {atoms}/{self.n} spheres in, {wall:.0f} s wall, {eta}",
              file=stream)

    def read(self, overwrite: bool = False) -> Path:
        """The run directory, converted from the deck's output (liggghts_adapter.read)."""
        return convert(self.raw, self.out, overwrite=overwrite)


def deck_defaults() -> dict[str, str]:
    """The deck's parameters and their defaults, as its parameter block sets them
    (``variable NAME index VALUE``): one place for them, the deck itself."""
    return dict(DECK_VARIABLE.findall(DECK.read_text()))
