"""One shell for every heapdip command (issue 44): what a failure prints and the status it exits
with, the same for ``heapdip-post``, ``python -m refsolver``, ``python -m heapcore``,
``python -m liggghts_adapter`` and YADE's ``yade_scripts/heap.py``.

- 2: input the command cannot take (``ConfigError``: a value, a flag, a path), nothing written;
- 1: data it cannot read or measure (``ContractError``, ``AnalysisError``), an engine that failed
  (``EngineError``), or a write that failed (``OSError``: a full disk, a read-only folder);
- 130: Ctrl-C;
- 0: a reader that closed the pipe (``heapdip-post profile RUN | head``) has what it wanted.
Each is one line, ``PROG: error: ...``, never a traceback.
"""
from __future__ import annotations

import os
import sys
from typing import Callable

from heapcore.errors import USER_ERRORS, ConfigError, EngineError

EXIT_DATA, EXIT_INPUT, EXIT_INTERRUPTED = 1, 2, 130


def error_line(prog: str, e: BaseException) -> str:
    """The one line of a failure: an OSError names its file and its reason."""
    if isinstance(e, OSError) and not isinstance(e, ConnectionError):
        what = (f"{e.filename}: " if e.filename else "") + (e.strerror or str(e))
        return f"{prog}: error: {what}"
    return f"{prog}: error: {e}"


def run_command(prog: str, body: Callable[[], int | None], stream=None) -> int:
    """Run ``body`` (the command's work, returning its own status or None for 0) and turn what it
    raises into one line on stderr (or ``stream``) and the status above."""
    err = sys.stderr if stream is None else stream
    try:
        return body() or 0
    except ConfigError as e:
        print(error_line(prog, e), file=err)
        return EXIT_INPUT
    except (*USER_ERRORS, EngineError) as e:
        print(error_line(prog, e), file=err)
        return EXIT_DATA
    except KeyboardInterrupt:
        print(f"{prog}: interrupted", file=err)
        return EXIT_INTERRUPTED
    except BrokenPipeError:
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
    except OSError as e:
        print(error_line(prog, e), file=err)
        return EXIT_DATA
