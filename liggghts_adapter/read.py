"""Reading LIGGGHTS: the output of ``liggghts_inputs/heap.in`` -> a run directory.

The deck writes, into its output directory: ``heap.dump`` (one ``write_dump ... custom``
snapshot: id type x y z radius mass vx vz and the base force averaged over the window,
f_avg[1] = F_x, f_avg[2] = F_z on the sphere), ``contacts.dump`` (one ``write_dump ... local``
of ``compute pair/gran/local pos id force contactPoint``: the sphere-sphere contacts at the end;
output of decks older than it has none, and converts without contacts.csv), ``run.txt`` (one
line of key=value: the parameters and what happened) and ``log.lammps``. This module reads them
(one reader per file) and writes the data contract.

Conversion of the quasi-2D slab (recorded in run.json under ``liggghts``; ``in_plane``, the one
place it is done, for positions and forces alike): the heap's plane is
LIGGGHTS's x-z, so the contract's y is LIGGGHTS's z; each sphere is the disc of the same radius,
area pi r^2, whose mass rho2D pi r^2 the deck gave the sphere (density 3 rho2D / 4 r): masses,
weights and base forces are those of the 2D model particle by particle, in N, so nothing is
rescaled per unit depth. Release times: k / rate for the k-th sphere of the wedge (the deck
inserts one per insertion period, in id order), the deck's own record (f_trel) for the layers.
With the rough base (type-3 atoms, fixed), the base forces are those on the base spheres, written
with particle_id -1 (``contract.BASE_ELEMENT``); contacts with them are not in contacts.csv.
Contacts (``contacts``): i < j the particle ids, n the unit vector from i's centre to j's in the
plane, the force point LIGGGHTS's contact point, and the force on j (minus the dumped force, which
is on the first atom of the pair) split as fn n - ft t with t = n turned by +90 degrees.
"""
from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np

from heapcore.contract import BASE_ELEMENT, refuse_unwritable, write_run
from heapcore.errors import ConfigError, ContractError

DUMP_COLUMNS = ("id", "type", "x", "y", "z", "radius", "mass", "vx", "vz", "f_avg[1]", "f_avg[2]", "f_trel")
# compute pair/gran/local pos id force contactPoint, in the compute's own column order: the centres of
# the pair's two atoms, their ids and a periodic-image flag, the force on the first atom (N), the contact
# point (r2 x1 + r1 x2) / (r1 + r2)
CONTACT_COLUMNS = ("x1", "y1", "z1", "x2", "y2", "z2", "id1", "id2", "periodic", "fx", "fy", "fz", "cx", "cy", "cz")


def in_plane(x, z):
    """The slab in the contract's plane, for positions and forces alike: the contract's (x, y) is
    LIGGGHTS's (x, z), the slab's depth (LIGGGHTS's y) drops out, and lengths (m) and forces (N)
    stay as they are, since each sphere carries its disc's mass rho2D pi r^2 (nothing per unit
    depth to rescale)."""
    return np.asarray(x, dtype=float), np.asarray(z, dtype=float)


def read_dump(path) -> dict:
    """The one snapshot of a ``write_dump custom`` file: column name -> array."""
    path = Path(path)
    columns, data = _read_snapshot(path, "ATOMS", "atoms")
    missing = [c for c in DUMP_COLUMNS if c not in columns]
    if missing:
        raise ContractError(f"{path}: dump lacks the columns {', '.join(missing)}")
    out = {c: data[:, k] for k, c in enumerate(columns)}
    order = np.argsort(out["id"])
    return {c: v[order] for c, v in out.items()}


def read_contacts(path) -> dict:
    """The one snapshot of the deck's ``write_dump local`` of its pair/gran/local compute:
    CONTACT_COLUMNS name -> array, one entry per sphere-sphere contact."""
    path = Path(path)
    columns, data = _read_snapshot(path, "ENTRIES", "entries")
    if len(columns) != len(CONTACT_COLUMNS):
        raise ContractError(f"{path}: {len(columns)} columns, expected the {len(CONTACT_COLUMNS)} of "
                            f"compute pair/gran/local pos id force contactPoint")
    return {c: data[:, k] for k, c in enumerate(CONTACT_COLUMNS)}


