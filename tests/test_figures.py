"""Figures that cannot mislead (issue 38, item 4), integration tier: checked on the drawn
matplotlib artists, not on pixels. Fits are drawn only over the data they fit (flanks between
the heights they were fitted on, the quartic inside the outermost fitted bin and above zero);
the strata have a colour bar; a figure with nothing to show is not written; compare draws no
mean for a kind of one run."""
import matplotlib
import numpy as np
import pytest

import postprocess.plot as plot
from heapcore.contract import read_run
from postprocess.summary import measure
from postprocess.synthetic import synthetic_heap


@pytest.fixture()
def figures(monkeypatch):
    """The figures the plot functions close, kept for inspection."""
    kept = []
    real = plot.plt.close

    def close(fig=None):
        kept.append(fig)
        real(fig)
    monkeypatch.setattr(plot.plt, "close", close)
    return kept


@pytest.fixture(scope="module")
def heap(tmp_path_factory):
    run = read_run(synthetic_heap(tmp_path_factory.mktemp("syn") / "heap", dip=0.25, base_particles=120))
    return run, measure(run, 6)


def _lines(fig):
    return [ln for ax in fig.axes for ln in ax.get_lines()]


def test_flank_fits_are_drawn_only_between_the_heights_they_fit(heap, figures, tmp_path):
    run, m = heap
    plot.plot_heap(run, tmp_path / "heap.png", m)
    flanks = [ln for ln in _lines(figures[-1]) if ln.get_color() == "r"]
    assert len(flanks) == 2
    lo, hi = m.repose.window
    for ln in flanks:
        y = np.asarray(ln.get_ydata())
        assert y.min() >= lo * m.surface.height - 1e-12 and y.max() <= hi * m.surface.height + 1e-12


def test_the_heap_figure_has_a_colour_bar_for_its_strata(heap, figures, tmp_path):
    run, m = heap
    plot.plot_heap(run, tmp_path / "heap.png", m)
    assert any("release time" in ax.get_ylabel() for ax in figures[-1].axes)


def test_the_quartic_is_drawn_inside_its_outermost_bin_and_above_zero(heap, figures, tmp_path):
    run, m = heap
    plot.plot_profile(m, tmp_path / "profile.png")
    fit = next(ln for ln in _lines(figures[-1]) if ln.get_label().startswith("4th-order fit"))
    x, y = np.asarray(fit.get_xdata()), np.asarray(fit.get_ydata())
    outermost = m.profile.s[m.profile.s <= m.profile.fit_extent].max()
    assert np.abs(x).max() <= outermost + 1e-12 and np.nanmin(y) >= 0.0


def test_no_force_chains_without_contacts(heap, tmp_path, capsys):
    from postprocess.cli import main
    run, _ = heap
    assert run.contacts is None and plot.plot_force_chains(run, tmp_path / "chains.png") is None
    assert not (tmp_path / "chains.png").exists()
    assert main(["plot", str(run.path), "--out", str(tmp_path / "figs"), "--min-per-bin", "6"]) == 0
    out = capsys.readouterr().out
    assert "force_chains.png" not in out and not list((tmp_path / "figs").glob("*force_chains*"))


def test_compare_draws_no_mean_for_a_kind_of_one_run(heap, figures, tmp_path):
    run, m = heap
    groups = [{"label": "one heap", "measurements": [m], "angle": 30.0, "angle_se": np.nan,
               "p0_over_max_fit": m.profile.p0_over_max_fit, "p0_over_max_fit_se": np.nan, "paper": None}]
    plot.plot_compare(groups, tmp_path / "compare.png")
    profile_axes = figures[-1].axes[0]
    assert not [ln for ln in profile_axes.get_lines() if ln.get_linestyle() == "-"]
    assert "no mean drawn" in " ".join(t.get_text() for t in profile_axes.get_legend().get_texts())
