"""``heapdip-post contrast``: the same heap kinds built by two or more engines, from studies."""
from __future__ import annotations

from pathlib import Path

from heapcore.atomic import replacing, write_text
from heapcore.errors import AnalysisError, ConfigError
from heapcore.flags import add_subcommand
from postprocess.commands.common import PROG, _fill_doc


def add(sub):
    p = add_subcommand(sub, "contrast", "the same heap kinds built by two or more engines, from studies",
                       f"{PROG} contrast docs/data/paper docs/data/yade-paper --out docs/data/engines")
    p.add_argument("studies", nargs="+", metavar="STUDY", help="study directories (heapdip-post study --out)")
    p.add_argument("--out", required=True, help="directory for contrast.csv, contrast.md (and contrast.png)")
    p.add_argument("--img", help="directory for contrast.png (default: OUT)")
    p.add_argument("--reference", default=None, metavar="ENGINE",
                   help="the engine the others are compared with (default: the one that built the most heaps)")
    p.add_argument("--doc", help="a Markdown file whose contrast:NAME markers (NAME = OUT's name) get the table")
    p.set_defaults(func=run)


def run(args):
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
