"""The run-directory data contract: one writer, one reader, one schema.

Every engine (refsolver, the YADE scripts, the LIGGGHTS adapter) writes one run directory;
every analysis reads it through :func:`read_run` and nothing else.  The layout, column names
and units are documented in ``docs/data_contract.md``; this module is their executable form.

Only the standard library and numpy are used, so the YADE scripts can import this module under
Debian's own Python (numpy 1.24, no pandas).

All quantities are SI and two-dimensional (docs/model.md): lengths m, masses kg (per particle of the
2D model), forces N, 2D density kg/m^2, 2D modulus N/m.
"""
from __future__ import annotations

import csv
import json
import math
import os
import re
import shutil
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from heapcore.configuration import configuration
from heapcore import provenance
from heapcore.particles import polygon_area
from heapcore.errors import ContractError  # noqa: F401  (raised here; re-exported for the readers)

CONTRACT_VERSION = "1.0"
KNOWN_VERSIONS = ("1.0",)

SI_UNITS = {"length": "m", "mass": "kg", "time": "s", "force": "N", "angle": "rad"}
STATUSES = ("complete", "failed", "interrupted")
PROTOCOLS = ("wedge", "layered")
SHAPES = ("polygon", "disc")

RUN_JSON_KEYS = (
    "contract_version", "engine", "engine_version", "protocol", "particles", "material", "g",
    "dt", "release", "settle", "averaging_window", "counts", "wall_time_s", "status",
    "status_reason", "units",
)
MATERIAL_KEYS = ("rho2d", "Y", "mu", "gamma_n")

# file name -> (columns, columns that may be empty, count key in run.json["counts"])
TABLES = {
    "particles.csv": (("id", "x", "y", "theta", "area", "mass", "a", "b", "radius", "t_release"),
                      ("a", "b", "radius", "t_release"), "particles"),
    "shapes.csv": (("id", "k", "x", "y"), (), "shape_vertices"),
    "base_contacts.csv": (("particle_id", "x", "fn", "ft"), (), "base_contacts"),
    "contacts.csv": (("i", "j", "x", "y", "nx", "ny", "fn", "ft"), (), "contacts"),
}
INTEGER_COLUMNS = {"id", "k", "particle_id", "i", "j"}
BASE_ELEMENT = -1  # particle_id of a base contact measured on a fixed base element (rough base)

Table = dict  # column name -> 1D numpy array


