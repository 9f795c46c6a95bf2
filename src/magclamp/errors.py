"""Exceptions of magclamp.

Every exception subclasses both :class:`MagclampError` and the builtin that matches
its meaning, so callers can catch either (the pattern of ``pint.errors``).
"""

from __future__ import annotations

__all__ = [
    "InputError",
    "MagclampError",
    "ModelNotAvailableError",
    "ParameterError",
    "RecordingError",
]


class MagclampError(Exception):
    """Base class of every error raised by magclamp."""


class InputError(MagclampError, ValueError):
    """An argument has the wrong shape, type or value."""


class ParameterError(InputError):
    """A physical parameter is meaningless (e.g. a negative mass)."""


class RecordingError(InputError):
    """A recording file cannot be read or does not hold what was asked for."""


class ModelNotAvailableError(MagclampError, NotImplementedError):
    """The requested model or feature is not available."""


class Cancelled(MagclampError):
    """Work stopped because its caller asked (a ``cancel`` callable returned True)."""
