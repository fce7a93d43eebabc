#!/usr/bin/env bash
# The YADE cross-check of the paper study (issue 8): the paper's four configurations at small N in
# YADE on CGAL's geometry (--contact cgal, as the committed rows were built; heap.py's defaults
# otherwise: a drop of 0.10 m at 1 m/s, 100 per second; the overlap-centroid force point, cgal's
# only one), one heap per seed, repeatable (tools/yade-repeatable); heaps already written
# (complete or failed) are kept, so it can be re-run. cgal heaps have no checkpoints: an interrupted heap
# starts again.
# usage: tools/yade_ensemble.sh N OUTROOT [extra heap.py flags...]
#   writes OUTROOT/yade-<protocol>-<spec>-N/seed-S
set -uo pipefail
cd "$(dirname "$0")/.."
N=$1; ROOT=$2; shift 2
# a heap in the committed study of ROOT (its runs.csv) whose directory is gone was built on
# another machine: it is kept, not built again
MEASURED=${MEASURED:-docs/data/$(basename "$ROOT")/runs.csv}
SEEDS=${SEEDS:-"1 2"}
CONFIGS=${CONFIGS:-"wedge:4x5 wedge:4x4-5.5 wedge:2-5.5x2-5.5 layered:4x4-5.5"}
for seed in $SEEDS; do
    for c in $CONFIGS; do
        protocol=${c%%:*}; spec=${c#*:}
        out="$ROOT/yade-$protocol-$spec-$N/seed-$seed"
        if [ ! -e "$out" ] && [ -f "$MEASURED" ] && grep -qF ",$out," "$MEASURED"; then
            echo "keeping $out (measured before, in $MEASURED)"; continue
        fi
        if [ -f "$out/run.json" ]; then
            if grep -q '"status": "interrupted"' "$out/run.json"; then
                echo "restarting $out (interrupted; YADE heaps have no checkpoint)"
            else
                echo "keeping $out ($(grep -o '"status": "[a-z]*"' "$out/run.json"))"; continue
            fi
        elif [ -e "$out" ]; then
            echo "skipping $out: it holds files that are not a YADE run"; continue
        fi
        mkdir -p "$(dirname "$out")"
        t0=$(date +%s)
        tools/yade-repeatable -n -x yade_scripts/heap.py --protocol "$protocol" --particles "$spec" --n "$N" \
            --seed "$seed" --contact cgal --quiet --overwrite --out "$out" "$@" 2>&1 | grep -E "^wrote|error" \
            && echo "$out: $(( $(date +%s) - t0 )) s"
    done
done
