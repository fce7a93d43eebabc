"""``heapdip-post stress``: the coarse-grained stress, principal directions and fabric inside each run."""
from __future__ import annotations

from pathlib import Path

from heapcore.contract import read_run
from heapcore.errors import ConfigError
from heapcore.flags import add_subcommand, number
from postprocess.commands.common import PROG, RUNS_HELP, W, _fill_doc


def _stress_outs(runs: list[str], out: str | None) -> list[Path]:
    """Where `stress` writes each run's files: the run directory, --out for one run, or with
    several runs one subfolder of --out each, named after the run's last two path parts (e.g.
    wedge-4x5-seed-1); refuses names that collide and --out that is a file, before any work."""
    if not out:
        return [Path(r) for r in runs]
    if Path(out).exists() and not Path(out).is_dir():
        raise ConfigError(f"{out} is a file, not a directory; --out names a folder")
    if len(runs) == 1:
        return [Path(out)]
    names = ["-".join(Path(r).resolve().parts[-2:]) for r in runs]
    twice = sorted({n for n in names if names.count(n) > 1})
    if twice:
        raise ConfigError(f"runs would share the folder {twice[0]} under {out}; give them apart")
    return [Path(out) / n for n in names]


def add(sub):
    p = add_subcommand(sub, "stress", "the coarse-grained stress, principal directions and contact fabric "
                                      "inside each run: CSV, VTK and stress.png",
                       f"{PROG} stress {W}",
                       f"{PROG} stress runs/author-law/*/seed-* --ensemble runs/inside-author-law",
                       more="The stress field of each run by coarse-graining its contacts (Lucy kernel; "
                            "docs/measurements.md, 'Inside the heap'), with the contact fabric of the "
                            "centre and the flanks.")
    p.add_argument("runs", nargs="+", metavar="RUN", help=RUNS_HELP)
    p.add_argument("--cutoff", type=number, help="the kernel's cutoff in m (default 3 mean particle diameters)")
    p.add_argument("--spacing", type=number, help="the grid's spacing in m (default cutoff / 3)")
    p.add_argument("--out", help="folder for the files (default: each run directory; with several runs, "
                                 "one subfolder each)")
    p.add_argument("--ensemble", metavar="OUT", help="also average the runs of each configuration on the "
                                                    "heap-scaled grid: inside_mean.csv, inside_fabric.csv, "
                                                    "inside.md and inside.png in OUT")
    p.add_argument("--img", help="folder for inside.png (default: the --ensemble folder)")
    p.add_argument("--doc", help="a Markdown file whose inside:NAME markers (NAME = the --ensemble folder's "
                                 "name) get the ensemble's table")
    p.set_defaults(func=run)


def run(args):
    from postprocess.inside import measure_inside, write_inside
    from postprocess.plot import plot_stress
    for name in ("cutoff", "spacing"):
        v = getattr(args, name)
        if v is not None and not v > 0:
            raise ConfigError(f"--{name} {v:g}: must be a positive length in m")
    from postprocess.compare import configuration
    states = {}
    outs = _stress_outs(args.runs, args.out)
    for path, out in zip(args.runs, outs):
        run = read_run(path)
        state = measure_inside(run, args.cutoff, args.spacing)
        files = write_inside(state, out)
        files.append(plot_stress(state, out / "stress.png"))
        if args.ensemble:
            states.setdefault(configuration(run.meta)[0], []).append(state)
        ch = state.checks()
        print(f"{run.path}: cutoff {state.stress.cutoff * 1e3:.1f} mm, grid {len(state.stress.x)} x "
              f"{len(state.stress.y)}; base line carries {ch['base_line_over_weight']:.3f} of the weight; "
              f"wrote " + ", ".join(str(f.relative_to(out)) for f in files) + f" in {out}")
    if args.ensemble:
        from postprocess.inside import MeanInnerState, write_inside_ensemble
        from postprocess.plot import plot_inside_ensemble
        means = {label: MeanInnerState().compute(group) for label, group in states.items()}
        files = write_inside_ensemble(means, Path(args.ensemble))
        img = Path(args.img or args.ensemble)
        img.mkdir(parents=True, exist_ok=True)
        files.append(plot_inside_ensemble(means, img / "inside.png"))
        print((Path(args.ensemble) / "inside.md").read_text())
        if args.doc:
            _fill_doc(Path(args.doc), Path(args.ensemble).name, (Path(args.ensemble) / "inside.md").read_text().strip(),
                      block="inside")
        print("wrote " + ", ".join(map(str, files)))
