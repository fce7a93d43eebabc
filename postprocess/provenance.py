"""Which code made a file: the packages' versions and the git commit of the checkout (``--version``
of every command). stdlib only: YADE's scripts use it under Debian's Python."""
from __future__ import annotations

import functools
import subprocess
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


@functools.lru_cache(maxsize=1)
def commit() -> str:
    """The checkout's commit, 12 hex digits, with ``+dirty`` when tracked files differ from it;
    ``unknown`` outside a git checkout."""
    def git(*args):
        return subprocess.run(["git", "-C", str(ROOT), *args], capture_output=True, text=True, timeout=10)
    try:
        head = git("rev-parse", "--short=12", "HEAD")
        if head.returncode != 0:
            return "unknown"
        dirty = git("status", "--porcelain", "--untracked-files=no").stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return "unknown"
    return head.stdout.strip() + ("+dirty" if dirty else "")


def version_line(prog: str) -> str:
    """``PROG (heapdip): refsolver X, postprocess Y, commit Z``."""
    from postprocess import __version__ as post
    from refsolver import __version__ as ref
    return f"{prog} (heapdip): refsolver {ref}, postprocess {post}, commit {commit()}"


def add_version_flag(ap, prog: str):
    """``--version`` on an argparse parser; git runs only when the flag is given."""
    import argparse

    class Version(argparse.Action):
        def __init__(self, option_strings, dest, **kw):
            super().__init__(option_strings, dest, nargs=0, help="print the versions and the commit, then exit")

        def __call__(self, parser, namespace, values, option_string=None):
            print(version_line(prog))
            parser.exit()

    ap.add_argument("--version", action=Version)
