"""What YADE's two contact engines (``polygon2d``, ``cgal``) share: the PyRunner's entry point.

A contact engine is called once a step by a PyRunner as ``apply()``; it adds every contact
force to ``O.forces``. A failure it detects (an EngineError) must not escape into YADE's loop,
which would report it as a bare Python error: it is kept in ``error`` and the loop paused, and
``YadeHeap.run`` raises it after the step (the run is then written as failed).
"""
from heapcore.errors import EngineError


class PyRunnerContacts:
    """Base of the contact engines: ``O`` is YADE's Omega; subclasses define ``_apply``."""

    error = None

    def apply(self):
        """The contact forces of this step, added to O.forces (the PyRunner's command)."""
        try:
            self._apply()
        except EngineError as e:
            self.error = str(e)
            self.O.pause()

    def _apply(self):
        raise NotImplementedError
