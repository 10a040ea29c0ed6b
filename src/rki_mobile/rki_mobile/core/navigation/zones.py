"""The four zones around the robot and the obstacle share λ(d) (lecture 2.1).

Lecture 2.1, "Hinderniserkennung und -vermeidung" (after von Puttkamer et al.,
1993): the surroundings of the robot are divided into four zones by the
distance d of the nearest obstacle measured by the sonar ring:

1. collision zone  d < d_c         -> the robot stops,
2. core zone       d_c <= d < d_k  -> pure obstacle avoidance (λ = 1),
3. ring zone       d_k <= d < d_r  -> avoidance and path following blended,
4. outer zone      d >= d_r        -> pure path following (λ = 0),

and the drive command is R = λ(d) R_Hind + (1 - λ(d)) R_Bahn.

Here d is the *gap*: the distance from the robot's circular footprint of radius
R (not from its centre) to the obstacle, so that the zones are rings around the
footprint. In the ring zone λ falls as a raised cosine,

    λ(d) = ½ (1 + cos(π (d - d_k) / (d_r - d_k))),

which is 1 at d = d_k and 0 at d = d_r with zero slope at both borders, so λ
is continuous and continuously differentiable in d.

Obstacle points come from the sonar ring and the laser (lecture 2.2,
"Ultraschall", "Laserscanner"), both in the robot frame (x forward, y left).
A sonar reading only says that the nearest echo lies somewhere on the arc of
its cone at the measured range; :func:`readings_to_points` samples that arc.
Encoding of the ranges as in REP 117: +inf no echo (ignored), -inf closer than
range_min (counted at range_min, i.e. dangerously close), NaN invalid (ignored).
"""
from __future__ import annotations

import enum
import math
from dataclasses import dataclass
from typing import Callable

import numpy as np

from rki_mobile.core.errors import InvalidInput

__all__ = ["Zone", "ZoneConfig", "RangeReadings", "ObstacleReport", "obstacle_share",
           "zone_of", "sonar_readings", "laser_readings", "readings_to_points",
           "nearest_obstacle", "MapFilter"]


class Zone(enum.IntEnum):
    """The four zones of lecture 2.1, ordered from near to far."""

    COLLISION = 0
    CORE = 1
    RING = 2
    OUTER = 3


@dataclass(frozen=True)
class ZoneConfig:
    """Zone borders as gaps from the robot's footprint (lecture 2.1).

    Attributes:
        robot_radius: Radius R of the circular footprint [m], > 0.
        d_collision: Outer border d_c of the collision zone [m], >= 0. Too large
            and the robot stops in every door; too small and the stop comes late.
        d_core: Outer border d_k of the core zone [m], > d_collision.
        d_ring: Outer border d_r of the ring zone [m], > d_core. Larger values
            start the avoidance earlier (smoother, but more detours).
    """

    robot_radius: float = 0.25
    d_collision: float = 0.05
    d_core: float = 0.30
    d_ring: float = 1.00

    def __post_init__(self) -> None:
        vals = (self.robot_radius, self.d_collision, self.d_core, self.d_ring)
        if not all(isinstance(v, (int, float)) and math.isfinite(v) for v in vals):
            raise InvalidInput(f"ZoneConfig values must be finite numbers [m], got {vals}")
        if not (self.robot_radius > 0.0 and 0.0 <= self.d_collision < self.d_core < self.d_ring):
            raise InvalidInput(
                f"ZoneConfig needs robot_radius > 0 and 0 <= d_collision < d_core < d_ring [m], got "
                f"R={self.robot_radius}, d_c={self.d_collision}, d_k={self.d_core}, d_r={self.d_ring}")


def zone_of(d: float, cfg: ZoneConfig) -> Zone:
    """The zone an obstacle at gap ``d`` lies in (lecture 2.1, the four zones).

    Args:
        d: Gap between footprint and obstacle [m]; +inf if there is none; NaN is
            treated as "inside the collision zone" (fail safe).
        cfg: Zone borders.
    """
    if not d >= cfg.d_collision:  # also catches NaN
        return Zone.COLLISION
    if d < cfg.d_core:
        return Zone.CORE
    if d < cfg.d_ring:
        return Zone.RING
    return Zone.OUTER


def obstacle_share(d: float, cfg: ZoneConfig) -> float:
    """The obstacle share λ(d) of the drive command (lecture 2.1, R = λ R_Hind + (1-λ) R_Bahn).

    λ = 1 in the collision and core zones, the raised cosine
    ½ (1 + cos(π (d - d_k) / (d_r - d_k))) in the ring zone, 0 in the outer zone.

    Args:
        d: Gap between footprint and nearest obstacle [m] (+inf: none; NaN: λ = 1).
        cfg: Zone borders.

    Returns:
        λ in [0, 1] [1].
    """
    if not d >= cfg.d_core:
        return 1.0
    if d >= cfg.d_ring:
        return 0.0
    u = (d - cfg.d_core) / (cfg.d_ring - cfg.d_core)
    return 0.5 * (1.0 + math.cos(math.pi * u))