@dataclass
class Run:
    """One run directory, read and checked.

    ``particles``, ``base_contacts`` and ``contacts`` map column names to 1D arrays (a row per
    particle or contact). ``shapes`` maps a particle id to its body-frame vertices, shape (k, 2),
    in m, counter-clockwise; it is empty for discs.
    """

    path: Path
    meta: dict
    particles: Table
    base_contacts: Table
    shapes: dict = field(default_factory=dict)
    contacts: Table | None = None
    snapshots: list | None = None  # read_snapshots' list, where read with read_run(snapshots=True)

    @property
    def status(self) -> str:
        return self.meta["status"]

    @property
    def shape(self) -> str:
        return self.meta["particles"]["shape"]

    @property
    def g(self) -> float:
        return float(self.meta["g"])

    @property
    def total_mass(self) -> float:
        """Sum of particle masses, kg."""
        return float(np.sum(self.particles["mass"]))

    def frames(self) -> dict:
        """The run's tables as pandas DataFrames: ``particles``, ``base_contacts``, ``shapes``
        (one row per vertex: id, k, x, y in the body frame; empty for discs) and ``contacts``
        (None where the engine wrote none). pandas is imported here, not with the contract."""
        import pandas as pd
        shapes = pd.DataFrame([(pid, k, x, y) for pid, v in self.shapes.items() for k, (x, y) in enumerate(v)],
                              columns=["id", "k", "x", "y"])
        return {"particles": pd.DataFrame(self.particles), "base_contacts": pd.DataFrame(self.base_contacts),
                "shapes": shapes, "contacts": None if self.contacts is None else pd.DataFrame(self.contacts)}

    def world_outlines(self, n_disc: int = 24, poses: Table | None = None) -> list[np.ndarray]:
        """Outline of every particle in the lab frame, one (k, 2) array each, in the order of
        ``poses`` (id, x, y, theta; default: particles.csv, the end state; a snapshot's table
        gives the particles at its time).

        Polygons: body-frame vertices rotated by theta and shifted to (x, y).
        Discs: ``n_disc`` points on the circle.
        """
        p = self.particles if poses is None else poses
        out = []
        if self.shape == "disc":
            radius = dict(zip(self.particles["id"].tolist(), self.particles["radius"]))
            phi = np.linspace(0.0, 2.0 * np.pi, n_disc, endpoint=False)
            ring = np.stack([np.cos(phi), np.sin(phi)], axis=1)
            for pid, x, y in zip(p["id"], p["x"], p["y"]):
                out.append(ring * radius[int(pid)] + (x, y))
            return out
        for pid, x, y, th in zip(p["id"], p["x"], p["y"], p["theta"]):
            c, s = math.cos(th), math.sin(th)
            v = self.shapes[int(pid)]
            out.append(np.stack([c * v[:, 0] - s * v[:, 1] + x, s * v[:, 0] + c * v[:, 1] + y], axis=1))
        return out

    def contact_network(self):
        """The contacts as segments, for force chains: centre to centre for every particle
        contact (contacts.csv, where written), centre to the force point on the base for every
        base contact (a fixed base element, id -1, has no centre and is left out). Returns
        (segments (M, 2, 2) m, fn (M,) N, ft (M,) N, kind (M,): 0 particle, 1 base)."""
        p, b, c = self.particles, self.base_contacts, self.contacts
        row = {int(i): k for k, i in enumerate(p["id"])}
        centre = np.column_stack([p["x"], p["y"]])
        segs, fn, ft, kind = [], [], [], []
        if c is not None:
            for i, j, f, t in zip(c["i"], c["j"], c["fn"], c["ft"]):
                segs.append((centre[row[int(i)]], centre[row[int(j)]]))
                fn.append(f), ft.append(t), kind.append(0)
        for i, x, f, t in zip(b["particle_id"], b["x"], b["fn"], b["ft"]):
            if int(i) in row:
                segs.append((centre[row[int(i)]], (x, 0.0)))
                fn.append(f), ft.append(t), kind.append(1)
        return (np.array(segs, dtype=float).reshape(-1, 2, 2), np.array(fn, dtype=float),
                np.array(ft, dtype=float), np.array(kind, dtype=np.int64))


# ----------------------------------------------------------------------------- writing

def _fmt(v) -> str:
    if v is None:
        return ""
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    f = float(v)
    return "" if math.isnan(f) else repr(f)


def _write_table(path: Path, columns, table: Table) -> int:
    extra = [c for c in table if c not in columns]
    cols = list(columns) + extra
    n = len(next(iter(table.values()))) if table else 0
    for c in cols:
        if c not in table:
            raise ContractError(f"{path.name}: writer got no column '{c}'")
        if len(table[c]) != n:
            raise ContractError(f"{path.name}: column '{c}' has {len(table[c])} rows, expected {n}")
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh, lineterminator="\n")
        w.writerow(cols)
        for row in zip(*(table[c] for c in cols)):
            w.writerow([_fmt(v) for v in row])
        fh.flush()
        os.fsync(fh.fileno())
    return n


def shapes_table(shapes: dict) -> Table:
    """{id: (k, 2) vertices} -> the shapes.csv table."""
    ids, ks, xs, ys = [], [], [], []
    for pid in sorted(shapes):
        v = np.asarray(shapes[pid], dtype=float)
        for k, (x, y) in enumerate(v):
            ids.append(int(pid)); ks.append(k); xs.append(x); ys.append(y)
    return {"id": np.array(ids, dtype=int), "k": np.array(ks, dtype=int),
            "x": np.array(xs), "y": np.array(ys)}


# What heapdip itself writes into a run directory: the contract's files, a checkpoint, and what
# heapdip-post adds (docs/data_contract.md). Overwriting a run replaces these and keeps the rest.
OWN_ENTRIES = frozenset({"run.json", *TABLES, "snapshots", "checkpoint.npz", "profile.csv", "summary.json",
                         "profile.png", "heap.png", "force_chains.png", "stress.png", "stress.csv",
                         "stress_lines.csv", "fabric.csv", "stress.json", "vtk"})


