"""Numba settings shared by every kernel module (import this before any parallel kernel runs).

The OpenMP threading layer: with the default choice here numba fell back to its 'workqueue'
layer, under which a parallel kernel called from inside another compiled loop got slower with
every call (measured: 0.04 s, then 0.07, 0.12, 0.24, 0.39 s per 100 steps of one particle, against
a steady 0.0033 s with OpenMP). NUMBA_THREADING_LAYER in the environment still wins.

OpenMP's threads keep libgomp's default wait (they spin a while): on an idle machine that is
2.9 times faster than OMP_WAIT_POLICY=PASSIVE at N = 1000 (0.66 against 1.9 us per
particle-step), but on a machine busy with other work spinning threads make two threads far
slower than one (a 20-particle heap: more than 120 s against 5 s; a 30-particle heap beside two
single-thread heaps: 102 s, and 166 s with OMP_WAIT_POLICY=PASSIVE, against 13 s on one thread).
So the default thread count is the cores that the tasks running now leave idle (``idle_cores``), and
``busy_machine_note`` warns when more threads than that are asked for.

The compiled-kernel cache: numba keys a cached kernel on its own file only, so a kernel that
inlines one from another file (evaluate inlines the overlap of geometry.py) kept its old code
after that file was edited. The cache therefore lives in a directory named after a hash of the
sources numba compiles (``kernel_sources``: the modules that jit, and the polycontact and
refsolver modules they import), ``polycontact/__pycache__/numba-<hash>``, or under NUMBA_CACHE_DIR when that is
set: an edit of any of them compiles everything afresh, an edit elsewhere (the orchestration,
the CLI) nothing. The directory's name carries numba's version
too, since YADE's scripts compile the same kernels with Debian's numba (``yade_scripts/
polygon2d.py``): a cache written by one version is discarded by the other, and two versions
sharing one directory would each recompile everything on every start.
"""
import hashlib
import os
import re
import time
from pathlib import Path

import numba

if "NUMBA_THREADING_LAYER" not in os.environ:
    numba.config.THREADING_LAYER = "omp"


PACKAGES = ("polycontact", "refsolver")  # the packages whose modules numba compiles

# The contact frame's helpers (polycontact.forces, .walls) take arrays; a call that is not
# inlined counts their references, and made refsolver's step 1.7-2.6 times slower. Inlined at
# numba's level they cost nothing, but Debian's numba 0.56 (YADE's) then took over 26 minutes to
# compile the kernels, against about 13: it inlines them only from numba 0.57 on (.venv's).
INLINE_HELPERS = "always" if tuple(int(v) for v in numba.__version__.split(".")[:2]) >= (0, 57) else "never"


def kernel_sources(root: Path = Path(__file__).parents[1]) -> list[Path]:
    """The modules numba compiles: those of polycontact and refsolver (under ``root``) that jit a
    function, and the modules of those packages they import, transitively (contact_law.py is
    jitted by forces.py)."""
    imports = re.compile(r"^(?:from (%s)\.(\w+) import|import (%s)\.(\w+))" % ("|".join(PACKAGES), "|".join(PACKAGES)), re.M)
    todo = [f for pkg in PACKAGES for f in (root / pkg).glob("*.py")
            if re.search(r"\b(njit|jit)\(|@(njit|jit)\b", f.read_text())]
    found = set()
    while todo:
        f = todo.pop()
        if f in found or not f.is_file():
            continue
        found.add(f)
        todo += [root / (a or c) / f"{b or d}.py" for a, b, c, d in imports.findall(f.read_text())]
    return sorted(found - {Path(__file__)})  # this module sets numba up; it compiles nothing


def _sources_hash() -> str:
    h = hashlib.sha1()
    for f in kernel_sources():
        h.update(f"{f.parent.name}/{f.name}".encode() + b"\0" + f.read_bytes())
    return h.hexdigest()[:12]


numba.config.CACHE_DIR = os.path.join(
    os.environ.get("NUMBA_CACHE_DIR") or os.path.join(os.path.dirname(__file__), "__pycache__"),
    f"numba-{_sources_hash()}-{numba.__version__}")


def other_runnable(proc_loadavg=Path("/proc/loadavg"), samples: int = 5, interval: float = 0.02) -> float:
    """Tasks (threads) runnable right now besides the caller: /proc/loadavg's running count less
    one, the median of ``samples`` reads ``interval`` s apart. A job that computes is runnable in
    most of them; a kernel thread that wakes for a moment, such as DAMON's kdamond, which made an
    idle machine read as busy in one of three reads here, is not. (The least of the reads would
    miss a job that waits for a moment, and two threads beside it would spin.) Where there is no
    /proc, the last minute's load average."""
    try:
        counts = []
        for k in range(samples):
            if k:
                time.sleep(interval)
            counts.append(int(Path(proc_loadavg).read_text().split()[3].split("/")[0]) - 1)
        return float(sorted(counts)[len(counts) // 2])
    except (OSError, IndexError, ValueError):
        return os.getloadavg()[0] if hasattr(os, "getloadavg") else 0.0


def idle_cores(busy: float | None = None) -> int:
    """The cores that ``busy`` runnable tasks (default: ``other_runnable()``) leave idle, at least
    1 and at most numba's threads."""
    busy = other_runnable() if busy is None else busy
    cores = min(os.cpu_count() or 1, numba.config.NUMBA_NUM_THREADS)
    return max(1, cores - int(busy + 0.5))


def set_threads(n: int | None):
    """Use n numba threads (None: the idle cores, ``idle_cores``)."""
    numba.set_num_threads(n or idle_cores())


def busy_machine_note() -> str:
    """A one-line note when more threads will run than other tasks leave cores for, else ''."""
    threads, busy = numba.get_num_threads(), other_runnable()
    if threads > 1 and threads > idle_cores(busy):
        return (f"refsolver: note: {busy:.0f} other tasks running on {os.cpu_count()} cores; {threads} OpenMP "
                f"threads on a busy machine can be many times slower than one (--threads 1; docs/performance.md)")
    return ""