def _read_snapshot(path: Path, item: str, what: str):
    """The header's column names and the rows of a one-snapshot dump (ITEM: NUMBER OF <what>, ITEM:
    <item> ...), checked: as many rows as announced, each as wide as the header, finite numbers."""
    try:
        lines = path.read_text().splitlines()
    except OSError as e:
        raise ContractError(f"{path}: cannot read: {e.strerror}") from None
    try:
        n = int(lines[lines.index(f"ITEM: NUMBER OF {what.upper()}") + 1])
        head = next(i for i, ln in enumerate(lines) if ln.startswith(f"ITEM: {item}"))
    except (ValueError, IndexError, StopIteration):
        kind = "custom" if item == "ATOMS" else "local"
        raise ContractError(f"{path}: not a LIGGGHTS {kind} dump (no NUMBER OF {what.upper()} / {item} "
                            f"header)") from None
    columns = lines[head].split()[2:]
    rows = [ln.split() for ln in lines[head + 1:] if ln.strip()]
    if len(rows) != n:
        raise ContractError(f"{path}: truncated dump: {n} {what} announced, {len(rows)} rows found")
    if any(len(r) != len(columns) for r in rows):
        bad = next(i for i, r in enumerate(rows) if len(r) != len(columns))
        raise ContractError(f"{path}: line {head + 2 + bad}: {len(rows[bad])} values for {len(columns)} columns")
    try:
        data = np.array(rows, dtype=float).reshape(n, len(columns))
    except ValueError:
        raise ContractError(f"{path}: a value that is not a number") from None
    if not np.all(np.isfinite(data)):
        raise ContractError(f"{path}: NaN or inf in the dump")
    return columns, data


def contacts(dump: dict, pairs: dict, path="contacts.dump") -> dict:
    """contacts.csv's table from the pair dump and the atom dump of the same moment. Particle ids are
    the spheres' (type 1) ranks in LIGGGHTS id order, as in particles.csv; a pair with an atom of
    another type (a base sphere) is left out, a pair naming an atom the atom dump lacks refused."""
    tag = dump["id"]  # sorted (read_dump)
    a, b = pairs["id1"], pairs["id2"]
    for ids in (a, b):
        stray = ~np.isin(ids, tag)
        if stray.any():
            raise ContractError(f"{path}: a contact names atom {int(ids[stray][0])}, which heap.dump lacks "
                                f"(not dumped at the same moment?)")
    sphere = tag[dump["type"] == 1]
    keep = np.isin(a, sphere) & np.isin(b, sphere)
    a, b = a[keep], b[keep]
    fx, fy = in_plane(pairs["fx"][keep], pairs["fz"][keep])  # on atom a
    cx, cy = in_plane(pairs["cx"][keep], pairs["cz"][keep])
    i = np.searchsorted(sphere, np.minimum(a, b))
    j = np.searchsorted(sphere, np.maximum(a, b))
    if np.any(i == j) or len(np.unique(i * len(sphere) + j)) != len(i):
        raise ContractError(f"{path}: a pair twice, or an atom with itself")
    on_j = np.where(a < b, -1.0, 1.0)  # the force on j: -F when a is i, F when a is j
    fx, fy = on_j * fx, on_j * fy
    m = dump["type"] == 1
    px, py = in_plane(dump["x"][m], dump["z"][m])
    dx, dy = px[j] - px[i], py[j] - py[i]
    d = np.hypot(dx, dy)
    nx, ny = dx / d, dy / d
    fn = fx * nx + fy * ny
    ft = -(fx * -ny + fy * nx)  # force on j = fn n - ft t, t = (-ny, nx)
    # a pair whose dashpot pulls as it separates (fn < 0, Hertz with damping in a heap not yet
    # at rest) is no pressing contact: contacts.csv holds none (the contract's fn >= 0); how many
    # were left out, and the largest pull, are returned under PULLING for run.json
    pressing = fn >= 0.0
    order = np.lexsort((j[pressing], i[pressing]))
    table = {"i": i, "j": j, "x": cx, "y": cy, "nx": nx, "ny": ny, "fn": fn, "ft": ft}
    out = {k: v[pressing][order] for k, v in table.items()}
    out[PULLING] = (int((~pressing).sum()), float(-fn[~pressing].min()) if (~pressing).any() else 0.0)
    return out


