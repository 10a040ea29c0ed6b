"""Core tests of the navigator R = λ R_Hind + (1 - λ) R_Bahn of lecture 2.1 (no ROS, kinematic sim)."""
from __future__ import annotations

import math

import numpy as np
import pytest

from rki_mobile.core.errors import InvalidInput
from rki_mobile.core.geometry2d import Pose2D
from rki_mobile.core.navigation import (MapFilter, Mode, Navigator, NavigatorConfig, PathFollower,
                                        PathRejected, laser_readings, sonar_readings)
from rki_mobile.core.planning import PolygonMap

R = 0.25
SONAR_B = 2 * math.pi * np.arange(16) / 16


def ray_circle(ox: float, oy: float, ang: np.ndarray, circles: list[tuple[float, float, float]]) -> np.ndarray:
    """Range along each ray to the nearest circle (inf if none)."""
    out = np.full(len(ang), np.inf)
    dx, dy = np.cos(ang), np.sin(ang)
    for cx, cy, r in circles:
        fx, fy = ox - cx, oy - cy
        b = fx * dx + fy * dy
        c = fx * fx + fy * fy - r * r
        disc = b * b - c
        t = -b - np.sqrt(np.maximum(disc, 0.0))
        out = np.where((disc >= 0) & (t > 0), np.minimum(out, t), out)
    return out


def feed(nav: Navigator, t: float, pose: Pose2D, laser_obs: list, sonar_obs: list, bumper=None) -> None:
    """Synthetic sonar ring (16, 25°) and front laser (181 beams) around circular obstacles."""
    nav.update_pose(t, pose)
    las_ang = np.linspace(-math.pi / 2, math.pi / 2, 181)
    r_l = ray_circle(pose.x, pose.y, pose.theta + las_ang, laser_obs)
    r_l[r_l > 20.0] = np.inf
    nav.update_readings(laser_readings(t, -math.pi / 2, math.pi / 180, r_l, 0.05, 20.0))
    r_s = np.full(16, np.inf)
    for k, b in enumerate(SONAR_B):
        ox, oy = pose.x + R * math.cos(pose.theta + b), pose.y + R * math.sin(pose.theta + b)
        cone = pose.theta + b + np.linspace(-math.radians(12.5), math.radians(12.5), 9)
        r_s[k] = ray_circle(ox, oy, cone, sonar_obs).min()
    r_s[r_s > 5.0] = np.inf
    nav.update_readings(sonar_readings(t, SONAR_B, r_s, R, math.radians(25), 0.05, 5.0))
    nav.update_bumper(t, np.zeros(8, dtype=bool) if bumper is None else bumper)


def drive(nav: Navigator, pose: Pose2D, laser_obs: list, sonar_obs: list, t_end: float,
          dt: float = 0.05) -> tuple[list, list[Pose2D]]:
    """Unicycle integration of the navigator's commands; returns the states and poses."""
    states, poses = [], []
    t = 0.0
    while t < t_end:
        feed(nav, t, pose, laser_obs, sonar_obs)
        st = nav.step(t)
        states.append(st)
        poses.append(pose)
        if st.mode == Mode.GOAL_REACHED:
            break
        th = pose.theta + st.omega * dt
        pose = Pose2D(pose.x + st.v * dt * math.cos(pose.theta + 0.5 * st.omega * dt),
                      pose.y + st.v * dt * math.sin(pose.theta + 0.5 * st.omega * dt), th)
        t += dt
    return states, poses


def true_gap(poses: list[Pose2D], circles: list) -> float:
    """Smallest true distance from the footprint to any circle along the run."""
    return min(math.hypot(p.x - cx, p.y - cy) - r - R for p in poses for cx, cy, r in circles)


def straight_nav(length: float = 12.0) -> Navigator:
    nav = Navigator(NavigatorConfig())
    nav.set_path(np.array([[0.0, 0.0], [length, 0.0]]), stamp=0.0)
    return nav


