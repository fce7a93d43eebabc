"""Which code made a file: the packages' versions and the git commit of the checkout (``--version``
of every command). stdlib only: YADE's scripts use it under Debian's Python."""
from __future__ import annotations

import functools
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _head_sha() -> str | None:
    """HEAD's commit, read from .git's files (no subprocess), or None outside a checkout."""
    git = ROOT / ".git"
    if git.is_file():  # a worktree: "gitdir: PATH"
        git = Path(git.read_text().split(":", 1)[1].strip())
    try:
        head = (git / "HEAD").read_text().strip()
        if not head.startswith("ref: "):
            return head
        ref = head[5:]
        common = Path((git / "commondir").read_text().strip()) if (git / "commondir").is_file() else None
        for base in (git, (git / common) if common else None):
            if base is not None and (base / ref).is_file():
                return (base / ref).read_text().strip()
            packed = base / "packed-refs" if base is not None else None
            if packed is not None and packed.is_file():
                for line in packed.read_text().splitlines():
                    if line.endswith(" " + ref):
                        return line.split()[0]
    except (OSError, IndexError):
        return None
    return None


@functools.lru_cache(maxsize=1)
def commit() -> str:
    """The checkout's commit, 12 hex digits, with ``+dirty`` when tracked files differ from it;
    ``unknown`` outside a git checkout. Inside YADE the dirty check (a git subprocess) is left
    out and marked ``+unchecked``: a subprocess's pipe reads move the process's memory by
    amounts that vary from run to run, and cgal's results follow memory addresses
    (docs/yade.md), so a cgal heap would not repeat."""
    sha = _head_sha()
    if not sha:
        return "unknown"
    if "yade" in sys.modules:
        return sha[:12] + "+unchecked"
    try:
        r = subprocess.run(["git", "-C", str(ROOT), "status", "--porcelain", "--untracked-files=no"],
                           capture_output=True, text=True, timeout=10)
    except (OSError, subprocess.SubprocessError):
        return sha[:12] + "+unchecked"
    if r.returncode != 0:
        return sha[:12] + "+unchecked"
    return sha[:12] + ("+dirty" if r.stdout.strip() else "")


def version_line(prog: str, **versions) -> str:
    """``PROG (heapdip X), commit Z``: heapdip has one version, heapcore's (pip's and every
    package's are read from it), then the commit. ``versions`` is kept for callers that name
    their package's, which is the same."""
    from heapcore import __version__
    return f"{prog} (heapdip {__version__}), commit {commit()}"


def add_version_flag(ap, prog: str, **versions):
    """``--version`` on an argparse parser; git runs only when the flag is given."""
    import argparse

    class Version(argparse.Action):
        def __init__(self, option_strings, dest, **kw):
            super().__init__(option_strings, dest, nargs=0, help="print the versions and the commit, then exit")

        def __call__(self, parser, namespace, values, option_string=None):
            print(version_line(prog, **versions))
            parser.exit()

    ap.add_argument("--version", action=Version)


def add_version_to_subcommands(sub, prog: str):
    """``--version`` on every subcommand of an argparse subparsers action, the same line as the
    command's own (``refsolver run --version``)."""
    for name, p in sub.choices.items():
        add_version_flag(p, f"{prog} {name}")


def code() -> dict:
    """run.json's ``code``: the commit and the versions of what made the file: heapcore's, those
    of heapdip's other packages and of numpy and numba where they were loaded (a cgal YADE run
    never loads numba, a LIGGGHTS conversion no engine)."""
    import platform
    import sys
    from heapcore import __version__
    out = {"commit": commit(), "heapcore": __version__, "python": platform.python_version()}
    for name in ("refsolver", "postprocess", "numpy", "numba"):
        if name in sys.modules:
            out[name] = getattr(sys.modules[name], "__version__", "unknown")
    return out
