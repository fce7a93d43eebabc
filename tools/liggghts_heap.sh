#!/usr/bin/env bash
# make liggghts-heap: check the arguments, then run liggghts_inputs/heap.in and convert its output
# into a run directory (python -m liggghts_adapter run).
# usage: tools/liggghts_heap.sh N OUT NP [extra -var pairs...]
# The deck's own output (dump, run.txt, log) goes to OUT.liggghts/; the run directory to OUT.
set -uo pipefail
cd "$(dirname "$0")/.."
die() { echo "liggghts-heap: error: $*" >&2; exit 2; }
if [ "${1:-}" = "--version" ]; then
    echo "liggghts-heap, $(command -v liggghts || command -v lmp || echo 'no LIGGGHTS binary') $(.venv/bin/python -c 'from heapcore.provenance import version_line; print(version_line("").strip())')"
    exit 0
fi
[ $# -ge 3 ] || die "usage: tools/liggghts_heap.sh N OUT NP [-var NAME VALUE ...] (got $# arguments)"
N=$1; OUT=$2; NP=$3; shift 3
# N and NP are checked by the adapter (liggghts_adapter/heap.py: sphere_count, rank_count)
.venv/bin/python -c 'import sys; from heapcore.errors import ConfigError
from liggghts_adapter.heap import sphere_count, rank_count
try: sphere_count(sys.argv[1]); rank_count(sys.argv[2])
except ConfigError as e: sys.exit(f"liggghts-heap: error: {e}")' "$N" "$NP" || exit 2
[ -e "$OUT" ] && [ ! -d "$OUT" ] && die "$OUT is a file, not a directory; OUT names the run directory to write"
if [ -e "$OUT" ] && [ -n "$(ls -A "$OUT" 2>/dev/null)" ]; then
    echo "liggghts-heap: error: $OUT already holds files; refusing to overwrite" >&2; exit 2
fi
command -v liggghts >/dev/null || command -v lmp >/dev/null || { echo "liggghts-heap: error: no liggghts or lmp binary" >&2; exit 2; }
# the adapter (liggghts_adapter/heap.py): the deck's variables, LIGGGHTS with a progress line every
# 10 s, its output read into the run directory
exec .venv/bin/python -m liggghts_adapter run "$N" "$OUT" "$NP" "$@"
