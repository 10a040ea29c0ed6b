"""Scan points and the line-segment type (lecture 2.3, "Messdatenaggregation").

A range scan gives measuring points i with Cartesian coordinates
(x_i, y_i) = (r_i cos(phi_i), r_i sin(phi_i)) in the sensor frame; with the
sensor pose (x_s, y_s, theta_s) they are placed in the map frame by
x = x_s + cos(theta_s) x_i - sin(theta_s) y_i, y = y_s + sin(theta_s) x_i + cos(theta_s) y_i.

Beams follow REP 117: NaN (no measurement), +inf (no return within range_max)
and -inf (closer than range_min) are invalid, as is any finite value outside
[range_min, range_max]. Invalid beams are skipped and counted, never an error.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from rki_mobile.core.errors import InvalidInput
from rki_mobile.core.geometry2d import Pose2D

__all__ = ["LineSegment", "ScanPoints", "SkipCounts", "scan_to_points", "segments_array",
           "point_segment_distances"]


@dataclass(frozen=True)
class LineSegment:
    """A straight line segment from (x1, y1) to (x2, y2) [m].

    Attributes:
        x1: First endpoint x [m].
        y1: First endpoint y [m].
        x2: Second endpoint x [m].
        y2: Second endpoint y [m].
        n_points: Number of scan points it was fitted to [1] (0 if not fitted).
        rms: Root of the lecture's error epsilon, i.e. RMS orthogonal distance [m].
    """

    x1: float
    y1: float
    x2: float
    y2: float
    n_points: int = 0
    rms: float = 0.0

    @property
    def length(self) -> float:
        """Segment length [m]."""
        return math.hypot(self.x2 - self.x1, self.y2 - self.y1)

    @property
    def angle(self) -> float:
        """Direction angle of the (undirected) line in [-pi/2, pi/2) [rad]."""
        a = math.atan2(self.y2 - self.y1, self.x2 - self.x1)
        return (a + math.pi / 2.0) % math.pi - math.pi / 2.0

    @property
    def midpoint(self) -> tuple[float, float]:
        """Midpoint (x, y) [m]."""
        return 0.5 * (self.x1 + self.x2), 0.5 * (self.y1 + self.y2)

    def as_array(self) -> np.ndarray:
        """Endpoints as [x1, y1, x2, y2], shape (4,) [m]."""
        return np.array([self.x1, self.y1, self.x2, self.y2])

    def transformed(self, pose: Pose2D) -> "LineSegment":
        """This segment (given in the frame of ``pose``) expressed in the parent frame."""
        c, s = math.cos(pose.theta), math.sin(pose.theta)
        return LineSegment(pose.x + c * self.x1 - s * self.y1, pose.y + s * self.x1 + c * self.y1,
                           pose.x + c * self.x2 - s * self.y2, pose.y + s * self.x2 + c * self.y2,
                           self.n_points, self.rms)


@dataclass
class SkipCounts:
    """What the extractors skipped, per reason [1]; never an exception.

    Attributes:
        invalid_beams: NaN/inf/out-of-range beams.
        too_few_points: Candidate lines with fewer than ``min_points`` points.
        degenerate: Fits with a^2 + b^2 = 0 (points collinear with the sensor, or coincident).
        too_short: Lines shorter than ``min_length`` (incl. zero length).
        bad_scans: Scans rejected as a whole (wrong shape, non-finite pose or angles).
    """

    invalid_beams: int = 0
    too_few_points: int = 0
    degenerate: int = 0
    too_short: int = 0
    bad_scans: int = 0

    def add(self, other: "SkipCounts") -> None:
        """Accumulate another set of counts into this one."""
        for k in self.__dataclass_fields__:
            setattr(self, k, getattr(self, k) + getattr(other, k))

    def as_dict(self) -> dict[str, int]:
        """The counts as a plain dict."""
        return {k: int(getattr(self, k)) for k in self.__dataclass_fields__}


@dataclass(frozen=True)
class ScanPoints:
    """The valid points of one scan.

    Attributes:
        local: Points in the sensor frame, shape (N, 2) [m], in beam order.
        world: The same points in the map frame, shape (N, 2) [m].
        beam: Beam index of each point, shape (N,) [1].
        ranges: Range of each point, shape (N,) [m].
        n_beams: Number of beams in the scan [1].
        n_invalid: Beams skipped as invalid [1].
        pose: Sensor pose in the map frame used for ``world``.
    """

    local: np.ndarray
    world: np.ndarray
    beam: np.ndarray
    ranges: np.ndarray
    n_beams: int
    n_invalid: int
    pose: Pose2D = field(default_factory=Pose2D)


def scan_to_points(ranges: np.ndarray, angle_min: float, angle_increment: float,
                   pose: Pose2D | None = None, range_min: float = 0.0,
                   range_max: float = math.inf) -> ScanPoints:
    """Convert a range scan into points (lecture 2.3, Messdatenaggregation).

    Args:
        ranges: Ranges, shape (B,) [m]; NaN/inf per REP 117 allowed.
        angle_min: Bearing of beam 0 in the sensor frame [rad].
        angle_increment: Bearing step between beams [rad] (non-zero).
        pose: Sensor pose in the map frame (identity if None).
        range_min: Smallest valid range [m].
        range_max: Largest valid range [m].

    Returns:
        The valid points; ``n_invalid`` counts the skipped beams.

    Raises:
        InvalidInput: ``ranges`` is not one-dimensional, or an angle or the pose is not finite.
    """
    r = np.asarray(ranges, dtype=float)
    if r.ndim != 1:
        raise InvalidInput(f"ranges must have shape (B,), got {r.shape}")
    if not (math.isfinite(angle_min) and math.isfinite(angle_increment) and angle_increment != 0.0):
        raise InvalidInput(f"angle_min={angle_min}, angle_increment={angle_increment}: "
                           "need finite values and a non-zero increment [rad]")
    pose = pose or Pose2D()
    if not all(math.isfinite(v) for v in (pose.x, pose.y, pose.theta)):
        raise InvalidInput(f"sensor pose {pose} is not finite")
    with np.errstate(invalid="ignore"):
        ok = np.isfinite(r) & (r >= range_min) & (r <= range_max)
    beam = np.flatnonzero(ok)
    rr = r[beam]
    phi = angle_min + angle_increment * beam
    local = np.column_stack((rr * np.cos(phi), rr * np.sin(phi)))
    c, s = math.cos(pose.theta), math.sin(pose.theta)
    world = np.column_stack((pose.x + c * local[:, 0] - s * local[:, 1],
                             pose.y + s * local[:, 0] + c * local[:, 1]))
    return ScanPoints(local, world, beam, rr, int(r.size), int(r.size - beam.size), pose)


def segments_array(segments) -> np.ndarray:
    """Endpoints of LineSegments (or an (S, 4) array) as an (S, 4) float array [m]."""
    if isinstance(segments, np.ndarray):
        return segments.reshape(-1, 4).astype(float)
    return np.array([s.as_array() for s in segments], dtype=float).reshape(-1, 4)


def point_segment_distances(points: np.ndarray, segments: np.ndarray) -> np.ndarray:
    """Euclidean distance of every point to every segment.

    Args:
        points: Shape (P, 2) [m].
        segments: Shape (S, 4) as [x1, y1, x2, y2] [m].

    Returns:
        Distances, shape (P, S) [m].
    """
    p = np.asarray(points, dtype=float).reshape(-1, 1, 2)
    s = np.asarray(segments, dtype=float).reshape(1, -1, 4)
    a, d = s[..., :2], s[..., 2:] - s[..., :2]
    dd = np.maximum((d * d).sum(-1), 1e-300)
    t = np.clip(((p - a) * d).sum(-1) / dd, 0.0, 1.0)
    q = a + t[..., None] * d
    return np.hypot(p[..., 0] - q[..., 0], p[..., 1] - q[..., 1])
