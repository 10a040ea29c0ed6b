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
* collision zone held: if the obstacle stays in the collision zone for
  ``backoff_delay`` (a box, not a person passing by), the robot backs off at
  ``retreat_speed`` away from it, if that side is free, until the gap is
  ``backoff_gap`` beyond d_c; then R_Hind takes over again;
* going around an obstacle (lecture 2.1: "diese Hindernisse umfahren und
  wieder auf seine vorgeplante Sollbahn zurückkehren"): R_Hind does not aim at
  the pure-pursuit carrot (which lies in or behind the obstacle when the
  obstacle is on the path) but at the *rejoin point*, the first path point
  beyond the carrot that keeps R + ``rejoin_margin`` from every unmapped point
  seen (also those remembered from the last ``memory_time``) and that the robot
  sees without a mapped wall in between. The side on which R_Hind passes the
  obstacle is kept until the direction to the rejoin point has been open for
  ``side_hold`` (edge following, no flipping between the two sides); when a
  side is to be chosen, a breadth-first search on a 0.1 m grid of the sensed,
  remembered and mapped obstacles (:meth:`Navigator.detour_side`) tells on
  which side the way around lies (a gap that looks open from afar can be too
  narrow, e.g. between the obstacle and a wall);
* blocked way: when the robot has made no progress for ``blocked_time`` while
  an unmapped obstacle is in the core or collision zone, the step carries an
  announcement text (for a speech or display output), the robot waits
  ``wait_time`` stopped, and if the way is still blocked it asks for a replan
  (:attr:`AvoidanceState.replan_requested`, :meth:`Navigator.blocking_points`).
  Progress is path progress or, while going around, getting closer to the
  goal over the rejoin point (Φ = |rejoin - robot| + remaining path length
  after the rejoin point, at least ``blocked_progress`` below its best);
* braking: whatever the blend commands, v is limited so that the robot can
  stop before any sensed point straight ahead (also a mapped wall, e.g. a door
  jamb when R_Bahn steers back from a detour), allowing for the scans' age;
* limits: |v| <= v_max, |ω| <= ω_max, and speed *increases* limited to
  a_max·Δt and α_max·Δt per step (decreases are passed on at once).

Only obstacles that the map does not explain (:class:`.zones.MapFilter`) set
the zone and λ while the robot is on its path (the planned path keeps clear of
the mapped ones); farther than ``off_path`` from the path every sensed point
counts. All sensed points enter R_Hind's free distances and the collision
zone; a sonar arc whose echo a laser point explains is replaced by that point.
All times are float seconds from the data's stamps.
"""
from __future__ import annotations

import enum
import math
from dataclasses import dataclass, field
from typing import Mapping

import numpy as np

from rki_mobile.core.errors import InvalidInput
from rki_mobile.core.geometry2d import Pose2D, wrap_angle
from rki_mobile.core.navigation.avoidance import AvoidanceConfig, avoidance_command, free_distance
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
        rejoin_margin: Clearance beyond R from the unmapped points that a path point
            needs to be R_Hind's goal (the rejoin point) [m].
        rejoin_horizon: Path length beyond the carrot searched for the rejoin point [m].
        rejoin_beyond: The rejoin point lies this much path length beyond the first clear
            path point, if that is clear too (the far side of an obstacle is not seen yet) [m].
        side_hold: Time the direction to the rejoin point must be open before the side
            of the detour is released [s].
        memory_time: How long unmapped points are remembered (rejoin point and
            :meth:`Navigator.blocking_points`) [s].
        backoff_delay: Time an obstacle must stay in the collision zone before the robot
            backs off [s] (inf: never, the robot only stops).
        backoff_gap: Gap beyond d_c at which the back-off ends [m].
        sonar_laser_tolerance: Range difference within which a laser point on a sonar
            beam's arc explains its echo [m] (0: never, every sonar arc is kept).
        off_path: Distance from the path beyond which the mapped obstacles count for the
            zones too [m] (the planned path keeps clear of them, the robot off it does not;
            inf: never).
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
    rejoin_margin: float = 0.30
    rejoin_horizon: float = 4.0
    rejoin_beyond: float = 0.5
    side_hold: float = 1.0
    memory_time: float = 10.0
    backoff_delay: float = 0.6
    backoff_gap: float = 0.05
    sonar_laser_tolerance: float = 0.08
    off_path: float = 0.15

    def __post_init__(self) -> None:
        for name in ("v_max", "omega_max", "a_max", "alpha_max", "pose_timeout", "blocked_time",
                     "blocked_progress", "wait_time", "stall_time", "retreat_speed"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0.0):
                raise InvalidInput(f"NavigatorConfig.{name} must be finite and > 0, got {v!r}")
        for name in ("max_future", "bumper_hold", "retreat_distance", "map_tolerance", "rejoin_margin",
                     "rejoin_horizon", "rejoin_beyond", "side_hold", "memory_time", "backoff_gap",
                     "sonar_laser_tolerance"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v >= 0.0):
                raise InvalidInput(f"NavigatorConfig.{name} must be finite and >= 0, got {v!r}")
        for name in ("backoff_delay", "off_path"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and v >= 0.0):   # inf allowed: never
                raise InvalidInput(f"NavigatorConfig.{name} must be >= 0 (inf: never), got {v!r}")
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
        source: Which sensor saw the nearest relevant obstacle (the readings' source,
            e.g. "sonar" or "laser"; "" if none).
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
    source: str = ""


class Navigator:
    """Blends R_Hind and R_Bahn by the four zones and guards the robot (lecture 2.1).

    Typical cycle: feed data with :meth:`update_pose`, :meth:`update_readings`,
    :meth:`update_bumper`; call :meth:`step` at a fixed rate and send its (v, ω).

    Args:
        config: Parameters.
        map_filter: Separates mapped from unmapped obstacles (None: every point counts).

    Attributes:
        rejoin_point: R_Hind's goal point of the last step in the map frame (the
            carrot while no unmapped obstacle is near), for display; None before.
    """

    def __init__(self, config: NavigatorConfig | None = None, map_filter: MapFilter | None = None) -> None:
        self.config = config or NavigatorConfig()
        self.map_filter = map_filter
        self._follower: PathFollower | None = None
        self._pose: Pose2D | None = None
        self._pose_stamp: float | None = None
        self._readings: dict[str, RangeReadings] = {}
        self._cache: dict[str, tuple] = {}
        self._point_sources: tuple[np.ndarray, np.ndarray] = (np.zeros(0, dtype=object), np.zeros(0, dtype=object))
        self._step_source = ""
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
        self._phi_best = math.inf                 # best progress potential Φ since the last reset
        self._side = 0                            # committed detour side of R_Hind (+1 left, -1 right)
        self._goal_open_since: float | None = None
        self._collision_since: float | None = None
        self._backing_off = False
        # short-term memory of unmapped points: 5 cm grid cell -> (x, y, stamp, wide beam)
        self._memory: dict[tuple[int, int], tuple[float, float, float, bool]] = {}
        self._memory_arrays: tuple[np.ndarray, np.ndarray] | None = None
        self.rejoin_point: np.ndarray | None = None  # R_Hind's goal point of the last step (map frame)
        self._clear_cache: dict[tuple[int, int], float] = {}
        self._oldest_scan = 0.0
        self._clear_cache_filter: MapFilter | None = None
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
        """Replace the map filter (e.g. after a floor change).

        A filter on other geometry (another floor) also empties the memory of unmapped
        points; the same map again (e.g. for a replan) keeps it.
        """
        old = self.map_filter
        if old is None or map_filter is None or old.clearance != map_filter.clearance:
            self._memory, self._memory_arrays = {}, None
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
        self._phi_best = math.inf
        self._announced_at = None
        self._replan = False
        self._prev_heading_world = None
        self._side, self._goal_open_since = 0, None
        self._collision_since, self._backing_off = None, False

    def clear_path(self) -> None:
        """Drop the path; the output becomes zero."""
        self._follower = None
        self._replan = False
        self._announced_at = None
        self._side, self._goal_open_since = 0, None
        self._collision_since, self._backing_off = None, False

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
        """The blocking obstacle's points in the map frame, shape (P, 2) [m], for a replan around it.

        These are the unmapped points seen now within the ring zone together with
        those remembered from the last ``memory_time`` (sides seen while going
        around), restricted to the one obstacle that blocks: the cluster (points
        closer than 2 (R + side margin) to each other, i.e. gaps the robot cannot
        pass) that contains the nearest unmapped point. Within it, sonar points
        next to laser points are dropped: a sonar echo lies somewhere on its wide
        cone, the laser point is exact. Empty if nothing unmapped is near.
        """
        cur = self._unknown_world
        if len(cur) == 0:
            return cur.copy()
        pose = self._pose
        mem, mem_wide = self._remembered(self._t_last if self._t_last is not None else 0.0)
        if len(mem):
            pts, wide = mem.copy(), mem_wide.copy()
        else:
            pts, wide = cur.copy(), np.zeros(len(cur), dtype=bool)
        if pose is not None:
            near = np.hypot(pts[:, 0] - pose.x, pts[:, 1] - pose.y) < 4.0
            pts, wide = pts[near], wide[near]
        if len(pts) == 0:
            return cur.copy()
        link = 2.0 * (self.config.zones.robot_radius + self.config.avoidance.side_margin)
        if pose is not None:
            seed = int(np.argmin(np.hypot(pts[:, 0] - pose.x, pts[:, 1] - pose.y)))
        else:
            seed = 0
        member = np.zeros(len(pts), dtype=bool)
        member[seed] = True
        frontier = np.array([seed])
        while len(frontier):
            d = np.hypot(pts[:, None, 0] - pts[None, frontier, 0], pts[:, None, 1] - pts[None, frontier, 1])
            new = (d.min(axis=1) < link) & ~member
            member |= new
            frontier = np.nonzero(new)[0]
        pts, wide = pts[member], wide[member]
        laser = pts[~wide]
        if len(laser) >= 3 and np.any(wide):
            d = np.hypot(pts[wide, None, 0] - laser[None, :, 0], pts[wide, None, 1] - laser[None, :, 1])
            keep = ~wide
            keep[np.nonzero(wide)[0]] = d.min(axis=1) > 0.3
            pts = pts[keep]
        return pts.copy()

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
        """All fresh points and the unmapped ones, robot frame (the map test is done once per scan).

        The source of each point (the readings' ``source``) is left in
        ``self._point_sources`` as (all, unmapped) arrays of the same lengths.

        A wide sonar beam only says that its echo lies somewhere on the arc of its
        cone; if a fresh laser point lies on that arc (same range within
        ``sonar_laser_tolerance``, inside the cone), the laser point explains the
        echo and the beam's arc points are dropped (they would narrow every gap by
        up to r tan(half cone)). Beams the laser does not explain (glass, outside its
        field of view, no laser) keep their whole arc. Each new scan's unmapped
        points also go to the short-term memory (map frame).
        """
        c = self.config
        pose = self._pose
        fresh = []
        for src, r in self._readings.items():
            timeout = c.sensor_timeouts.get(src, 0.5)
            if now - r.stamp > timeout or r.stamp - now > c.max_future:
                continue
            cached = self._cache.get(src)
            if cached is None or cached[0] is not r or cached[1] is not self.map_filter:
                pts, beams = readings_to_points(r, c.arc_samples)
                if self.map_filter is not None and pose is not None and len(pts):
                    mask = self.map_filter.unknown_mask(pts, beams, (pose.x, pose.y, pose.theta))
                else:
                    mask = np.ones(len(pts), dtype=bool)
                cached = (r, self.map_filter, pts, beams, mask, None, None)
                self._cache[src] = cached
            fresh.append((src, cached))
        narrow = [cch for _, cch in fresh if cch[0].half_cone == 0.0]
        laser = np.vstack([cch[2] for cch in narrow]) if narrow else np.zeros((0, 2))
        laser_ids = tuple(id(cch[0]) for cch in narrow)
        all_p, unk_p = [np.zeros((0, 2))], [np.zeros((0, 2))]
        all_n, unk_n, names = [], [], []
        self._oldest_scan = min((cch[0].stamp for _, cch in fresh), default=now)
        for src, cached in fresh:
            r, mf, pts, beams, mask, keep, key = cached
            if keep is None or (r.half_cone > 0.0 and key != laser_ids):
                keep = np.ones(len(pts), dtype=bool)
                if r.half_cone > 0.0 and len(laser) and len(pts):
                    keep = ~self._explained(r, laser)[beams]
                first = cached[5] is None
                cached = (r, mf, pts, beams, mask, keep, laser_ids)
                self._cache[src] = cached
                if first and pose is not None and np.any(mask & keep):
                    self._remember(r, pts[mask & keep], beams[mask & keep], pose)
            all_p.append(pts[keep])
            unk_p.append(pts[keep & mask])
            names.append(src)
            all_n.append(len(all_p[-1]))
            unk_n.append(len(unk_p[-1]))
        names_a = np.array(names, dtype=object)
        self._point_sources = (np.repeat(names_a, all_n), np.repeat(names_a, unk_n))
        return np.vstack(all_p), np.vstack(unk_p)

    def _explained(self, r: RangeReadings, laser: np.ndarray) -> np.ndarray:
        """Per beam of a wide-beam scan: True if a laser point lies on its echo's arc, (K,)."""
        tol = self.config.sonar_laser_tolerance
        rr = r.ranges.copy()
        rr[np.isneginf(rr)] = r.range_min
        rel = laser[None, :, :] - r.origins[:, None, :]
        dist = np.hypot(rel[..., 0], rel[..., 1])
        ang = np.arctan2(rel[..., 1], rel[..., 0]) - r.bearings[:, None]
        ang = (ang + math.pi) % (2.0 * math.pi) - math.pi
        on_arc = (np.abs(dist - rr[:, None]) <= tol) & (np.abs(ang) <= r.half_cone + 0.02)
        return np.isfinite(rr) & np.any(on_arc, axis=1)

    def _remember(self, r: RangeReadings, unk: np.ndarray, beams: np.ndarray, pose: Pose2D) -> None:
        """Put a scan's unmapped points near the robot into the memory (map frame, 5 cm cells)."""
        c = self.config
        wide = r.half_cone > 0.0
        dist = np.hypot(unk[:, 0], unk[:, 1])
        keep = dist < c.zones.robot_radius + c.zones.d_ring + 1.0
        if wide:
            # a wide beam's arc is only worth remembering close by (its spread grows with the range)
            keep &= np.hypot(*(unk - r.origins[beams]).T) < 1.2
        if not np.any(keep):
            return
        u = unk[keep]
        cth, sth = math.cos(pose.theta), math.sin(pose.theta)
        wx = pose.x + cth * u[:, 0] - sth * u[:, 1]
        wy = pose.y + sth * u[:, 0] + cth * u[:, 1]
        kx, ky = np.round(wx / 0.05).astype(int), np.round(wy / 0.05).astype(int)
        t = float(r.stamp)
        for a, b, x, y in zip(kx.tolist(), ky.tolist(), wx.tolist(), wy.tolist()):
            old = self._memory.get((a, b))
            # a laser point is not replaced by a sonar arc point of the same cell
            self._memory[(a, b)] = (x, y, t, wide and (old is None or old[3]))
        self._memory_arrays = None

    def _remembered(self, now: float) -> tuple[np.ndarray, np.ndarray]:
        """The remembered unmapped points (map frame, (P, 2) [m]) and their wide-beam flags (P,)."""
        c = self.config
        if self._memory and any(now - m[2] > c.memory_time for m in self._memory.values()):
            self._memory = {k: m for k, m in self._memory.items() if now - m[2] <= c.memory_time}
            self._memory_arrays = None
        if self._memory_arrays is None:
            if self._memory:
                m = np.array(list(self._memory.values()), dtype=float)
                self._memory_arrays = (m[:, :2].copy(), m[:, 3] > 0.5)
            else:
                self._memory_arrays = (np.zeros((0, 2)), np.zeros(0, dtype=bool))
        return self._memory_arrays

    def detour_side(self, goal: np.ndarray, points_robot: np.ndarray | None = None) -> tuple[int, np.ndarray]:
        """Which side of the direct line to ``goal`` (2,) [m] the way around the obstacles lies on.

        A breadth-first search on a 0.1 m grid around the robot and the goal: a cell
        is free if it keeps R + side margin from every sensed point (``points_robot``,
        robot frame; default: the current scans), every remembered unmapped point
        and, with a map filter, the mapped geometry. The side is where the found way
        departs farthest from the straight line (+1 left, -1 right, 0 straight).

        Returns:
            (side, way): side is 0 and way empty (0, 2) if the robot is boxed in (no way).
        """
        c = self.config
        pose = self._pose
        if pose is None:
            return 0, np.zeros((0, 2))
        if points_robot is None:
            points_robot = self._points(self._t_last if self._t_last is not None else 0.0)[0]
        res = 0.1
        rm = c.zones.robot_radius + c.avoidance.side_margin
        here = np.array([pose.x, pose.y])
        goal = np.asarray(goal, dtype=float)
        lo = np.minimum(here, goal) - 1.5
        hi = np.maximum(here, goal) + 1.5
        n = np.minimum(np.ceil((hi - lo) / res).astype(int) + 1, 140)
        hi = lo + (n - 1) * res
        cth, sth = math.cos(pose.theta), math.sin(pose.theta)
        pr = np.asarray(points_robot, dtype=float).reshape(-1, 2)
        pw = np.column_stack((pose.x + cth * pr[:, 0] - sth * pr[:, 1], pose.y + sth * pr[:, 0] + cth * pr[:, 1]))
        mem, _ = self._remembered(self._t_last if self._t_last is not None else 0.0)
        pw = np.vstack((pw, mem))
        pw = pw[np.all((pw >= lo - rm) & (pw <= hi + rm), axis=1)]
        blocked = np.zeros((n[0], n[1]), dtype=bool)
        k = int(math.ceil(rm / res))
        ox, oy = np.meshgrid(np.arange(-k, k + 1), np.arange(-k, k + 1), indexing="ij")
        if len(pw):
            base = np.round((pw - lo) / res).astype(int)
            cells = base[:, None, :] + np.stack((ox.ravel(), oy.ravel()), axis=1)[None]
            centers = lo + cells * res
            near = np.hypot(*(centers - pw[:, None, :]).transpose(2, 0, 1)) < rm
            cells = cells[near]
            ok = (cells[:, 0] >= 0) & (cells[:, 0] < n[0]) & (cells[:, 1] >= 0) & (cells[:, 1] < n[1])
            blocked[cells[ok, 0], cells[ok, 1]] = True
        gx, gy = np.meshgrid(np.arange(n[0]), np.arange(n[1]), indexing="ij")
        centers = lo + np.stack((gx, gy), axis=-1) * res
        if self.map_filter is not None:
            blocked |= self._map_clearance(centers.reshape(-1, 2), lo, res).reshape(n[0], n[1]) < rm
        d_here = np.hypot(centers[..., 0] - here[0], centers[..., 1] - here[1])
        d_goal = np.hypot(centers[..., 0] - goal[0], centers[..., 1] - goal[1])
        seeds = ~blocked & (d_here <= 0.3)
        targets = ~blocked & (d_goal <= 0.3)
        if not np.any(seeds) or not np.any(targets):
            return 0, np.zeros((0, 2))
        # wavefront from the targets over the free cells (8-neighbourhood)
        free = ~blocked
        dist = np.full(blocked.shape, -1, dtype=int)
        dist[targets] = 0
        front = targets.copy()
        step = 0
        while np.any(front) and not np.any(front & seeds):
            step += 1
            grow = np.zeros_like(front)
            grow[1:, :] |= front[:-1, :]
            grow[:-1, :] |= front[1:, :]
            grow[:, 1:] |= front[:, :-1]
            grow[:, :-1] |= front[:, 1:]
            grow[1:, 1:] |= front[:-1, :-1]
            grow[:-1, :-1] |= front[1:, 1:]
            grow[1:, :-1] |= front[:-1, 1:]
            grow[:-1, 1:] |= front[1:, :-1]
            front = grow & free & (dist < 0)
            dist[front] = step
        reached = seeds & (dist >= 0)
        if not np.any(reached):
            return 0, np.zeros((0, 2))
        i, j = np.unravel_index(int(np.argmin(np.where(reached, dist * 10 + d_here * 10, 1 << 30))), dist.shape)
        way = [centers[i, j]]
        while dist[i, j] > 0:
            best = None
            for di in (-1, 0, 1):
                for dj in (-1, 0, 1):
                    a, b = i + di, j + dj
                    if (di or dj) and 0 <= a < n[0] and 0 <= b < n[1] and 0 <= dist[a, b] < dist[i, j]:
                        if best is None or dist[a, b] < dist[best] or (
                                dist[a, b] == dist[best] and d_goal[a, b] < d_goal[best]):
                            best = (a, b)
            if best is None:
                break
            i, j = best
            way.append(centers[i, j])
        way = np.array(way)
        u = goal - here
        nu = float(np.hypot(*u))
        if nu < 1e-9:
            return 0, way
        cross = (u[0] * (way[:, 1] - here[1]) - u[1] * (way[:, 0] - here[0])) / nu
        m = int(np.argmax(np.abs(cross)))
        side = 0 if abs(cross[m]) < 0.5 * res else (1 if cross[m] > 0 else -1)
        return side, way

    def _map_clearance(self, pts: np.ndarray, lo: np.ndarray, res: float) -> np.ndarray:
        """Clearance of the mapped geometry at grid cell centres, cached per cell [m]."""
        assert self.map_filter is not None
        if self._clear_cache_filter is not self.map_filter:
            self._clear_cache, self._clear_cache_filter = {}, self.map_filter
        keys = [(int(round(x / res)), int(round(y / res))) for x, y in pts.tolist()]
        out = np.empty(len(keys))
        miss = [i for i, kk in enumerate(keys) if kk not in self._clear_cache]
        if miss:
            vals = np.asarray(self.map_filter.clearance(pts[miss]), dtype=float)
            for i, v in zip(miss, vals.tolist()):
                self._clear_cache[keys[i]] = v
        for i, kk in enumerate(keys):
            out[i] = self._clear_cache[kk]
        return out

    def _rejoin(self, f: PathFollower, s_now: float, pose: Pose2D, unknown_world: np.ndarray
                ) -> tuple[np.ndarray, float]:
        """R_Hind's goal point (map frame) and its arc length: where the path is clear again.

        The first path point from the carrot on (every 0.1 m, up to ``rejoin_horizon``
        beyond it) that keeps R + ``rejoin_margin`` from all unmapped points; it must be
        visible from the robot (the straight line crosses no mapped wall); if it is
        not, the last visible point before it.
        """
        c = self.config
        s0 = min(s_now + f.config.lookahead, f.length)
        carrot = f.points_at(np.array([s0]))[0]
        if len(unknown_world) == 0:
            return carrot, s0
        s1 = min(s0 + c.rejoin_horizon, f.length)
        ss = np.arange(s0, s1 + 1e-9, 0.1)
        if ss[-1] < s1 - 1e-9:
            ss = np.append(ss, s1)
        q = f.points_at(ss)
        d = np.full(len(q), np.inf)
        for chunk in range(0, len(unknown_world), 512):
            u = unknown_world[chunk:chunk + 512]
            d = np.minimum(d, np.min(np.hypot(q[:, None, 0] - u[None, :, 0], q[:, None, 1] - u[None, :, 1]),
                                     axis=1))
        clear = d >= c.zones.robot_radius + c.rejoin_margin
        if np.any(clear):
            i0 = int(np.argmax(clear))
            i = i0
            # a bit beyond, as long as the path stays clear (the far side is not seen yet)
            while i + 1 < len(q) and clear[i + 1] and ss[i + 1] - ss[i0] <= c.rejoin_beyond + 1e-9:
                i += 1
        else:
            i = len(q) - 1
        if self.map_filter is None:
            return q[i], float(ss[i])
        here = np.array([pose.x, pose.y])
        for j in range(i, -1, -1):
            seg = q[j] - here
            n = float(np.hypot(*seg))
            if n < 0.35:
                return q[j], float(ss[j])
            t = np.arange(0.3, n, 0.05) / n
            samples = here + t[:, None] * seg
            if float(np.min(self.map_filter.clearance(samples))) >= 0.6 * c.zones.robot_radius:
                return q[j], float(ss[j])
        return carrot, s0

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
                            float(cross), self._step_source)
        self.last_state = st
        return st

    def step(self, now: float) -> AvoidanceState:
        """Compute the drive command for time ``now`` [s] (see the module doc for the rules).

        Raises:
            InvalidInput: Non-finite ``now``.
        """
        if not (isinstance(now, (int, float)) and math.isfinite(now)):
            raise InvalidInput(f"step time must be finite [s], got {now!r}")
        self._step_source = ""      # set below with the nearest obstacle; _finish reports it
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
        src_all, src_unk = self._point_sources
        rep_all = nearest_obstacle(pts_all, src_all, z.robot_radius)
        rep_unk = nearest_obstacle(pts_unk, src_unk, z.robot_radius)
        # the map's obstacles are cleared by the planned path only while the robot is on it
        off_path = (self._follower is not None and math.isfinite(c.off_path)
                    and self._follower.project(pose.x, pose.y, update=False).cross_track > c.off_path)
        if rep_all.d < z.d_collision or off_path:
            d, bearing, self._step_source = rep_all.d, rep_all.bearing, rep_all.source
        else:
            d, bearing, self._step_source = rep_unk.d, rep_unk.bearing, rep_unk.source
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
        if f.done(pose):
            return self._finish(now, Mode.GOAL_REACHED, zone, d, bearing, lam, 0, 0, 0, 0, 0.0, 0.0,
                                "", ramp=False, progress=f.length, cross=proj.cross_track)

        # ---- R_Hind's goal: the rejoin point beyond the obstacle (the carrot if none is near)
        if lam > 0.0:
            mem, _ = self._remembered(now)
            unk_w = np.vstack((self._unknown_world, mem)) if len(mem) else self._unknown_world
            goal_pt, s_goal = self._rejoin(f, proj.s, pose, unk_w)
        else:
            s_goal = min(proj.s + f.config.lookahead, f.length)
            goal_pt = f.points_at(np.array([s_goal]))[0]
        self.rejoin_point = goal_pt
        goal_dist = math.hypot(goal_pt[0] - pose.x, goal_pt[1] - pose.y)
        phi = goal_dist + (f.length - s_goal)

        # ---- progress: along the path, or toward the goal over the rejoin point
        if f.progress - self._s_progress >= c.blocked_progress:
            self._s_progress, self._t_progress = f.progress, now
            self._announced_at = None
            self._phi_best = min(self._phi_best, phi)
        if phi <= self._phi_best - c.blocked_progress:
            self._phi_best, self._t_progress = phi, now
            self._announced_at = None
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

        # ---- collision zone: stop at once; back off if the obstacle stays there
        if zone == Zone.COLLISION or (self._backing_off and rep_all.d < z.d_collision + c.backoff_gap):
            if self._collision_since is None:
                self._collision_since = now
            if self._backing_off or now - self._collision_since >= c.backoff_delay:
                self._backing_off = True
                speed = -c.retreat_speed if math.cos(rep_all.bearing) >= 0.0 else c.retreat_speed
                # the footprint's free travel in the direction of the back-off
                way = float(free_distance(pts_all, np.array([0.0 if speed > 0 else math.pi]),
                                          z.robot_radius, 1.0)[0])
                if way > z.d_collision:
                    return self._finish(now, Mode.RETREAT, zone, d, bearing, lam, vb, wb, 0, 0, speed, 0.0,
                                        f"obstacle in the collision zone ({d:.3f} m): backing off",
                                        ramp=False, progress=proj.s, cross=proj.cross_track)
            return self._finish(now, Mode.STOP, zone, d, bearing, lam, vb, wb, 0, 0, 0.0, 0.0,
                                f"obstacle in the collision zone ({d:.3f} m)", ramp=False,
                                progress=proj.s, cross=proj.cross_track)
        self._collision_since = None
        self._backing_off = False

        # ---- R_Hind and the blend
        vh = wh = 0.0
        if lam > 0.0:
            goal_bearing = wrap_angle(math.atan2(goal_pt[1] - pose.y, goal_pt[0] - pose.x) - pose.theta)
            prev = None if self._prev_heading_world is None else wrap_angle(self._prev_heading_world - pose.theta)
            cmd = avoidance_command(pts_all, goal_bearing, c.avoidance, prev, side=self._side,
                                    goal_distance=goal_dist)
            if not cmd.goal_open and cmd.side != self._side:
                # a side is to be chosen (or the kept one has closed): ask the local grid search
                # which side the way around lies on (a gap that looks open can be a dead end)
                way_side, _ = self.detour_side(goal_pt, pts_all)
                if way_side != 0 and way_side != cmd.side:
                    cmd = avoidance_command(pts_all, goal_bearing, c.avoidance, prev, side=way_side,
                                            goal_distance=goal_dist)
            vh, wh = cmd.v, cmd.omega
            self._prev_heading_world = pose.theta + cmd.heading
            # keep the detour side until the way to the rejoin point has been open for side_hold
            if cmd.goal_open:
                if self._goal_open_since is None:
                    self._goal_open_since = now
                if now - self._goal_open_since >= c.side_hold:
                    self._side = 0
                else:
                    self._side = cmd.side
            else:
                self._goal_open_since = None
                self._side = cmd.side
        else:
            self._prev_heading_world = None
            self._side, self._goal_open_since = 0, None
        v = lam * vh + (1.0 - lam) * vb
        w = lam * wh + (1.0 - lam) * wb
        # whatever the blend says: brake before anything sensed straight ahead (also mapped walls,
        # e.g. a door jamb when the robot comes back from a detour), allowing for the scans' age
        ahead = float(free_distance(pts_all, np.zeros(1), z.robot_radius + 0.02, 3.0)[0])
        ahead -= abs(self._v) * max(0.0, now - self._oldest_scan)
        v = min(v, math.sqrt(2.0 * c.avoidance.a_dec * max(0.0, ahead - z.d_collision)))
        mode = Mode.AVOID if zone == Zone.CORE else (Mode.BLEND if lam > 0.0 else Mode.FOLLOW)
        return self._finish(now, mode, zone, d, bearing, lam, vb, wb, vh, wh, v, w, "",
                            progress=proj.s, cross=proj.cross_track)
