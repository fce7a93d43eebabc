"""Command line: ``python -m postprocess`` or ``heapdip-post``.

    profile RUN           base pressure profile, dip, angle of repose, mass balance
    plot RUN...           profile.png, heap.png, force_chains.png (and stress.png) of each run
    vtk RUN               the run as VTK files for ParaView and OVITO
    stress RUN...         the coarse-grained stress field, principal directions and fabric inside
    compare RUN...        one table and one plot across runs, beside the paper's values
    contrast STUDY...     the same heap kinds built by two or more engines, side by side
    liggghts RAW OUT      the LIGGGHTS deck's output -> a run directory
    check RUN...          check run directories against the data contract
    synthetic OUT         write a synthetic run with a prescribed dip, flank angle and balance

Errors in the input (a broken run directory, a run that cannot be measured) end in one line on
stderr and exit status 1; a wrong command line in exit status 2.
"""
from __future__ import annotations

import argparse
import sys
import subprocess
from pathlib import Path

from heapcore.atomic import replacing, write_text
from heapcore.provenance import add_version_flag, add_version_to_subcommands
from postprocess import __version__
from heapcore.contract import Run, check_run, read_meta, read_run
from heapcore.errors import USER_ERRORS, AnalysisError, ConfigError
from heapcore.flags import Parser, add_subcommand, examples, number, whole
from postprocess.defaults import FLANK_WINDOW, MIN_PER_BIN

PROG = "heapdip-post"


def _measure_args(p: argparse.ArgumentParser):
    p.add_argument("--min-per-bin", type=whole, default=None, metavar="N",
                   help=f"base particles per bin and half (default {MIN_PER_BIN}, docs/model.md, or fewer for a "
                        f"heap too small for {MIN_PER_BIN}: the largest that gives the fit three bins)")
    p.add_argument("--flank-window", type=number, nargs=2, default=FLANK_WINDOW, metavar=("LO", "HI"),
                   help=f"heights, as fractions of h, between which the flanks are fitted (default {FLANK_WINDOW[0]:g} {FLANK_WINDOW[1]:g})")


def _min_per_bin(args) -> int:
    """The --min-per-bin asked, or the paper's 12 when none was given."""
    return MIN_PER_BIN if args.min_per_bin is None else args.min_per_bin


def _check_measure_args(args):
    """--min-per-bin and --flank-window, refused in one line (exit 2) before any run is read."""
    if getattr(args, "min_per_bin", None) is not None and args.min_per_bin < 1:
        raise ConfigError(f"--min-per-bin {args.min_per_bin}: must be a positive number of particles")
    window = getattr(args, "flank_window", None)
    if window is not None and not 0 <= window[0] < window[1] <= 1:
        raise ConfigError(f"--flank-window {window[0]:g} {window[1]:g}: must be LO < HI within [0, 1] (fractions of h)")


def _refuse_out_file(out):
    """--out that names a file, refused in one line before any work."""
    if out and Path(out).exists() and not Path(out).is_dir():
        raise ConfigError(f"{out} is a file, not a directory; --out names a folder")


def _measure(path, args):
    from postprocess.summary import measure
    run = read_run(path)
    if run.status != "complete":
        print(f"{PROG}: note: {path} has status {run.status!r}: {run.meta['status_reason']}", file=sys.stderr)
    return measure(run, _min_per_bin(args), tuple(args.flank_window),
                   fewer_if_needed=args.min_per_bin is None)


def cmd_profile(args):
    from postprocess.summary import format_summary, write_results
    m = _measure(args.run, args)
    prof, summ = write_results(m)
    print(format_summary(m, verbose=args.verbose))
    print(f"\nwrote {prof} and {summ}")


def cmd_plot(args):
    from postprocess.plot import plot_force_chains, plot_heap, plot_profile
    for path in args.runs:
        run = read_run(path)
        out = Path(args.out) if args.out else run.path
        out.mkdir(parents=True, exist_ok=True)
        stem = "" if not args.out else f"{run.path.name}-"
        # a figure with nothing to show is not written: no force chains without contacts.csv
        chains = [c for c in [plot_force_chains(run, out / f"{stem}force_chains.png")] if c is not None]
        try:
            m = _measure(path, args)
        except AnalysisError:  # still draw the particles: the picture shows what went wrong
            print("wrote " + ", ".join(map(str, [plot_heap(run, out / f'{stem}heap.png'), *chains])))
            raise
        figures = [plot_profile(m, out / f"{stem}profile.png"), plot_heap(run, out / f"{stem}heap.png", m), *chains]
        if run.contacts is not None:  # the stress field needs the particle contacts
            from postprocess.inside import measure_inside
            from postprocess.plot import plot_stress
            figures.append(plot_stress(measure_inside(run), out / f"{stem}stress.png"))
        print("wrote " + ", ".join(map(str, figures)))


