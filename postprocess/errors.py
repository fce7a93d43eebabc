"""Errors that the command line turns into one line and a non-zero exit."""
from postprocess.contract import ContractError


class AnalysisError(ValueError):
    """A run that is valid but cannot be measured as asked (too few base contacts, no flank...)."""


class ConfigError(ValueError):
    """A parameter out of range or malformed, found before any work starts."""


USER_ERRORS = (ContractError, AnalysisError, ConfigError)