def foreign_entries(path) -> list[str]:
    """The names in the run directory ``path`` that heapdip did not write (the user's notes, an
    analysis folder): overwriting the run keeps them."""
    path = Path(path)
    return sorted(q.name for q in path.iterdir() if q.name not in OWN_ENTRIES) if path.is_dir() else []


def real_directory(path) -> Path:
    """The directory a run is written to: ``path`` with its symlinks followed (a link's target is
    written, the link stays). A ContractError for a symlink loop, and for the working directory
    or one above it (``.``), which cannot be replaced while it is in use."""
    try:
        real = Path(path).resolve()
    except (RuntimeError, OSError):  # Python 3.11 says "Symlink loop" as a RuntimeError
        raise ContractError(f"{path}: a symbolic link that loops; name a real directory") from None
    cwd = Path.cwd()
    if real == cwd or real in cwd.parents:
        raise ContractError(f"{path}: is the working directory (or holds it), which cannot be replaced; "
                            f"name a run directory inside it")
    return real


def refuse_unwritable(path, overwrite: bool = False) -> Path:
    """The path a run directory may be written to (symlinks followed: ``real_directory``); a
    ContractError when it is a file, or holds files (unless ``overwrite``, and then only a run
    directory is replaced). A writer calls this before its work, so that a refusal costs nothing."""
    path = real_directory(path)
    if path.exists() and not path.is_dir():
        raise ContractError(f"{path}: is a file, not a directory; a run directory is written there")
    existing = sorted(q.name for q in path.iterdir()) if path.exists() else []
    if existing and not overwrite:
        raise ContractError(f"{path}: already holds files; refusing to overwrite (use overwrite)")
    if existing and not is_run_directory(path):
        shown = ", ".join(existing[:3]) + (f" and {len(existing) - 3} more" if len(existing) > 3 else "")
        raise ContractError(f"{path}: holds files that are not a heapdip run ({shown}); only a run "
                            f"directory is replaced")
    return path


def write_run(path, meta: dict, particles: Table, base_contacts: Table, shapes: dict | None = None,
              contacts: Table | None = None, overwrite: bool = False, extra_files: dict | None = None,
              keep_files=()) -> Path:
    """Write a complete run directory atomically and return its path.

    The files are built in a temporary sibling directory and swapped into place in one atomic
    exchange (renameat2 RENAME_EXCHANGE; where the system lacks it, two renames), so a reader, or
    a process killed at any instant, sees the old directory or the new one, never a mixture.
    An existing non-empty directory is refused unless ``overwrite``; what heapdip did not write
    in it (``foreign_entries``) is moved into the new one, never deleted. ``extra_files`` maps a file
    name to a function that writes it into a given path (a checkpoint, for instance);
    ``keep_files`` are taken over from the existing directory when there. ``contract_version``,
    ``units``, ``counts``, ``code`` and ``configuration`` (its label and the key the studies
    group runs by) are filled in here.
    """
    path = refuse_unwritable(path, overwrite)
    meta = dict(meta)
    meta["contract_version"] = CONTRACT_VERSION
    meta.setdefault("code", provenance.code())  # the commit and versions that made it
    meta.setdefault("units", dict(SI_UNITS))
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{path.name}.", dir=path.parent))
    moved, exchanged = [], False
    try:
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o777 & ~umask)  # mkdtemp's 0700 would hide the run from the group
        counts = dict(meta.get("counts", {}))
        counts["particles"] = _write_table(tmp / "particles.csv", TABLES["particles.csv"][0], particles)
        counts["base_contacts"] = _write_table(tmp / "base_contacts.csv", TABLES["base_contacts.csv"][0],
                                               base_contacts)
        if shapes:
            counts["shape_vertices"] = _write_table(tmp / "shapes.csv", TABLES["shapes.csv"][0],
                                                    shapes_table(shapes))
        if contacts is not None:
            counts["contacts"] = _write_table(tmp / "contacts.csv", TABLES["contacts.csv"][0], contacts)
        meta["counts"] = counts
        missing = [k for k in RUN_JSON_KEYS if k not in meta]
        if missing:
            raise ContractError(f"run.json: writer got no key(s) {', '.join(missing)}")
        label, key = configuration(meta)  # what the studies group it by (heapcore.configuration)
        meta["configuration"] = {"label": label, "key": key}
        for name, write in (extra_files or {}).items():
            write(tmp / name)
        for name in keep_files:
            if (path / name).is_file() and not (tmp / name).exists():
                os.link(path / name, tmp / name)
        with open(tmp / "run.json", "w") as fh:
            json.dump(meta, fh, indent=2, sort_keys=False, default=_json_default)
            fh.write("\n")
            fh.flush()
            os.fsync(fh.fileno())
        _fsync_dir(tmp)
        if path.exists():
            for name in foreign_entries(path):  # the user's own files go with the run (a rename each)
                os.rename(path / name, tmp / name)
                moved.append(name)
            _exchange(tmp, path)  # tmp now holds the old directory
            exchanged = True
            shutil.rmtree(tmp)
        else:
            os.rename(tmp, path)
        _fsync_dir(path.parent)
    except BaseException:
        if not exchanged:  # the user's files back where they were, before tmp goes
            for name in moved:
                os.rename(tmp / name, path / name)
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    return path