def cmd_vtk(args):
    from postprocess.vtk_export import write_vtk
    run = read_run(args.run)
    out = Path(args.out) if args.out else run.path / "vtk"
    if out.exists() and not out.is_dir():
        raise ConfigError(f"{out} is a file, not a directory; --out names the folder for the VTK files")
    files = write_vtk(run, out)
    print(f"wrote {len(files)} files to {out}: " + ", ".join(f.name for f in files)
          + " (ParaView: File > Open; docs/paraview.md)")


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


def cmd_stress(args):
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


def cmd_compare(args):
    from postprocess.compare import compare, format_table
    from postprocess.plot import plot_compare
    ms = []
    for path in args.runs:
        run = read_run(path)
        if run.status != "complete" and not args.include_incomplete:
            print(f"{PROG}: leaving out {path}: status {run.status!r} ({run.meta['status_reason']}); "
                  f"--include-incomplete keeps it", file=sys.stderr)
            continue
        m = _measure(path, args)
        if m.not_a_heap:
            print(f"{PROG}: leaving out {path}: not a heap ({m.not_a_heap})", file=sys.stderr)
            continue
        ms.append(m)
    if not ms:
        raise AnalysisError("no complete heap to compare")
    table, groups = compare(ms)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    md = format_table(table)
    with replacing(out / "compare.csv") as tmp:
        table.to_csv(tmp, index=False)
    write_text(out / "compare.md", md + "\n")
    png = plot_compare(groups, out / "compare.png")
    print(md)
    print(f"\nwrote {out / 'compare.csv'}, {out / 'compare.md'} and {png}")


def cmd_study(args):
    import shlex
    from postprocess.compare import format_table
    from postprocess.plot import plot_ensemble, plot_heap
    from postprocess.centre_shape import format_centre_table
    from postprocess.dip_bound import format_dip_bound_table
    from postprocess.heap_shape import format_triangle_table
    from postprocess.study import Study, format_fold_axes_table, has_study, read_study
    out, img = Path(args.out), Path(args.img or args.out)
    if args.from_data:
        img.mkdir(parents=True, exist_ok=True)
        ensemble = read_study(out)["ensemble"]
        print(f"redrew {plot_ensemble(ensemble, img / 'profiles.png')}")
        return
    if args.doc:  # its markers before any work, not after 13 files are written
        _fill_doc(Path(args.doc), out.name, None)
    runs = [_read_if_complete(p) for p in _run_dirs(args.runs)]
    earlier = read_study(out) if has_study(out) and not args.fresh else None
    study = Study(_min_per_bin(args), args.flank_window).compute(runs, earlier)
    for path, status, why in study.left_out:
        print(f"{PROG}: leaving out {path}: status {status!r} ({why})", file=sys.stderr)
    if study.per_run.empty:
        raise AnalysisError(f"no complete run among {len(runs)}")
    if study.carried:
        print(f"{PROG}: carrying {len(study.carried)} heaps measured before from {out} "
              "(their run directories are not here)", file=sys.stderr)
    img.mkdir(parents=True, exist_ok=True)
    study.write(out, command="heapdip-post " + " ".join(shlex.quote(a) for a in sys.argv[1:]))
    plot_ensemble(study.ensemble, img / "profiles.png")
    for g in study.groups:  # one heap per configuration, its lowest seed, shaded by release time
        lowest = g["runs"].loc[g["runs"]["seed"].idxmin(), "run"]
        m = next((m for m in g["measurements"] if str(m.run.path) == lowest), None)
        if m is not None:  # a carried heap keeps the figure drawn when it was measured
            plot_heap(m.run, img / f"heap-{_slug(g['label'])}.png", m, label=g["label"])
    for name in _growth_figures(study, out, img):
        print(f"wrote {name}")
    print(format_table(study.table))
    if args.doc:
        doc = Path(args.doc)
        _fill_doc(doc, out.name, format_table(study.table) + "\n\n" + _left_out_text(study))
        _fill_doc(doc, out.name, format_triangle_table(study.triangle), block="triangle", required=False)
        _fill_doc(doc, out.name, format_centre_table(study.centre), block="centre", required=False)
        _fill_doc(doc, out.name, format_dip_bound_table(study.dip_bound), block="dip", required=False)
        _fill_doc(doc, out.name, format_fold_axes_table(study.axes), block="axes", required=False)
    print(f"\nwrote {out}/runs.csv, profiles.csv, ensemble.csv, table.md, triangle.csv, centre.csv, dip_bound.csv, "
          f"fold_axes.csv; "
          f"figures in {img}")


