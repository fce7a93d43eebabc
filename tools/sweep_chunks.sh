#!/usr/bin/env bash
# Run a sweep in resumable chunks of at most HOURS hours each (issue 8: runs of hours get
# interrupted), until no heap is new or interrupted, or CHUNKS chunks have run. Each chunk ends
# at a safe point with checkpoints; the next resumes the interrupted heaps. Ctrl-C or SIGTERM
# stops the current chunk the same way and ends the loop.
#   tools/sweep_chunks.sh sweeps/paper.toml [CHUNKS=6] [HOURS=2] [-- extra sweep flags]
set -u
file=${1:?usage: tools/sweep_chunks.sh SWEEP.toml [CHUNKS] [HOURS] [-- flags]}
chunks=${2:-6}
hours=${3:-2}
shift $(( $# < 3 ? $# : 3 ))
[ "${1:-}" = "--" ] && shift
PY=${PY:-.venv/bin/python}
stop=0
trap 'stop=1; kill -TERM "$child" 2>/dev/null' INT TERM
for k in $(seq 1 "$chunks"); do
    left=$($PY -m refsolver sweep "$file" --list "$@" | grep -cE '^(new|interrupted) ')
    [ "$left" -gt 0 ] || { echo "nothing left to run"; exit 0; }
    echo "chunk $k/$chunks, $left heaps to go: $(date -u +%FT%TZ)"
    $PY -m refsolver sweep "$file" --hours "$hours" "$@" &
    child=$!
    wait "$child"; rc=$?
    [ $stop -eq 1 ] && wait "$child"
    echo "chunk $k/$chunks ended with status $rc: $(date -u +%FT%TZ)"
    [ $stop -eq 0 ] || exit 130
    [ $rc -eq 2 ] && exit 2  # bad input: the next chunk would fail the same way
done
