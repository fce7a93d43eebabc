"""``heapdip-post study``: runs grouped by configuration: small result files and figures."""
from __future__ import annotations

import sys
from pathlib import Path

from heapcore.atomic import replacing
from heapcore.errors import AnalysisError
from heapcore.flags import add_subcommand
from postprocess.commands.common import (PROG, _fill_doc, _measure_args, _min_per_bin, _read_if_complete, _run_dirs,
                                         _slug)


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


def _left_out_text(study) -> str:
    n = len(study.measurements) + len(study.carried)
    text = f"{n} complete runs"
    if study.carried:
        text += f" ({len(study.carried)} of them carried from the committed study: measured on an earlier machine)"
    if not study.left_out:
        return text + "; none left out."
    return text + "; left out (not complete): " + ", ".join(f"`{p}` ({st})" for p, st, _ in study.left_out) + "."


def add(sub):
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
    p.set_defaults(func=run)


def run(args):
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
