"""``heapdip-post vtk``: the run as VTK files for ParaView and OVITO."""
from __future__ import annotations

from pathlib import Path

from heapcore.contract import read_run
from heapcore.errors import ConfigError
from heapcore.flags import add_subcommand
from postprocess.commands.common import PROG, W


def add(sub):
    p = add_subcommand(sub, "vtk", "the run as VTK files for ParaView and OVITO (particles, contacts, base, growth)",
                       f"{PROG} vtk {W}   # -> {W}/vtk/", more="docs/paraview.md says how to open them.")
    p.add_argument("run", help="the run directory")
    p.add_argument("--out", help="folder for the files (default: RUN/vtk)")
    p.set_defaults(func=run)


def run(args):
    from postprocess.vtk_export import write_vtk
    run = read_run(args.run)
    out = Path(args.out) if args.out else run.path / "vtk"
    if out.exists() and not out.is_dir():
        raise ConfigError(f"{out} is a file, not a directory; --out names the folder for the VTK files")
    files = write_vtk(run, out)
    print(f"wrote {len(files)} files to {out}: " + ", ".join(f.name for f in files)
          + " (ParaView: File > Open; docs/paraview.md)")
