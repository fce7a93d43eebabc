#!/usr/bin/env bash
# heapdip demo: checks both engines, then measures a heap and shows its pressure profile.
# Until the reference solver lands (issue 3) the heap is a synthetic, known-answer one:
# a 30-degree triangle of heptagons whose base forces carry a prescribed 25 % dip.
set -euo pipefail
cd "$(dirname "$0")/.."
OUT=${1:-runs/demo}
PY=.venv/bin/python

echo "== engines"
yade -n -x yade_scripts/env_check.py 2>/dev/null | grep HEAPDIP-ENV || echo "yade: check failed"
(command -v liggghts >/dev/null && liggghts -in liggghts_inputs/env_check.in -log none | grep HEAPDIP-ENV) \
    || echo "liggghts: check failed"

echo "== synthetic heap (prescribed: dip 25 %, flanks 30 deg, mass balance 1)"
if [ -f "$OUT/synthetic/run.json" ]; then
    echo "keeping the existing $OUT/synthetic (make clean to rebuild)"
else
    $PY -m postprocess synthetic "$OUT/synthetic" --dip 0.25 --angle 30 --base-particles 300
fi
$PY -m postprocess profile "$OUT/synthetic"
$PY -m postprocess plot "$OUT/synthetic"
echo
echo "pictures: $OUT/synthetic/profile.png (paper Figs. 6-7) and $OUT/synthetic/heap.png (Fig. 8)"
