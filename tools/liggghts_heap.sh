#!/usr/bin/env bash
# make liggghts-heap: run liggghts_inputs/heap.in and convert its output into a run directory.
# usage: tools/liggghts_heap.sh N OUT NP [extra -var pairs...]
# The deck's own output (dump, run.txt, log) goes to OUT.liggghts/; the run directory to OUT.
set -uo pipefail
cd "$(dirname "$0")/.."
die() { echo "liggghts-heap: error: $*" >&2; exit 2; }
if [ "${1:-}" = "--version" ]; then
    echo "liggghts-heap (heapdip): $(.venv/bin/python -c 'from postprocess.provenance import version_line; print(version_line("x").split(": ", 1)[1])'), $(command -v liggghts || command -v lmp || echo 'no LIGGGHTS binary')"
    exit 0
fi
[ $# -ge 3 ] || die "usage: tools/liggghts_heap.sh N OUT NP [-var NAME VALUE ...] (got $# arguments)"
N=$1; OUT=$2; NP=$3; shift 3
[[ "$N" =~ ^[1-9][0-9]*$ ]] && [ "${#N}" -le 6 ] && [ "$N" -le 100000 ] ||
    die "N = $N must be a whole number of spheres from 1 to 100000"
CORES=$(nproc)
[[ "$NP" =~ ^[1-9][0-9]*$ ]] && [ "${#NP}" -le 4 ] && [ "$NP" -le "$CORES" ] ||
    die "NP = $NP must be a whole number of MPI ranks from 1 to this machine's $CORES cores"
[ -e "$OUT" ] && [ ! -d "$OUT" ] && die "$OUT is a file, not a directory; OUT names the run directory to write"
RAW="$OUT.liggghts"
if [ -e "$OUT" ] && [ -n "$(ls -A "$OUT" 2>/dev/null)" ]; then
    echo "liggghts-heap: error: $OUT already holds files; refusing to overwrite" >&2; exit 2
fi
LIG=$(command -v liggghts || command -v lmp) || { echo "liggghts-heap: error: no liggghts or lmp binary" >&2; exit 2; }
mkdir -p "$RAW"
RUN=(stdbuf -o0 "$LIG")  # stdbuf: without it LIGGGHTS loses its error messages when redirected
[ "$NP" -gt 1 ] && RUN=(mpirun --allow-run-as-root -np "$NP" "${RUN[@]}")
"${RUN[@]}" -in liggghts_inputs/heap.in -var out "$RAW" -var N "$N" -var nprocs "$NP" "$@" -log "$RAW/log.lammps" \
    > "$RAW/screen.txt" 2>&1 &
pid=$!
trap 'kill "$pid" 2>/dev/null; echo "liggghts-heap: interrupted (LIGGGHTS runs do not resume: run it again)" >&2; exit 130' INT TERM
start=$SECONDS
# progress every 10 s from the deck's thermo lines (step, time, atoms, ...): spheres in, an ETA
# for the pour from its pace so far, then the settling
while kill -0 "$pid" 2>/dev/null; do
    for _ in 1 2 3 4 5 6 7 8 9 10; do kill -0 "$pid" 2>/dev/null && sleep 1; done
    last=$(grep -aE '^ *[0-9]+ +[0-9.eE+-]+ +[0-9]+ ' "$RAW/screen.txt" | tail -n 1) || true
    [ -n "$last" ] || continue
    read -r step t atoms _ <<<"$last"
    wall=$((SECONDS - start))
    if [ "$atoms" -lt "$N" ] && [ "$atoms" -gt 0 ]; then
        eta="pour ETA ~$(( wall * (N - atoms) / atoms )) s"
    else
        eta="all in: settling"
    fi
    printf 'liggghts-heap: step %s, t = %.2f s, %s/%s spheres in, %s s wall, %s\n' "$step" "$t" "$atoms" "$N" "$wall" "$eta" >&2
done
wait "$pid"
rc=$?
trap - INT TERM
if [ $rc -ne 0 ] || ! grep -q "^HEAPDIP-LIGGGHTS" "$RAW/screen.txt"; then
    msg=$(grep -a -m1 "ERROR" "$RAW/screen.txt" || tail -n 1 "$RAW/screen.txt")
    echo "liggghts-heap: error: LIGGGHTS failed (exit $rc): $msg (full output: $RAW/screen.txt)" >&2
    exit 1
fi
grep "^HEAPDIP-LIGGGHTS" "$RAW/screen.txt"
exec .venv/bin/python -m postprocess liggghts "$RAW" "$OUT"
