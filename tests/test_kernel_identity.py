"""refsolver 0.3's faster overlap kernel builds Gear's heaps bit for bit as 0.2.1 did, so the
study's heaps (docs/results.md, built by 0.2.x) are the heaps this version builds
(refsolver.SAME_HEAPS). Reference: tests/data/gear-0.2.1-heaps.json, written by 0.2.1 (its
provenance inside). Integration tier: two small heaps, seconds each."""
import hashlib
import json
import subprocess
import sys
from pathlib import Path

import pytest

REFERENCE = json.loads((Path(__file__).parent / "data" / "gear-0.2.1-heaps.json").read_text())


@pytest.mark.parametrize("heap", REFERENCE["heaps"], ids=[h["name"] for h in REFERENCE["heaps"]])
def test_gear_builds_the_heaps_of_0_2_1_bit_for_bit(tmp_path, heap):
    out = tmp_path / heap["name"]
    r = subprocess.run([sys.executable, "-m", "refsolver", "run", *heap["flags"], "--out", str(out)],
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr[-2000:]
    assert json.loads((out / "run.json").read_text())["steps"] == heap["steps"]
    for name, digest in heap["sha256"].items():
        assert hashlib.sha256((out / name).read_bytes()).hexdigest() == digest, (
            f"{name} differs from 0.2.1's ({REFERENCE['provenance']['machine']})")
