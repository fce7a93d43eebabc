"""``python -m liggghts_adapter run N OUT NP [-var NAME VALUE ...]`` | ``convert RAW OUT [--overwrite]``."""
import sys


from heapcore.flags import Parser, add_subcommand, examples
from heapcore.provenance import add_version_flag, add_version_to_subcommands


CMD = "python -m liggghts_adapter"  # how the examples of the helps call it


def parser() -> Parser:
    ap = Parser(prog="liggghts_adapter", description="heapdip's LIGGGHTS adapter: a heap of spheres by "
                                                     "liggghts_inputs/heap.in, as a run directory (docs/liggghts.md).",
                epilog=examples(f"{CMD} run 300 runs/lig-300 2",
                                f"{CMD} convert runs/lig-300.liggghts runs/lig-300"))
    add_version_flag(ap, "liggghts_adapter")
    sub = ap.add_subparsers(dest="command", required=True, metavar="COMMAND",
                            help="what to do (COMMAND --help: its arguments and an example)")
    r = add_subcommand(sub, "run", "build one heap with liggghts_inputs/heap.in and write its run directory",
                       f"{CMD} run 300 runs/lig-300 2 -var mu_roll 0   # 300 spheres on 2 MPI ranks",
                       more="make liggghts-heap N=300 OUT=runs/lig-300 runs it through tools/liggghts_heap.sh. "
                            "Ctrl-C or SIGTERM stops it (exit 130; LIGGGHTS "
                            "heaps do not resume).")
    r.add_argument("n", help="the number of spheres (1-100000)")
    r.add_argument("out", help="the run directory to write (the deck's output: OUT.liggghts/)")
    r.add_argument("np", help="MPI ranks (1 to this machine's cores)")
    r.add_argument("-var", nargs=2, action="append", default=[], metavar=("NAME", "VALUE"),
                   help="a variable of the deck (repeatable)")
    c = add_subcommand(sub, "convert", "turn the output of liggghts_inputs/heap.in into a run directory",
                       f"{CMD} convert runs/lig-300.liggghts runs/lig-300 --overwrite")
    c.add_argument("raw", help="the deck's output directory (heap.dump, run.txt, log.lammps)")
    c.add_argument("out", help="the run directory to write")
    c.add_argument("--overwrite", action="store_true", help="replace an existing run directory")
    add_version_to_subcommands(sub, "liggghts_adapter")
    return ap


def main(argv=None) -> int:
    ap = parser()
    words = sys.argv[1:] if argv is None else list(argv)
    prog = "liggghts-heap" if words[:1] == ["run"] else "liggghts_adapter"  # run is make liggghts-heap's
    from heapcore.shell import run_command

    def body():  # the exit status and error lines of every heapdip command (heapcore.shell)
        args = ap.parse_args(argv)
        if args.command == "convert":
            from liggghts_adapter.read import convert
            print(f"wrote {convert(args.raw, args.out, overwrite=args.overwrite)}")
            return 0
        from liggghts_adapter.heap import LiggghtsHeap
        heap = LiggghtsHeap(args.n, args.out, args.np, dict(args.var))
        heap.refuse_unwritable()  # before LIGGGHTS runs for minutes
        heap.execute()
        print(f"wrote {heap.read()}")
        return 0
    return run_command(prog, body)


if __name__ == "__main__":
    sys.exit(main())
