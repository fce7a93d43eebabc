"""The run configuration as command-line flags, one per field of ``RunConfig`` (or of an
engine's subclass of it): refsolver's ``run`` and YADE's ``heap.py`` take the same flags.

Every heapdip command parses with ``Parser``: numbers strictly (``whole``, ``number``: ASCII
digits, no spaces or underscores), and a command line it cannot take is one ConfigError line,
not argparse's usage dump (``--help`` shows the usage).
"""
from __future__ import annotations

import argparse
import re
from dataclasses import fields

from heapcore.config import PARTS, RunConfig, part_of
from heapcore.errors import ConfigError

_WHOLE = re.compile(r"[+-]?[0-9]+", re.ASCII)
_NUMBER = re.compile(r"[+-]?([0-9]+\.?[0-9]*|\.[0-9]+)([eE][+-]?[0-9]+)?|[+-]?(inf|infinity|nan)", re.ASCII | re.I)


class HelpFormatter(argparse.HelpFormatter):
    """argparse's help layout, except that a line of a description or an epilog that starts
    with two spaces (an example command) is kept as typed; the other lines are wrapped as
    paragraphs (a blank line between them)."""

    def _fill_text(self, text, width, indent):
        out, para = [], []

        def flush():
            if para:
                out.append(super(HelpFormatter, self)._fill_text(" ".join(para), width, indent))
                para.clear()
        for line in text.splitlines():
            if line.startswith("  "):
                flush()
                out.append(indent + line)
            elif not line.strip():
                flush()
                out.append("")
            else:
                para.append(line.strip())
        flush()
        return "\n".join(out)


class Parser(argparse.ArgumentParser):
    """An ArgumentParser whose errors raise ConfigError (one line, exit 2 in every command's
    main), so that a mistyped flag does not print the whole usage; its help keeps the example
    commands of an epilog line by line (``HelpFormatter``, also its subcommands')."""

    def __init__(self, *args, formatter_class=HelpFormatter, **kwargs):
        super().__init__(*args, formatter_class=formatter_class, **kwargs)

    def error(self, message):
        raise ConfigError(message)


def examples(*commands: str) -> str:
    """An epilog of example commands, one a line (kept as typed by ``HelpFormatter``)."""
    return ("example:" if len(commands) == 1 else "examples:") + "\n" + "\n".join(f"  {c}" for c in commands)


def add_subcommand(sub, name: str, purpose: str, *example: str, more: str = ""):
    """A subcommand on an argparse subparsers action: ``purpose`` (one line) in the command's
    list and atop the subcommand's help, ``more`` below it, and its example commands (at least
    one, real) as the epilog."""
    if not example:
        raise ValueError(f"subcommand {name}: give it an example command")
    first = purpose if "." in purpose.split()[0] else purpose[:1].upper() + purpose[1:]  # not "Profile.png"
    description = first + "." + (f"\n\n{more}" if more else "")
    return sub.add_parser(name, help=purpose, description=description, epilog=examples(*example))


def whole(text: str) -> int:
    """An integer as typed: ASCII digits with an optional sign (not 1e2, 1_0 or full-width digits)."""
    if not _WHOLE.fullmatch(text):
        raise argparse.ArgumentTypeError(f"{text!r} is not a whole number (ASCII digits)")
    return int(text)


def number(text: str) -> float:
    """A real number as typed: decimal or exponent notation in ASCII (inf and nan reach the checks)."""
    if not _NUMBER.fullmatch(text):
        raise argparse.ArgumentTypeError(f"{text!r} is not a number (ASCII digits, no spaces)")
    return float(text)