def cmd_contrast(args):
    import pandas as pd
    from postprocess.engine_contrast import EngineContrast, format_contrast_table
    from postprocess.plot import plot_engine_contrast
    from postprocess.study import has_study, read_study
    if args.doc:  # its markers before any work
        _fill_doc(Path(args.doc), Path(args.out).name, None, block="contrast")
    missing = [d for d in args.studies if not has_study(d)]
    if missing:
        raise ConfigError(f"{missing[0]}: no study here (runs.csv; written by heapdip-post study --out)")
    studies = [read_study(d) for d in args.studies]
    per_run = pd.concat([s["runs"] for s in studies], ignore_index=True)
    contrast = EngineContrast(args.reference).compute(per_run, pd.concat([s["profiles"] for s in studies]))
    args.reference = contrast.reference
    if not contrast.kinds:
        raise AnalysisError(f"no heap kind (protocol, particles, count) built by {args.reference} and another "
                            f"engine among {len(per_run)} heaps")
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    with replacing(out / "contrast.csv") as tmp:
        contrast.table.to_csv(tmp, index=False)
    text = format_contrast_table(contrast)
    write_text(out / "contrast.md", text + "\n")
    ensemble = pd.concat([s["ensemble"] for s in studies], ignore_index=True)
    img = Path(args.img or args.out)
    img.mkdir(parents=True, exist_ok=True)
    png = plot_engine_contrast(contrast, ensemble, img / "contrast.png",
                               title=f"the same heaps in {', '.join(dict.fromkeys(contrast.table['engine']))}")
    print(text)
    if args.doc:
        _fill_doc(Path(args.doc), out.name, text, block="contrast")
    print(f"\nwrote {out / 'contrast.csv'}, {out / 'contrast.md'} and {png}")


PHASE_AXES = {"drop_height_m": "drop height [m]", "release_rate_per_s": "release rate [1/s]",
              "gamma_n": "gamma_n", "mu": "mu (particles)", "mu_base": "mu of the base", "Y_N_m": "Y [N/m]",
              "rocking_damping": "rocking damping"}


def _growth_figures(study, out: Path, img: Path) -> list[Path]:
    """growth.csv and growth.png for the runs with snapshots; phase.png when the runs vary
    parameters one at a time (issue 21)."""
    import pandas as pd
    from postprocess.growth import GrowthHistory
    from postprocess.plot import plot_growth, plot_phase
    written, rows = [], []
    label_of = dict(zip(study.per_run["run"], study.per_run["configuration"]))
    for m in study.measurements:
        g = GrowthHistory(study.flank_window, min_per_bin=study.min_per_bin).compute(m.run)
        if g.available:
            rows.append(pd.DataFrame({"configuration": label_of.get(str(m.run.path)), "run": str(m.run.path),
                                      "seed": m.run.meta["particles"].get("seed"),
                                      "release_end_s": g.release_end_s, **g.table}))
    if rows and (out / "growth.csv").is_file() and study.carried:  # the carried heaps keep their histories
        from postprocess.study import renamed
        before = pd.read_csv(out / "growth.csv")
        before.columns = renamed(list(before.columns))
        rows.insert(0, before[before["run"].isin(set(study.carried))])
    if rows:
        growth = pd.concat(rows, ignore_index=True)
        with replacing(out / "growth.csv") as tmp:
            growth.to_csv(tmp, index=False)
        written += [out / "growth.csv", plot_growth(growth, img / "growth.png")]
    try:
        written.append(plot_phase(study.per_run, img / "phase.png", PHASE_AXES))
    except ValueError:
        pass  # no parameter varies alone: no phase figure
    return written


def _read_if_complete(path) -> Run:
    """A complete run, read and checked whole; any other only by its run.json (one being built
    may not have all its files yet), to be named as left out."""
    meta = read_meta(path)
    if meta["status"] != "complete":
        return Run(path=Path(path), meta=meta, particles={}, base_contacts={})
    return read_run(path)


