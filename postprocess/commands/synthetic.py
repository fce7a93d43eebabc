"""``heapdip-post synthetic``: a synthetic run with known answers."""
from __future__ import annotations

import sys
from pathlib import Path

from heapcore.errors import USER_ERRORS, ConfigError
from heapcore.flags import add_subcommand, number, whole
from postprocess.commands.common import PROG


def add(sub):
    p = add_subcommand(sub, "synthetic", "write a synthetic run with known answers",
                       f"{PROG} synthetic runs/demo/synthetic --dip 0.25 --angle 30 --base-particles 300",
                       f"{PROG} synthetic runs/gauss --dip-shape gaussian --dip-width 0.1 --dip-offset 0.1",
                       more="A run directory with a prescribed dip, flank angle and mass balance, to check "
                            "the measurements against.")
    p.add_argument("out", help="the run directory to write")
    p.add_argument("--dip-depth", "--dip", dest="dip", type=number, default=0.25, metavar="DEPTH",
                   help="prescribed dip depth, 1 - p(0)/max: 0 is no dip (default 0.25; --dip, its old name, "
                        "still works)")
    p.add_argument("--angle", type=number, default=30.0, help="flank angle, degrees (default 30)")
    p.add_argument("--base-particles", type=whole, default=300, help="lattice sites along the base (default 300)")
    p.add_argument("--spec", default="4x5", help="particle spec in mm (default 4x5)")
    p.add_argument("--shape", choices=("polygon", "disc"), default="polygon",
                   help="the particles: the polygons of --spec (refsolver's) or discs of their areas (default polygon)")
    p.add_argument("--mass-balance", type=number, default=1.0, help="base forces over weight (default 1)")
    p.add_argument("--dip-shape", choices=("quartic", "gaussian"), default="quartic",
                   help="the dip's shape: the quartic fit's own (default) or a gaussian of --dip-width")
    p.add_argument("--dip-width", type=number, default=0.2, help="the gaussian dip's width in R (default 0.2)")
    p.add_argument("--dip-offset", type=number, default=0.0,
                   help="where the dip sits, in R from the heap's centre (default 0; recorded as the source's axis)")
    p.add_argument("--seed", type=whole, default=1, help="random seed of the particle generator (default 1)")
    p.add_argument("--overwrite", action="store_true", help="replace an existing run directory")
    p.set_defaults(func=run)


def run(args):
    from postprocess.synthetic import synthetic_heap
    from heapcore.record import kept_note
    note = args.overwrite and Path(args.out).is_dir() and kept_note(Path(args.out), PROG)
    try:
        path = synthetic_heap(args.out, dip=args.dip, angle_deg=args.angle,
                              base_particles=args.base_particles, spec=args.spec, shape=args.shape,
                              mass_balance=args.mass_balance, seed=args.seed, overwrite=args.overwrite,
                              dip_shape=args.dip_shape, dip_width=args.dip_width, dip_offset=args.dip_offset)
    except ValueError as e:
        if isinstance(e, USER_ERRORS):
            raise
        raise ConfigError(str(e)) from None
    if note:
        print(note, file=sys.stderr)
    print(f"wrote synthetic run {path}")
