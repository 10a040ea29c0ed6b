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


def test_state_names_the_sensor_that_saw_the_nearest_obstacle():
    """source is "laser" for a post both sensors see (the laser point explains the echo), "sonar" for glass."""
    post = [(1.2, 0.0, 0.1)]
    nav = straight_nav()
    feed(nav, 0.0, Pose2D(0.0, 0.0, 0.0), post, post)
    st = nav.step(0.0)
    assert math.isfinite(st.d) and st.source == "laser"
    nav = straight_nav()
    feed(nav, 0.0, Pose2D(0.0, 0.0, 0.0), [], post)
    st = nav.step(0.0)
    assert math.isfinite(st.d) and st.source == "sonar"
    nav = straight_nav()
    feed(nav, 0.0, Pose2D(0.0, 0.0, 0.0), [], [])
    st = nav.step(0.0)
    assert st.d == math.inf and st.source == ""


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


# ------------------------------------------------------------------ polygon worlds (walls and boxes)
def rect(x0: float, y0: float, x1: float, y1: float) -> list[tuple[float, float]]:
    return [(x0, y0), (x1, y0), (x1, y1), (x0, y1)]


def segments_of(walls: list[tuple[float, float, float, float]], boxes: list[list[tuple[float, float]]]) -> np.ndarray:
    """All solid segments (x0, y0, x1, y1): walls and box outlines, shape (N, 4)."""
    segs = [tuple(w) for w in walls]
    for b in boxes:
        for p, q in zip(b, b[1:] + b[:1]):
            segs.append((p[0], p[1], q[0], q[1]))
    return np.array(segs, dtype=float)


def ray_segments(ox: np.ndarray, oy: np.ndarray, ang: np.ndarray, segs: np.ndarray) -> np.ndarray:
    """Range along each ray (origins ox, oy, directions ang) to the nearest segment (inf if none)."""
    ox, oy = np.broadcast_to(ox, ang.shape), np.broadcast_to(oy, ang.shape)
    dx, dy = np.cos(ang)[:, None], np.sin(ang)[:, None]
    px, py = segs[None, :, 0], segs[None, :, 1]
    ex, ey = segs[None, :, 2] - px, segs[None, :, 3] - py
    den = dx * ey - dy * ex
    wx, wy = px - ox[:, None], py - oy[:, None]
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (wx * ey - wy * ex) / den
        u = (wx * dy - wy * dx) / den
    hit = (np.abs(den) > 1e-12) & (t > 1e-9) & (u >= 0.0) & (u <= 1.0)
    return np.where(hit, t, np.inf).min(axis=1)


def feed_world(nav: Navigator, t: float, pose: Pose2D, segs: np.ndarray) -> None:
    """Front laser (181 beams, 180°) and a 16 x 25° sonar ring (nearest echo in the cone) in a segment world."""
    nav.update_pose(t, pose)
    las_ang = np.linspace(-math.pi / 2, math.pi / 2, 181)
    r_l = ray_segments(np.array(pose.x), np.array(pose.y), pose.theta + las_ang, segs)
    r_l[r_l > 20.0] = np.inf
    nav.update_readings(laser_readings(t, -math.pi / 2, math.pi / 180, r_l, 0.05, 20.0))
    off = np.linspace(-math.radians(12.5), math.radians(12.5), 9)
    b = pose.theta + SONAR_B
    ang = (b[:, None] + off[None, :]).ravel()
    ox = np.repeat(pose.x + R * np.cos(b), len(off))
    oy = np.repeat(pose.y + R * np.sin(b), len(off))
    r_s = ray_segments(ox, oy, ang, segs).reshape(16, len(off)).min(axis=1)
    r_s[r_s > 5.0] = np.inf
    nav.update_readings(sonar_readings(t, SONAR_B, r_s, R, math.radians(25), 0.05, 5.0))
    nav.update_bumper(t, np.zeros(8, dtype=bool))