def clear_cut_short_writes(path) -> list[Path]:
    """Remove the temporary sibling directories that write_run left beside ``path`` when a kill
    cut a write short (``.<name>.<8 characters>``, or that plus ``.old``); return them. Only
    those of this run: a sibling run's (``.<name>.5.xxxxxxxx`` of run ``<name>.5``) do not match.
    The user's files a cut-short write was carrying (``foreign_entries``) go back into the run
    directory; a folder still holding some (a name taken there meanwhile) is left in place."""
    path = real_directory(path)
    stale = re.compile(re.escape(f".{path.name}.") + r"[a-z0-9_]{8}(\.old)?")
    found = [p for p in path.parent.iterdir() if p.is_dir() and stale.fullmatch(p.name)]
    for p in found:
        for name in foreign_entries(p):
            if not (path / name).exists():
                os.rename(p / name, path / name)
        if not foreign_entries(p):
            shutil.rmtree(p, ignore_errors=True)
    return found


def _fsync_dir(path: Path):
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def _exchange(a: Path, b: Path):
    """Swap two directories atomically (Linux renameat2 RENAME_EXCHANGE), else by two renames."""
    import ctypes
    libc = ctypes.CDLL(None, use_errno=True)
    renameat2 = getattr(libc, "renameat2", None)
    AT_FDCWD, RENAME_EXCHANGE = -100, 2
    if renameat2 is not None and renameat2(AT_FDCWD, os.fsencode(a), AT_FDCWD, os.fsencode(b),
                                           RENAME_EXCHANGE) == 0:
        return
    parked = a.with_name(a.name + ".old")
    os.rename(b, parked)
    os.rename(a, b)
    os.rename(parked, a)


def _json_default(o):
    if isinstance(o, np.integer):
        return int(o)
    if isinstance(o, np.floating):
        return float(o)
    if isinstance(o, np.ndarray):
        return o.tolist()
    raise TypeError(f"not JSON serialisable: {type(o).__name__}")


# ----------------------------------------------------------------------------- reading

def _fail(path: Path, problem: str):
    raise ContractError(f"{path}: {problem}")


def is_run_directory(path) -> bool:
    """Whether path holds a heapdip run directory: a run.json that names its contract version
    (of any version: an older run is still a run, and may be replaced)."""
    try:
        return "contract_version" in json.loads((Path(path) / "run.json").read_bytes().decode("utf-8"))
    except (OSError, ValueError, TypeError):
        return False