def test_path_follower_converges_onto_a_straight_path_from_an_offset():
    """Pure pursuit started 0.6 m beside a straight path ends within 2 cm of it."""
    f = PathFollower(np.array([[0.0, 0.0], [20.0, 0.0]]))
    x, y, th, dt = 0.0, 0.6, 0.0, 0.05
    for _ in range(400):
        v, w, _, _ = f.command(Pose2D(x, y, th))
        x, y, th = x + v * dt * math.cos(th), y + v * dt * math.sin(th), th + w * dt
    assert x > 8.0 and abs(y) < 0.02


def test_collision_zone_gives_zero_velocity():
    """An obstacle 3 cm from the footprint stops the robot at once (v = ω = 0, mode STOP)."""
    nav = straight_nav()
    obs = [(0.25 + 0.03 + 0.1, 0.0, 0.1)]
    feed(nav, 0.0, Pose2D(0.0, 0.0, 0.0), obs, obs)
    nav._v = 0.5  # the robot was moving: the stop must not ramp down
    st = nav.step(0.0)
    assert st.mode == Mode.STOP and st.v == 0.0 and st.omega == 0.0


def test_obstacle_ahead_is_passed_outside_the_collision_zone_and_the_path_regained():
    """With an obstacle on the path the blend turns away, passes it without entering the collision zone, and returns."""
    obs = [(4.0, 0.05, 0.3)]
    nav = straight_nav()
    states, poses = drive(nav, Pose2D(0.0, 0.0, 0.0), obs, obs, 60.0)
    turned = [abs(s.omega) > 0.2 and s.lam > 0 for s in states if s.stamp < 8.0]
    assert any(turned)
    assert true_gap(poses, obs) > nav.config.zones.d_collision
    assert max(abs(p.y) for p in poses) > 0.3          # it really went around
    assert states[-1].mode == Mode.GOAL_REACHED and abs(poses[-1].y) < 0.1
    after = [abs(p.y) for p in poses if p.x > 7.0]
    assert max(after) < 0.15


def test_glass_seen_only_by_sonar_is_avoided():
    """An obstacle the laser does not see (glass) but the sonar does is still avoided."""
    glass = [(3.0, 0.0, 0.35)]
    nav = straight_nav(8.0)
    states, poses = drive(nav, Pose2D(0.0, 0.0, 0.0), [], glass, 60.0)
    assert true_gap(poses, glass) > nav.config.zones.d_collision
    assert states[-1].mode == Mode.GOAL_REACHED


def test_bumper_contact_stops_then_retreats():
    """A front bumper contact gives v = 0 first, then a backward retreat, then normal driving."""
    nav = straight_nav()
    hit = np.zeros(8, dtype=bool)
    hit[0] = True
    feed(nav, 0.0, Pose2D(), [], [], bumper=hit)
    nav._v = 0.4
    first = nav.step(0.0)
    assert first.mode == Mode.RETREAT and first.v == 0.0
    feed(nav, 0.5, Pose2D(), [], [])
    assert nav.step(0.5).v < 0.0
    feed(nav, 3.0, Pose2D(), [], [])
    assert nav.step(3.0).mode == Mode.FOLLOW


def test_stale_sensor_stops():
    """A sonar reading older than its timeout stops the robot with the source named."""
    nav = straight_nav()
    feed(nav, 0.0, Pose2D(), [], [])
    assert nav.step(0.0).mode == Mode.FOLLOW
    nav.update_pose(1.0, Pose2D())
    nav.update_bumper(1.0, np.zeros(8, dtype=bool))
    st = nav.step(1.0)
    assert st.mode == Mode.STALE and st.v == 0.0 and st.omega == 0.0 and "sonar" in st.reason


def test_stale_pose_stops():
    """A pose older than its timeout stops the robot although the sensors are fresh."""
    nav = straight_nav()
    feed(nav, 0.0, Pose2D(), [], [])
    nav.update_readings(nav._readings["sonar"].__class__(**{**nav._readings["sonar"].__dict__, "stamp": 1.0}))
    nav.update_readings(nav._readings["laser"].__class__(**{**nav._readings["laser"].__dict__, "stamp": 1.0}))
    nav.update_bumper(1.0, np.zeros(8, dtype=bool))
    st = nav.step(1.0)
    assert st.mode == Mode.STALE and st.v == 0.0 and "pose" in st.reason


