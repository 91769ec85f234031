"""Errors of the bag tools; each message says what is wrong and what to do."""

from vts_control.core.errors import VtsError


class BagError(VtsError):
    """A bag that cannot be written or read as asked."""
