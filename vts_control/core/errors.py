"""Errors of the numerical core; every message names the offending value and its limit."""


class VtsError(Exception):
    """Base class of every error this package raises on purpose."""


class ParameterError(VtsError, ValueError):
    """A parameter value is missing, not a number, or outside its allowed range."""

    def __init__(self, name, value, limit):
        self.name = name
        self.value = value
        self.limit = limit
        super().__init__(f'{name} = {value!r} is invalid: {limit}')


class RefusedParameterError(VtsError, ValueError):
    """A node refused a parameter it was given (the text names it, the value and the range)."""


class InfeasibleError(VtsError, ValueError):
    """A requested operating point has no physical solution (e.g. no positive stiffness)."""


class ConfigFileError(VtsError):
    """A configuration file cannot be read or does not have the expected layout."""


class UnstableGainsError(VtsError, ValueError):
    """Gains or observer settings that make the sampled, delayed closed loop unstable."""


class PreviewError(ParameterError):
    """A planned reference (preview) that cannot be used; the last good target stays."""