def test_blocked_way_announces_after_the_set_time_then_requests_a_replan():
    """A person standing in the core zone: no announcement before blocked_time, one at it, replan after wait_time."""
    cfg = NavigatorConfig(blocked_time=3.0, wait_time=5.0)
    nav = Navigator(cfg)
    nav.set_path(np.array([[0.0, 0.0], [10.0, 0.0]]), stamp=0.0)
    person = [(0.25 + 0.15 + 0.6, 0.0, 0.6)]   # 0.15 m ahead: core zone, wider than the robot
    said = []
    replan_at = None
    for k in range(0, 200):
        t = 0.05 * k
        feed(nav, t, Pose2D(), person, person)
        st = nav.step(t)
        if st.announcement:
            said.append(t)
        if st.replan_requested and replan_at is None:
            replan_at = t
    assert len(said) == 1 and 3.0 - 0.051 <= said[0] <= 3.0 + 0.051
    assert replan_at is not None and replan_at == pytest.approx(said[0] + 5.0, abs=0.051)
    assert nav.last_state.mode == Mode.REPLAN and nav.last_state.v == 0.0


def test_outputs_stay_within_limits():
    """Commands never exceed v_max and ω_max, and speed rises at most a_max Δt per step."""
    obs = [(3.0, 0.2, 0.3)]
    nav = straight_nav(8.0)
    states, _ = drive(nav, Pose2D(0.0, -0.5, 0.8), obs, obs, 40.0)
    c = nav.config
    assert all(abs(s.v) <= c.v_max + 1e-12 and abs(s.omega) <= c.omega_max + 1e-12 for s in states)
    dv = np.diff([s.v for s in states])
    assert dv.max() <= c.a_max * 0.05 + 1e-9


def test_nan_path_is_refused_and_robot_stays_stopped():
    """A path with NaN is refused with the vertex named; the navigator then commands zero."""
    nav = straight_nav()
    with pytest.raises(InvalidInput, match="vertex 1"):
        nav.set_path(np.array([[0.0, 0.0], [np.nan, 1.0], [2.0, 0.0]]))
    feed(nav, 0.0, Pose2D(), [], [])
    st = nav.step(0.0)
    assert st.mode == Mode.IDLE and st.v == 0.0 and st.omega == 0.0


def test_path_through_an_obstacle_is_refused():
    """A path crossing a mapped obstacle is refused with its clearance; the robot stays stopped."""
    pmap = PolygonMap.create((0, 0, 10, 10), [[(4, 4), (6, 4), (6, 6), (4, 6)]], [])
    nav = Navigator()
    with pytest.raises(PathRejected, match="passes 0.000 m") as err:
        nav.set_path(np.array([[1.0, 5.0], [9.0, 5.0]]), known_map=pmap)
    assert err.value.required == pytest.approx(R)
    feed(nav, 0.0, Pose2D(1.0, 5.0, 0.0), [], [])
    assert nav.step(0.0).v == 0.0


def test_map_filter_ignores_mapped_walls_for_the_zones():
    """A wall that is in the map does not raise λ, an unmapped box at the same distance does."""
    pmap = PolygonMap.create((-5, -5, 15, 5), [], [(-2.0, 0.6, 10.0, 0.6)])
    nav = Navigator(NavigatorConfig(), MapFilter(pmap.clearance, 0.15))
    nav.set_path(np.array([[0.0, 0.0], [10.0, 0.0]]), stamp=0.0)
    wall = [(x, 0.6 + 0.05, 0.05) for x in np.arange(-1.0, 3.0, 0.05)]   # the wall as a row of posts
    feed(nav, 0.0, Pose2D(), wall, wall)
    assert nav.step(0.0).lam == 0.0
    box = [(1.0, -0.6, 0.1)]
    feed(nav, 0.05, Pose2D(), wall + box, wall + box)
    assert nav.step(0.05).lam > 0.0