HELP = {
    "protocol": "wedge or layered", "particles": "full ellipse axes in mm: 4x5, 4x4-5.5, 2-5.5x2-5.5",
    "n": "number of particles", "seed": "random seed of the particle generator",
    "rho2d": "2D density, kg/m^2", "Y": "2D modulus, N/m", "mu": "friction coefficient",
    "mu_base": "the base's friction coefficient (default: mu, as in the paper)",
    "snapshot_every": "s of simulated time between snapshots of the growing heap (snapshots/ of the run "
                      "directory; 0: none)",
    "gamma_n": "normal damping constant", "g": "gravity, m/s^2",
    "rocking_damping": "not the paper's law: the normal dashpot also spread along the chord, so that it "
                       "damps a rocking about the contact, times this (0: the paper's; docs/refsolver.md)",
    "dt": "time step, s (default: dt_fraction of the paper's rule)",
    "integrator": "gear (the paper's 5th-order Gear predictor-corrector, two force evaluations a step) "
                  "or leapfrog (YADE's and LIGGGHTS' velocity Verlet, one)",
    "dt_fraction": "time step as a fraction of the paper's rule 0.1 pi sqrt(m_min / Y) (default: the "
                   "integrator's limit, 0.5 for gear, 1 for leapfrog; docs/refsolver.md)",
    "force_dt": "accept a time step above the engine's stability limit",
    "law": "the reading of the contact law: paper1998 (Appendix A as printed) or hgm2014 (the author's later "
           "code, HGM_DEM_2D); the switches below override it one by one (docs/model.md)",
    "force_point": "chord (paper1998) or centroid (hgm2014); default: the reading's",
    "tangential_damping": "prefactor of the tangential damping sqrt(m_t Y_t) v_t: 1 (paper1998), 0.25 (hgm2014); "
                          "default: the reading's",
    "tangential_cut": "sum (paper1998: spring plus damping cut at mu F_n, the spring set to the cut) or spring "
                      "(hgm2014: the spring cut on its own first and kept, then the sum cut); default: the reading's",
    "length_factor": "l = factor x l1 l2 / (l1 + l2) in F_n = Y A / l: 1 (paper1998), 4 (hgm2014); "
                     "default: the reading's",
    "approach_cap": "the normal damping force on approach at most this times F_el: 0 = no cap (paper1998), 4 (hgm2014); "
                    "default: the reading's",
    "floor_thickness": "m: 0 = the base is a half-plane (paper1998); > 0 a slab of this thickness whose centroid "
                       "gives l2, 0.006 (hgm2014); default: the reading's",
    "drop_height": "release height above the base, m",
    "release_speed": "initial downward speed, m/s", "release_rate": "wedge: particles per second",
    "source_x": "x of the source, m",
    "source_gap": "wedge, not the paper's: raise the source with the heap, this far above its top, m "
                  "(0: fixed at drop_height)", "ballistic": "create falling particles low (free-fall state)",
    "layer_angle_deg": "layered: angle of the stack of layer widths, degrees",
    "layer_gap": "layered: release height above the surface, mean diameters",
    "layer_settle_time": "layered: settling time per layer, s",
    "settle_speed": "settled when the largest speed is below this, m/s",
    "settle_ke": "... and the mean kinetic energy per particle below this, J",
    "settle_max_time": "give up settling after this, s", "average_time": "force-averaging window, s",
    "skin": "neighbour skin, mean diameters",
    "max_overlap": "blow-up: overlap deeper than this fraction of the smaller particle's area",
    "domain_half_width": "blow-up: a particle farther than this from x = 0, m",
    "max_energy_gain": "blow-up: energy above (1 + this) times what the particles brought in",
    "threads": "numba threads (0 = the cores that the tasks running now leave idle)",
    "out": "output run directory", "overwrite": "replace an existing run directory",
}


def _bool(text: str) -> bool:
    if text.lower() in ("1", "true", "yes", "on"):
        return True
    if text.lower() in ("0", "false", "no", "off"):
        return False
    raise argparse.ArgumentTypeError(f"{text!r} is not a boolean")


def add_config_flags(p: argparse.ArgumentParser, config_class=RunConfig, help_text=HELP):
    """One flag per field of the config dataclass, plus --config for a TOML file."""
    p.add_argument("--config", help="TOML file with any of the keys below, in the tables of their parts "
                                    "([material] mu = 0.3) or at its top level")
    groups = {part: p.add_argument_group(f"[{part}]", doc) for part, (doc, _) in PARTS.items()}
    for f in sorted(fields(config_class), key=lambda f: list(groups).index(part_of(f.name))
                    if part_of(f.name) in groups else len(groups)):
        part = part_of(f.name)
        if part not in groups:
            groups[part] = p.add_argument_group(f"[{part}]", "this engine's own parameters")
        group = groups[part]
        flag = "--" + f.name.replace("_", "-")
        type_name = f.type if isinstance(f.type, str) else getattr(f.type, "__name__", str(f.type))
        type_name = type_name.split("|")[0].strip()  # "float | None" -> "float"
        kind = {"int": whole, "float": number, "str": str}.get(type_name, number)
        text = help_text.get(f.name) or f.name.replace("_", " ")
        if type_name == "bool":
            group.add_argument(flag, nargs="?", const=True, type=_bool, default=None,
                               help=text if "default" in text else f"{text} (default {'yes' if f.default else 'no'})")
        else:
            # a help text that names its default itself ("default: mu") is not given a second one,
            # nor one that is none ("": a value the command asks for, as --out)
            group.add_argument(flag, type=kind, default=None,
                               help=text if "default" in text or f.default in (None, "") else f"{text} (default {f.default})")


def config_from_args(args, config_class=RunConfig, base=None):
    """Defaults (or ``base``), then the TOML file of --config, then the flags given."""
    cfg = base if base is not None else config_class()
    if args.config:
        cfg = config_class.from_toml(args.config, base=cfg)
    for f in fields(config_class):
        v = getattr(args, f.name)
        if v is not None:
            setattr(cfg, f.name, v)
    return cfg
