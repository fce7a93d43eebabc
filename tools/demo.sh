#!/usr/bin/env bash
# heapdip demo: checks both engines, builds three small wedge heaps with the reference solver
# (their angles and dips beside the paper's; the first one's profile, strata, force chains, stress
# field and ParaView files), the
# same small layered heap in refsolver and in YADE (compared), and a synthetic, known-answer heap.
set -euo pipefail
cd "$(dirname "$0")/.."
OUT=${1:-runs/demo}
PY=.venv/bin/python

echo "== engines"
yade -n -x yade_scripts/env_check.py 2>/dev/null | grep HEAPDIP-ENV || echo "yade: check failed"
(command -v liggghts >/dev/null && liggghts -in liggghts_inputs/env_check.in -log none | grep HEAPDIP-ENV) \
    || echo "liggghts: check failed"

echo "== refsolver: wedge heaps of 250 polydisperse heptagons 2-5.5 x 2-5.5 mm, seeds 1-3 (about a minute each)"
# the paper's heap with the strongest dip (its Sec. 4.3), at the corner of the model that
# docs/investigations/growth-and-dip.md found nearest the paper's strata (leapfrog, gamma_n 4, mu 1,
# 50 particles per second from 20 cm); at the paper's own gamma_n 0.5 and mu 0.6 a heap this small
# spreads flat. Three seeds, all reported: one heap's dip scatters too much to say anything alone.
for SEED in 1 2 3; do
    R="$OUT/wedge-250/seed-$SEED"
    if [ -f "$R/run.json" ]; then
        echo "keeping the existing $R (make clean to rebuild)"
    else
        $PY -m refsolver run --protocol wedge --particles 2-5.5x2-5.5 --n 250 --seed $SEED --integrator leapfrog \
            --gamma-n 4 --mu 1 --release-rate 50 --drop-height 0.2 --settle-max-time 2 --quiet --out "$R"
    fi
    $PY -m postprocess profile "$R" --min-per-bin 3 > /dev/null
done
W="$OUT/wedge-250/seed-1"  # the one drawn and exported
$PY -m postprocess profile "$W" --min-per-bin 3 | head -9
$PY -m postprocess plot "$W" --min-per-bin 3
$PY -m postprocess vtk "$W"
$PY - "$OUT/wedge-250" <<'PYEOF'
"""The three seeds beside what the paper expects (its Table 3 and Sec. 4.3)."""
import json, sys
from pathlib import Path
import numpy as np
rows = [json.loads(p.read_text()) for p in sorted(Path(sys.argv[1]).glob("seed-*/summary.json"))]
angle = np.array([r["angle_of_repose_deg"]["mean"] for r in rows])
bins = np.array([r["p0_over_max_bins"] for r in rows])
fit = np.array([r["p0_over_max_fit"] for r in rows])
print(f"the paper (2000 heptagons 2-5.5 x 2-5.5 mm, poured): 28 degrees and its strongest dip, p(0)/max < 1")
print(f"this model ({len(rows)} seeds of 250, each: " + ", ".join(f"{a:.1f}" for a in angle) + " degrees):")
print(f"  angle {angle.mean():.1f} +- {angle.std(ddof=1):.1f} degrees (mean +- sd over seeds)")
print(f"  p(0)/max from the bins {bins.mean():.3f} +- {bins.std(ddof=1):.3f}, from the quartic fit "
      f"{fit.mean():.3f} +- {fit.std(ddof=1):.3f} (1 = no dip)")
print("  the paper's scale, 20 heaps and their 95 % bounds: docs/results.md")
PYEOF

echo "== the same 20 heptagons in both engines: a layered heap (YADE: under a minute)"
if [ -f "$OUT/layered-20-refsolver/run.json" ]; then
    echo "keeping the existing $OUT/layered-20-refsolver (make clean to rebuild)"
else
    $PY -m refsolver run --protocol layered --particles 4x4-5.5 --n 20 --seed 2 --force-point centroid \
        --settle-max-time 1 --average-time 0.02 --quiet --out "$OUT/layered-20-refsolver"
fi
if [ -f "$OUT/layered-20-yade/run.json" ]; then
    echo "keeping the existing $OUT/layered-20-yade (make clean to rebuild)"
else
    tools/yade-repeatable -n -x yade_scripts/heap.py --protocol layered --particles 4x4-5.5 --n 20 --seed 2 --force-point centroid \
        --out "$OUT/layered-20-yade" 2>&1 | grep -E "^wrote|error" || true
fi
for r in "$OUT/layered-20-refsolver" "$OUT/layered-20-yade"; do
    [ -f "$r/run.json" ] && $PY -m postprocess plot "$r" --min-per-bin 1 --flank-window 0.1 0.9 || true
done
# a heap a few particles high: flanks fitted between 0.1 and 0.9 of its height
$PY -m postprocess compare "$OUT/layered-20-refsolver" "$OUT/layered-20-yade" --min-per-bin 1 --flank-window 0.1 0.9 \
    --out "$OUT/layered-20-compare" \
    || echo "demo: no comparison of the layered heaps: 20 particles make a heap a few particles high, and" \
            "one of them did not form two flanks this time (the line above says which; docs/yade.md, finding 4)"

echo "== LIGGGHTS: the round-particle baseline, 300 spheres poured into a slab (about 20 s)"
if [ -f "$OUT/lig-300/run.json" ]; then
    echo "keeping the existing $OUT/lig-300 (make clean to rebuild)"
else
    bash tools/liggghts_heap.sh 300 "$OUT/lig-300" 1 || true
fi
if [ -f "$OUT/lig-300/run.json" ]; then
    $PY -m postprocess plot "$OUT/lig-300" --min-per-bin 3
    $PY -m postprocess compare "$W" "$OUT/lig-300" --min-per-bin 3 --out "$OUT/wedge-compare" || true
fi

echo "== synthetic heap (prescribed: dip 25 %, flanks 30 deg, mass balance 1)"
if [ -f "$OUT/synthetic/run.json" ]; then
    echo "keeping the existing $OUT/synthetic (make clean to rebuild)"
else
    $PY -m postprocess synthetic "$OUT/synthetic" --dip-depth 0.25 --angle 30 --base-particles 300
fi
$PY -m postprocess profile "$OUT/synthetic" | head -6
$PY -m postprocess plot "$OUT/synthetic"
echo
echo "pictures:"
for f in "$W"/heap.png "$W"/force_chains.png "$W"/profile.png "$W"/stress.png "$OUT"/layered-20-*/heap.png \
         "$OUT"/layered-20-compare/compare.png "$OUT"/lig-300/heap.png "$OUT"/wedge-compare/compare.png \
         "$OUT"/synthetic/*.png; do
    if [ -e "$f" ]; then echo "  $f"; fi
done