def read_meta(path) -> dict:
    """Read and check run.json of a run directory (no tables)."""
    path = Path(path)
    f = path / "run.json"
    if not path.is_dir():
        _fail(path, "no such run directory")
    if not f.is_file():
        if any(path.glob("*.dump")):  # LIGGGHTS' raw output (the deck's heap.dump), not yet converted
            _fail(f, f"missing (not a heapdip run directory but LIGGGHTS output: 'heapdip-post liggghts "
                     f"{path} OUT' converts it to one)")
        _fail(f, "missing (not a heapdip run directory)")
    try:
        meta = json.loads(f.read_bytes().decode("utf-8"))
    except UnicodeDecodeError:
        _fail(f, "is not UTF-8 text (corrupted?)")
    except json.JSONDecodeError as e:
        _fail(f, f"not valid JSON (truncated or corrupted?): {e.msg} at line {e.lineno}")
    if not isinstance(meta, dict):
        _fail(f, "top level is not a JSON object")
    version = meta.get("contract_version")
    if version not in KNOWN_VERSIONS:
        written = f"{version!r}, not a string" if version is not None and not isinstance(version, str) \
            else repr(version)
        _fail(f, f"unknown contract_version {written} (this heapdip reads "
                 f"{', '.join(map(repr, KNOWN_VERSIONS))})")
    missing = [k for k in RUN_JSON_KEYS if k not in meta]
    if missing:
        _fail(f, f"missing key(s) {', '.join(missing)}")
    if meta["status"] not in STATUSES:
        _fail(f, f"status {meta['status']!r} is not one of {', '.join(STATUSES)}")
    if meta["protocol"] not in PROTOCOLS:
        _fail(f, f"protocol {meta['protocol']!r} is not one of {', '.join(PROTOCOLS)}")
    if meta["units"] != SI_UNITS:
        _fail(f, f"units {meta['units']!r} are not the contract's SI units {SI_UNITS!r}")
    parts = meta["particles"]
    if not isinstance(parts, dict) or parts.get("shape") not in SHAPES:
        _fail(f, f"particles.shape must be one of {', '.join(SHAPES)}")
    mat = meta["material"]
    missing = [k for k in MATERIAL_KEYS if not isinstance(mat, dict) or k not in mat]
    if missing:
        _fail(f, f"material lacks {', '.join(missing)}")
    for key, value in (("g", meta["g"]), ("material.rho2d", mat["rho2d"]), ("material.Y", mat["Y"])):
        if not _positive_number(value):
            _fail(f, f"{key} = {value!r} is not a positive number")
    if not isinstance(meta["counts"], dict):
        _fail(f, "counts is not an object")
    for key, value in meta["counts"].items():
        if not (isinstance(value, int) and not isinstance(value, bool) and value >= 0):
            _fail(f, f"counts.{key} = {value!r} is not a whole number of rows")
    return meta


def _positive_number(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) and v > 0


def _read_table(path: Path, name: str, expected_rows, tables=TABLES) -> Table:
    columns, may_be_empty, _ = tables[name]
    f = path / name
    if not f.is_file():
        _fail(f, "missing")
    raw = f.read_bytes()
    if not raw:
        _fail(f, "empty (truncated?)")
    if not raw.endswith(b"\n"):
        _fail(f, "last line is incomplete (file truncated)")
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError:
        _fail(f, "is not UTF-8 text (corrupted?)")
    try:
        rows = list(csv.reader(text.splitlines()))
    except csv.Error as e:  # a field past the csv module's limit, a NUL byte
        _fail(f, f"is not a CSV table ({e})")
    header = rows[0]
    twice = next((c for k, c in enumerate(header) if c in header[:k]), None)
    if twice is not None:
        _fail(f, f"line 1: column {twice!r} appears twice in the header")
    absent = [c for c in columns if c not in header]
    if absent:
        _fail(f, f"missing column(s) {', '.join(absent)}")
    body = rows[1:]
    if expected_rows is not None and len(body) != expected_rows:
        _fail(f, f"holds {len(body)} rows but run.json counts {expected_rows} (truncated?)")
    width = len(header)
    cols = {c: [] for c in header}
    for lineno, row in enumerate(body, start=2):
        if len(row) != width:
            _fail(f, f"line {lineno} has {len(row)} fields, expected {width} (truncated or malformed)")
        for c, v in zip(header, row):
            cols[c].append(v)
    table = {}
    for c in header:
        values = cols[c]
        if c in INTEGER_COLUMNS:
            try:
                table[c] = np.array([int(v) for v in values], dtype=np.int64)
            except ValueError:
                bad = next(i for i, v in enumerate(values) if not _is_int(v))
                _fail(f, f"line {bad + 2}, column {c}: {values[bad]!r} is not an integer")
            continue
        arr = np.empty(len(values))
        for i, v in enumerate(values):
            if v == "":
                if c not in may_be_empty and c in columns:
                    _fail(f, f"line {i + 2}, column {c}: empty value")
                arr[i] = np.nan
                continue
            try:
                arr[i] = float(v)
            except ValueError:
                _fail(f, f"line {i + 2}, column {c}: {v!r} is not a number")
            if not math.isfinite(arr[i]):
                _fail(f, f"line {i + 2}, column {c}: {v} (NaN or infinite)")
        table[c] = arr
    return table


