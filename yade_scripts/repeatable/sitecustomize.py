"""Loaded by ``tools/yade-repeatable`` (it puts this directory on PYTHONPATH): switches off IPython's
history database before YADE builds its embedded shell.

Why: ``yade`` starts an IPython shell even under ``-x``, and IPython writes its history from a
second thread (``IPythonHistorySavingThread``) that opens SQLite while the main thread goes on.
Which of the two allocates first decides where later objects lie in memory, and YADE's polyhedra
geometry depends on memory addresses (docs/yade.md), so two runs of the same input drifted apart
whenever that race went the other way. Without the thread (and with ``setarch -R``) the same
input in the same environment gives the same files.
"""
try:
    from IPython.core import history as _history
except ImportError:  # no IPython: no history thread either
    pass
else:
    _init = _history.HistoryManager.__init__

    def _init_without_history(self, shell=None, config=None, **traits):
        _init(self, shell=shell, config=config, **dict(traits, enabled=False))

    _history.HistoryManager.__init__ = _init_without_history
