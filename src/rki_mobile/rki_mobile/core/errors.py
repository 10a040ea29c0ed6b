"""The error hierarchy of rki_mobile's core.

Every error says what was wrong and, where it helps, what would be valid.
Nodes catch ``RkiError`` and answer services with the matching error code.
"""
from __future__ import annotations

import math


class RkiError(Exception):
    """Base class of every error raised by rki_mobile's core."""


class InvalidInput(RkiError, ValueError):
    """An argument is malformed, non-finite or out of range."""


def finite_float(name: str, value: object) -> float:
    """``float(value)`` if it is a finite real number (not a bool), else InvalidInput naming ``name``."""
    if isinstance(value, bool):
        raise InvalidInput(f"{name}={value!r} is invalid; valid: a finite number")
    try:
        v = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise InvalidInput(f"{name}={value!r} is invalid; valid: a finite number") from None
    if not math.isfinite(v):
        raise InvalidInput(f"{name}={value!r} is invalid; valid: a finite number")
    return v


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


class NotPositiveDefinite(InvalidInput):
    """A covariance matrix is not symmetric positive (semi-)definite.

    Attributes:
        field: Name of the offending argument.
        eigenvalues: Eigenvalues of its symmetric part (empty if it was not even square).
    """

    def __init__(self, field: str, problem: str, eigenvalues: tuple[float, ...] = ()) -> None:
        self.field = field
        self.eigenvalues = eigenvalues
        shown = ", ".join(f"{e:.3g}" for e in eigenvalues)
        extra = f" (eigenvalues: {shown})" if eigenvalues else ""
        super().__init__(f"{field}: {problem}{extra}")


class StartBlocked(NoPathFound):
    """The start lies inside a (grown) obstacle or outside the free space.

    Attributes:
        point: The start (x, y) [m].
        clearance: Its distance to the nearest ungrown obstacle [m] (0 inside one).
        robot_radius: The radius it would have needed [m].
    """

    def __init__(self, message: str, point: tuple[float, float] = (0.0, 0.0),
                 clearance: float = 0.0, robot_radius: float = 0.0) -> None:
        super().__init__(message)
        self.point = point
        self.clearance = clearance
        self.robot_radius = robot_radius


class GoalBlocked(StartBlocked):
    """The goal lies inside a (grown) obstacle; attributes as :class:`StartBlocked`."""


class LocalMinimum(NoPathFound):
    """Gradient descent on a potential (lecture 2.4) stopped in a local minimum.

    Attributes:
        position: Where the descent got stuck (x, y) [m].
        distance_to_goal: Its distance to the goal [m].
        iterations: Gradient steps taken.
        path: The partial path up to the minimum, shape (N, 2) [m].
    """

    def __init__(self, message: str, position: tuple[float, float],
                 distance_to_goal: float, iterations: int, path: object = None) -> None:
        super().__init__(message)
        self.position = position
        self.distance_to_goal = distance_to_goal
        self.iterations = iterations
        self.path = path
