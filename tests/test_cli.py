"""The command line, as a user runs it: outputs written, bad input named in one line."""
import json
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from postprocess.synthetic import synthetic_heap

ROOT = Path(__file__).resolve().parents[1]


def cli(*args, exe=None):
    cmd = [exe] if exe else [sys.executable, "-m", "postprocess"]
    return subprocess.run(cmd + [str(a) for a in args], capture_output=True, text=True, timeout=120)


def test_profile_writes_summary_and_prints_the_table(dip_heap, tmp_path):
    run = tmp_path / "run"
    shutil.copytree(dip_heap, run)
    r = cli("profile", run)
    assert r.returncode == 0, r.stderr
    s = json.loads((run / "summary.json").read_text())
    for key in ("p0_over_max_bins", "p0_over_max_fit", "mass_balance", "height_m", "n_particles",
                "particles_per_bin"):
        assert key in s
    assert set(s["angle_of_repose_deg"]) == {"left", "right", "mean"}
    assert abs(s["p0_over_max_fit"] - 0.75) < 0.02 and abs(s["mass_balance"] - 0.97) < 1e-9
    assert "repose angle" in r.stdout and "p/(g rho h)" in r.stdout
    header = (run / "profile.csv").read_text().splitlines()[0].split(",")
    assert {"x_over_R", "p_N_m", "p_norm", "p_norm_fit", "n_left", "n_right"} <= set(header)
    assert not OLD_DIP_NAMES & set(_keys(s)), "summary.json keeps an old dip name (issue 38: one name)"


OLD_DIP_NAMES = {"dip_ratio_bins", "dip_ratio_bins_se", "dip_ratio_fit", "dip_bins", "dip_fit", "dip"}


def _keys(d):
    """Every key of a nested summary.json."""
    for k, v in d.items():
        yield k
        if isinstance(v, dict):
            yield from _keys(v)


def test_profile_names_the_papers_heap_of_its_kind_and_survives_a_closed_pipe(dip_heap, tmp_path, capsys):
    from postprocess.cli import main
    run = tmp_path / "run"
    shutil.copytree(dip_heap, run)
    assert main(["profile", str(run)]) == 0
    assert "the paper's" not in capsys.readouterr().out  # a synthetic heap is no simulation of the paper's
    meta = json.loads((run / "run.json").read_text())
    (run / "run.json").write_text(json.dumps({**meta, "engine": "refsolver"}))
    assert main(["profile", str(run)]) == 0
    assert "the paper's    wedge 4x5: 23 deg, 0.14 m high, 2600 particles" in capsys.readouterr().out
    meta["particles"]["spec"] = "3x5"
    (run / "run.json").write_text(json.dumps({**meta, "engine": "refsolver"}))
    assert main(["profile", str(run)]) == 0
    assert "the paper's" not in capsys.readouterr().out  # the paper has no heap of 3 x 5 mm
    # `| head`: the reader has gone before the table is printed (the imports take a second)
    p = subprocess.Popen([sys.executable, "-m", "postprocess", "profile", str(run)], stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True)
    p.stdout.close()
    assert p.wait(timeout=120) == 0 and p.stderr.read() == ""  # no BrokenPipeError


def _one_error_line(r):
    assert r.returncode != 0
    assert "Traceback" not in r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1, r.stderr
    assert lines[0].startswith("heapdip-post: error: ")
    return lines[0]


def test_truncated_base_contacts_gives_one_error_line(small_heap):
    f = small_heap / "base_contacts.csv"
    f.write_bytes(f.read_bytes()[:-10])
    line = _one_error_line(cli("profile", small_heap))
    assert "base_contacts.csv" in line and "truncated" in line
    assert not (small_heap / "summary.json").exists()


def test_unknown_contract_version_gives_one_error_line(small_heap):
    meta = json.loads((small_heap / "run.json").read_text())
    meta["contract_version"] = "2.0"
    (small_heap / "run.json").write_text(json.dumps(meta))
    line = _one_error_line(cli("profile", small_heap))
    assert "unknown contract_version '2.0'" in line


