"""Reference data (issue 36, item 5): a small layered heap's measures (angle, height, both dips,
mass balance), stored for five seeds in tests/data/reference_heaps.json with the commit and the
command that made them.

The same code on the same machine gives the same heap; another machine's rounding may grow into
another realisation of it, so the tolerances are set by the spread between the seeds:
- integration tier: seed 1 built again, each measure within three standard deviations of the
  stored one. Coarse: it catches a heap that is no longer one (a broken law, integrator or
  generator), not a friction halved (mu 0.3 moves seed 1's angle by 9.9 of the 12.3 degrees it
  allows);
- slow tier: all five built again, the mean of each within three standard errors of the
  difference of two five-seed means (3 sd sqrt(2/5)); that one catches mu 0.3 (shown here).
The contact law's own numbers are the unit tier's (tests/test_reference_data.py).

To write the file anew after a change of the physics that is meant (say why in the commit):
    .venv/bin/python -m tests.test_reference_heaps --write
"""
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

DATA = Path(__file__).parent / "data" / "reference_heaps.json"
SEEDS = (1, 2, 3, 4, 5)
FLAGS = ["--protocol", "layered", "--particles", "4x5", "--n", "150", "--integrator", "leapfrog",
         "--settle-max-time", "1", "--threads", "1", "--quiet"]
MEASURES = ("angle_deg", "height_m", "p0_over_max_bins", "p0_over_max_fit", "mass_balance")
TOLERANCE = 3.0  # standard deviations between the seeds


def build_and_measure(seed: int, out: Path, extra=()) -> dict:
    """Build the reference heap of this seed in out (refsolver, FLAGS and any extra flags) and
    measure it as ``heapdip-post profile`` does."""
    r = subprocess.run([sys.executable, "-m", "refsolver", "run", *FLAGS, *extra, "--seed", str(seed), "--out", str(out)],
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr[-2000:]
    from postprocess import load, measure
    from postprocess.summary import summary
    s = summary(measure(load(out)))
    return {"angle_deg": s["angle_of_repose_deg"]["mean"], **{k: s[k] for k in MEASURES[1:]}}


def test_a_rebuilt_reference_heap_measures_as_stored(tmp_path):
    stored = json.loads(DATA.read_text())
    assert stored["flags"] == FLAGS  # the stored heaps are the ones this test builds
    got = build_and_measure(1, tmp_path / "seed-1")
    for m in MEASURES:
        values = np.array([stored["seeds"][str(s)][m] for s in SEEDS])
        spread = float(values.std(ddof=1))
        assert abs(got[m] - stored["seeds"]["1"][m]) <= TOLERANCE * spread + 1e-12, (m, got[m], values)


def _means(tmp_path, extra=()) -> dict:
    got = [build_and_measure(s, tmp_path / f"seed-{s}", extra) for s in SEEDS]
    return {m: float(np.mean([g[m] for g in got])) for m in MEASURES}


def _outside(stored, means) -> list[str]:
    """The measures whose five-seed mean lies beyond 3 sd sqrt(2/5) of the stored mean."""
    out = []
    for m in MEASURES:
        values = np.array([stored["seeds"][str(s)][m] for s in SEEDS])
        if abs(means[m] - values.mean()) > TOLERANCE * values.std(ddof=1) * np.sqrt(2 / len(SEEDS)) + 1e-12:
            out.append(m)
    return out


@pytest.mark.slow
def test_the_five_reference_heaps_measure_as_stored_and_half_the_friction_does_not(tmp_path):
    stored = json.loads(DATA.read_text())
    assert _outside(stored, _means(tmp_path / "as-stored")) == []
    assert _outside(stored, _means(tmp_path / "mu-0.3", ("--mu", "0.3"))) != []


def main(argv) -> int:
    if argv != ["--write"]:
        print(__doc__)
        return 2
    import tempfile
    from heapcore.provenance import commit
    with tempfile.TemporaryDirectory() as tmp:
        seeds = {str(s): build_and_measure(s, Path(tmp) / f"seed-{s}") for s in SEEDS}
    spread = {m: float(np.std([v[m] for v in seeds.values()], ddof=1)) for m in MEASURES}
    DATA.write_text(json.dumps({
        "provenance": f"written by `python -m tests.test_reference_heaps --write` at commit {commit()}: "
                      f"`python -m refsolver run {' '.join(FLAGS)} --seed K` for K in {list(SEEDS)}, each "
                      f"measured by postprocess.measure (heapdip-post profile's defaults)",
        "flags": FLAGS, "seeds": seeds, "spread_between_seeds": spread}, indent=1) + "\n")
    print(f"wrote {DATA}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
