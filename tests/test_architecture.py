"""The layers of docs/ARCHITECTURE.md, read from the code: which package may import which, that
nothing points outside the repository, and that every polygon engine implements the protocols'
engine interface (heapcore.protocols.Engine)."""
import ast
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
# heapdip's packages, found in the tree: every top-level folder with an __init__.py but the tests
PACKAGES = tuple(sorted(p.parent.name for p in ROOT.glob("*/__init__.py") if p.parent.name != "tests"))
# what each layer may import of heapdip's packages (docs/ARCHITECTURE.md, "Layers")
ALLOWED = {
    "heapcore": {"heapcore"},
    "polycontact": {"heapcore", "polycontact"},
    "refsolver": {"heapcore", "polycontact", "refsolver"},
    "yade_scripts": {"heapcore", "polycontact", "yade_scripts"},
    "liggghts_adapter": {"heapcore", "liggghts_adapter"},
    "postprocess": {"heapcore", "postprocess"},
}


def _imported_packages(path: Path) -> set[str]:
    """heapdip's packages that the module at path imports, anywhere in it (functions included;
    a relative import is its own package's), or runs as ``python -m PACKAGE`` in a subprocess
    (a list or tuple that holds the strings "-m" and then the module)."""
    own = path.relative_to(ROOT).parts[0]
    found = set()
    for node in ast.walk(ast.parse(path.read_text(), filename=str(path))):
        names = []
        if isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            names = [node.module or ""] if node.level == 0 else [own]
        elif isinstance(node, (ast.List, ast.Tuple)):
            words = [e.value for e in node.elts if isinstance(e, ast.Constant) and isinstance(e.value, str)]
            names = [words[k + 1] for k in range(len(words) - 1) if words[k] == "-m"]
        found |= {n.split(".")[0] for n in names if n.split(".")[0] in PACKAGES}
    return found


def test_every_package_of_the_tree_has_its_layer():
    assert set(PACKAGES) == set(ALLOWED), "a package without a layer in docs/ARCHITECTURE.md (ALLOWED)"


# the one crossing, stated in docs/ARCHITECTURE.md: heapdip-post's `liggghts` subcommand runs the
# adapter's conversion in a subprocess (a convenience; postprocess reads none of its files)
CROSSINGS = {"postprocess/commands/liggghts.py": {"liggghts_adapter"}}


@pytest.mark.parametrize("package", sorted(ALLOWED))
def test_each_layer_imports_only_the_layers_below_it(package):
    def beyond(p):
        return _imported_packages(p) - ALLOWED[package] - CROSSINGS.get(str(p.relative_to(ROOT)), set())
    bad = {f"{p.relative_to(ROOT)}: {', '.join(sorted(beyond(p)))}"
           for p in sorted((ROOT / package).rglob("*.py")) if beyond(p)}
    assert not bad, f"imports across the layers: {sorted(bad)}"


def test_the_core_loads_without_numba_or_pandas():
    """heapcore is what YADE's cgal runs import (they must not load numba) and what a LIGGGHTS
    conversion needs: numpy only."""
    code = ("import sys, heapcore.config, heapcore.protocols, heapcore.record, heapcore.resumable, "
            "heapcore.contract, heapcore.ensemble, heapcore.checkpoint, heapcore.snapshots, heapcore.flags, "
            "polycontact.contact_law\n"
            "print(sorted(m for m in ('numba', 'pandas', 'matplotlib', 'refsolver', 'postprocess') if m in sys.modules))")
    r = subprocess.run(["python3", "-c", code], cwd=ROOT, capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stderr[-1500:]
    assert r.stdout.strip() == "[]"


def test_no_file_points_outside_the_repository():
    """docs/model.md is the model statement; nothing refers to the workplace's ../shared/."""
    tracked = subprocess.run(["git", "ls-files"], cwd=ROOT, capture_output=True, text=True).stdout.split()
    if not tracked:
        pytest.skip("not a git checkout")
    hits = [f for f in tracked if (ROOT / f).is_file() and f != "tests/test_architecture.py"
            and "../shared" in (ROOT / f).read_text(errors="replace")]
    assert not hits


def _members(cls: ast.ClassDef) -> set[str]:
    """Methods, properties and the attributes set on self in the methods of a class (AST)."""
    out = {n.name for n in cls.body if isinstance(n, ast.FunctionDef)}
    for node in ast.walk(cls):
        if isinstance(node, ast.Attribute) and isinstance(node.ctx, ast.Store) \
                and isinstance(node.value, ast.Name) and node.value.id == "self":
            out.add(node.attr)
    return out


def test_every_polygon_engine_implements_the_engine_interface():
    """refsolver's Simulation (an instance, by typing's runtime check) and YADE's YadeHeap (its
    source: YADE's modules load only under yade) have every member of heapcore.protocols.Engine."""
    from heapcore.particles import generate
    from heapcore.protocols import Engine
    from refsolver.simulation import Material, Simulation
    sim = Simulation(generate("4x5", 3, 1), Material(), 1e-5, 1e-3)
    assert isinstance(sim, Engine)
    wanted = {n for n in dir(Engine) if not n.startswith("_")} | set(Engine.__annotations__)
    tree = ast.parse((ROOT / "yade_scripts" / "yade_engine.py").read_text())
    yade = next(n for n in tree.body if isinstance(n, ast.ClassDef) and n.name == "YadeHeap")
    assert wanted - _members(yade) == set()
