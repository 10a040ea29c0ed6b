"""The error hierarchy of rki_mobile's core.

Every error says what was wrong and, where it helps, what would be valid.
Nodes catch ``RkiError`` and answer services with the matching error code.
"""
from __future__ import annotations


class RkiError(Exception):
    """Base class of every error raised by rki_mobile's core."""


class InvalidInput(RkiError, ValueError):
    """An argument is malformed, non-finite or out of range."""


class UnknownName(InvalidInput):
    """A name (node, region, object) is not known.

    Attributes:
        name: The name that was asked for.
        valid: The names that would have been accepted.
    """

    def __init__(self, what: str, name: str, valid: list[str]) -> None:
        self.name = name
        self.valid = sorted(valid)
        shown = ", ".join(self.valid[:40]) + (" ..." if len(self.valid) > 40 else "")
        super().__init__(f"unknown {what} '{name}'; known: {shown}")


class NoPathFound(RkiError):
    """No route or path connects start and goal under the given constraints."""
