"""Small planar helpers shared by the localization core (Lecture 2.2, Odometrie).

Angles are in radians, lengths in metres. Everything here is plain Python for
speed on scalars (a numpy call costs about a microsecond even on a 2-vector).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

__all__ = ["Pose2D", "wrap_angle"]

_TWO_PI = 2.0 * math.pi


def wrap_angle(angle: float) -> float:
    """Wrap an angle into [-pi, pi).

    Args:
        angle: Any finite angle [rad].

    Returns:
        The equivalent angle in [-pi, pi) [rad].
    """
    return (angle + math.pi) % _TWO_PI - math.pi


@dataclass(frozen=True)
class Pose2D:
    """A planar pose in some frame.

    Attributes:
        x: Position x [m].
        y: Position y [m].
        theta: Heading, counter-clockwise from the x axis [rad].
    """

    x: float = 0.0
    y: float = 0.0
    theta: float = 0.0
