"""The drive control R = λ(d) R_Hind + (1 - λ(d)) R_Bahn with its safety logic (lecture 2.1).

Lecture 2.1, "Hinderniserkennung und -vermeidung": the drive command is the
blend of the avoidance strategy R_Hind and the path controller R_Bahn with the
obstacle share λ(d) of the four zones (:mod:`.zones`); the controlled
quantities are v and ω. Around this blend the :class:`Navigator` adds what a
robot among people needs (lecture 2.1: a person blocking the way is addressed):

* collision zone (any sensed point, mapped or not, closer than d_c to the
  footprint): v = ω = 0 at once, without ramp;
* bumper contact (lecture 2.2, "Taster"): stop, hold ``bumper_hold``, then
  retreat ``retreat_distance`` away from the touched side, then go on;
* stale data: if a required sensor or the pose is older than its timeout (or
  has never arrived) the output is zero until fresh data come;
* blocked way: when the path progress has stalled for ``blocked_time`` while an
  unmapped obstacle is in the core or collision zone, the step carries an
  announcement text (for a speech or display output), the robot waits
  ``wait_time`` stopped, and if the way is still blocked it asks for a replan
  (:attr:`AvoidanceState.replan_requested`, :meth:`Navigator.blocking_points`);
* limits: |v| <= v_max, |ω| <= ω_max, and speed *increases* limited to
  a_max·Δt and α_max·Δt per step (decreases are passed on at once).

Only obstacles that the map does not explain (:class:`.zones.MapFilter`) set
the zone and λ; all sensed points enter R_Hind's free distances and the
collision zone. All times are float seconds from the data's stamps.
"""
from __future__ import annotations

import enum
import math
from dataclasses import dataclass, field
from typing import Mapping

import numpy as np

from rki_mobile.core.errors import InvalidInput
from rki_mobile.core.geometry2d import Pose2D, wrap_angle
from rki_mobile.core.navigation.avoidance import AvoidanceConfig, avoidance_command
from rki_mobile.core.navigation.path_follower import PathFollower, PathFollowerConfig, validate_path
from rki_mobile.core.navigation.zones import (MapFilter, RangeReadings, Zone, ZoneConfig,
                                              nearest_obstacle, obstacle_share, readings_to_points,
                                              zone_of)
from rki_mobile.core.planning.polygon_map import PolygonMap

__all__ = ["Mode", "NavigatorConfig", "AvoidanceState", "Navigator", "PathRejected",
           "DEFAULT_ANNOUNCEMENT"]

DEFAULT_ANNOUNCEMENT = ("Entschuldigung, Sie stehen mir im Weg. Bitte lassen Sie mich vorbei. "
                        "(Excuse me, you are blocking my way. Please let me pass.)")


class PathRejected(InvalidInput):
    """A path was refused (it comes too close to a mapped obstacle).

    Attributes:
        clearance: Smallest distance of the path to the map's obstacles [m].
        required: The clearance it would have needed [m].
        where: A path point (x, y) [m] where the clearance is smallest.
    """

    def __init__(self, message: str, clearance: float, required: float, where: tuple[float, float]) -> None:
        super().__init__(message)
        self.clearance = clearance
        self.required = required
        self.where = where


class Mode(enum.Enum):
    """What the navigator does in a step."""

    IDLE = "idle"                  # no path
    FOLLOW = "follow"              # outer zone: R_Bahn only
    BLEND = "blend"                # ring zone: λ R_Hind + (1-λ) R_Bahn
    AVOID = "avoid"                # core zone: R_Hind only
    STOP = "stop"                  # collision zone
    RETREAT = "retreat"            # after a bumper contact
    STALE = "stale"                # sensor or pose data too old
    WAIT_BLOCKED = "wait_blocked"  # announced, waiting for the way to clear
    REPLAN = "replan"              # still blocked: a new path is needed
    GOAL_REACHED = "goal_reached"  # end of the path