def _is_int(v: str) -> bool:
    try:
        int(v)
        return True
    except ValueError:
        return False


def read_run(path, snapshots: bool = False) -> Run:
    """Read a run directory and check it against the contract; raise ContractError if not. With
    ``snapshots``, its snapshots too (``Run.snapshots``; ``check_run``)."""
    path = Path(path)
    meta = read_meta(path)
    counts = meta["counts"]
    shape = meta["particles"]["shape"]
    particles = _read_table(path, "particles.csv", counts.get("particles"))
    _check_particles(path / "particles.csv", particles, shape)
    base = _read_table(path, "base_contacts.csv", counts.get("base_contacts"))
    known = set(particles["id"].tolist())
    # -1: a force on a fixed element of a rough base (a base sphere), not on one particle
    unknown = [int(i) for i in base["particle_id"] if int(i) not in known and int(i) != BASE_ELEMENT]
    if unknown:
        _fail(path / "base_contacts.csv", f"particle_id {unknown[0]} is not in particles.csv")
    if np.any(base["fn"] < 0):
        _fail(path / "base_contacts.csv", "negative normal force fn (a base contact cannot pull)")
    shapes = {}
    if shape == "polygon":
        shapes = _shapes_from_table(path / "shapes.csv", _read_table(path, "shapes.csv",
                                                                     counts.get("shape_vertices")))
        _check_shapes(path / "shapes.csv", shapes, particles)
    reach = circumradii(particles, shapes)
    _check_in_range(path / "particles.csv", particles, float(meta["material"]["rho2d"]))
    row = {int(i): k for k, i in enumerate(particles["id"].tolist())}
    # base_contacts.csv is not checked so: its force points are averaged over the window, in
    # which a particle of a heap that has not settled may move farther than its own size
    contacts = None
    if (path / "contacts.csv").exists():
        contacts = _read_table(path, "contacts.csv", counts.get("contacts"))
        _check_contacts(path / "contacts.csv", contacts, known)
        for end in ("i", "j"):
            _check_within_reach(path / "contacts.csv", contacts, end, particles, reach, row)
    run = Run(path=path, meta=meta, particles=particles, base_contacts=base, shapes=shapes,
              contacts=contacts)
    if snapshots:
        run.snapshots = read_snapshots(path, known)
    return run


def check_run(path) -> Run:
    """Everything a command may read of a run directory, checked: ``read_run`` with its snapshots
    (``heapdip-post check``)."""
    return read_run(path, snapshots=True)


def _check_contacts(f: Path, c: Table, known: set):
    """contacts.csv against particles.csv and the contract's ranges: i < j, both particles, fn >= 0,
    a unit normal."""
    for k, (i, j) in enumerate(zip(c["i"].tolist(), c["j"].tolist())):
        if i not in known or j not in known:
            _fail(f, f"line {k + 2}, column {'i' if i not in known else 'j'}: particle "
                     f"{i if i not in known else j} is not in particles.csv")
        if not i < j:
            _fail(f, f"line {k + 2}: i = {i} is not below j = {j}")
    bad = np.flatnonzero(c["fn"] < 0)
    if bad.size:
        _fail(f, f"line {bad[0] + 2}, column fn: {float(c['fn'][bad[0]])!r} is negative (a contact cannot pull)")
    bad = np.flatnonzero(np.abs(np.hypot(c["nx"], c["ny"]) - 1.0) > 1e-6)
    if bad.size:
        _fail(f, f"line {bad[0] + 2}, columns nx, ny: not a unit normal")


def _check_particles(f: Path, p: Table, shape: str):
    if len(np.unique(p["id"])) != len(p["id"]):
        _fail(f, "duplicate particle ids")
    for c in ("area", "mass"):
        bad = np.flatnonzero(~(p[c] > 0))
        if bad.size:
            _fail(f, f"line {bad[0] + 2}: {c} must be positive")
    need = ("radius",) if shape == "disc" else ("a", "b")
    for c in need:
        bad = np.flatnonzero(~(p[c] > 0))
        if bad.size:
            _fail(f, f"line {bad[0] + 2}: {c} must be a positive number for {shape}s")


# how far a force point may lie beyond a particle's circumradius before it is out of reach: the
# engines' rounding of the overlap's geometry, far below any real error (a point a diameter away)
REACH_TOLERANCE = 1e-3


