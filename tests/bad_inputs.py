"""The bad inputs tried on every command (issue 24): each is what a user could type or hand over,
with the exit status it must get and a part of the one line it must print.

`tests/test_bad_input.py` runs the refsolver, postprocess and wrapper cases; `tools/bad_input_table.py`
runs all of them, YADE's included, as subprocesses from a shell and writes what each got to
`docs/bad_input.md`. In every case the command must leave its working directory as it found it:
nothing written, nothing deleted.

A case's command is a list of words; ``{tmp}`` stands for its working directory, in which
``prepare`` (a function of that directory) first puts whatever the case needs. A case that must
succeed (issue 35: an --overwrite that keeps the user's files, a --out through a symlink) may
write, and ``kept`` (a function of the directory) then says what of the user's it lost, or None.
"""
from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

from postprocess.synthetic import synthetic_heap

ROOT = Path(__file__).resolve().parents[1]
REFSOLVER = ["python", "-m", "refsolver"]
POST = ["python", "-m", "postprocess"]
HEAPCORE = ["python", "-m", "heapcore"]
LIGGGHTS_ADAPTER = ["python", "-m", "liggghts_adapter"]
YADE = ["yade", "-n", "-x", "yade_scripts/heap.py"]
LIGGGHTS_HEAP = ["bash", "tools/liggghts_heap.sh"]


@dataclass(frozen=True)
class Case:
    klass: str  # the class of bad input (the issue's, and our own)
    what: str  # the input, in words
    command: list  # the words typed; {tmp} is the case's directory
    status: int  # the exit status it must get
    message: str  # a part of the one line it must print
    prepare: Callable[[Path], None] = lambda tmp: None
    kept: Callable[[Path], str | None] | None = None  # a case that writes: what it lost, or None

    @property
    def engine(self) -> str:
        return {"python": "python", "yade": "yade", "bash": "shell"}[self.command[0]]

    def words(self, tmp: Path) -> list[str]:
        return [w.replace("{tmp}", str(tmp)) for w in self.command]


# ------------------------------------------------------------------ what the cases start from

def keep(tmp: Path):
    """A directory of someone's own files, given as --out."""
    (tmp / "keep").mkdir()
    (tmp / "keep" / "keep.txt").write_text("an earlier result\n")


def notes(tmp: Path):
    """A file, given as --out."""
    (tmp / "notes.txt").write_text("mine\n")


def write(name: str, data: bytes | str):
    def prepare(tmp: Path):
        f = tmp / name
        f.parent.mkdir(parents=True, exist_ok=True)
        f.write_bytes(data.encode() if isinstance(data, str) else data)
    return prepare


def run(damage: Callable[[Path], None] | None = None):
    """A small synthetic run directory at {tmp}/run, then damaged."""
    def prepare(tmp: Path):
        synthetic_heap(tmp / "run", base_particles=30, seed=5)
        if damage:
            damage(tmp / "run")
    return prepare


def edit_json(**changes):
    def damage(path: Path):
        meta = json.loads((path / "run.json").read_text())
        meta.update(changes)
        (path / "run.json").write_text(json.dumps(meta))
    return damage


def replace_field(name: str, column: str, value: str):
    def damage(path: Path):
        lines = (path / name).read_text().splitlines()
        header, row = lines[0].split(","), lines[1].split(",")
        row[header.index(column)] = value
        lines[1] = ",".join(row)
        (path / name).write_text("\n".join(lines) + "\n")
    return damage


def truncate(name: str, keep_bytes: Callable[[int], int]):
    def damage(path: Path):
        data = (path / name).read_bytes()
        (path / name).write_bytes(data[:keep_bytes(len(data))])
    return damage


def interrupted(config: dict):
    """A run directory that says it is an interrupted refsolver run, with this config."""
    return write("run/run.json", json.dumps({"contract_version": "1.0", "engine": "refsolver",
                                             "status": "interrupted", "config": config}))


def sweep_file(text: str):
    return write("s.toml", f'[sweep]\nout = "runs"\nseeds = [1]\n{text}')


def users_run(tmp: Path):
    """A run directory runB that also holds the user's notes and an analysis folder (issue 35)."""
    synthetic_heap(tmp / "runB", base_particles=30, seed=5)
    (tmp / "runB" / "my_notes.txt").write_text("my notes\n")
    (tmp / "runB" / "analysis").mkdir()
    (tmp / "runB" / "analysis" / "fit.py").write_text("print('fit')\n")