def test_a_run_that_is_no_heap_gives_one_error_line(tmp_path):
    run = synthetic_heap(tmp_path / "tiny", base_particles=8)
    line = _one_error_line(cli("profile", run))
    assert "too few" in line or "flank" in line


def test_plot_writes_pngs(small_heap, tmp_path):
    r = cli("plot", small_heap, "--out", tmp_path / "png", "--min-per-bin", "6")
    assert r.returncode == 0, r.stderr
    for name in ("small-profile.png", "small-heap.png"):
        png = (tmp_path / "png" / name).read_bytes()
        assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 10_000


def test_compare_averages_seeds_and_leaves_out_incomplete_runs(tmp_path):
    runs = [synthetic_heap(tmp_path / f"s{k}", base_particles=80, dip=0.2, seed=k) for k in (1, 2, 3)]
    meta = json.loads((runs[2] / "run.json").read_text())
    meta.update(status="interrupted", status_reason="SIGINT at step 10")
    (runs[2] / "run.json").write_text(json.dumps(meta))
    exe = Path(sys.executable).parent / "heapdip-post"  # the console script
    r = cli("compare", *runs, "--out", tmp_path / "cmp", "--min-per-bin", "6",
            exe=str(exe) if exe.exists() else None)
    assert r.returncode == 0, r.stderr
    assert "leaving out" in r.stderr and "interrupted" in r.stderr
    rows = (tmp_path / "cmp" / "compare.csv").read_text().splitlines()
    assert len(rows) == 2  # header + one configuration
    header, row = rows[0].split(","), rows[1].split(",")
    assert row[header.index("runs")] == "2"
    assert float(row[header.index("angle_deg_se")]) > 0
    assert "| synthetic wedge 4x5 | 2 |" in r.stdout
    assert not OLD_DIP_NAMES & {c.removesuffix("_se") for c in header}
    assert "| p(0)/max (bins) | p(0)/max (quartic drawing) |" in r.stdout
    assert (tmp_path / "cmp" / "compare.png").stat().st_size > 10_000


@pytest.mark.parametrize("args, message", [
    (["synthetic", "X", "--dip", "1.5"], "dip must lie in [0, 1)"),
    (["synthetic", "X", "--spec", "4by5"], "particle spec"),
])
def test_bad_synthetic_parameters(tmp_path, args, message):
    r = cli(*[str(tmp_path / a) if a == "X" else a for a in args])
    assert r.returncode != 0 and message in r.stderr and "Traceback" not in r.stderr


def test_profile_of_a_small_heap_notes_the_smaller_bins_and_an_explicit_number_is_kept(tmp_path):
    run = synthetic_heap(tmp_path / "tiny", base_particles=30, seed=5)  # too few for 12 per bin
    r = cli("profile", run)
    assert r.returncode == 0, r.stderr
    s = json.loads((run / "summary.json").read_text())
    assert s["min_per_bin_asked"] == 12 and 1 <= s["min_per_bin"] < 12
    assert f"too few for 12 per bin and half: binned with {s['min_per_bin']}" in r.stdout
    r = cli("profile", run, "--min-per-bin", "12")
    assert r.returncode == 1 and "too few for two bins" in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1


def test_every_command_and_subcommand_prints_the_one_version():
    """issue 38, item 6: --version on refsolver, heapdip-post, the sweep, the LIGGGHTS wrapper
    and each of their subcommands (YADE's: test_yade.py) prints heapdip's one version (pip's
    too) and the commit."""
    import re
    from importlib.metadata import version

    from heapcore import __version__
    line = re.compile(r"\(heapdip %s\), commit ([0-9a-f]{12}(\+dirty)?|unknown)$" % re.escape(__version__))
    assert version("heapdip") == __version__
    py = [sys.executable, "-m"]
    for cmd in ([*py, "refsolver"], [*py, "refsolver", "run"], [*py, "refsolver", "resume"], [*py, "refsolver", "sweep"],
                [*py, "postprocess"], [*py, "postprocess", "profile"], [*py, "postprocess", "stress"],
                [*py, "postprocess", "study"], [*py, "heapcore"], [*py, "heapcore", "sweep"],
                [*py, "liggghts_adapter", "convert"], ["bash", "tools/liggghts_heap.sh"]):
        r = subprocess.run([*cmd, "--version"], cwd=ROOT, capture_output=True, text=True, timeout=60)
        assert r.returncode == 0 and line.search(r.stdout.strip()), (cmd, r.stdout, r.stderr)