@dataclass(frozen=True)
class RangeReadings:
    """One scan of range beams in the robot frame (sonar ring or laser).

    Attributes:
        stamp: Time of the scan [s].
        source: Name of the source ("sonar", "laser", ...), used for the timeouts.
        origins: Beam origins in the robot frame, shape (K, 2) [m].
        bearings: Beam directions in the robot frame, shape (K,) [rad].
        ranges: Measured ranges from each origin, shape (K,) [m], REP 117 encoded.
        half_cone: Half opening angle of each beam [rad] (0 for a laser).
        range_min: Smallest valid range [m].
        range_max: Largest valid range [m].
    """

    stamp: float
    source: str
    origins: np.ndarray
    bearings: np.ndarray
    ranges: np.ndarray
    half_cone: float
    range_min: float
    range_max: float

    def __post_init__(self) -> None:
        if not (isinstance(self.stamp, (int, float)) and math.isfinite(self.stamp)):
            raise InvalidInput(f"{self.source}: stamp must be a finite time [s], got {self.stamp!r}")
        o = np.asarray(self.origins, dtype=float).reshape(-1, 2)
        b = np.asarray(self.bearings, dtype=float).reshape(-1)
        r = np.asarray(self.ranges, dtype=float).reshape(-1)
        if not (len(o) == len(b) == len(r)):
            raise InvalidInput(f"{self.source}: origins {len(o)}, bearings {len(b)} and ranges {len(r)} "
                               "must have the same length")
        if not (np.all(np.isfinite(o)) and np.all(np.isfinite(b))):
            raise InvalidInput(f"{self.source}: beam origins and bearings must be finite")
        if not (math.isfinite(self.range_min) and math.isfinite(self.range_max)
                and 0.0 <= self.range_min < self.range_max):
            raise InvalidInput(f"{self.source}: need 0 <= range_min < range_max [m], got "
                               f"{self.range_min}, {self.range_max}")
        if not (math.isfinite(self.half_cone) and 0.0 <= self.half_cone < math.pi / 2):
            raise InvalidInput(f"{self.source}: half_cone must be in [0, pi/2) [rad], got {self.half_cone}")
        object.__setattr__(self, "origins", o)
        object.__setattr__(self, "bearings", b)
        object.__setattr__(self, "ranges", r)


def sonar_readings(stamp: float, bearings: np.ndarray, ranges: np.ndarray, ring_radius: float,
                   cone_angle: float, range_min: float, range_max: float) -> RangeReadings:
    """Readings of a sonar ring whose transducers sit on a circle and look radially outward.

    Args:
        stamp: Time of the reading [s].
        bearings: Sensor bearings relative to the heading, shape (K,) [rad].
        ranges: Ranges from each transducer, shape (K,) [m], REP 117 encoded.
        ring_radius: Distance of the transducers from the robot centre [m].
        cone_angle: Full opening angle of each cone [rad].
        range_min: Minimum range [m].
        range_max: Maximum range [m].
    """
    b = np.asarray(bearings, dtype=float).reshape(-1)
    origins = ring_radius * np.column_stack((np.cos(b), np.sin(b)))
    return RangeReadings(float(stamp), "sonar", origins, b, np.asarray(ranges, dtype=float),
                         0.5 * float(cone_angle), float(range_min), float(range_max))


def laser_readings(stamp: float, angle_min: float, angle_increment: float, ranges: np.ndarray,
                   range_min: float, range_max: float, mount_x: float = 0.0, mount_y: float = 0.0,
                   mount_yaw: float = 0.0) -> RangeReadings:
    """Readings of a laser scanner (sensor_msgs/LaserScan layout) mounted on the robot.

    Args:
        stamp: Time of the scan [s].
        angle_min: Angle of the first beam in the scanner frame [rad].
        angle_increment: Angle between beams [rad].
        ranges: Ranges, shape (K,) [m], REP 117 encoded.
        range_min: Minimum range [m].
        range_max: Maximum range [m].
        mount_x: Scanner position in the robot frame [m].
        mount_y: Scanner position in the robot frame [m].
        mount_yaw: Scanner yaw in the robot frame [rad].
    """
    r = np.asarray(ranges, dtype=float).reshape(-1)
    b = mount_yaw + angle_min + angle_increment * np.arange(len(r))
    origins = np.tile([mount_x, mount_y], (len(r), 1)).astype(float)
    return RangeReadings(float(stamp), "laser", origins, b, r, 0.0, float(range_min), float(range_max))