def notes_kept(tmp: Path) -> str | None:
    ok = (tmp / "runB" / "my_notes.txt").read_text() == "my notes\n" and \
        (tmp / "runB" / "analysis" / "fit.py").read_text() == "print('fit')\n"
    return None if ok and (tmp / "runB" / "run.json").is_file() else "the user's notes or the run lost"


def link(name: str, target: str, prepare_target=None):
    """A symlink {tmp}/name to {tmp}/target (made by prepare_target, else an empty directory)."""
    def prepare(tmp: Path):
        if prepare_target:
            prepare_target(tmp)
        elif not (tmp / target).exists():
            (tmp / target).mkdir()
        (tmp / name).symlink_to(target)
    return prepare


def link_kept(tmp: Path) -> str | None:
    if not (tmp / "L").is_symlink():
        return "the link L became a directory"
    if not (tmp / "L" / "run.json").is_file():
        return "no run written through the link"
    stray = [p.name for p in tmp.iterdir() if p.name.startswith(".L.") and not p.name.endswith(".lock")]
    return f"left {stray}" if stray else None


def study(damage=None):
    """A copy of the committed YADE study (6 heaps) at {tmp}/st, then damaged (runs.csv)."""
    def prepare(tmp: Path):
        (tmp / "st").mkdir()
        for name in ("runs", "profiles", "ensemble", "table"):
            data = (ROOT / "docs/data/yade-paper" / f"{name}.csv").read_bytes()
            (tmp / "st" / f"{name}.csv").write_bytes(damage(name, data) if damage else data)
    return prepare


def runs_csv(change):
    """A damage of a study's runs.csv alone: change(bytes) -> bytes."""
    return lambda name, data: change(data) if name == "runs" else data


def snapshot_of(ids):
    """A run whose snapshots/ hold the given particle ids (one snapshot)."""
    def damage(path: Path):
        from heapcore.contract import write_snapshots
        import numpy as np
        n = len(ids)
        table = {"id": np.array(ids), **{c: np.zeros(n) for c in ("x", "y", "theta", "vx", "vy", "omega")},
                 "n_contacts": np.zeros(n, dtype=int)}
        write_snapshots(path / "snapshots", [(0.1, table)])
    return damage


def base_at_one_x(path: Path):
    lines = (path / "base_contacts.csv").read_text().splitlines()
    rows = [line.split(",") for line in lines[1:]]
    (path / "base_contacts.csv").write_text("\n".join([lines[0], *(",".join([r[0], "0.001", *r[2:]]) for r in rows)]) + "\n")


def _nan_angle(data: bytes) -> bytes:
    import csv
    import io
    rows = list(csv.reader(io.StringIO(data.decode())))
    rows[1][rows[0].index("angle_deg")] = "nan"
    out = io.StringIO()
    csv.writer(out, lineterminator="\n").writerows(rows)
    return out.getvalue().encode()


def both(*prepares):
    def prepare(tmp: Path):
        for p in prepares:
            p(tmp)
    return prepare


