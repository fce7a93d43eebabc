#!/usr/bin/env bash
# Re-derive every committed study (docs/data/NAME) and the engine contrast from the committed
# files alone, with no run directory: each study's heaps are carried from its own runs.csv and
# profiles.csv, measured with the parameters of its study.json, and its tables and the --doc
# blocks are written again. Run it after a change to what a study writes (a column's name, a
# table's heading); `git diff docs/` then shows what the change did, and the tables' numbers
# must come out the same (heap figures of carried heaps are kept; profiles.png is redrawn).
# Usage: bash tools/rederive_studies.sh          (from the checkout, after make setup)
set -euo pipefail
cd "$(dirname "$0")/.."
PY=${PY:-.venv/bin/python}

# study -> the document whose study:NAME block it fills
declare -A DOC=(
    [paper]=docs/investigations/paper-study.md
    [paper-small]=docs/investigations/paper-study.md
    [layer-angle]=docs/investigations/paper-study.md
    [paper-rule-dt]=docs/investigations/archive/paper-rule-dt.md
    [integrators]=docs/refsolver.md
    [author-law]=docs/investigations/author-law.md
    [author-law-parts]=docs/investigations/author-law.md
    [growth]=docs/investigations/growth-and-dip.md
    [rocking]=docs/investigations/growth-and-dip.md
    [low-source]=docs/investigations/growth-and-dip.md
    [rising-source]=docs/investigations/growth-and-dip.md
    [paper-corner]=docs/investigations/growth-and-dip.md
    [lig-strata]=docs/investigations/growth-and-dip.md
    [yade-paper]=docs/investigations/yade-paper-scale.md
)

for study in "${!DOC[@]}"; do
    data=docs/data/$study
    [ -f "$data/runs.csv" ] || { echo "rederive: $data has no runs.csv" >&2; exit 1; }
    read -r bins lo hi < <("$PY" -c 'import json, sys; m = json.load(open(sys.argv[1]))["measurement"]
print(m["min_per_bin"], *m["flank_window"])' "$data/study.json")
    echo "rederive: $study (min_per_bin $bins, flank window $lo-$hi) -> ${DOC[$study]}"
    "$PY" -m postprocess study --out "$data" --img "docs/img/$study" --doc "${DOC[$study]}" \
        --min-per-bin "$bins" --flank-window "$lo" "$hi" > /dev/null
done
echo "rederive: the engine contrast"
"$PY" -m postprocess contrast docs/data/paper docs/data/yade-paper --out docs/data/engines \
    --img docs/img/engines --doc docs/investigations/yade-paper-scale.md > /dev/null