def readings_to_points(readings: RangeReadings, arc_samples: int = 5) -> tuple[np.ndarray, np.ndarray]:
    """Obstacle points in the robot frame from one scan.

    A laser beam gives one point. A sonar beam with half cone β gives
    ``arc_samples`` points on the arc of radius r from -β to +β, since its echo
    may come from anywhere in the cone (lecture 2.2, "Ultraschall": wide beam).

    Args:
        readings: The scan.
        arc_samples: Points per sonar arc [1], >= 1 (odd keeps the beam centre).

    Returns:
        (points, beam): points of shape (P, 2) [m] and the beam index of each, (P,).
    """
    r = readings.ranges.copy()
    r[np.isneginf(r)] = readings.range_min
    ok = np.isfinite(r) & (r <= readings.range_max)
    idx = np.nonzero(ok)[0]
    if len(idx) == 0:
        return np.zeros((0, 2)), np.zeros(0, dtype=int)
    n = max(1, int(arc_samples)) if readings.half_cone > 0.0 else 1
    offs = np.linspace(-readings.half_cone, readings.half_cone, n) if n > 1 else np.zeros(1)
    ang = (readings.bearings[idx][:, None] + offs[None, :]).reshape(-1)
    rr = np.repeat(r[idx], n)
    org = np.repeat(readings.origins[idx], n, axis=0)
    pts = org + rr[:, None] * np.column_stack((np.cos(ang), np.sin(ang)))
    return pts, np.repeat(idx, n)


@dataclass(frozen=True)
class ObstacleReport:
    """The nearest obstacle seen by the fused sensors (robot frame).

    Attributes:
        d: Gap between the footprint and the nearest point [m] (+inf if none; may
            be negative if a point lies inside the footprint).
        bearing: Bearing of that point from the robot centre [rad] (0 if none).
        point: The nearest point (x, y) in the robot frame [m] (nan if none).
        source: Source of the nearest point ("" if none).
        n_points: Number of points considered [1].
    """

    d: float
    bearing: float
    point: tuple[float, float]
    source: str
    n_points: int


def nearest_obstacle(points: np.ndarray, sources: list[str] | np.ndarray, robot_radius: float
                     ) -> ObstacleReport:
    """Nearest obstacle point of the fused sonar and laser points.

    The gap of a point p is ||p|| - R: its distance from the circular footprint.

    Args:
        points: Points in the robot frame, shape (P, 2) [m].
        sources: Source name of each point, length P.
        robot_radius: Footprint radius R [m].
    """
    p = np.asarray(points, dtype=float).reshape(-1, 2)
    if len(p) == 0:
        return ObstacleReport(math.inf, 0.0, (math.nan, math.nan), "", 0)
    dist = np.hypot(p[:, 0], p[:, 1])
    i = int(np.argmin(dist))
    return ObstacleReport(float(dist[i] - robot_radius), float(math.atan2(p[i, 1], p[i, 0])),
                          (float(p[i, 0]), float(p[i, 1])), str(sources[i]), len(p))


class MapFilter:
    """Separates obstacles that the map already knows from unmapped ones (lecture 2.1).

    The lecture's obstacle avoidance is for "Hindernisse, die nicht in seinem
    Umweltmodell verzeichnet sind": walls and furniture of the map are already
    avoided by the planned path. A point counts as *known* if it lies within
    ``tolerance`` of the map geometry; a sonar beam counts as known if any point
    of its arc does (its echo may come from anywhere on the arc).

    Args:
        clearance: Function mapping world points (P, 2) [m] to their distance to
            the mapped geometry (P,) [m], e.g. ``PolygonMap.clearance``.
        tolerance: Distance below which a point is explained by the map [m]; it
            must cover the localization error plus the range noise.
    """

    def __init__(self, clearance: Callable[[np.ndarray], np.ndarray], tolerance: float = 0.15) -> None:
        if not (math.isfinite(tolerance) and tolerance >= 0.0):
            raise InvalidInput(f"MapFilter tolerance must be finite and >= 0 [m], got {tolerance}")
        self.clearance = clearance
        self.tolerance = float(tolerance)

    def unknown_mask(self, points_robot: np.ndarray, beams: np.ndarray, pose: tuple[float, float, float]
                     ) -> np.ndarray:
        """True for the points whose beam is not explained by the map, shape (P,).

        Args:
            points_robot: Points in the robot frame, shape (P, 2) [m].
            beams: Beam index of each point (points of one beam share it), shape (P,).
            pose: Robot pose (x [m], y [m], θ [rad]) in the map frame.
        """
        p = np.asarray(points_robot, dtype=float).reshape(-1, 2)
        if len(p) == 0:
            return np.zeros(0, dtype=bool)
        c, s = math.cos(pose[2]), math.sin(pose[2])
        w = np.column_stack((pose[0] + c * p[:, 0] - s * p[:, 1], pose[1] + s * p[:, 0] + c * p[:, 1]))
        known_pt = np.asarray(self.clearance(w), dtype=float) <= self.tolerance
        b = np.asarray(beams)
        known_beam = np.zeros(int(b.max()) + 1, dtype=bool)
        np.logical_or.at(known_beam, b, known_pt)
        return ~known_beam[b]