@dataclass(frozen=True)
class NavigatorConfig:
    """Parameters of the navigator (defaults fit the lecture robot: R = 0.25 m, 0.5 m/s).

    Attributes:
        zones: Zone borders (lecture 2.1).
        follower: R_Bahn parameters.
        avoidance: R_Hind parameters.
        v_max: Output speed limit [m/s].
        omega_max: Output angular speed limit [rad/s].
        a_max: Limit of speed increases [m/s²].
        alpha_max: Limit of angular speed increases [rad/s²].
        sensor_timeouts: Required sources and their timeouts [s]; a source missing
            for longer stops the robot. About 3 periods is a good value.
        pose_timeout: Timeout of the pose [s].
        max_future: Stamps further than this ahead of ``now`` are refused [s].
        blocked_time: Stall time with a near obstacle before the announcement [s].
        blocked_progress: Path progress that counts as "not stalled" [m].
        wait_time: Waiting time after the announcement before a replan request [s].
        stall_time: Stall time after which a replan is requested in any case [s].
        announcement: Text emitted when the way is blocked.
        bumper_hold: Standstill after a contact before the retreat [s].
        retreat_speed: Speed of the retreat [m/s], > 0.
        retreat_distance: Length of the retreat [m].
        arc_samples: Points per sonar arc [1].
        map_tolerance: Distance at which a point is explained by the map [m].
    """

    zones: ZoneConfig = field(default_factory=ZoneConfig)
    follower: PathFollowerConfig = field(default_factory=PathFollowerConfig)
    avoidance: AvoidanceConfig = field(default_factory=AvoidanceConfig)
    v_max: float = 0.5
    omega_max: float = 1.5
    a_max: float = 1.0
    alpha_max: float = 4.0
    sensor_timeouts: Mapping[str, float] = field(
        default_factory=lambda: {"sonar": 0.35, "laser": 0.35, "bumper": 0.15})
    pose_timeout: float = 0.2
    max_future: float = 0.05
    blocked_time: float = 3.0
    blocked_progress: float = 0.1
    wait_time: float = 5.0
    stall_time: float = 30.0
    announcement: str = DEFAULT_ANNOUNCEMENT
    bumper_hold: float = 0.3
    retreat_speed: float = 0.1
    retreat_distance: float = 0.15
    arc_samples: int = 5
    map_tolerance: float = 0.15

    def __post_init__(self) -> None:
        for name in ("v_max", "omega_max", "a_max", "alpha_max", "pose_timeout", "blocked_time",
                     "blocked_progress", "wait_time", "stall_time", "retreat_speed"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0.0):
                raise InvalidInput(f"NavigatorConfig.{name} must be finite and > 0, got {v!r}")
        for name in ("max_future", "bumper_hold", "retreat_distance", "map_tolerance"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v >= 0.0):
                raise InvalidInput(f"NavigatorConfig.{name} must be finite and >= 0, got {v!r}")
        for src, t in self.sensor_timeouts.items():
            if not (isinstance(t, (int, float)) and math.isfinite(t) and t > 0.0):
                raise InvalidInput(f"NavigatorConfig.sensor_timeouts[{src!r}] must be > 0 [s], got {t!r}")


@dataclass(frozen=True)
class AvoidanceState:
    """Everything the navigator decided in one step.

    Attributes:
        stamp: Time of the step [s].
        mode: What it did.
        zone: Zone of the nearest relevant obstacle.
        d: Its gap from the footprint [m] (+inf if none).
        bearing: Its bearing in the robot frame [rad].
        lam: Obstacle share λ(d) [1].
        v_path: R_Bahn's speed [m/s].
        omega_path: R_Bahn's angular speed [rad/s].
        v_avoid: R_Hind's speed [m/s] (0 if not evaluated).
        omega_avoid: R_Hind's angular speed [rad/s].
        v: Output speed [m/s].
        omega: Output angular speed [rad/s].
        blocked: True while the way counts as blocked.
        blocked_for: Time since the path progress stalled [s].
        announcement: The announcement text in the step it is emitted, else "".
        replan_requested: True once waiting did not clear the way.
        reason: Why the robot stops, if it does ("" otherwise).
        progress: Arc length reached on the path [m].
        cross_track: Distance of the robot from the path [m].
    """

    stamp: float
    mode: Mode
    zone: Zone
    d: float
    bearing: float
    lam: float
    v_path: float
    omega_path: float
    v_avoid: float
    omega_avoid: float
    v: float
    omega: float
    blocked: bool
    blocked_for: float
    announcement: str
    replan_requested: bool
    reason: str
    progress: float
    cross_track: float