def true_gap_segments(pose: Pose2D, segs: np.ndarray) -> float:
    """Distance from the footprint to the nearest segment [m]."""
    p = np.array([pose.x, pose.y])
    a, e = segs[:, :2], segs[:, 2:] - segs[:, :2]
    t = np.clip(((p - a) * e).sum(1) / np.maximum((e * e).sum(1), 1e-12), 0.0, 1.0)
    return float(np.min(np.hypot(*(a + t[:, None] * e - p).T))) - R


def step_pose(pose: Pose2D, v: float, w: float, dt: float) -> Pose2D:
    return Pose2D(pose.x + v * dt * math.cos(pose.theta + 0.5 * w * dt),
                  pose.y + v * dt * math.sin(pose.theta + 0.5 * w * dt), pose.theta + w * dt)


def drive_world(nav: Navigator, pose: Pose2D, segs: np.ndarray, t_end: float, dt: float = 0.05):
    """Closed loop of the navigator in a segment world; returns the states and poses."""
    states, poses = [], []
    t = 0.0
    while t < t_end:
        feed_world(nav, t, pose, segs)
        st = nav.step(t)
        states.append(st)
        poses.append(pose)
        if st.mode == Mode.GOAL_REACHED:
            break
        pose = step_pose(pose, st.v, st.omega, dt)
        t += dt
    return states, poses


CORRIDOR_WALLS = [(-1.0, -1.0, 13.0, -1.0), (-1.0, 1.0, 13.0, 1.0)]


def corridor_nav(walls: list, path_end: float = 10.0) -> Navigator:
    """A navigator whose map knows the corridor walls (not the boxes) and a straight path along y = 0."""
    pmap = PolygonMap.create((-2.0, -3.0, 14.0, 3.0), [], walls)
    nav = Navigator(NavigatorConfig(), MapFilter(pmap.clearance, 0.15))
    nav.set_path(np.array([[0.0, 0.0], [path_end, 0.0]]), stamp=0.0)
    return nav


def test_box_in_a_corridor_that_leaves_room_is_passed_without_stopping():
    """An unmapped 0.5 m box in the middle of a 2 m corridor (0.75 m left on each side) is passed.

    Before, the goal direction of R_Hind (the carrot behind the box) and the flipping between
    the two sides made the robot circle in front of such boxes until the way counted as blocked.
    """
    box = rect(4.0, -0.25, 4.5, 0.25)
    segs = segments_of(CORRIDOR_WALLS, [box])
    nav = corridor_nav(CORRIDOR_WALLS)
    states, poses = drive_world(nav, Pose2D(0.0, 0.0, 0.0), segs, 60.0)
    assert states[-1].mode == Mode.GOAL_REACHED, states[-1]
    assert not any(s.announcement for s in states) and not any(s.replan_requested for s in states)
    assert min(true_gap_segments(p, segs) for p in poses) > nav.config.zones.d_collision
    assert max(abs(p.y) for p in poses) > 0.45                  # it went around the box
    assert states[-1].stamp < 40.0
    assert abs(poses[-1].y) < 0.1 and states[-1].lam == 0.0   # back on the path, λ back to 0


def test_box_is_passed_on_the_side_with_room_even_if_the_other_side_is_nearer():
    """The side with the nearer edge (0.25 m off the path) leaves only 0.55 m to the wall; the robot
    must take the other side (0.95 m), found by the local grid search, not the nearer dead end."""
    walls = [(-1.0, -1.3, 13.0, -1.3), (-1.0, 0.8, 13.0, 0.8)]
    box = rect(4.0, -0.35, 4.6, 0.25)
    segs = segments_of(walls, [box])
    nav = corridor_nav(walls)
    states, poses = drive_world(nav, Pose2D(0.0, 0.0, 0.0), segs, 60.0)
    assert states[-1].mode == Mode.GOAL_REACHED, states[-1]
    assert not any(s.announcement for s in states)
    assert min(true_gap_segments(p, segs) for p in poses) > 0.0
    beside = [p.y for p in poses if 4.0 <= p.x <= 4.6]
    assert beside and max(beside) < -0.35                        # below the box, where the room is