FLAGS = [  # (flags, what the message must say)
    (["--n", "0"], "n = 0 must be a positive integer"),
    (["--seed", "-1"], "seed = -1 must be a non-negative integer"),
    (["--particles", "4x"], "particle spec '4x' is not of the form"),
    (["--particles", "0x5"], "range of a must be positive"),
    (["--particles", "2-1x5"], "range of a must be positive and ascending"),
    (["--rho2d", "0"], "rho2d = 0.0 must be a positive number"),
    (["--Y", "nan"], "Y = nan must be a finite number"),
    (["--mu", "11"], "mu = 11.0 must lie in [0, 10]"),
    (["--gamma-n", "-1"], "gamma_n = -1.0 must lie in [0, 10]"),
    (["--mu-base", "-0.1"], "mu_base = -0.1 must lie in [0, 10]"),
    (["--source-gap", "-0.1"], "source_gap = -0.1 m must lie in [0, 1]"),
    (["--rocking-damping", "101"], "rocking_damping = 101.0 must lie in [0, 100]"),
    (["--snapshot-every", "0.001"], "snapshot_every = 0.001 s must be 0 (none) or at least 0.01 s"),
    (["--g", "0"], "g = 0.0 must be a positive number"),
    (["--dt", "1"], "exceeds the stability rule"),
    (["--dt-fraction", "1"], "dt_fraction = 1 of the paper's rule exceeds the stability rule of the gear integrator under this law, 0.5"),
    (["--integrator", "leapfrog", "--dt-fraction", "1.2"],
     "dt_fraction = 1.2 of the paper's rule exceeds the stability rule of the leapfrog integrator under this law, 1"),
    (["--integrator", "verlet"], "integrator 'verlet' is not one of this engine's: gear, leapfrog"),
    (["--dt-fraction", "0"], "dt_fraction = 0.0 must be a positive number"),
    (["--drop-height", "0"], "drop_height = 0.0 must be a positive number"),
    (["--release-speed", "-1"], "release_speed = -1.0 must be >= 0"),
    (["--release-rate", "0"], "release_rate = 0.0 must be a positive number"),
    (["--protocol", "heap"], "protocol 'heap' is not wedge or layered"),
    (["--force-point", "middle"], "force_point 'middle' is not chord or centroid"),
    (["--settle-ke", "-1"], "settle_ke = -1.0 must be a positive number"),
    (["--average-time", "0"], "average_time = 0.0 must be a positive number"),
    (["--skin", "0"], "skin = 0.0 must be a positive number"),
    (["--threads", "-1"], "threads = -1 must be >= 0"),
    (["--layer-angle-deg", "90"], "layer_angle_deg = 90.0 must lie in (0, 90)"),
]
TOML = [  # (file text, what the message must say)
    ('mu = "x"\n', "mu = 'x' must be a number"),
    ('n = 2.5\n', "n = 2.5 must be an integer"),
    ('gamma_n = true\n', "gamma_n = True must be a number"),
    ('particles = 45\n', "particles = 45 must be a string"),
    ('ballistic = "maybe"\n', "ballistic = 'maybe' must be true or false"),
    ('Y = [1]\n', "Y = [1] must be a number"),
    ('integrator = 2\n', "integrator = 2 must be a string"),
    ('foo = 1\n', "unknown key 'foo'"),
    ('n = \n', "cannot read TOML"),
    ('dt = 1.0\n', "exceeds the stability rule"),
]

RUN = [*REFSOLVER, "run", "--quiet", "--out", "{tmp}/r"]  # a run to {tmp}/r, flags after it
A_SWEEP = '[[config]]\nname = "a"\nn = 5\n'
STRICT = [  # issue 35: numbers and specs parsed strictly, one line instead of argparse's usage
    (["--n", "1e2"], "argument --n: '1e2' is not a whole number"),
    (["--seed", "1e3"], "argument --seed: '1e3' is not a whole number"),
    (["--threads", "1.5"], "argument --threads: '1.5' is not a whole number"),
    (["--overwrite", "maybe"], "argument --overwrite: 'maybe' is not a boolean"),
    (["--n", "1_0"], "argument --n: '1_0' is not a whole number"),
    (["--mu", "０.５"], "argument --mu: '０.５' is not a number"),
    (["--particles", "4 x 5"], "particle spec '4 x 5' is not of the form"),
    (["--particles", "４x５"], "particle spec '４x５' is not of the form"),
    (["--Y", "1e-300"], "the first step does not resolve the fall"),
    (["--rho2d", "1e300"], "the first step does not resolve the fall"),
    (["--drop-height", "1e6"], "drop_height = 1e+06 m exceeds the bound of 10 m"),
    (["--release-speed", "1e5"], "the first step does not resolve the fall"),
    (["--nonsense", "1"], "unrecognized arguments: --nonsense 1"),
]