def _left_out_text(study) -> str:
    n = len(study.measurements) + len(study.carried)
    text = f"{n} complete runs"
    if study.carried:
        text += f" ({len(study.carried)} of them carried from the committed study: measured on an earlier machine)"
    if not study.left_out:
        return text + "; none left out."
    return text + "; left out (not complete): " + ", ".join(f"`{p}` ({st})" for p, st, _ in study.left_out) + "."


def _fill_doc(doc: Path, name: str, text: str, block: str = "study", required: bool = True):
    """Put text between the markers <!-- BLOCK:NAME:start --> and <!-- BLOCK:NAME:end --> of doc
    (a doc without them is an error, unless not ``required``). text None: only check that they are there."""
    start, end = f"<!-- {block}:{name}:start -->", f"<!-- {block}:{name}:end -->"
    try:
        body = doc.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as e:
        raise ConfigError(f"{doc}: cannot read it as text ({type(e).__name__})") from None
    if not required and start not in body:
        return
    if start not in body or end not in body:
        raise ConfigError(f"{doc}: no markers {start} ... {end} to fill")
    if text is None:
        return
    head, rest = body.split(start, 1)
    _, tail = rest.split(end, 1)
    write_text(doc, head + start + "\n" + text + "\n" + end + tail)


def _slug(label: str) -> str:
    return "".join(c if c.isalnum() or c in "-." else "-" for c in label).strip("-")


def _run_dirs(paths):
    """Run directories given, or found (run.json) below the directories given, sorted."""
    found = []
    for p in map(Path, paths):
        if (p / "run.json").is_file():
            found.append(p)
        elif p.is_dir():
            found += sorted(q.parent for q in p.rglob("run.json"))
        else:
            raise ConfigError(f"{p}: neither a run directory nor a directory holding runs")
    return found


def cmd_check(args):
    """The contract's whole reader (check_run: every table, their ids across files, the
    snapshots): what it passes, every command can read."""
    for path in args.runs:
        run = check_run(path)
        snaps = f", {len(run.snapshots)} snapshots" if run.snapshots else ""
        print(f"{path}: ok (contract {run.meta['contract_version']}, {run.meta['engine']}, "
              f"{len(run.particles['id'])} particles{snaps}, status {run.status})")


def cmd_synthetic(args):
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


def cmd_liggghts(args):
    """Hand the conversion to the LIGGGHTS adapter: analysis never reads an engine's files."""
    cmd = [sys.executable, "-m", "liggghts_adapter", "convert", args.raw, args.out]
    r = subprocess.run(cmd + (["--overwrite"] if args.overwrite else []), stderr=subprocess.PIPE, text=True)
    print(r.stderr.replace("liggghts_adapter: error:", f"{PROG}: error:"), end="", file=sys.stderr)
    return r.returncode


W = "runs/demo/wedge-250/seed-1"  # make demo's heap: the examples of the helps
RUNS_HELP = "run directories"


