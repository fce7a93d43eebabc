"""Run every bad input of tests/bad_inputs.py as a user would, from a shell, and write what each got
to docs/bad_input.md: the exit status, the line printed, and whether the working directory was
left as it was. Run: .venv/bin/python tools/bad_input_table.py [--out docs/bad_input.md]

YADE's cases need `yade` (Debian's) and take a few seconds each to start; without it they are
listed as not run.
"""
from __future__ import annotations

import argparse
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from tests.bad_inputs import CASES  # noqa: E402
from tests.test_bad_input import tree  # noqa: E402

HEAD = """# Bad input: what each command gets

Every case below was run from a shell by `tools/bad_input_table.py` (the cases are
`tests/bad_inputs.py`; `tests/test_bad_input.py` runs all but YADE's in `make test`). Exit status 2
means a value, a flag or a path the command cannot take; 1 means data it cannot read or measure
(a broken run directory) or a write it refuses. "kept" says that the command left its working
directory as it found it, file by file: nothing written, nothing deleted; "written; the user's
files kept", for a command that must succeed, that it wrote its run and lost nothing of the
user's (their notes beside a run that --overwrite replaces, a symlink given as --out). Paths are shortened to
`{tmp}`, the case's directory.

The bounds on sizes (`heapcore/config.py`): at most 100 000 particles (25 times the paper's
largest heap); full ellipse axes from 0.1 mm up to a quarter of the drop height; a time step of at
least 1e-7 s, given or derived; at most as many numba threads as the machine has cores.

Outside the table: the run lock taken through a symlink (`test_the_lock_is_the_same_through_a_symlink`),
kill-and-resume at any instant, run.json compared too (`tests/test_resume.py`), the contract's
malformed-file cases (`tests/test_contract.py`, 29 more, and 7 broken snapshot folders), and the
user's files through a full disk, a read-only directory and a kill mid-write, and YADE's stop at
the first checkpoint that cannot be written (`tests/test_user_files.py`); the derived files
(figures, a study's tables) through a write that fails midway and through a real full and a
real read-only disk, a small tmpfs (`tests/test_atomic_writes.py`).

"""


def run_case(case, tmp: Path) -> tuple[str, str, bool]:
    """(status, the line printed, kept) of one case run in tmp."""
    case.prepare(tmp)
    before = tree(tmp)
    words = case.words(tmp)
    if words[0] == "python":
        words[0] = sys.executable
    if words[0] == "yade" and not shutil.which("yade"):
        return "not run", "no yade on this machine", True
    r = subprocess.run(words, cwd=ROOT, capture_output=True, text=True, timeout=120)
    lines = [ln for ln in r.stderr.splitlines() if ln.strip()]
    if words[0] == "yade":  # YADE's own start-up lines come before the script's
        lines = [ln for ln in lines if "error" in ln.lower() or "Traceback" in ln] or lines[-1:]
    line = " / ".join(lines) if len(lines) <= 2 else f"{len(lines)} lines: {lines[-1]}"
    kept = tree(tmp) == before if case.kept is None else case.kept(tmp) is None
    return str(r.returncode), line.replace(str(tmp), "{tmp}"), kept


def _directory(case, kept: bool) -> str:
    """The table's last column: the directory as it was, or, for a case that writes, the user's
    files in it as they were."""
    if not kept:
        return "**changed**"
    return "kept" if case.kept is None else "written; the user's files kept"


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", default=str(ROOT / "docs" / "bad_input.md"))
    args = p.parse_args(argv)
    rows, wrong, t0 = [], 0, time.perf_counter()
    for i, case in enumerate(CASES, start=1):
        with tempfile.TemporaryDirectory() as d:
            status, line, kept = run_case(case, Path(d))
        ok = status == "not run" or (status == str(case.status) and case.message in line and kept)
        wrong += not ok
        print(f"[{i}/{len(CASES)}] {'ok  ' if ok else 'WRONG'} {case.klass}: {case.what} -> {status}",
              file=sys.stderr)
        command = " ".join(w if w.startswith("{tmp}") or " " not in w else repr(w) for w in case.command)
        rows.append(f"| {i} | {case.klass} | {case.what} | `{_cell(command)}` | {status} | "
                    f"{_cell(line)} | {_directory(case, kept)} |")
    table = ["| # | class | input | command | exit | what it printed | directory |",
             "|---|---|---|---|---|---|---|", *rows]
    took = time.perf_counter() - t0
    foot = f"\n{len(CASES)} cases, {wrong} not as expected; {took:.0f} s on this machine.\n"
    Path(args.out).write_text(HEAD + "\n".join(table) + "\n" + foot)
    print(f"wrote {args.out}: {len(CASES)} cases, {wrong} not as expected", file=sys.stderr)
    return 1 if wrong else 0


def _cell(text: str) -> str:
    text = text if len(text) <= 220 else text[:200] + " ..."
    return text.replace("|", "\\|").replace("`", "'")


if __name__ == "__main__":
    sys.exit(main())
