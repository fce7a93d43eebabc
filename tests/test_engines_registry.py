"""Engines registered by name (issue 36, item 1): the sweep runs a fourth engine defined in the
test directory, and the analysis measures its heaps, with nothing in heapcore/ or postprocess/
naming it; the three built-in engines come from the entry-point group heapdip.engines."""
import ast
import subprocess
import sys
from pathlib import Path

import pytest

from heapcore import engines
from heapcore.ensemble import expand, run_sweep
from heapcore.contract import read_run
from heapcore.errors import ConfigError
from postprocess.study import Study
from tests.toy_engine import ENGINE as TOY

ROOT = Path(__file__).resolve().parents[1]


def test_the_built_in_engines_are_found_through_their_entry_points():
    assert {"refsolver", "yade", "liggghts"} <= set(engines.names())
    assert engines.get("refsolver").resumes(None) and engines.get("liggghts").binaries == ("liggghts", "lmp")
    assert engines.get("lammps") is None


@pytest.fixture
def toy_registered():
    engines.register(TOY)
    yield TOY
    engines._REGISTRY.pop("toy", None)


def _sweep_file(tmp_path, body: str) -> Path:
    f = tmp_path / "toy.toml"
    f.write_text(f'[sweep]\nout = "{tmp_path / "runs"}"\nseeds = [1, 2]\n' + body)
    return f


def test_a_fourth_engine_is_swept_and_measured(tmp_path, toy_registered):
    f = _sweep_file(tmp_path, '[[config]]\nname = "toy-heap"\nengine = "toy"\nangle = 25.0\n')
    jobs = expand(f)
    assert [(j.engine, j.seed, j.cfg.angle) for j in jobs] == [("toy", 1, 25.0), ("toy", 2, 25.0)]
    counts = run_sweep(f, workers=2, stream=None, poll=0.05)
    assert counts == {"complete": 2}
    study = Study(min_per_bin=3).compute([read_run(tmp_path / "runs" / "toy-heap" / f"seed-{s}") for s in (1, 2)])
    assert len(study.table) == 1 and int(study.table["runs"].iloc[0]) == 2
    assert abs(float(study.per_run["angle_deg"].mean()) - 25.0) < 1.0  # the toy's flanks, measured


def test_a_fourth_engines_bad_config_is_one_line_naming_the_file(tmp_path, toy_registered):
    f = _sweep_file(tmp_path, '[[config]]\nname = "steep"\nengine = "toy"\nangle = 80.0\n')
    with pytest.raises(ConfigError, match=r"toy.toml: config 'steep': angle = 80.0 must be from 5 to 60 degrees"):
        expand(f)
    f = _sweep_file(tmp_path, '[[config]]\nname = "odd"\nengine = "toy"\nmu = 0.3\n')
    with pytest.raises(ConfigError, match="unknown toy key"):
        expand(f)


ENGINE_NAMES = {"refsolver", "yade", "liggghts"}
# where the core may hold an engine's name as a value: the sweep file's default engine, and the
# provenance record (the packages whose versions it notes; inside YADE no git call)
CORE_MAY_NAME = {("ensemble.py", "DEFAULT_ENGINE"), ("ensemble.py", "Job"), ("provenance.py", "code"),
                 ("provenance.py", "commit")}


def _named_values(path: Path):
    """(enclosing top-level name, value) of every string constant in the code of path that is an
    engine's name (docstrings, comments and messages are text: a message is never exactly a name)."""
    import ast
    tree = ast.parse(path.read_text())
    for top in tree.body:
        owner = getattr(top, "name", None) or next((t.id for t in getattr(top, "targets", []) if hasattr(t, "id")), "")
        for node in ast.walk(top):
            if isinstance(node, ast.Constant) and isinstance(node.value, str) and node.value.lower() in ENGINE_NAMES:
                yield owner, node.value


def test_the_core_holds_no_engine_and_no_engines_defaults():
    """No engine's name as a value in heapcore/'s code but the sweep file's default engine and
    the provenance record; YADE's defaults live in its own package."""
    found = [(f.name, owner, v) for f in sorted((ROOT / "heapcore").glob("*.py")) for owner, v in _named_values(f)
             if (f.name, owner) not in CORE_MAY_NAME]
    assert found == [], found
    from heapcore import config
    assert not hasattr(config, "YadeHeapConfig")  # YADE's defaults: yade_scripts/heap_config.py


def test_the_analysis_asks_no_engine_by_name():
    """postprocess names an engine only as the name of its `liggghts` subcommand, which hands a
    LIGGGHTS output folder to the adapter: nothing it measures depends on which engine ran."""
    found = [(str(f.relative_to(ROOT / "postprocess")), owner, v) for f in sorted((ROOT / "postprocess").rglob("*.py"))
             for owner, v in _named_values(f)]
    assert found == [("cli.py", "main", "liggghts"), ("commands/__init__.py", "COMMANDS", "liggghts"),
                     ("commands/liggghts.py", "add", "liggghts")], found


def test_the_analysis_imports_no_engine_registry():
    """postprocess reads what it needs from run.json and the study tables: it imports nothing of
    heapcore.engines (issue 44), so measuring a run loads no engine's module."""
    for f in sorted((ROOT / "postprocess").rglob("*.py")):
        for node in ast.walk(ast.parse(f.read_text())):
            if isinstance(node, ast.ImportFrom):
                names = [f"{node.module}.{a.name}" for a in node.names]
            elif isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            else:
                continue
            assert not any(n.startswith("heapcore.engines") for n in names), (f.name, names)


def test_a_run_records_its_configuration_and_an_old_one_gets_the_same(tmp_path):
    """run.json records the label and key the studies group by; a run.json written before that
    (the key removed) is grouped the same, since the key is computed again where it is read."""
    import json
    from heapcore.configuration import configuration
    from postprocess.synthetic import synthetic_heap
    run = synthetic_heap(tmp_path / "run", base_particles=30, seed=3)
    meta = json.loads((run / "run.json").read_text())
    recorded = meta.pop("configuration")
    assert (recorded["label"], recorded["key"]) == configuration(meta) == configuration(read_run(run).meta)
    yade = {**meta, "engine": "yade", "yade": {"contact": "polygon2d"}}
    assert configuration(yade)[0].endswith(", polygon2d") and configuration(yade)[1] != configuration(meta)[1]
