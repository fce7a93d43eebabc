#!/usr/bin/env bash
# heapdip set-up: Debian's engines (yade, liggghts) and the Python side in .venv/.
# Idempotent: each step checks first and does nothing when its result is already there.
# Usage: bash tools/setup.sh        (as root, or with sudo available, on Debian 12)
#        HEAPDIP_NO_ENGINES=1 bash tools/setup.sh   skips the Debian engines
set -euo pipefail
cd "$(dirname "$0")/.."

PYTHON=${PYTHON:-python3}
VENV=.venv
STAMP=$VENV/.heapdip-deps

say() { printf 'setup: %s\n' "$*"; }

# one setup at a time: two at once (make demo beside make test) compiled the same kernels into
# the same caches, and Debian's numba crashed on it; the second waits for the first
exec 9>.setup.lock
if ! flock -n 9; then
    say "another setup is running in this checkout; waiting for it"
    flock 9
fi

# --- 1. Debian packages -------------------------------------------------------
missing=()
if [ -z "${HEAPDIP_NO_ENGINES:-}" ]; then
    command -v yade >/dev/null 2>&1 || missing+=(yade)
    command -v liggghts >/dev/null 2>&1 || command -v lmp >/dev/null 2>&1 || missing+=(liggghts)
    command -v mpirun >/dev/null 2>&1 || missing+=(openmpi-bin)
    # YADE's polygon2d contact engine compiles polycontact's kernels with Debian's numba
    # (yade_scripts/polygon2d.py); YADE runs Debian's python3, not .venv's
    /usr/bin/python3 -c 'import numba' >/dev/null 2>&1 || missing+=(python3-numba)
fi
"$PYTHON" -c 'import ensurepip, venv' >/dev/null 2>&1 || missing+=(python3-venv)
# numba's OpenMP threading layer (polycontact/numba_setup.py) needs GNU OpenMP
[ -n "$(find /usr/lib /lib -name 'libgomp.so.1' -print -quit 2>/dev/null)" ] || missing+=(libgomp1)

if [ ${#missing[@]} -gt 0 ]; then
    if [ "$(id -u)" -eq 0 ]; then SUDO=""; elif command -v sudo >/dev/null 2>&1; then SUDO=sudo; else
        say "need Debian packages ${missing[*]} but am not root and have no sudo"; exit 1; fi
    say "installing Debian packages: ${missing[*]}"
    $SUDO apt-get update -q
    DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
else
    say "Debian packages present"
fi

# --- 2. Python virtual environment -------------------------------------------
if [ ! -x "$VENV/bin/python" ]; then
    say "creating $VENV with $PYTHON ($("$PYTHON" --version 2>&1))"
    "$PYTHON" -m venv "$VENV"
fi
want=$(sha256sum pyproject.toml | cut -d' ' -f1)
if [ ! -f "$STAMP" ] || [ "$(cat "$STAMP")" != "$want" ]; then
    say "installing Python dependencies into $VENV"
    "$VENV/bin/python" -m pip install -q --upgrade pip
    "$VENV/bin/python" -m pip install -q -e '.[test,cluster]'
    echo "$want" > "$STAMP"
else
    say "$VENV up to date"
fi

# --- 3. refsolver's kernels ----------------------------------------------------
# compiled once per version of their sources by .venv's numba (about 30 s of one core), here
# rather than inside the first heap or test; a 3-particle heap of each integrator does it
cache=$("$VENV/bin/python" -c 'import polycontact.numba_setup, numba; print(numba.config.CACHE_DIR)')
if ls "$cache"/*/dynamics.advance_gear-*.nbi "$cache"/*/dynamics.advance_leapfrog-*.nbi >/dev/null 2>&1; then
    say "refsolver's kernels compiled"
else
    say "compiling refsolver's kernels (once; about 30 s)"
    warm=$(mktemp -d)
    for integrator in gear leapfrog; do
        if ! "$VENV/bin/python" -m refsolver run --n 3 --integrator "$integrator" --settle-max-time 0.01 \
                --average-time 0.001 --threads 1 --quiet --out "$warm/$integrator" >"$warm/log" 2>&1; then
            say "compiling refsolver's kernels failed: $(tail -n 1 "$warm/log")"; rm -rf "$warm"; exit 1
        fi
    done
    rm -rf "$warm"
fi

# --- 4. YADE's polygon2d kernels ----------------------------------------------
# compiled once per version of polycontact's and refsolver's sources by Debian's numba (about 10 min of one core;
# yade_scripts/polygon2d.py), here rather than inside the first YADE heap or test
if [ -z "${HEAPDIP_NO_ENGINES:-}" ]; then
    cache=$(/usr/bin/python3 -c 'import sys; sys.path.insert(0, "."); import numba, polycontact.numba_setup; print(numba.config.CACHE_DIR)')
    # every kernel a YADE run may call (polycontact/warm.py: the 2-prism heap alone left out the
    # guard's polygon_overlap, which the first dense scene then compiled for minutes)
    if ls "$cache"/*/step.contact_step-*.nbi "$cache"/*/geometry.polygon_overlap-*.nbi \
            "$cache"/*/walls.wall_forces-*.nbi "$cache"/*/polygon2d.turns-*.nbi >/dev/null 2>&1; then
        say "YADE's polygon2d kernels compiled"
    else
        say "compiling YADE's polygon2d kernels with Debian's numba (once; about 15 min)"
        warm=$(mktemp -d)
        if ! /usr/bin/python3 -m polycontact.warm >"$warm/log" 2>&1 || \
                ! yade -n -x yade_scripts/heap.py --n 2 --settle-max-time 0.01 --average-time 0.001 --quiet \
                --out "$warm/run" >"$warm/log" 2>&1; then
            say "compiling YADE's polygon2d kernels failed: $(tail -n 1 "$warm/log")"; rm -rf "$warm"; exit 1
        fi
        rm -rf "$warm"
    fi
    # the repository on Debian's python3's path, so that any script run by yade can import
    # yade_scripts.plugin (docs/yade.md, "The law in your own scene")
    site=$(/usr/bin/python3 -c 'import site; print(site.getsitepackages()[0])')
    if [ "$(cat "$site/heapdip.pth" 2>/dev/null)" != "$PWD" ]; then
        if [ "$(id -u)" -eq 0 ]; then SUDO=""; else SUDO=sudo; fi
        if mkdir -p "$site" 2>/dev/null || $SUDO mkdir -p "$site"; then
            echo "$PWD" | $SUDO tee "$site/heapdip.pth" >/dev/null && say "installed $site/heapdip.pth ($PWD)"
        fi
    fi
fi