def circumradii(p: Table, shapes: dict) -> np.ndarray:
    """Each particle's circumradius about its centre of mass (m), in the rows of particles.csv:
    the farthest vertex of a polygon (shapes.csv is in the body frame), the radius of a disc."""
    if not shapes:
        return np.asarray(p["radius"], dtype=float)
    return np.array([float(np.max(np.hypot(*shapes[int(i)].T))) for i in p["id"]])


def _check_in_range(f: Path, p: Table, rho2d: float):
    """particles.csv against physics: every centre above the base (y > 0: a particle cannot sit
    under the plane it rests on) and each mass rho2d * area (the run's own material; every engine
    gives a particle its 2D mass, docs/data_contract.md)."""
    bad = np.flatnonzero(~(p["y"] > 0))
    if bad.size:
        _fail(f, f"line {bad[0] + 2}, column y: {float(p['y'][bad[0]])!r} m puts particle {int(p['id'][bad[0]])} "
                 f"under the base (y = 0)")
    expected = rho2d * p["area"]
    bad = np.flatnonzero(np.abs(p["mass"] / expected - 1.0) > 1e-4)
    if bad.size:
        k = bad[0]
        _fail(f, f"line {k + 2}, column mass: {float(p['mass'][k]):.6g} kg/m is not rho2d * area = "
                 f"{float(expected[k]):.6g} kg/m (run.json's material.rho2d {rho2d:g} kg/m^2)")


def _check_within_reach(f: Path, c: Table, end: str, p: Table, reach: np.ndarray, row: dict):
    """Each force point of contacts.csv (the last step's, not averaged) within reach of the
    particle named in column ``end``: no farther from its centre than its circumradius."""
    ids = c[end].tolist()
    ok = [k for k, i in enumerate(ids) if int(i) in row]  # the base's own elements (-1) have no particle
    if not ok:
        return
    k_p = np.array([row[int(ids[k])] for k in ok])
    d = np.hypot(c["x"][ok] - p["x"][k_p], c["y"][ok] - p["y"][k_p])
    bad = np.flatnonzero(d > reach[k_p] * (1.0 + REACH_TOLERANCE) + 1e-12)
    if bad.size:
        k = ok[bad[0]]
        _fail(f, f"line {k + 2}: the force point is {float(d[bad[0]]):.4g} m from particle {int(ids[k])}'s "
                 f"centre, beyond its circumradius {float(reach[k_p[bad[0]]]):.4g} m")


def _shapes_from_table(f: Path, t: Table) -> dict:
    shapes = {}
    order = np.lexsort((t["k"], t["id"]))
    ids, ks, xs, ys = (t[c][order] for c in ("id", "k", "x", "y"))
    starts = np.flatnonzero(np.r_[True, ids[1:] != ids[:-1]])
    for s, e in zip(starts, np.r_[starts[1:], len(ids)]):
        if not np.array_equal(ks[s:e], np.arange(e - s)):
            _fail(f, f"particle {ids[s]}: vertex indices k are not 0..{e - s - 1}")
        shapes[int(ids[s])] = np.stack([xs[s:e], ys[s:e]], axis=1)
    return shapes


def _check_shapes(f: Path, shapes: dict, p: Table):
    extra = sorted(set(shapes) - set(p["id"].tolist()))
    if extra:
        _fail(f, f"vertices of particle {extra[0]}, which is not in particles.csv")
    for pid, area in zip(p["id"], p["area"]):
        v = shapes.get(int(pid))
        if v is None:
            _fail(f, f"no vertices for particle {pid}")
        if len(v) < 3:
            _fail(f, f"particle {pid} has {len(v)} vertices (at least 3)")
        a = polygon_area(v)
        if not math.isclose(a, area, rel_tol=1e-6):
            _fail(f, f"particle {pid}: vertex polygon area {a:.6g} m^2 differs from particles.csv "
                     f"area {area:.6g} m^2 (units or winding?)")


# ----------------------------------------------------------------------------- snapshots

