"""Reference data (issue 36, item 5), unit tier: the forces of a few contacts at a fixed state,
computed by the whole chain a run uses (the generator's heptagons, ``Material.from_config`` of a
RunConfig, the compiled ``ContactModel``) under each reading of the law, against the numbers
stored in tests/data/reference_contacts.json. Unlike the hand-computed tests of one law
(tests/test_law_readings.py), which take Y_t and the geometry from the code they test, this
fails when any part of the chain changes what it gives: a tangential stiffness 10 % off, a
vertex of the generator, the force point, a reading's switch.

To write the file anew after a change of the physics that is meant (say why in the commit):
    .venv/bin/python -m tests.test_reference_data --write
"""
import json
import sys
from pathlib import Path

import numpy as np
import pytest

from heapcore.config import RunConfig, resolve_law
from heapcore.particles import generate
from polycontact.model import ContactModel, Material

DATA = Path(__file__).parent / "data" / "reference_contacts.json"
READINGS = {"paper1998": {}, "likeliest": {"tangential_damping": 0.25, "tangential_cut": "spring",
                                           "force_point": "centroid"},
            "hgm2014": {"law": "hgm2014"}}
# three 4 x 5 mm heptagons (seed 7): one on the base (overlap 1.9e-9 m^2) and sliding, one on it
# (3.3e-9 m^2) and turning, one beside it (6.9e-9 m^2); two steps, so the tangential history enters
STATE = [(0.0, 0.002389, 0.3, 0.01, -0.02, 0.5), (0.0006, 0.006489, 1.1, -0.02, -0.01, -2.0),
         (0.00432, 0.002889, 2.0, -0.03, 0.0, 1.0)]  # x, y (m), theta (rad), vx, vy (m/s), omega (rad/s)
DT = 1e-5


def evaluate(reading: dict) -> dict:
    """The forces of the reference state after two steps: per particle (Fx, Fy, torque) and
    the base's and the pairs' (A, F_n, F_t, force point) rows, as lists of floats."""
    cfg = resolve_law(RunConfig(**reading))
    model = ContactModel(generate("4x5", len(STATE), 7), Material.from_config(cfg), DT, 1e-3)
    for x, y, th, vx, vy, om in STATE:
        model.activate(x, y, th, vx, vy, om, 0.0)
    vel = np.array([s[3:] for s in STATE])
    model.contact_forces(model.positions().copy(), vel)
    forces = model.contact_forces(model.positions().copy() + DT * vel, vel)
    _, base = model.base_contacts()
    i, j, pairs = model.contacts()
    return {"forces": forces.tolist(), "base": base[:, [0, 2, 3, 4, 5]].tolist(),
            "pairs": [[int(a), int(b), *row[[0, 2, 3, 4, 5]].tolist()] for a, b, row in zip(i, j, pairs)]}


@pytest.fixture(scope="module")
def stored():
    return json.loads(DATA.read_text())


@pytest.mark.parametrize("name", list(READINGS))
def test_the_contact_chain_gives_the_stored_forces(stored, name):
    got, want = evaluate(READINGS[name]), stored["readings"][name]
    assert len(got["pairs"]) == len(want["pairs"]) > 0 and len(got["base"]) == len(want["base"]) > 0
    for key in ("forces", "base", "pairs"):
        np.testing.assert_allclose(np.array(got[key]), np.array(want[key]), rtol=1e-9, atol=1e-15, err_msg=key)


def test_a_tangential_stiffness_ten_percent_off_is_caught(stored, monkeypatch):
    """What the test above guards against, shown once: Y_t = 2/7 Y made 10 % stiffer."""
    import polycontact.model as model_module
    real = model_module.tangential_stiffness
    monkeypatch.setattr(model_module, "tangential_stiffness", lambda Y: 1.1 * real(Y))
    got, want = evaluate(READINGS["paper1998"]), stored["readings"]["paper1998"]
    assert not np.allclose(np.array(got["forces"]), np.array(want["forces"]), rtol=1e-3)


def main(argv) -> int:
    if argv != ["--write"]:
        print(__doc__)
        return 2
    from heapcore.provenance import commit
    DATA.write_text(json.dumps({"provenance": f"written by `python -m tests.test_reference_data --write` at commit "
                                              f"{commit()}; the state and readings are those of this file",
                                "readings": {k: evaluate(v) for k, v in READINGS.items()}}, indent=1) + "\n")
    print(f"wrote {DATA}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