def test_a_carpet_is_marked_as_no_heap_and_left_out_of_compare(tmp_path):
    """A 3-degree layer a couple of particles thick is measured, but summary.json, the table and
    the figure say it is no heap, and compare leaves it out, saying why."""
    flat = synthetic_heap(tmp_path / "flat", angle_deg=3.0, base_particles=120, seed=2)
    heap = synthetic_heap(tmp_path / "heap", angle_deg=30.0, base_particles=120, seed=2)
    r = cli("profile", flat)
    assert r.returncode == 0, r.stderr
    s = json.loads((flat / "summary.json").read_text())
    assert s["is_heap"] is False and "flatter than 5" in s["not_a_heap_because"]
    assert "NOT A HEAP" in r.stdout
    assert json.loads((cli("profile", heap), heap / "summary.json")[1].read_text())["is_heap"] is True
    r = cli("compare", flat, heap, "--out", tmp_path / "cmp")
    assert r.returncode == 0, r.stderr
    assert f"leaving out {flat}: not a heap (flanks at" in r.stderr
    assert (tmp_path / "cmp" / "compare.csv").read_text().count("\n") == 2  # the header and the heap


def test_synthetic_names_its_dip_a_depth_and_keeps_the_old_flag(tmp_path):
    """--dip-depth D prescribes p(0)/max = 1 - D; --dip, its old name, gives the same heap."""
    for flag in ("--dip-depth", "--dip"):
        r = cli("synthetic", tmp_path / flag.strip("-"), flag, "0.3", "--base-particles", "120")
        assert r.returncode == 0, r.stderr
    a = (tmp_path / "dip-depth" / "base_contacts.csv").read_bytes()
    assert a == (tmp_path / "dip" / "base_contacts.csv").read_bytes()
    r = cli("profile", tmp_path / "dip-depth", "--min-per-bin", "3")
    fit = json.loads((tmp_path / "dip-depth" / "summary.json").read_text())["p0_over_max_fit"]
    assert r.returncode == 0 and abs(fit - 0.7) < 0.03  # p(0)/max, 1 - the depth


def test_a_table_row_of_one_heap_shows_its_bins_own_uncertainty(tmp_path):
    """Issue 38, item 2: a single heap's p(0)/max from the bins is never printed bare; a row of
    one heap carries that heap's own uncertainty (summary.json's p0_over_max_bins_se, the scatter
    of its bins' base forces), where a row of several carries the standard error over seeds."""
    run = synthetic_heap(tmp_path / "one", base_particles=80, dip=0.2, seed=1)
    r = cli("compare", run, "--out", tmp_path / "cmp", "--min-per-bin", "6")
    assert r.returncode == 0, r.stderr
    assert cli("profile", run, "--min-per-bin", "6").returncode == 0
    own = json.loads((run / "summary.json").read_text())["p0_over_max_bins_se"]
    row = next(line for line in r.stdout.splitlines() if line.startswith("| synthetic"))
    bins = row.split(" | ")[4]
    assert own > 0 and bins.endswith(f" ± {own:.3f}"), (bins, own)
    r = cli("study", run, "--out", tmp_path / "study", "--min-per-bin", "6")
    assert r.returncode == 0, r.stderr
    assert f" ± {own:.3f} |" in (tmp_path / "study" / "table.md").read_text()