SNAPSHOT_DIR = "snapshots"
SNAPSHOT_TABLES = {
    "snapshots/index.csv": (("snapshot", "time_s", "n_particles"), (), None),
    "snapshots/positions.csv": (("snapshot", "id", "x", "y", "theta", "vx", "vy", "omega", "n_contacts"), (), None),
}
# positions.csv's columns that an engine writes when it can (refsolver 0.5 and later): the base's
# normal force on the particle (N, 0 without a base contact) and the x of its force point (m, NaN
# without one), at the snapshot's step
SNAPSHOT_BASE_COLUMNS = ("base_fn", "base_x")
INTEGER_COLUMNS |= {"snapshot", "n_particles", "n_contacts"}


def write_snapshots(folder, snapshots) -> int:
    """Write ``snapshots``, a list of (time s, table with id, x, y, theta, vx, vy, omega,
    n_contacts, and base_fn, base_x when every snapshot has them), into ``folder`` (the run
    directory's ``snapshots/``): index.csv (snapshot, time_s, n_particles) and positions.csv
    (snapshot, id, x, y, theta, vx, vy, omega, n_contacts[, base_fn, base_x]; m, rad, m/s, rad/s,
    the particle's contacts with others and the base, N, m), snapshots numbered from 1 in time
    order. Returns how many were written."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    columns = SNAPSHOT_TABLES["snapshots/positions.csv"][0]
    if snapshots and all(c in table for _, table in snapshots for c in SNAPSHOT_BASE_COLUMNS):
        columns = columns + SNAPSHOT_BASE_COLUMNS
    index = {"snapshot": [], "time_s": [], "n_particles": []}
    rows = {c: [] for c in columns}
    for k, (t, table) in enumerate(snapshots, start=1):
        n = len(table["id"])
        index["snapshot"].append(k)
        index["time_s"].append(float(t))
        index["n_particles"].append(n)
        rows["snapshot"].append(np.full(n, k, np.int64))
        for c in columns[1:]:
            rows[c].append(np.asarray(table[c]))
    _write_table(folder / "index.csv", SNAPSHOT_TABLES["snapshots/index.csv"][0], index)
    _write_table(folder / "positions.csv", columns,
                 {c: np.concatenate(v) if v else np.empty(0) for c, v in rows.items()})
    return len(index["snapshot"])


def read_snapshots(path, known_ids=None) -> list[tuple[float, Table]]:
    """The snapshots of a run directory (``write_snapshots``), as (time s, table of id, x, y,
    theta, vx, vy, omega, n_contacts, and base_fn, base_x where written) in time order; an empty
    list when it has none. Raises ContractError on a folder that breaks the layout (a missing or
    truncated file, a snapshot whose rows do not match its count, times out of order; with
    ``known_ids``, the set of particles.csv's ids, a particle that is not among them or is twice in
    one snapshot)."""
    path = Path(path)
    if not (path / SNAPSHOT_DIR).is_dir():
        return []
    index = _read_table(path, "snapshots/index.csv", None, SNAPSHOT_TABLES)
    pos = _read_table(path, "snapshots/positions.csv", int(index["n_particles"].sum()), SNAPSHOT_TABLES)
    f = path / "snapshots/index.csv"
    if not np.array_equal(index["snapshot"], np.arange(1, len(index["snapshot"]) + 1)):
        _fail(f, "snapshots are not numbered 1, 2, ... in order")
    if np.any(np.diff(index["time_s"]) <= 0):
        _fail(f, "snapshot times do not increase")
    columns = SNAPSHOT_TABLES["snapshots/positions.csv"][0][1:]
    columns += tuple(c for c in SNAPSHOT_BASE_COLUMNS if c in pos)
    out, start = [], 0
    for k, t, n in zip(index["snapshot"], index["time_s"], index["n_particles"]):
        sl = slice(start, start + int(n))
        if not np.all(pos["snapshot"][sl] == k):
            _fail(path / "snapshots/positions.csv", f"rows of snapshot {k} do not match its count in index.csv")
        if known_ids is not None:
            ids = pos["id"][sl].tolist()
            stranger = next((i for i in ids if i not in known_ids), None)
            if stranger is not None:
                _fail(path / "snapshots/positions.csv", f"line {start + ids.index(stranger) + 2}, column id: "
                      f"particle {stranger} of snapshot {k} is not in particles.csv")
            if len(set(ids)) != len(ids):
                _fail(path / "snapshots/positions.csv", f"snapshot {k} holds a particle twice")
        out.append((float(t), {c: pos[c][sl] for c in columns}))
        start += int(n)
    return out