class Navigator:
    """Blends R_Hind and R_Bahn by the four zones and guards the robot (lecture 2.1).

    Typical cycle: feed data with :meth:`update_pose`, :meth:`update_readings`,
    :meth:`update_bumper`; call :meth:`step` at a fixed rate and send its (v, ω).

    Args:
        config: Parameters.
        map_filter: Separates mapped from unmapped obstacles (None: every point counts).
    """

    def __init__(self, config: NavigatorConfig | None = None, map_filter: MapFilter | None = None) -> None:
        self.config = config or NavigatorConfig()
        self.map_filter = map_filter
        self._follower: PathFollower | None = None
        self._pose: Pose2D | None = None
        self._pose_stamp: float | None = None
        self._readings: dict[str, RangeReadings] = {}
        self._cache: dict[str, tuple] = {}
        self._bumper_stamp: float | None = None
        self._contact: np.ndarray | None = None   # latched sector contacts not yet handled
        self._v = 0.0
        self._w = 0.0
        self._t_last: float | None = None
        self._retreat: tuple[float, float, float] | None = None  # (t_start_move, t_end, speed)
        self._prev_heading_world: float | None = None
        self._t_progress = 0.0
        self._s_progress = 0.0
        self._announced_at: float | None = None
        self._replan = False
        self._unknown_world = np.zeros((0, 2))
        self.last_state: AvoidanceState | None = None

    # ------------------------------------------------------------------ inputs
    @property
    def pose(self) -> Pose2D | None:
        """The last pose received (None before the first)."""
        return self._pose

    @property
    def has_path(self) -> bool:
        """True while a path is set."""
        return self._follower is not None

    @property
    def path(self) -> np.ndarray | None:
        """The current path, shape (N, 2) [m], or None."""
        return None if self._follower is None else self._follower.path

    def set_map_filter(self, map_filter: MapFilter | None) -> None:
        """Replace the map filter (e.g. after a floor change)."""
        self.map_filter = map_filter

    def set_path(self, path: np.ndarray, known_map: PolygonMap | None = None,
                 required_clearance: float | None = None, stamp: float | None = None) -> None:
        """Start following a new path (resets the blocked logic).

        Args:
            path: Vertices, shape (N, 2) [m] in the map frame.
            known_map: If given, the path must keep ``required_clearance`` from its obstacles.
            required_clearance: Needed clearance [m] (default: the robot radius).
            stamp: Time of the request [s] (starts the stall timer; default: last step).

        Raises:
            InvalidInput: Malformed path (NaN, wrong shape, zero length).
            PathRejected: The path comes closer than the required clearance to an obstacle.
            The previous path is dropped in either case, so the robot stays stopped.
        """
        self._follower = None
        p = validate_path(path)
        if known_map is not None:
            need = self.config.zones.robot_radius if required_clearance is None else float(required_clearance)
            clear = known_map.path_clearance(p)
            if clear < need - 1e-6:
                seg = np.linspace(0.0, 1.0, 21)
                pts = np.vstack([a + seg[:, None] * (b - a) for a, b in zip(p[:-1], p[1:])])
                c = known_map.clearance(pts)
                w = pts[int(np.argmin(c))]
                raise PathRejected(f"path rejected: it passes {clear:.3f} m from an obstacle near "
                                   f"({w[0]:.2f}, {w[1]:.2f}); it needs >= {need:.3f} m (robot radius)",
                                   float(clear), need, (float(w[0]), float(w[1])))
        self._follower = PathFollower(p, self.config.follower)
        t = stamp if stamp is not None else (self._t_last if self._t_last is not None else 0.0)
        self._t_progress, self._s_progress = float(t), 0.0
        self._announced_at = None
        self._replan = False
        self._prev_heading_world = None

    def clear_path(self) -> None:
        """Drop the path; the output becomes zero."""
        self._follower = None
        self._replan = False
        self._announced_at = None

    def update_pose(self, stamp: float, pose: Pose2D) -> None:
        """Set the robot pose in the map frame (e.g. from the EKF).

        Raises:
            InvalidInput: Non-finite stamp or pose (the old pose stays).
        """
        vals = (stamp, pose.x, pose.y, pose.theta)
        if not all(isinstance(v, (int, float)) and math.isfinite(v) for v in vals):
            raise InvalidInput(f"pose update must be finite, got stamp={stamp!r}, pose={pose!r}")
        self._pose, self._pose_stamp = pose, float(stamp)

    def update_readings(self, readings: RangeReadings) -> None:
        """Store the newest scan of a source (sonar, laser, ...)."""
        self._readings[readings.source] = readings

    def update_bumper(self, stamp: float, contacts: np.ndarray) -> None:
        """Store a bumper reading; contacts are latched until the next step handles them.

        Args:
            stamp: Time [s].
            contacts: Per sector (sector 0 front, counter-clockwise), True if touched, (S,).

        Raises:
            InvalidInput: Non-finite stamp.
        """
        if not (isinstance(stamp, (int, float)) and math.isfinite(stamp)):
            raise InvalidInput(f"bumper stamp must be finite, got {stamp!r}")
        c = np.asarray(contacts, dtype=bool).reshape(-1)
        self._bumper_stamp = float(stamp)
        if np.any(c):
            self._contact = c if self._contact is None or len(self._contact) != len(c) else (self._contact | c)

    def blocking_points(self) -> np.ndarray:
        """Unmapped obstacle points within the ring zone in the map frame, shape (P, 2) [m]."""
        return self._unknown_world.copy()

    # ------------------------------------------------------------------ step
    def _stale(self, now: float) -> str:
        c = self.config
        bad = []
        for src, timeout in c.sensor_timeouts.items():
            t = self._bumper_stamp if src == "bumper" else (
                self._readings[src].stamp if src in self._readings else None)
            if t is None:
                bad.append(f"{src} never received")
            elif now - t > timeout:
                bad.append(f"{src} {now - t:.3f} s old (timeout {timeout} s)")
            elif t - now > c.max_future:
                bad.append(f"{src} stamped {t - now:.3f} s in the future")
        if self._pose_stamp is None:
            bad.append("pose never received")
        elif now - self._pose_stamp > c.pose_timeout:
            bad.append(f"pose {now - self._pose_stamp:.3f} s old (timeout {c.pose_timeout} s)")
        elif self._pose_stamp - now > c.max_future:
            bad.append(f"pose stamped {self._pose_stamp - now:.3f} s in the future")
        return "stale data: " + "; ".join(bad) if bad else ""

    def _points(self, now: float) -> tuple[np.ndarray, np.ndarray]:
        """All fresh points and the unmapped ones, robot frame (the map test is done once per scan)."""
        c = self.config
        all_p, unk_p = [np.zeros((0, 2))], [np.zeros((0, 2))]
        pose = self._pose
        for src, r in self._readings.items():
            timeout = c.sensor_timeouts.get(src, 0.5)
            if now - r.stamp > timeout or r.stamp - now > c.max_future:
                continue
            cached = self._cache.get(src)
            if cached is None or cached[0] is not r or cached[1] is not self.map_filter:
                pts, beams = readings_to_points(r, c.arc_samples)
                if self.map_filter is not None and pose is not None and len(pts):
                    unk = pts[self.map_filter.unknown_mask(pts, beams, (pose.x, pose.y, pose.theta))]
                else:
                    unk = pts
                cached = (r, self.map_filter, pts, unk)
                self._cache[src] = cached
            all_p.append(cached[2])
            unk_p.append(cached[3])
        return np.vstack(all_p), np.vstack(unk_p)

    def _finish(self, now: float, mode: Mode, zone: Zone, d: float, bearing: float, lam: float,
                vb: float, wb: float, vh: float, wh: float, v: float, w: float, reason: str = "",
                announcement: str = "", ramp: bool = True, progress: float = 0.0,
                cross: float = 0.0) -> AvoidanceState:
        c = self.config
        v = max(-c.v_max, min(c.v_max, v))
        w = max(-c.omega_max, min(c.omega_max, w))
        if ramp and self._t_last is not None:
            dt = max(0.0, min(now - self._t_last, 0.2))
            if abs(v) > abs(self._v) or v * self._v < 0:
                v = self._v + max(-c.a_max * dt, min(c.a_max * dt, v - self._v))
            if abs(w) > abs(self._w) or w * self._w < 0:
                w = self._w + max(-c.alpha_max * dt, min(c.alpha_max * dt, w - self._w))
        self._v, self._w, self._t_last = float(v), float(w), float(now)
        stalled = now - self._t_progress
        blocked = self._announced_at is not None or self._replan
        st = AvoidanceState(float(now), mode, zone, float(d), float(bearing), float(lam), float(vb),
                            float(wb), float(vh), float(wh), float(v), float(w), blocked,
                            float(stalled), announcement, self._replan, reason, float(progress),
                            float(cross))
        self.last_state = st
        return st

    def step(self, now: float) -> AvoidanceState:
        """Compute the drive command for time ``now`` [s] (see the module doc for the rules).

        Raises:
            InvalidInput: Non-finite ``now``.
        """
        if not (isinstance(now, (int, float)) and math.isfinite(now)):
            raise InvalidInput(f"step time must be finite [s], got {now!r}")
        c = self.config
        z = c.zones
        inf = math.inf
        if self._follower is None:
            self._contact = None
            return self._finish(now, Mode.IDLE, Zone.OUTER, inf, 0.0, 0.0, 0, 0, 0, 0, 0.0, 0.0,
                                "no path", ramp=False)
        stale = self._stale(now)
        if stale:
            return self._finish(now, Mode.STALE, Zone.OUTER, inf, 0.0, 0.0, 0, 0, 0, 0, 0.0, 0.0,
                                stale, ramp=False)
        pose = self._pose
        assert pose is not None
        pts_all, pts_unk = self._points(now)
        rep_all = nearest_obstacle(pts_all, ["*"] * len(pts_all), z.robot_radius)
        rep_unk = nearest_obstacle(pts_unk, ["*"] * len(pts_unk), z.robot_radius)
        if rep_all.d < z.d_collision:
            d, bearing = rep_all.d, rep_all.bearing
        else:
            d, bearing = rep_unk.d, rep_unk.bearing
        zone = zone_of(d, z)
        lam = obstacle_share(d, z)
        # unmapped points near the robot, for a replan around them
        near = pts_unk[np.hypot(pts_unk[:, 0], pts_unk[:, 1]) < z.robot_radius + z.d_ring]
        cth, sth = math.cos(pose.theta), math.sin(pose.theta)
        self._unknown_world = np.column_stack((pose.x + cth * near[:, 0] - sth * near[:, 1],
                                               pose.y + sth * near[:, 0] + cth * near[:, 1]))

        # ---- bumper contact: stop, hold, retreat away from the touched side
        if self._contact is not None:
            n = len(self._contact)
            ang = 2.0 * math.pi * np.arange(n) / n
            sx = float(np.sum(np.cos(ang[self._contact])))
            speed = -c.retreat_speed if sx >= 0.0 else c.retreat_speed
            t0 = now + c.bumper_hold
            self._retreat = (t0, t0 + c.retreat_distance / c.retreat_speed, speed)
            self._contact = None
        if self._retreat is not None:
            t0, t1, speed = self._retreat
            if now < t1:
                v = 0.0
                reason = "bumper contact: holding"
                if now >= t0:
                    # do not retreat into something sensed on that side
                    side = pts_all[(pts_all[:, 0] * math.copysign(1.0, speed)) > 0.0]
                    gap = float(np.min(np.hypot(side[:, 0], side[:, 1]))) - z.robot_radius if len(side) else inf
                    v = speed if gap > z.d_collision else 0.0
                    reason = "bumper contact: retreating" if v else "bumper contact: retreat blocked"
                return self._finish(now, Mode.RETREAT, zone, d, bearing, lam, 0, 0, 0, 0, v, 0.0,
                                    reason, ramp=False)
            self._retreat = None
            self._t_progress = now

        # ---- R_Bahn
        f = self._follower
        vb, wb, proj, carrot = f.command(pose)
        if f.progress - self._s_progress >= c.blocked_progress:
            self._s_progress, self._t_progress = f.progress, now
            self._announced_at = None
        if f.done(pose):
            return self._finish(now, Mode.GOAL_REACHED, zone, d, bearing, lam, 0, 0, 0, 0, 0.0, 0.0,
                                "", ramp=False, progress=f.length, cross=proj.cross_track)
        stalled = now - self._t_progress

        # ---- blocked way: announce, wait, ask for a replan
        if self._replan:
            return self._finish(now, Mode.REPLAN, zone, d, bearing, lam, vb, wb, 0, 0, 0.0, 0.0,
                                "way blocked: replan requested", ramp=False, progress=proj.s,
                                cross=proj.cross_track)
        announcement = ""
        if self._announced_at is None and ((zone <= Zone.CORE and stalled >= c.blocked_time)
                                           or stalled >= c.stall_time):
            self._announced_at = now
            announcement = c.announcement
        if self._announced_at is not None:
            if zone >= Zone.RING and stalled < c.stall_time:
                # the way cleared while waiting: go on
                self._announced_at = None
                self._t_progress = now
            elif now - self._announced_at >= c.wait_time:
                self._replan = True
                return self._finish(now, Mode.REPLAN, zone, d, bearing, lam, vb, wb, 0, 0, 0.0, 0.0,
                                    "way blocked: replan requested", announcement, ramp=False,
                                    progress=proj.s, cross=proj.cross_track)
            else:
                return self._finish(now, Mode.WAIT_BLOCKED, zone, d, bearing, lam, vb, wb, 0, 0, 0.0,
                                    0.0, "way blocked: waiting", announcement, ramp=False,
                                    progress=proj.s, cross=proj.cross_track)

        # ---- collision zone
        if zone == Zone.COLLISION:
            return self._finish(now, Mode.STOP, zone, d, bearing, lam, vb, wb, 0, 0, 0.0, 0.0,
                                f"obstacle in the collision zone ({d:.3f} m)", ramp=False,
                                progress=proj.s, cross=proj.cross_track)

        # ---- R_Hind and the blend
        vh = wh = 0.0
        if lam > 0.0:
            goal_bearing = wrap_angle(math.atan2(carrot[1] - pose.y, carrot[0] - pose.x) - pose.theta)
            prev = None if self._prev_heading_world is None else wrap_angle(self._prev_heading_world - pose.theta)
            cmd = avoidance_command(pts_all, goal_bearing, c.avoidance, prev)
            vh, wh = cmd.v, cmd.omega
            self._prev_heading_world = pose.theta + cmd.heading
        else:
            self._prev_heading_world = None
        v = lam * vh + (1.0 - lam) * vb
        w = lam * wh + (1.0 - lam) * wb
        mode = Mode.AVOID if zone == Zone.CORE else (Mode.BLEND if lam > 0.0 else Mode.FOLLOW)
        return self._finish(now, mode, zone, d, bearing, lam, vb, wb, vh, wh, v, w, "",
                            progress=proj.s, cross=proj.cross_track)