def test_two_unmapped_posts_with_a_door_wide_gap_are_passed_through_the_gap():
    """Two unmapped posts 0.8 m apart on the path: the sonar arcs (±12.5° wide) would close the gap;
    echoes that a laser point explains are dropped, so the robot drives through."""
    posts = [rect(4.0, 0.4, 4.3, 0.7), rect(4.0, -0.7, 4.3, -0.4)]
    segs = segments_of(CORRIDOR_WALLS, posts)
    nav = corridor_nav(CORRIDOR_WALLS, 8.0)
    states, poses = drive_world(nav, Pose2D(0.0, 0.0, 0.0), segs, 40.0)
    assert states[-1].mode == Mode.GOAL_REACHED
    assert not any(s.announcement for s in states)
    assert min(true_gap_segments(p, segs) for p in poses) > nav.config.zones.d_collision
    through = [abs(p.y) for p in poses if 4.0 <= p.x <= 4.3]
    assert through and max(through) < 0.15                     # through the gap, not around the posts


def test_obstacle_staying_in_the_collision_zone_stops_then_the_robot_backs_off():
    """A box 3 cm in front: v = ω = 0 at once; after backoff_delay the robot backs off slowly until
    it is out of the collision zone, never moving toward the box meanwhile; no bumper contact."""
    box = rect(0.25 + 0.03, -0.3, 0.6, 0.3)
    segs = segments_of(CORRIDOR_WALLS, [box])
    nav = corridor_nav(CORRIDOR_WALLS)
    nav._v = 0.4
    c = nav.config
    pose, t, dt = Pose2D(0.0, 0.0, 0.0), 0.0, 0.05
    states, gaps = [], []
    while t < 3.0:
        feed_world(nav, t, pose, segs)
        st = nav.step(t)
        states.append(st)
        gaps.append(true_gap_segments(pose, segs))
        pose = step_pose(pose, st.v, st.omega, dt)
        t += dt
    assert states[0].mode == Mode.STOP and states[0].v == 0.0 and states[0].omega == 0.0
    early = [s for s in states if s.stamp < c.backoff_delay - 1e-9]
    assert all(s.v == 0.0 and s.omega == 0.0 for s in early)
    backing = [s for s in states if s.mode == Mode.RETREAT]
    assert backing and all(-c.retreat_speed - 1e-12 <= s.v < 0.0 for s in backing)
    assert all(s.v <= 0.0 for s, g in zip(states, gaps) if g < c.zones.d_collision)
    assert gaps[-1] >= c.zones.d_collision and min(gaps) > 0.0


def test_fully_blocked_corridor_is_announced_and_the_goal_fails_with_a_reason():
    """A box wall across the whole corridor: the robot stops outside the collision zone, announces
    the blocked way, asks for a replan; the goal module finds no other way and reports FAILED."""
    from rki_mobile.core.navigation import GoalManager, GoalPose, GoalState
    from rki_mobile.core.topology import TopologicalMap, TopoNode
    walls = [(-1.0, -1.0, 13.0, -1.0), (-1.0, 1.0, 13.0, 1.0), (-1.0, -1.0, -1.0, 1.0), (13.0, -1.0, 13.0, 1.0)]
    wall_of_boxes = rect(5.0, -1.0, 5.5, 1.0)
    segs = segments_of(walls, [wall_of_boxes])
    topo = TopologicalMap()
    topo.add_node(TopoNode("Corridor", "corridor", 1, 6.0, 0.0))
    pmap = PolygonMap.create((-1.0, -1.0, 13.0, 1.0), [], walls)
    nav = Navigator(NavigatorConfig())
    pose = Pose2D(1.0, 0.0, 0.0)
    nav.update_pose(0.0, pose)
    gm = GoalManager(topo, {1: pmap}, nav, lambda f: None, lambda f, x, y: "Corridor")
    assert gm.set_goal(GoalPose(10.0, 0.0, 1), 0.0, 1).state == GoalState.DRIVING
    t, dt, gaps, said = 0.0, 0.05, [], 0
    while t < 90.0 and gm.state not in (GoalState.FAILED, GoalState.REACHED):
        feed_world(nav, t, pose, segs)
        st = gm.step(t, 1)
        said += bool(st.nav is not None and st.nav.announcement)
        gaps.append(true_gap_segments(pose, segs))
        pose = step_pose(pose, st.v, st.omega, 0.05)
        t += dt
    assert gm.state == GoalState.FAILED and "blocked" in gm.reason, gm.reason
    assert said >= 1 and any(e.startswith("replan") for _, e in gm.events)
    assert min(gaps) > 0.0 and pose.x < 5.0 - R
    assert not nav.has_path                                     # the robot stands


