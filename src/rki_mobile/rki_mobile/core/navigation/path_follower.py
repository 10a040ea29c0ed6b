"""The path controller R_Bahn: pure pursuit on a polyline (lecture 2.1, "Bahnfolgeregelung").

Lecture 2.1 names the path controller R_Bahn as the second part of the drive
command R = λ R_Hind + (1 - λ) R_Bahn; its outputs are the robot's velocity v
and angular velocity ω. This one is pure pursuit: from the robot's projection
onto the path, go the look-ahead distance L along the path to the carrot point
g; with g = (x_g, y_g) in the robot frame the arc through the robot and g has
the curvature

    κ = 2 y_g / (x_g² + y_g²),

and the command is ω = κ v. The speed v is the smallest of the cruise speed,
the curvature limit ω_max / |κ|, and the braking limit sqrt(2 a_dec s_rest)
to the path's end (s_rest the remaining arc length). If the carrot lies more
than ``turn_in_place_angle`` off the heading the robot turns on the spot.

Returning to the path after an avoidance manoeuvre (lecture 2.1: "wieder auf
seine vorgeplante Sollbahn zurückkehren") needs no extra mode: the projection
is searched in a window ahead of the previous one (the progress never runs
backwards), and the carrot, always a point on the path L beyond the
projection, pulls the robot back onto it.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from rki_mobile.core.errors import InvalidInput
from rki_mobile.core.geometry2d import Pose2D, wrap_angle

__all__ = ["PathFollowerConfig", "PathFollower", "PathProjection", "validate_path"]


@dataclass(frozen=True)
class PathFollowerConfig:
    """Parameters of the pure-pursuit path controller.

    Attributes:
        lookahead: Look-ahead distance L [m], > 0. Short: tight tracking but
            oscillation; long: smooth but corners are cut.
        v_max: Cruise speed [m/s], > 0.
        omega_max: Largest angular velocity [rad/s], > 0.
        a_dec: Deceleration used for the braking limit at the end [m/s²], > 0.
        goal_tolerance: Distance to the last vertex at which the path counts as done [m].
        turn_in_place_angle: Heading error above which v = 0 and the robot turns [rad].
        k_turn: Gain of the turn on the spot, ω = k_turn · heading error [1/s].
        search_window: Arc length ahead of the last projection searched for the new one [m].
    """

    lookahead: float = 0.5
    v_max: float = 0.5
    omega_max: float = 1.5
    a_dec: float = 0.5
    goal_tolerance: float = 0.1
    turn_in_place_angle: float = math.radians(60.0)
    k_turn: float = 2.0
    search_window: float = 3.0

    def __post_init__(self) -> None:
        for name in ("lookahead", "v_max", "omega_max", "a_dec", "goal_tolerance", "k_turn",
                     "search_window", "turn_in_place_angle"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0.0):
                raise InvalidInput(f"PathFollowerConfig.{name} must be finite and > 0, got {v!r}")


def validate_path(path: np.ndarray) -> np.ndarray:
    """Check a polyline and drop repeated vertices.

    Args:
        path: Vertices, shape (N, 2) [m], N >= 2, finite, with positive length.

    Returns:
        The cleaned vertices, shape (M, 2) [m], M >= 2 (a read-only copy).

    Raises:
        InvalidInput: Wrong shape, NaN/inf, fewer than two distinct vertices.
    """
    try:
        p = np.array(path, dtype=float)
    except (TypeError, ValueError) as exc:
        raise InvalidInput(f"path must be an (N, 2) array of numbers [m]: {exc}") from None
    if p.ndim != 2 or p.shape[1] != 2 or len(p) < 2:
        raise InvalidInput(f"path must have shape (N, 2) with N >= 2, got {p.shape}")
    bad = ~np.all(np.isfinite(p), axis=1)
    if np.any(bad):
        raise InvalidInput(f"path vertex {int(np.argmax(bad))} is not finite: {p[int(np.argmax(bad))].tolist()}")
    keep = np.ones(len(p), dtype=bool)
    keep[1:] = np.hypot(*np.diff(p, axis=0).T) > 1e-9
    p = p[keep]
    if len(p) < 2:
        raise InvalidInput("path has zero length (all vertices coincide)")
    p.setflags(write=False)
    return p


@dataclass(frozen=True)
class PathProjection:
    """Where the robot is relative to the path.

    Attributes:
        s: Arc length of the projection point from the path's start [m].
        cross_track: Distance of the robot from the path [m].
        point: The projection point (x, y) [m].
        remaining: Arc length from the projection to the end [m].
    """

    s: float
    cross_track: float
    point: tuple[float, float]
    remaining: float


class PathFollower:
    """Pure pursuit along a fixed polyline (R_Bahn of lecture 2.1).

    Args:
        path: Vertices, shape (N, 2) [m] (checked with :func:`validate_path`).
        config: Controller parameters.
    """

    def __init__(self, path: np.ndarray, config: PathFollowerConfig | None = None) -> None:
        self.config = config or PathFollowerConfig()
        self.path = validate_path(path)
        seg = np.diff(self.path, axis=0)
        self._len = np.hypot(seg[:, 0], seg[:, 1])
        self._cum = np.concatenate(([0.0], np.cumsum(self._len)))
        self._s = 0.0

    @property
    def length(self) -> float:
        """Arc length of the path [m]."""
        return float(self._cum[-1])

    @property
    def progress(self) -> float:
        """Arc length of the last projection [m] (never decreases)."""
        return self._s

    def point_at(self, s: float) -> np.ndarray:
        """The path point at arc length s (clamped to [0, length]), shape (2,) [m]."""
        s = min(max(s, 0.0), self.length)
        i = int(np.clip(np.searchsorted(self._cum, s, side="right") - 1, 0, len(self._len) - 1))
        t = (s - self._cum[i]) / self._len[i]
        return self.path[i] + t * (self.path[i + 1] - self.path[i])

    def points_at(self, s: np.ndarray) -> np.ndarray:
        """The path points at the arc lengths s (each clamped to [0, length]), shape (K, 2) [m]."""
        ss = np.clip(np.asarray(s, dtype=float).reshape(-1), 0.0, self.length)
        i = np.clip(np.searchsorted(self._cum, ss, side="right") - 1, 0, len(self._len) - 1)
        t = (ss - self._cum[i]) / self._len[i]
        return self.path[i] + t[:, None] * (self.path[i + 1] - self.path[i])

    def distance_to_path(self, points: np.ndarray) -> np.ndarray:
        """Distance of each point to the whole polyline, shape (P,) [m]."""
        q = np.asarray(points, dtype=float).reshape(-1, 2)
        a, b = self.path[:-1], self.path[1:]
        d = b - a
        t = np.clip(((q[:, None, :] - a[None]) * d[None]).sum(-1) / (self._len ** 2)[None], 0.0, 1.0)
        near = a[None] + t[..., None] * d[None]
        return np.min(np.hypot(*(q[:, None, :] - near).transpose(2, 0, 1)), axis=1)

    def project(self, x: float, y: float, update: bool = True) -> PathProjection:
        """Project (x, y) onto the path within the search window ahead of the last projection.

        Args:
            x: Robot position x [m].
            y: Robot position y [m].
            update: Store the new progress (it never decreases).
        """
        c = self.config
        lo = int(np.clip(np.searchsorted(self._cum, self._s, side="right") - 1, 0, len(self._len) - 1))
        hi = int(np.clip(np.searchsorted(self._cum, self._s + c.search_window, side="right"), lo + 1,
                         len(self._len)))
        a, b = self.path[lo:hi], self.path[lo + 1:hi + 1]
        d = b - a
        ll = self._len[lo:hi]
        # the projection may not step back behind the last progress: clamp t from below
        t_lo = np.clip((self._s - self._cum[lo:hi]) / ll, 0.0, 1.0)
        t = np.clip(((x - a[:, 0]) * d[:, 0] + (y - a[:, 1]) * d[:, 1]) / (ll * ll), t_lo, 1.0)
        qx, qy = a[:, 0] + t * d[:, 0], a[:, 1] + t * d[:, 1]
        dist = np.hypot(x - qx, y - qy)
        s_all = self._cum[lo:hi] + t * ll
        k = int(np.argmin(dist))
        s_new, ct, pt = max(float(s_all[k]), self._s), float(dist[k]), (float(qx[k]), float(qy[k]))
        if update:
            self._s = s_new
        return PathProjection(s_new, ct, pt, self.length - s_new)

    def carrot(self, projection: PathProjection) -> np.ndarray:
        """The look-ahead point: L along the path beyond the projection, shape (2,) [m]."""
        return self.point_at(projection.s + self.config.lookahead)

    def done(self, pose: Pose2D) -> bool:
        """True when the robot is within goal_tolerance of the last vertex."""
        g = self.path[-1]
        return math.hypot(pose.x - g[0], pose.y - g[1]) <= self.config.goal_tolerance

    def command(self, pose: Pose2D) -> tuple[float, float, PathProjection, np.ndarray]:
        """R_Bahn: the pure-pursuit command for the current pose.

        Args:
            pose: Robot pose in the path's frame [m, m, rad].

        Returns:
            (v [m/s], ω [rad/s], projection, carrot (2,) [m]); (0, 0) once done.
        """
        c = self.config
        proj = self.project(pose.x, pose.y)
        goal = self.path[-1]
        if self.done(pose):
            return 0.0, 0.0, proj, goal.copy()
        g = self.carrot(proj)
        dist_goal = math.hypot(goal[0] - pose.x, goal[1] - pose.y)
        if proj.remaining < c.lookahead or dist_goal < c.lookahead:
            g = goal
        dx, dy = g[0] - pose.x, g[1] - pose.y
        ct, st = math.cos(pose.theta), math.sin(pose.theta)
        xg, yg = ct * dx + st * dy, -st * dx + ct * dy
        alpha = math.atan2(yg, xg)
        if abs(alpha) > c.turn_in_place_angle:
            w = max(-c.omega_max, min(c.omega_max, c.k_turn * alpha))
            return 0.0, w, proj, g
        l2 = xg * xg + yg * yg
        kappa = 2.0 * yg / l2 if l2 > 1e-12 else 0.0
        rest = max(0.0, min(proj.remaining, dist_goal) - 0.5 * c.goal_tolerance)
        v = min(c.v_max, math.sqrt(2.0 * c.a_dec * rest) + 0.05)
        if abs(kappa) > 1e-9:
            v = min(v, c.omega_max / abs(kappa))
        w = kappa * v
        return v, max(-c.omega_max, min(c.omega_max, w)), proj, g


def heading_error_to(pose: Pose2D, point: np.ndarray) -> float:
    """Bearing of ``point`` (2,) [m] seen from ``pose`` relative to its heading [rad]."""
    return wrap_angle(math.atan2(point[1] - pose.y, point[0] - pose.x) - pose.theta)
