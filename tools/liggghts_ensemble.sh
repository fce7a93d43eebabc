#!/usr/bin/env bash
# The sphere baseline of the paper study (issue 8): LIGGGHTS slab heaps of N spheres, poured from a
# point (wedge) and layered, one per seed; heaps already written are skipped, so it can be re-run.
# usage: tools/liggghts_ensemble.sh N OUTROOT [extra -var pairs...]
#   writes OUTROOT/lig-wedge-N/seed-S and OUTROOT/lig-layered-N/seed-S (run directories)
# Seeds are primes above 10000 (LIGGGHTS requires them). The wedge enters the spheres at 0.30 m with
# the speed of the free fall from the paper's 0.40 m at 0.2 m/s (1.42 m/s), 150 per second, so that
# the stream does not collide in the air (spacing 9.5 mm); the deck's other values are its defaults.
set -uo pipefail
cd "$(dirname "$0")/.."
N=$1; ROOT=$2; shift 2
# a heap in the committed study of ROOT (its runs.csv) whose directory is gone was built on
# another machine: it is kept, not built again
MEASURED=${MEASURED:-docs/data/$(basename "$ROOT")/runs.csv}
SEEDS=${SEEDS:-"10007 10009 10037 10039 10061"}
WEDGE=(-var protocol wedge -var drop 0.30 -var v0 1.42 -var rate 150)
LAYERED=(-var protocol layered -var drop 0.30)  # drop sets the box top: the layers reach 0.2 m
for seed in $SEEDS; do
    for protocol in wedge layered; do
        out="$ROOT/lig-$protocol-$N/seed-$seed"
        if [ ! -e "$out" ] && [ -f "$MEASURED" ] && grep -qF ",$out," "$MEASURED"; then
            echo "keeping $out (measured before, in $MEASURED)"; continue
        fi
        if [ -f "$out/run.json" ]; then echo "keeping $out"; continue; fi
        rm -rf "$out.liggghts"  # the raw output of a run that did not finish is not a result
        mkdir -p "$(dirname "$out")"
        if [ "$protocol" = wedge ]; then vars=("${WEDGE[@]}"); else vars=("${LAYERED[@]}"); fi
        t0=$(date +%s)
        tools/liggghts_heap.sh "$N" "$out" 1 -var seed "$seed" "${vars[@]}" "$@" \
            && echo "$out: $(( $(date +%s) - t0 )) s"
    done
done