def parser() -> argparse.ArgumentParser:
    ap = Parser(prog=PROG, description="heapdip post-processing of run directories: the base's pressure "
                                       "profile and its dip, the angles of repose, figures, VTK files and "
                                       "tables across runs and engines (docs/measurements.md).",
                epilog=examples(f"{PROG} profile {W}", f"{PROG} plot {W}",
                                f"{PROG} study runs/paper --out docs/data/paper --img docs/img/paper"))
    add_version_flag(ap, PROG, postprocess=__version__)
    sub = ap.add_subparsers(dest="command", required=True, metavar="COMMAND",
                            help="what to do (COMMAND --help: its arguments and an example)")
    p = add_subcommand(sub, "profile", "pressure profile, dip, angle of repose, mass balance of one run",
                       f"{PROG} profile {W} --min-per-bin 3",
                       more="Writes profile.csv and summary.json into the run directory and prints the summary.")
    p.add_argument("run", help="the run directory (a LIGGGHTS output folder: convert it with heapdip-post "
                               "liggghts first)")
    p.add_argument("--verbose", action="store_true",
                   help="also the strata by tenth of the release order and the profile folded about the "
                        "source's axis and the apex")
    _measure_args(p)
    p.set_defaults(func=cmd_profile)
    p = add_subcommand(sub, "plot", "profile.png, heap.png, force_chains.png and, where the run has "
                                    "contacts.csv, stress.png of each run",
                       f"{PROG} plot {W} --min-per-bin 3")
    p.add_argument("runs", nargs="+", metavar="RUN", help=RUNS_HELP)
    p.add_argument("--out", help="directory for the PNGs (default: each run directory)")
    _measure_args(p)
    p.set_defaults(func=cmd_plot)
    p = add_subcommand(sub, "vtk", "the run as VTK files for ParaView and OVITO (particles, contacts, base, growth)",
                       f"{PROG} vtk {W}   # -> {W}/vtk/", more="docs/paraview.md says how to open them.")
    p.add_argument("run", help="the run directory")
    p.add_argument("--out", help="folder for the files (default: RUN/vtk)")
    p.set_defaults(func=cmd_vtk)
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
    p.set_defaults(func=cmd_stress)
    p = add_subcommand(sub, "compare", "one table and plot across runs and engines",
                       f"{PROG} compare {W} runs/demo/lig-300 --min-per-bin 3 --out runs/demo/wedge-compare",
                       more="The seeds of a configuration averaged, beside the paper's values.")
    p.add_argument("runs", nargs="+", metavar="RUN", help=RUNS_HELP)
    p.add_argument("--out", default="runs/compare", help="output directory (default runs/compare)")
    p.add_argument("--include-incomplete", action="store_true",
                   help="keep runs whose status is not complete")
    _measure_args(p)
    p.set_defaults(func=cmd_compare)
    p = add_subcommand(sub, "study", "runs grouped by configuration: small result files and figures",
                       f"{PROG} study runs/paper --out docs/data/paper --img docs/img/paper")
    p.add_argument("runs", nargs="*", metavar="RUN", help="run directories, or directories to search for them (none: "
                   "OUT's study written again from its own files, its heaps carried)")
    p.add_argument("--out", required=True, help="directory for the result files (e.g. docs/data/paper)")
    p.add_argument("--img", help="directory for the figures (default: OUT)")
    p.add_argument("--from-data", action="store_true", help="only redraw the profile figure from OUT's files")
    p.add_argument("--doc", help="a Markdown file whose study:NAME markers (NAME = OUT's name) get the table")
    p.add_argument("--fresh", action="store_true",
                   help="measure only the runs given; drop the heaps of OUT's earlier study that are not among them")
    _measure_args(p)
    p.set_defaults(func=cmd_study)
    p = add_subcommand(sub, "liggghts", "the output of liggghts_inputs/heap.in as a run directory "
                                        "(python -m liggghts_adapter convert)",
                       f"{PROG} liggghts runs/lig-300.liggghts runs/lig-300")
    p.add_argument("raw", help="the deck's output directory (heap.dump, run.txt, log.lammps)")
    p.add_argument("out", help="the run directory to write")
    p.add_argument("--overwrite", action="store_true", help="replace an existing run directory")
    p.set_defaults(func=cmd_liggghts)
    p = add_subcommand(sub, "contrast", "the same heap kinds built by two or more engines, from studies",
                       f"{PROG} contrast docs/data/paper docs/data/yade-paper --out docs/data/engines")
    p.add_argument("studies", nargs="+", metavar="STUDY", help="study directories (heapdip-post study --out)")
    p.add_argument("--out", required=True, help="directory for contrast.csv, contrast.md (and contrast.png)")
    p.add_argument("--img", help="directory for contrast.png (default: OUT)")
    p.add_argument("--reference", default=None, metavar="ENGINE",
                   help="the engine the others are compared with (default: the one that built the most heaps)")
    p.add_argument("--doc", help="a Markdown file whose contrast:NAME markers (NAME = OUT's name) get the table")
    p.set_defaults(func=cmd_contrast)
    p = add_subcommand(sub, "check", "check run directories against the data contract",
                       f"{PROG} check {W} runs/demo/lig-300", more="docs/data_contract.md: the contract.")
    p.add_argument("runs", nargs="+", metavar="RUN", help=RUNS_HELP)
    p.set_defaults(func=cmd_check)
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
    p.set_defaults(func=cmd_synthetic)
    add_version_to_subcommands(sub, PROG)
    return ap


def main(argv=None) -> int:
    """Exit status and error lines: heapcore.shell (2 input, 1 data or a failed write, 130 Ctrl-C)."""
    from heapcore.shell import run_command

    def body():
        args = parser().parse_args(argv)
        _check_measure_args(args)
        for name in ("out", "img", "ensemble"):
            if args.command not in ("synthetic", "vtk", "liggghts"):  # their own: a run directory, a folder
                _refuse_out_file(getattr(args, name, None))
        return args.func(args)
    return run_command(PROG, body)
