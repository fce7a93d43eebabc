"""Progress lines in a log (issue 38, item 7): on a terminal one line overwritten with \\r; on a
stream that is not one (a file, a pipe, io.StringIO) one line per update, ending in \\n, at most
every LOG_EVERY s, the first and the last always written. A fake clock: no sleeping."""
import io
from types import SimpleNamespace

from heapcore.progress import LOG_EVERY, Progress, StatusLine


class Terminal(io.StringIO):
    def isatty(self):
        return True


class Clock:
    def __init__(self):
        self.t = 0.0

    def __call__(self):
        return self.t


def test_a_log_gets_one_line_per_update_throttled_first_and_last_kept():
    out, clock = io.StringIO(), Clock()
    line = StatusLine(out, every=1.0, log_every=30.0, clock=clock)
    for second in range(0, 101):  # an update a second for 100 s
        clock.t = float(second)
        line.show(f"update {second}   ")
    line.end()
    text = out.getvalue()
    assert "\r" not in text and text.endswith("\n")
    assert text.splitlines() == ["update 0", "update 30", "update 60", "update 90", "update 100"]


def test_a_log_does_not_repeat_the_last_line_already_written():
    out, clock = io.StringIO(), Clock()
    line = StatusLine(out, log_every=30.0, clock=clock)
    line.show("first")
    clock.t = 30.0
    line.show("last")
    line.end()
    assert out.getvalue() == "first\nlast\n"


def test_a_terminal_gets_one_line_overwritten_with_cr():
    out, clock = Terminal(), Clock()
    line = StatusLine(out, every=1.0, log_every=30.0, clock=clock)
    for second in range(0, 5):
        clock.t = float(second)
        line.show(f"update {second}")
        clock.t += 0.5
        line.show("too soon")  # within a second of the last: not written
    line.end()
    text = out.getvalue()
    assert text == "".join(f"\rupdate {s}   " for s in range(5)) + "\rtoo soon   \n"
    assert text.count("\n") == 1


def test_no_stream_shows_nothing():
    line = StatusLine(None)
    line.show("x")
    line.end()  # no error


def _sim():
    return SimpleNamespace(time=0.0, dt=1e-5, n_active=0, step=0, particle_steps=0)


def _run(stream, clock, seconds=200):
    """A heap build's progress: an update per simulated second of wall time, then close."""
    sim = _sim()
    bar = Progress(sim, 100, 200.0, 5.0, stream, clock=clock)
    for second in range(1, seconds + 1):
        clock.t = float(second)
        sim.time, sim.step = second * 1e-3, second * 100
        sim.n_active = min(100, second)
        sim.particle_steps += sim.n_active * 100
        bar.update("release")
    bar.close("complete")
    return stream.getvalue()


def test_the_heap_progress_in_a_log_is_one_line_every_log_every_seconds():
    text = _run(io.StringIO(), Clock())
    lines = text.splitlines()
    assert "\r" not in text and text.endswith("\n")
    assert len(lines) == 200 // LOG_EVERY + 2  # the first, one per LOG_EVERY s, the final
    assert lines[0].startswith("release   released 1/100")
    assert all(ln.startswith("release ") for ln in lines[:-1]) and not any(ln != ln.rstrip() for ln in lines)
    assert lines[-1].startswith("done") and "ETA ~-" in lines[-1]


def test_the_heap_progress_on_a_terminal_overwrites_one_line():
    text = _run(Terminal(), Clock())
    assert text.count("\n") == 1 and text.endswith("\n")
    updates = text.rstrip("\n").split("\r")[1:]
    assert len(updates) == 200 + 1  # one a second (every = 1 s), and the final
    assert updates[-1].startswith("done") and "ETA ~-" in updates[-1]


def test_the_sweep_progress_in_a_log_and_on_a_terminal(monkeypatch):
    """The sweep's line (heapcore.ensemble._progress) goes through the same StatusLine."""
    from heapcore import ensemble
    job = SimpleNamespace(work=100.0, state=lambda: "new", work_done=lambda: 10.0)
    executor = SimpleNamespace(running=lambda: 1)
    for stream, want_cr in ((io.StringIO(), False), (Terminal(), True)):
        clock = Clock()
        line = StatusLine(stream, clock=clock)
        for second in range(0, 61, 2):  # the sweep polls every 2 s
            clock.t = float(second)
            ensemble._progress(line, [job], 100.0, 0.0, 0.0, executor)
        line.end()
        text = stream.getvalue()
        assert text.startswith("\rsweep: 0/1 complete" if want_cr else "sweep: 0/1 complete")
        if want_cr:
            assert text.count("\r") == 31 and text.count("\n") == 1
        else:
            assert "\r" not in text and len(text.splitlines()) == 3  # 0 s, 30 s, 60 s
