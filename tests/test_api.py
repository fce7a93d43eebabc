"""docs/api.md's example runs as written (issue 25): the notebook API measures a run as the
command line does, and the doc stays true."""
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_the_documented_example_runs(tmp_path, capsys):
    text = (ROOT / "docs" / "api.md").read_text()
    code = re.search(r"```python\n(.*?)```", text, re.S).group(1)
    exec(compile(code, "docs/api.md", "exec"), {"tmp": tmp_path})
    out = capsys.readouterr().out
    assert "dip p(0)/max (fit):" in out and "a heap? True" in out and "force chains: None" in out
    assert (tmp_path / "vtk" / "particles.vtu").is_file() and not (tmp_path / "chains.png").exists()


def test_measure_takes_a_small_heap_as_the_cli_does(tmp_path):
    """The issue's case: a heap too small for 12 base particles per bin and half raised in
    summary.measure unless given an undocumented flag; postprocess.measure bins it as the CLI."""
    import postprocess
    from postprocess.synthetic import synthetic_heap
    run = postprocess.load(synthetic_heap(tmp_path / "tiny", base_particles=30, seed=5))
    m = postprocess.measure(run)
    assert m.profile.min_per_bin_asked == 12 and 1 <= m.profile.min_per_bin < 12
    assert postprocess.measure(str(run.path)).profile.p0_over_max_fit == m.profile.p0_over_max_fit


def test_measure_gives_what_profile_wrote(tmp_path):
    """issue 38, item 2: a run profiled with other bins than the defaults (--min-per-bin 3)
    measures the same through postprocess.measure in a fresh call as in its summary.json."""
    import json

    import postprocess
    from postprocess.cli import main
    from postprocess.synthetic import synthetic_heap
    path = synthetic_heap(tmp_path / "heap", dip=0.2, base_particles=80, seed=2)
    assert main(["profile", str(path), "--min-per-bin", "3", "--flank-window", "0.1", "0.9"]) == 0
    written = json.loads((path / "summary.json").read_text())
    m = postprocess.measure(postprocess.load(path))
    assert m.profile.min_per_bin == written["min_per_bin"] == 3 and list(m.repose.window) == [0.1, 0.9]
    assert m.profile.p0_over_max_bins == written["p0_over_max_bins"] and m.profile.p0_over_max_fit == written["p0_over_max_fit"]
    assert postprocess.measure(path, min_per_bin=12).profile.min_per_bin == 12  # a number given is kept