PULLING = "pulling_left_out"  # contacts()'s entry: (pairs left out for fn < 0, the largest pull in N)


def _layer_rule(s: dict) -> str:
    """The layered rule a run used: heapcore's W_0, given by the adapter (run.txt's W0 > 0), or
    the deck's own (its runs before the adapter gave one, and the bare deck's)."""
    if s.get("W0", 0) > 0:
        return ("W_k = W_0 - 2 k h / tan(layer_angle), h = 0.85 d_mean, floor(W_k / 1.15 d_max) spheres each, "
                "W_0 the narrowest that holds all (heapcore.protocols.layer_widths)")
    return "W_k = W_0 - 2 k h / tan(layer_angle), h = 0.85 d_mean"


def read_summary(path) -> dict:
    """run.txt: key=value pairs on one line; numbers where they parse."""
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as e:
        raise ContractError(f"{path}: cannot read: {e.strerror}") from None
    out = {}
    for key, value in re.findall(r"(\S+)=(\S*)", text):
        try:
            out[key] = float(value) if key not in ("settled", "protocol", "base") else value
        except ValueError:
            out[key] = value
    for key in ("protocol", "N_requested", "atoms", "rate", "dt", "t_release_end", "t_settle", "t_end", "steps"):
        if key not in out:
            raise ContractError(f"{path}: no {key}= (the deck did not finish?)")
    return out


def engine_version(log_path) -> str:
    try:
        first = Path(log_path).read_text(errors="replace").splitlines()[0]
    except (OSError, IndexError):
        return "unknown"
    m = re.search(r"LIGGGHTS[^)]*?(\d+\.\d+\.\d+)", first)
    return m.group(1) if m else first.strip()


