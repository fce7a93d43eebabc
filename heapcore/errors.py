"""heapdip's errors, one module for every package: each message is one line naming the problem.

The first three are the user's (a command line turns them into that line and exit 2, or 1 for
data it cannot read); the engine's end a run as ``failed``.
"""


class ContractError(ValueError):
    """A run directory that breaks the contract; the message names the file and the problem."""


class AnalysisError(ValueError):
    """A run that is valid but cannot be measured as asked (too few base contacts, no flank...)."""


class ConfigError(ValueError):
    """A parameter out of range or malformed, found before any work starts."""


USER_ERRORS = (ContractError, AnalysisError, ConfigError)


class ReleaseError(RuntimeError):
    """A release that would put a particle into another one."""


class EngineError(RuntimeError):
    """The engine met a state it cannot go on from (a NaN, an impossible overlap, a failure
    inside the engine); the message is one line naming it."""