def test_blocking_points_are_the_blocking_obstacle_only():
    """For the replan only the obstacle in the way is reported (with what was seen of it), not
    another unmapped one nearby that leaves a gap the robot fits through."""
    in_the_way = rect(1.0, -0.4, 1.4, 0.4)
    beside = rect(1.0, 1.2, 1.4, 1.5)              # 0.8 m beyond the first: a separate obstacle
    segs = segments_of([], [in_the_way, beside])
    nav = straight_nav()
    for k in range(3):
        feed_world(nav, 0.05 * k, Pose2D(), segs)
        nav.step(0.05 * k)
    pts = nav.blocking_points()
    assert len(pts) >= 3
    assert np.all((pts[:, 0] > 0.9) & (pts[:, 0] < 1.5) & (np.abs(pts[:, 1]) < 0.5)), pts
    assert np.max(pts[:, 1]) > 0.3 and np.min(pts[:, 1]) < -0.3   # its whole front, not a part


def box_points(x0: float, y0: float, x1: float, y1: float, step: float = 0.02) -> np.ndarray:
    """Points on a rectangle's outline (robot frame)."""
    xs, ys = np.arange(x0, x1 + 1e-9, step), np.arange(y0, y1 + 1e-9, step)
    return np.vstack([np.column_stack((xs, np.full(len(xs), y0))), np.column_stack((xs, np.full(len(xs), y1))),
                      np.column_stack((np.full(len(ys), x0), ys)), np.column_stack((np.full(len(ys), x1), ys))])


def test_avoidance_keeps_the_committed_side_and_goes_along_the_edge():
    """A box straight ahead, a bit more to the left: free choice passes it on the right; with the
    left side committed the heading stays left of the goal direction, just clear of the box's edge."""
    from rki_mobile.core.navigation import AvoidanceConfig, avoidance_command, free_distance
    cfg = AvoidanceConfig()
    pts = box_points(0.8, -0.2, 1.2, 0.3)
    free = avoidance_command(pts, 0.0, cfg, goal_distance=2.0)
    assert not free.goal_open and free.side == -1 and free.heading < 0.0
    kept = avoidance_command(pts, 0.0, cfg, side=1, goal_distance=2.0)
    assert kept.side == 1 and kept.heading > 0.0 and kept.v > 0.0
    r_m = cfg.robot_radius + cfg.side_margin
    assert free_distance(pts, np.array([kept.heading]), r_m, cfg.horizon)[0] >= cfg.clear_distance
    # the edge: 10° closer to the goal direction is not open any more
    assert free_distance(pts, np.array([kept.heading - math.radians(10)]), r_m, cfg.horizon)[0] < 2.0


def test_avoidance_switches_side_only_when_nothing_is_open_there():
    """The committed (right) side is kept while a heading on it is free for min_clear, though for
    less than clear_distance (a short move); only a right side closed even for min_clear makes
    R_Hind switch to the left."""
    from rki_mobile.core.navigation import AvoidanceConfig, avoidance_command
    cfg = AvoidanceConfig()
    box = box_points(0.45, -0.3, 0.9, 0.3)
    wall = np.column_stack((np.arange(-1.0, 3.0, 0.02), np.full(200, -0.8)))
    cmd = avoidance_command(np.vstack((box, wall)), 0.0, cfg, side=-1, goal_distance=2.0)
    assert cmd.side == -1 and cmd.heading < 0.0 and not cmd.blocked
    assert cfg.min_clear <= cmd.free_chosen < cfg.clear_distance
    closed = np.column_stack((np.arange(-1.0, 3.0, 0.02), np.full(200, -0.4)))
    cmd = avoidance_command(np.vstack((box, closed)), 0.0, cfg, side=-1, goal_distance=2.0)
    assert cmd.side == 1 and cmd.heading > 0.0