def convert(raw, out, overwrite: bool = False) -> Path:
    """Write the run directory ``out`` from the deck's output directory ``raw``."""
    raw = Path(raw)
    if not raw.is_dir():
        raise ConfigError(f"{raw}: no such directory (the output of liggghts_inputs/heap.in, -var out)")
    refuse_unwritable(out, overwrite)  # before the reading
    s = read_summary(raw / "run.txt")
    dump = read_dump(raw / "heap.dump")
    mobile = dump["type"] == 1
    d = {c: v[mobile] for c, v in dump.items()}
    n = len(d["id"])
    r = d["radius"]
    ids = np.arange(n)
    t_release = d["f_trel"] if s["protocol"] == "layered" else ids / s["rate"]
    x, y = in_plane(d["x"], d["z"])
    particles = {"id": ids, "x": x, "y": y, "theta": np.zeros(n), "area": math.pi * r ** 2,
                 "mass": d["mass"], "a": np.full(n, np.nan), "b": np.full(n, np.nan), "radius": r,
                 "t_release": t_release}
    if s.get("base", "flat") == "rough":  # the heap's force on each base sphere: -(force on the heap)
        b = {c: v[dump["type"] == 3] for c, v in dump.items()}
        bx, _ = in_plane(b["x"], b["z"])
        ft, fn = in_plane(-b["f_avg[1]"], -b["f_avg[2]"])
        on = fn > 0.0
        base = {"particle_id": np.full(int(on.sum()), BASE_ELEMENT), "x": bx[on], "fn": fn[on], "ft": ft[on]}
    else:
        ft, fn = in_plane(d["f_avg[1]"], d["f_avg[2]"])
        on = fn > 0.0
        base = {"particle_id": ids[on], "x": x[on], "fn": fn[on], "ft": ft[on]}
    pairs = None
    if (raw / "contacts.dump").exists():  # the output of the deck before it dumped contacts: no contacts.csv
        pairs = contacts(dump, read_contacts(raw / "contacts.dump"), raw / "contacts.dump")
        pulling = pairs.pop(PULLING)
    requested = int(s["N_requested"])
    status, reason = "complete", ""
    if n != requested:
        status, reason = "failed", (f"LIGGGHTS inserted {n} of {requested} spheres (the inlet could not place "
                                    f"the rest: lower the rate or raise v0)")
    e = s.get("e", math.nan)
    meta = {
        "engine": "liggghts", "engine_version": engine_version(raw / "log.lammps"), "protocol": s["protocol"],
        "particles": {"shape": "disc", "spec": f"d {s['dmin'] * 1e3:g}-{s['dmax'] * 1e3:g} mm, 5 sizes",
                      "polydisperse": s["dmax"] > s["dmin"], "seed": int(s["seed"]), "n_requested": requested},
        "material": {"rho2d": s["rho2d"], "Y": s["Y"], "mu": s["mu"], "gamma_n": 0.5,
                     "restitution": e, "mu_side_walls": s["mu_side"], "mu_rolling": s["mu_roll"],
                     "contact_model": "hertz, tangential history, rolling friction epsd2",
                     "note": "Y is Young's modulus in Pa (3D Hertz); restitution matched to the "
                             "paper's gamma_n = 0.5"},
        "g": 9.81, "dt": s["dt"],
        "release": ({"protocol": "wedge", "drop_height_m": s["drop"], "release_speed_m_s": s["v0"],
                     "release_rate_per_s": s["rate"], "source_x_m": 0.0, "ballistic_shortcut": False}
                    if s["protocol"] == "wedge" else
                    {"protocol": "layered", "layers": _layer_rule(s),
                     "layer_angle_deg": s.get("layer_angle"), "layer_settle_time_s": s.get("layer_time"),
                     **({"W_0_m": s["W0"]} if s.get("W0", 0) > 0 else {})}),
        "settle": {"reached": s["settled"] == "yes", "time_after_last_release_s": s["t_settle"] - s["t_release_end"],
                   "max_speed_m_s": s.get("vmax"), "mean_ke_J": s.get("ke_mean"),
                   "note": "translational kinetic energy only (spin out of the plane never dies out in a slab)"},
        "averaging_window": {"t_start_s": s["t_end"] - s["average"], "t_end_s": s["t_end"],
                             "samples": int(round(s["average"] / s["dt"]))},
        "counts": {}, "steps": int(s["steps"]), "simulated_time_s": s["t_end"],
        "liggghts": {"deck": "liggghts_inputs/heap.in", "slab_gap_m": s["gap"],
                     "mpi_ranks": int(s.get("nprocs", 1)),
                     "base": ("rough: a row of fixed spheres of the smallest diameter; base_contacts are "
                              "the forces on them (particle_id -1)") if s.get("base") == "rough" else
                             "flat: a plane (fix wall/gran), base_contacts the force on each sphere",
                     "axes": "LIGGGHTS x-z plane; contract y = LIGGGHTS z",
                     "mass_per_particle": "rho2D pi r^2 (sphere density 3 rho2D / 4 r)",
                     "contacts": ("the sphere-sphere contacts at the end (compute pair/gran/local, not averaged): "
                                  "force point LIGGGHTS's contact point, n from i's centre to j's in the x-z plane, "
                                  "force on j = fn n - ft t (t = n turned by +90 degrees); contacts with base "
                                  f"spheres left out, and {pulling[0]} pairs whose dashpot pulled (fn < 0, at most "
                                  f"{pulling[1]:.3g} N)") if pairs is not None else
                                 "none (the raw output has no contacts.dump)",
                     "t_release": "k / rate for the k-th sphere (wedge: one per insertion) or the time of the "
                                  "sphere's layer (layered)", "raw_output": str(raw)},
        "wall_time_s": wall_time(raw / "log.lammps"), "status": status, "status_reason": reason,
    }
    return write_run(out, meta, particles, base, contacts=pairs, overwrite=overwrite)


def wall_time(log_path) -> float:
    """Sum of the 'Loop time of T' lines of the log, s (NaN without a log)."""
    try:
        text = Path(log_path).read_text(errors="replace")
    except OSError:
        return float("nan")
    return float(sum(float(t) for t in re.findall(r"Loop time of ([0-9.eE+-]+)", text)))