CASES = [
    # ---------------------------------------------------------------- values out of range
    *(Case("value", " ".join(flags), [*RUN, *flags], 2, message) for flags, message in FLAGS),
    *(Case("value", f"the config file's line `{text.strip()}`", [*RUN, "--config", "{tmp}/c.toml"], 2, message,
           write("c.toml", text)) for text, message in TOML),
    # ---------------------------------------------------------------- sizes beyond reason
    Case("size", "a hundred million particles", [*RUN, "--n", "100000000"], 2,
         "n = 100000000 exceeds the bound of 100000 particles"),
    Case("size", "particles of 0.01 mm", [*RUN, "--particles", "0.01x5"], 2,
         "an axis of 0.01 mm is below the bound of 0.1 mm"),
    Case("size", "particles of 20 cm, dropped from 40 cm", [*RUN, "--particles", "200x200"], 2,
         "an axis of 200 mm exceeds 0.25 of the drop height 0.4 m"),
    Case("size", "a time step of 1 ns, forced", [*RUN, "--dt", "1e-9", "--force-dt"], 2,
         "dt = 1e-09 s is below the bound of 1e-07 s"),
    Case("size", "a stiffness that makes the time step 1 ns", [*RUN, "--Y", "1e15"], 2,
         "(from the particles, Y and the dt rule) is below the bound of 1e-07 s"),
    Case("size", "64 numba threads on this machine", [*RUN, "--threads", "64"], 2,
         "threads = 64 exceeds this machine's"),
    Case("size", "64 numba threads per heap of a sweep", [*REFSOLVER, "sweep", "{tmp}/s.toml", "--threads", "64"],
         2, "threads = 64 exceeds this machine's", sweep_file(A_SWEEP)),
    Case("size", "no sweep workers", [*REFSOLVER, "sweep", "{tmp}/s.toml", "--workers", "0"], 2,
         "workers = 0 must be a positive integer", sweep_file(A_SWEEP)),
    Case("size", "a checkpoint interval of 0 s", [*RUN, "--checkpoint-every", "0"], 2,
         "checkpoint_every = 0.0 must be a positive number of seconds"),
    Case("size", "a YADE heap of a hundred million prisms",
         [*YADE, "--n", "100000000", "--out", "{tmp}/r"], 2, "n = 100000000 exceeds the bound"),
    Case("size", "a LIGGGHTS heap of no spheres", [*LIGGGHTS_HEAP, "0", "{tmp}/r", "1"], 2,
         "N = 0 must be a whole number of spheres from 1 to 100000"),
    Case("size", "a LIGGGHTS heap on 9 MPI ranks", [*LIGGGHTS_HEAP, "30", "{tmp}/r", "9"], 2,
         "NP = 9 must be a whole number of MPI ranks from 1 to this machine's"),
    # ---------------------------------------------------------------- files it cannot decode
    Case("undecodable", "a config file that is not text", [*RUN, "--config", "{tmp}/bad.toml"], 2,
         "cannot read TOML: not UTF-8 text", write("bad.toml", b"\xff\xfe\x00\x01")),
    Case("undecodable", "a config file cut mid-line", [*RUN, "--config", "{tmp}/bad.toml"], 2,
         "cannot read TOML", write("bad.toml", 'mu = 0.6\nn = ')),
    Case("undecodable", "a sweep file that is not text", [*REFSOLVER, "sweep", "{tmp}/s.toml"], 2,
         "s.toml", write("s.toml", b"\xff\xfe\x00\x01")),
    Case("undecodable", "a run.json that is not text", [*POST, "profile", "{tmp}/run"], 1,
         "run.json: is not UTF-8 text", run(lambda p: (p / "run.json").write_bytes(b"\xff\xfe{"))),
    Case("undecodable", "a run.json that is not text, resumed", [*REFSOLVER, "resume", "{tmp}/run"], 2,
         "run.json: cannot read it", run(lambda p: (p / "run.json").write_bytes(b"\xff\xfe{"))),
    Case("undecodable", "a CSV field of 200 000 characters", [*POST, "profile", "{tmp}/run"], 1,
         "particles.csv: is not a CSV table (field larger than field limit",
         run(replace_field("particles.csv", "x", '"' + "1" * 200_000 + '"'))),
    Case("undecodable", "a NUL byte in a table", [*POST, "check", "{tmp}/run"], 1,
         "base_contacts.csv: line 2, column fn: '1\\x00' is not a number",
         run(replace_field("base_contacts.csv", "fn", "1\x00"))),
    Case("undecodable", "a table that is not text", [*POST, "check", "{tmp}/run"], 1,
         "shapes.csv: is not UTF-8 text", run(lambda p: (p / "shapes.csv").write_bytes(b"\xff\xfe\n"))),
    # ---------------------------------------------------------------- --out it cannot use
    Case("out", "--out a file", [*REFSOLVER, "run", "--n", "5", "--out", "{tmp}/notes.txt"], 2,
         "is a file, not a directory", notes),
    Case("out", "--out inside a file", [*REFSOLVER, "run", "--n", "5", "--out", "{tmp}/notes.txt/run"], 2,
         "cannot write in", notes),
    Case("out", "--out a name of 300 characters", [*REFSOLVER, "run", "--n", "5", "--out", "{tmp}/" + "a" * 300],
         2, "is longer than 255 bytes; choose a shorter --out"),
    Case("out", "--out in /proc", [*REFSOLVER, "run", "--n", "5", "--out", "/proc/heapdip-run"], 2,
         "cannot write in /proc"),
    Case("out", "no --out at all", [*REFSOLVER, "run", "--n", "5"], 2, "no output directory given"),
    Case("out", "a synthetic run written over a file", [*POST, "synthetic", "{tmp}/notes.txt"], 1,
         "is a file, not a directory", notes),
    Case("out", "a YADE heap with --out a file", [*YADE, "--n", "5", "--out", "{tmp}/notes.txt"], 2,
         "is a file, not a directory", notes),
    Case("out", "a LIGGGHTS heap with OUT a file", [*LIGGGHTS_HEAP, "30", "{tmp}/notes.txt", "1"], 2,
         "is a file, not a directory", notes),
    # ---------------------------------------------------------------- what must not be lost
    Case("data loss", "--out a directory of one's own files", [*REFSOLVER, "run", "--n", "5", "--out", "{tmp}/keep"],
         2, "already holds files; refusing to overwrite", keep),
    Case("data loss", "--overwrite on a directory of one's own files",
         [*REFSOLVER, "run", "--n", "5", "--overwrite", "--out", "{tmp}/keep"], 2,
         "holds files that are not a heapdip run (keep.txt)", keep),
    Case("data loss", "a synthetic run --overwrite on one's own files",
         [*POST, "synthetic", "{tmp}/keep", "--overwrite"], 1, "holds files that are not a heapdip run (keep.txt)",
         keep),
    Case("data loss", "a new run over an unfinished one", [*REFSOLVER, "run", "--n", "5", "--out", "{tmp}/run"], 2,
         "holds an unfinished run; `python -m refsolver resume", both(run(), write("run/checkpoint.npz", b"x"))),
    Case("data loss", "a YADE heap over one's own files", [*YADE, "--n", "5", "--out", "{tmp}/keep"], 2,
         "already holds files", keep),
    Case("data loss", "a YADE heap --overwrite on one's own files",
         [*YADE, "--n", "5", "--overwrite", "--out", "{tmp}/keep"], 2, "not a heapdip run (keep.txt)", keep),
    Case("data loss", "a LIGGGHTS heap over one's own files", [*LIGGGHTS_HEAP, "30", "{tmp}/keep", "1"], 2,
         "already holds files; refusing to overwrite", keep),
    # ---------------------------------------------------------------- resume
    Case("resume", "resume a directory that does not exist", [*REFSOLVER, "resume", "{tmp}/nothing"], 2,
         "nothing: no such run directory"),
    Case("resume", "resume a complete run", [*REFSOLVER, "resume", "{tmp}/run"], 2,
         "a run of 'synthetic', not of refsolver", run()),
    Case("resume", "resume a run of an unknown version", [*REFSOLVER, "resume", "{tmp}/run"], 2,
         "config from an unknown version of heapdip (unknown key(s) wobble)", interrupted({"wobble": 1})),
    Case("resume", "resume with 64 threads", [*REFSOLVER, "resume", "{tmp}/run", "--threads", "64"], 2,
         "threads = 64 exceeds this machine's", interrupted({"n": 5})),
    Case("resume", "a YADE resume of a refsolver run", [*YADE, "--resume", "{tmp}/run"], 2,
         "not of yade", interrupted({"n": 5})),
    # ---------------------------------------------------------------- run directories broken
    Case("broken run", "no run.json", [*POST, "profile", "{tmp}/run"], 1, "run.json: missing",
         run(lambda p: (p / "run.json").unlink())),
    Case("broken run", "run.json cut in half", [*POST, "profile", "{tmp}/run"], 1, "not valid JSON (truncated",
         run(truncate("run.json", lambda n: n // 2))),
    Case("broken run", "an unknown contract version", [*POST, "profile", "{tmp}/run"], 1,
         "unknown contract_version '9.9'", run(edit_json(contract_version="9.9"))),
    Case("broken run", "base_contacts.csv cut mid-line", [*POST, "profile", "{tmp}/run"], 1,
         "last line is incomplete (file truncated)", run(truncate("base_contacts.csv", lambda n: n - 7))),
    Case("broken run", "a NaN force", [*POST, "profile", "{tmp}/run"], 1, "column fn: nan (NaN or infinite)",
         run(replace_field("base_contacts.csv", "fn", "nan"))),
    Case("broken run", "lengths in mm", [*POST, "check", "{tmp}/run"], 1, "are not the contract's SI units",
         run(edit_json(units={"length": "mm"}))),
    Case("broken run", "a plot of a directory that is no run", [*POST, "plot", "{tmp}/keep"], 1,
         "run.json: missing (not a heapdip run directory)", keep),
    Case("broken run", "a study of a directory without runs", [*POST, "study", "{tmp}/keep", "--out", "{tmp}/study"],
         1, "no complete run among 0", keep),
    Case("broken run", "a study of a path that is not there", [*POST, "study", "{tmp}/nothing", "--out", "{tmp}/study"],
         2, "neither a run directory nor a directory holding runs"),
    Case("broken run", "ParaView files of a directory that is no run", [*POST, "vtk", "{tmp}/keep"], 1,
         "run.json: missing (not a heapdip run directory)", keep),
    Case("out", "ParaView files into a file", [*POST, "vtk", "{tmp}/run", "--out", "{tmp}/notes.txt"], 2,
         "is a file, not a directory; --out names the folder for the VTK files", both(run(), notes)),
    Case("broken run", "an engine contrast of a directory that holds no study",
         [*POST, "contrast", "{tmp}/keep", "--out", "{tmp}/engines"], 2, "keep: no study here (runs.csv", keep),
    Case("broken run", "LIGGGHTS output that is not there", [*POST, "liggghts", "{tmp}/raw", "{tmp}/run"], 2,
         "raw: no such directory (the output of liggghts_inputs/heap.in"),
    Case("broken run", "LIGGGHTS output without its run.txt", [*POST, "liggghts", "{tmp}/raw", "{tmp}/run"], 1,
         "raw/run.txt: cannot read", write("raw/heap.dump", "ITEM: TIMESTEP\n")),
    # ---------------------------------------------------------------- sweeps and wrappers
    Case("sweep", "a sweep key that is no parameter", [*REFSOLVER, "sweep", "{tmp}/s.toml"], 2,
         "config 'a': unknown key(s) wobble", sweep_file('[[config]]\nname = "a"\nwobble = 1\n')),
    Case("sweep", "a sweep without seeds", [*REFSOLVER, "sweep", "{tmp}/s.toml"], 2, "[sweep] needs seeds",
         write("s.toml", '[sweep]\nout = "runs"\nseeds = []\n[[config]]\nname = "a"\n')),
    Case("sweep", "--only a configuration that is not there", [*REFSOLVER, "sweep", "{tmp}/s.toml", "--only", "c"],
         2, "no [[config]] named 'c' (there are a)", sweep_file(A_SWEEP)),
    Case("wrapper", "the LIGGGHTS wrapper with no arguments", [*LIGGGHTS_HEAP], 2,
         "usage: tools/liggghts_heap.sh N OUT NP"),
    Case("wrapper", "the LIGGGHTS wrapper with N not a number", [*LIGGGHTS_HEAP, "30x", "{tmp}/r", "1"], 2,
         "N = 30x must be a whole number"),
    Case("value", "a YADE heap on a contact engine that does not exist",
         [*YADE, "--contact", "gjk", "--n", "5", "--out", "{tmp}/r"], 2, "contact 'gjk' is not one of"),
    # ---------------------------------------------------------------- issue 35: parsed strictly, scales bounded
    *(Case("strict", " ".join(flags), [*RUN, *flags], 2, message) for flags, message in STRICT),
    Case("strict", "a config file that never ends", [*RUN, "--config", "/dev/zero"], 2,
         "/dev/zero: cannot read TOML: not a regular file"),
    Case("strict", "a YADE heap with --n 1e2", [*YADE, "--n", "1e2", "--out", "{tmp}/r"], 2,
         "argument --n: '1e2' is not a whole number"),
    Case("strict", "a YADE heap with a stiffness of 1e-300", [*YADE, "--Y", "1e-300", "--n", "5", "--out", "{tmp}/r"],
         2, "the first step does not resolve the fall"),
    Case("strict", "profile --min-per-bin 0", [*POST, "profile", "{tmp}/run", "--min-per-bin", "0"], 2,
         "--min-per-bin 0: must be a positive number of particles", run()),
    Case("strict", "profile --flank-window 0.8 0.2", [*POST, "profile", "{tmp}/run", "--flank-window", "0.8", "0.2"],
         2, "--flank-window 0.8 0.2: must be LO < HI", run()),
    Case("strict", "profile --min-per-bin x", [*POST, "profile", "{tmp}/run", "--min-per-bin", "x"], 2,
         "argument --min-per-bin: 'x' is not a whole number", run()),
    Case("strict", "a study --doc without its markers", [*POST, "study", "{tmp}/run", "--out", "{tmp}/st", "--doc",
                                                          "{tmp}/notes.txt"], 2, "no markers", both(run(), notes)),
    Case("strict", "compare --out a file", [*POST, "compare", "{tmp}/run", "--out", "{tmp}/notes.txt"], 2,
         "notes.txt is a file, not a directory", both(run(), notes)),
    Case("strict", "plot --out a file", [*POST, "plot", "{tmp}/run", "--out", "{tmp}/notes.txt"], 2,
         "notes.txt is a file, not a directory", both(run(), notes)),
    Case("strict", "the LIGGGHTS adapter with OUT a file", [*LIGGGHTS_ADAPTER, "run", "30", "{tmp}/notes.txt", "1"],
         2, "is a file, not a directory", notes),
    Case("strict", "a flag the layered protocol does not use",
         [*RUN, "--protocol", "layered", "--n", "3", "--release-rate", "50"], 0,
         "warning: the layered protocol does not use release_rate = 50.0", kept=lambda tmp: None),
    # ---------------------------------------------------------------- issue 35: sweeps
    Case("sweep", "two [[config]] of one name", [*HEAPCORE, "sweep", "{tmp}/s.toml"], 2,
         "two [[config]] tables named 'a'", sweep_file('[[config]]\nname = "a"\nmu = 0.3\n[[config]]\nname = "a"\nmu = 0.9\n')),
    Case("sweep", "one seed twice", [*HEAPCORE, "sweep", "{tmp}/s.toml"], 2, "[sweep] lists seed 1 twice",
         write("s.toml", '[sweep]\nout = "runs"\nseeds = [1, 1]\n' + A_SWEEP)),
    Case("sweep", "an unknown [sweep] key", [*HEAPCORE, "sweep", "{tmp}/s.toml"], 2,
         "[sweep] unknown key(s) workers", write("s.toml", '[sweep]\nout = "runs"\nseeds = [1]\nworkers = 2\n' + A_SWEEP)),
    Case("sweep", "a sweep whose out is a file", [*HEAPCORE, "sweep", "{tmp}/s.toml"], 2, "is a file, not a directory",
         lambda tmp: (notes(tmp), write("s.toml", f'[sweep]\nout = "{tmp}/notes.txt"\nseeds = [1]\n' + A_SWEEP)(tmp))),
    Case("sweep", "a scheduler that is no address", [*HEAPCORE, "sweep", "{tmp}/s.toml", "--scheduler", "not a url"],
         2, "scheduler", sweep_file(A_SWEEP)),
    # ---------------------------------------------------------------- issue 35: nothing of the user's lost
    Case("user's files", "--overwrite of a run that holds the user's notes (synthetic)",
         [*POST, "synthetic", "{tmp}/runB", "--base-particles", "30", "--overwrite"], 0,
         "--overwrite replaces only what heapdip wrote there; kept: analysis, my_notes.txt", users_run, notes_kept),
    Case("user's files", "--overwrite of a run that holds the user's notes (refsolver)",
         [*REFSOLVER, "run", "--quiet", "--n", "3", "--overwrite", "--out", "{tmp}/runB"], 0,
         "kept: analysis, my_notes.txt", users_run, notes_kept),
    Case("user's files", "--out a symlink to an empty directory",
         [*REFSOLVER, "run", "--quiet", "--n", "3", "--out", "{tmp}/L"], 0, "", link("L", "empty"), link_kept),
    Case("user's files", "--overwrite --out a symlink to a run",
         [*POST, "synthetic", "{tmp}/L", "--base-particles", "30", "--overwrite"], 0, "",
         link("L", "run", run()), link_kept),
    Case("user's files", "--out a symlink loop", [*REFSOLVER, "run", "--n", "5", "--out", "{tmp}/LOOP"], 2,
         "LOOP: a symbolic link that loops", link("LOOP", "LOOP", lambda tmp: None)),
    Case("user's files", "a synthetic run into a symlink loop", [*POST, "synthetic", "{tmp}/LOOP"], 1,
         "LOOP: a symbolic link that loops", link("LOOP", "LOOP", lambda tmp: None)),
    Case("user's files", "--out . (the working directory)", [*REFSOLVER, "run", "--n", "5", "--out", "."], 2,
         ".: is the working directory (or holds it), which cannot be replaced"),
    Case("user's files", "a YADE heap --out a symlink loop", [*YADE, "--n", "5", "--out", "{tmp}/LOOP"], 2,
         "LOOP: a symbolic link that loops", link("LOOP", "LOOP", lambda tmp: None)),
    # ---------------------------------------------------------------- issue 35: what the reader let through
    Case("broken run", "a duplicated column in particles.csv", [*POST, "profile", "{tmp}/run"], 1,
         "particles.csv: line 1: column 'x' appears twice in the header",
         run(lambda p: (p / "particles.csv").write_text((p / "particles.csv").read_text().replace("id,x,y,theta", "id,x,y,x", 1)))),
    Case("broken run", "a duplicated column, checked", [*POST, "check", "{tmp}/run"], 1, "appears twice in the header",
         run(lambda p: (p / "particles.csv").write_text((p / "particles.csv").read_text().replace("id,x,y,theta", "id,x,y,x", 1)))),
    Case("broken run", "contacts to a particle that is not there", [*POST, "check", "{tmp}/run"], 1,
         "contacts.csv: line 2, column j: particle 999 is not in particles.csv",
         run(lambda p: (p / "contacts.csv").write_text("i,j,x,y,nx,ny,fn,ft\n0,999,0,0,1,0,1,0\n"))),
    Case("broken run", "snapshot ids that particles.csv does not have", [*POST, "vtk", "{tmp}/run"], 1,
         "particle 999 of snapshot 1 is not in particles.csv", run(snapshot_of([0, 999]))),
    Case("broken run", "snapshot ids that particles.csv does not have, checked", [*POST, "check", "{tmp}/run"], 1,
         "particle 999 of snapshot 1 is not in particles.csv", run(snapshot_of([0, 999]))),
    Case("broken run", "a snapshot folder without its index", [*POST, "check", "{tmp}/run"], 1,
         "snapshots/index.csv: missing", run(lambda p: (snapshot_of([0, 1])(p), (p / "snapshots/index.csv").unlink()))),
    Case("broken run", "all base contacts at one x", [*POST, "profile", "{tmp}/run"], 1,
         "base contacts at coinciding x make a bin of zero width", run(base_at_one_x)),
    Case("broken run", "a particle under the base", [*POST, "check", "{tmp}/run"], 1,
         "under the base (y = 0)", run(replace_field("particles.csv", "y", "-0.001"))),
    Case("broken run", "a mass that is not rho2d times the area", [*POST, "profile", "{tmp}/run"], 1,
         "is not rho2d * area", run(replace_field("particles.csv", "mass", "1.0"))),
    Case("broken run", "a contact's force point far from its particles", [*POST, "check", "{tmp}/run"], 1,
         "beyond its circumradius",
         run(lambda p: (p / "contacts.csv").write_text("i,j,x,y,nx,ny,fn,ft\n0,1,5,5,1,0,1,0\n"))),
    Case("broken run", "summary.json that is a directory", [*POST, "profile", "{tmp}/run"], 1,
         "summary.json: is not a file", run(lambda p: (p / "summary.json").mkdir())),
    Case("broken run", "a contract version written as a number", [*POST, "check", "{tmp}/run"], 1,
         "unknown contract_version 1.0, not a string (this heapdip reads '1.0')", run(edit_json(contract_version=1.0))),
    Case("broken run", "a row count written as text", [*POST, "check", "{tmp}/run"], 1,
         "counts.particles = '60' is not a whole number of rows", run(edit_json(counts={"particles": "60"}))),
    Case("broken study", "a study's runs.csv that is empty", [*POST, "contrast", "{tmp}/st", "--out", "{tmp}/e"], 1,
         "st/runs.csv: empty", study(runs_csv(lambda d: b""))),
    Case("broken study", "a study's runs.csv that is binary", [*POST, "contrast", "{tmp}/st", "--out", "{tmp}/e"], 1,
         "st/runs.csv: is not a UTF-8 CSV table", study(runs_csv(lambda d: b"\xff\xfe\x00\x01\n"))),
    Case("broken study", "a study's runs.csv without an engine column",
         [*POST, "contrast", "{tmp}/st", "--out", "{tmp}/e"], 1, "st/runs.csv: missing column(s) engine",
         study(runs_csv(lambda d: d.replace(b",engine,", b",engin,", 1)))),
    Case("broken study", "a study's runs.csv cut mid-row", [*POST, "contrast", "{tmp}/st", "--out", "{tmp}/e"], 1,
         "st/runs.csv: last line is incomplete", study(runs_csv(lambda d: d[:len(d) // 2]))),
    Case("broken study", "a study's runs.csv with a NaN angle", [*POST, "contrast", "{tmp}/st", "--out", "{tmp}/e"], 1,
         "column angle_deg: nan is not a finite number", study(runs_csv(lambda d: _nan_angle(d)))),
    Case("broken study", "a study's runs.csv with a row twice", [*POST, "contrast", "{tmp}/st", "--out", "{tmp}/e"], 1,
         "is listed twice", study(runs_csv(lambda d: d + d.splitlines(keepends=True)[1]))),
    Case("value", "a YADE heap of particles 200 mm wide",
         [*YADE, "--particles", "200x200", "--n", "5", "--out", "{tmp}/r"], 2, "exceeds 0.25 of the drop height"),
]
