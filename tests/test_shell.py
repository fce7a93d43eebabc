"""One shell for every command (heapcore.shell, issue 44): each failure is one line and a status."""
import errno
import io

import pytest

from heapcore.errors import AnalysisError, ConfigError, ContractError, EngineError
from heapcore.shell import run_command


def _raise(e):
    def body():
        raise e
    return body


@pytest.mark.parametrize("error, status, line", [
    (ConfigError("mu = 11.0 must lie in [0, 10]"), 2, "prog: error: mu = 11.0 must lie in [0, 10]"),
    (ContractError("r/run.json: not JSON"), 1, "prog: error: r/run.json: not JSON"),
    (AnalysisError("too few base contacts"), 1, "prog: error: too few base contacts"),
    (EngineError("blow-up at step 3"), 1, "prog: error: blow-up at step 3"),
    (OSError(errno.ENOSPC, "No space left on device", "r/particles.csv"), 1,
     "prog: error: r/particles.csv: No space left on device"),
    (KeyboardInterrupt(), 130, "prog: interrupted"),
])
def test_each_failure_is_one_line_and_its_status(error, status, line):
    err = io.StringIO()
    assert run_command("prog", _raise(error), err) == status
    assert err.getvalue().splitlines() == [line]


def test_the_body_s_own_status_is_kept_and_none_is_zero():
    assert run_command("prog", lambda: 130) == 130 and run_command("prog", lambda: None) == 0


def test_an_error_of_the_code_itself_is_not_hidden():
    with pytest.raises(ZeroDivisionError):
        run_command("prog", lambda: 1 / 0)
