"""Node tests of coverage_node: plans for named regions, progress from the pose, refusals with reasons."""
from __future__ import annotations

import math

import numpy as np
import pytest
from geometry_msgs.msg import Point, PoseWithCovarianceStamped
from nav_msgs.msg import Path
from rclpy.node import Node
from rki_msgs.msg import CoverageProgress, MapPolygon, PolygonMap
from rki_msgs.srv import PlanCoverage
from sensor_msgs.msg import LaserScan

from rki_mobile.conversions import pose_xy_yaw
from rki_mobile.core.planning import PolygonMap as PolygonMapCore
from rki_mobile.nodes.coverage_node import CoverageNode
from rki_mobile.nodes.topology_node import GRAPH_QOS

pytestmark = pytest.mark.ros


def rect(x0, y0, x1, y1):
    return [Point(x=float(x), y=float(y)) for x, y in ((x0, y0), (x1, y0), (x1, y1), (x0, y1))]


def world() -> PolygonMap:
    """A 6 m x 4 m room with a 1 m box in it, and a region too small for one cell."""
    msg = PolygonMap()
    msg.polygons = [
        MapPolygon(name="outer", kind=MapPolygon.KIND_WALL, floor=0, closed=True, vertices=rect(0, 0, 6, 4)),
        MapPolygon(name="box", kind=MapPolygon.KIND_OBSTACLE, floor=0, closed=True, vertices=rect(2, 1.5, 3, 2.5)),
        MapPolygon(name="Room", kind=MapPolygon.KIND_REGION, region_type="room", floor=0, closed=True,
                   vertices=rect(0, 0, 6, 4)),
        MapPolygon(name="Niche", kind=MapPolygon.KIND_REGION, region_type="room", floor=0, closed=True,
                   vertices=rect(5.7, 3.7, 6, 4)),
    ]
    return msg


@pytest.fixture
def coverage(rclpy_context, spin_until):
    node = CoverageNode(context=rclpy_context)
    probe = Node("probe", context=rclpy_context)
    probe.create_publisher(PolygonMap, "world_map", GRAPH_QOS).publish(world())
    assert spin_until([node, probe], lambda: bool(node.regions), 5.0)
    client = probe.create_client(PlanCoverage, "plan_coverage")

    def call(**kw) -> PlanCoverage.Response:
        assert spin_until([node, probe], client.service_is_ready, 5.0)
        future = client.call_async(PlanCoverage.Request(**kw))
        assert spin_until([node, probe], future.done, 10.0)
        return future.result()
    return node, probe, call


def start(x, y):
    req = PlanCoverage.Request().start
    req.pose.position.x, req.pose.position.y = float(x), float(y)
    return req


@pytest.mark.parametrize("method", ["henrich_graf", "boustrophedon"])
def test_plan_covers_every_reachable_cell_and_progress_follows_the_pose(coverage, spin_until, method):
    """The plan covers all 92 reachable cells; poses along it drive the progress to DONE."""
    node, probe, call = coverage
    plans: list[Path] = []
    progress: list[CoverageProgress] = []
    probe.create_subscription(Path, "plan", plans.append, GRAPH_QOS)
    probe.create_subscription(CoverageProgress, "coverage_progress", progress.append, 10)
    res = call(region="Room", method=method, known_map=True, use_start=True, start=start(0.25, 0.25))
    assert res.error_code == PlanCoverage.Response.ERROR_NONE, res.error_message
    p = res.progress
    assert p.cells_reachable == 12 * 8 - 4 and p.cells_covered == p.cells_reachable and p.fraction == 1.0
    assert p.cells_blocked == 4 and p.cells_unreachable == 0
    assert len(res.path.poses) >= 10 and res.path.header.frame_id == "map"
    pts = np.array([(ps.pose.position.x, ps.pose.position.y) for ps in res.path.poses])
    grown = PolygonMapCore.create((0, 0, 6, 4), [[(2, 1.5), (3, 1.5), (3, 2.5), (2, 2.5)]])
    assert grown.path_clearance(pts) >= 0.25 + 0.15 - 1e-6 or np.min(grown.clearance(pts)) >= 0.25, \
        "waypoints must keep the robot off the walls and the box"
    assert spin_until([node, probe], lambda: bool(plans), 3.0), "the path was not handed to the navigator"
    assert len(plans[-1].poses) == len(res.path.poses)
    pub = probe.create_publisher(PoseWithCovarianceStamped, "pose", 10)
    dense = np.vstack([np.linspace(a, b, max(2, int(np.hypot(*(b - a)) / 0.2) + 1)) for a, b in zip(pts, pts[1:])])
    half = len(dense) // 2
    for i, (x, y) in enumerate(dense):
        msg = PoseWithCovarianceStamped()
        msg.pose.pose = pose_xy_yaw(float(x), float(y), 0.0)
        pub.publish(msg)
        spin_until([node, probe], lambda: node.pose is not None and node.pose[:2] == (x, y), 1.0)
        if i == half:
            assert spin_until([node, probe], lambda: bool(progress) and 0.3 < progress[-1].fraction < 0.8, 2.0)
            assert progress[-1].state == CoverageProgress.STATE_RUNNING
    assert spin_until([node, probe], lambda: progress[-1].state == CoverageProgress.STATE_DONE, 3.0)
    assert progress[-1].fraction == 1.0 and progress[-1].path_length > 40.0


def test_bad_requests_are_refused_with_reasons(coverage):
    """Unknown region and method, a region smaller than a cell, a start in the box, no pose, unknown mode."""
    _, _, call = coverage
    r = PlanCoverage.Response
    res = call(region="Kitchen", known_map=True, use_start=True, start=start(1, 1))
    assert res.error_code == r.ERROR_UNKNOWN_REGION and "Room" in res.error_message
    res = call(region="Room", method="spiral", known_map=True, use_start=True, start=start(1, 1))
    assert res.error_code == r.ERROR_INVALID_INPUT and "henrich_graf" in res.error_message
    res = call(region="Niche", known_map=True, use_start=True, start=start(5.8, 3.8))
    assert res.error_code == r.ERROR_REGION_TOO_SMALL, res.error_message
    res = call(region="Room", known_map=True, use_start=True, start=start(2.5, 2.0))
    assert res.error_code == r.ERROR_START_BLOCKED and "BLOCKED" in res.error_message
    res = call(region="Room", known_map=True, use_start=True, start=start(math.nan, 1.0))
    assert res.error_code == r.ERROR_INVALID_INPUT
    res = call(region="Room", known_map=True)
    assert res.error_code == r.ERROR_INVALID_INPUT and "pose" in res.error_message
    res = call(region="Room", known_map=True, use_start=True, start=start(1, 1))
    assert res.error_code == r.ERROR_NONE, "a good request after the refusals"


def box_scan(x: float, y: float) -> LaserScan:
    """A 181-beam scan over 360 deg from (x, y), yaw 0, of the 6 m x 4 m room and the 1 m box."""
    segs = np.array([[0, 0, 6, 0], [6, 0, 6, 4], [6, 4, 0, 4], [0, 4, 0, 0],
                     [2, 1.5, 3, 1.5], [3, 1.5, 3, 2.5], [3, 2.5, 2, 2.5], [2, 2.5, 2, 1.5]], dtype=float)
    n = 361
    ang = -math.pi + 2 * math.pi * np.arange(n) / n
    d = np.column_stack((np.cos(ang), np.sin(ang)))
    ranges = np.full(n, np.inf)
    for x0, y0, x1, y1 in segs:
        e = np.array([x1 - x0, y1 - y0])
        den = d[:, 0] * (-e[1]) - d[:, 1] * (-e[0])
        with np.errstate(divide="ignore", invalid="ignore"):
            t = ((x0 - x) * (-e[1]) - (y0 - y) * (-e[0])) / den
            u = (d[:, 0] * (y0 - y) - d[:, 1] * (x0 - x)) / den
        ok = (np.abs(den) > 1e-12) & (t > 0) & (u >= 0) & (u <= 1)
        ranges = np.where(ok, np.minimum(ranges, t), ranges)
    return LaserScan(angle_min=-math.pi, angle_increment=2 * math.pi / n, range_min=0.05, range_max=20.0,
                     ranges=[float(v) for v in ranges])


def test_unknown_map_discovers_the_box_from_scans_and_replans(coverage, spin_until):
    """Unknown map: the box is not in the grid; scans that show it block its cells and the rest is replanned."""
    node, probe, call = coverage
    plans: list[Path] = []
    probe.create_subscription(Path, "plan", plans.append, GRAPH_QOS)
    res = call(region="Room", known_map=False, use_start=True, start=start(1.75, 2.25))
    assert res.error_code == PlanCoverage.Response.ERROR_NONE, res.error_message
    assert res.progress.cells_blocked == 0 and res.progress.cells_reachable == 96
    assert spin_until([node, probe], lambda: bool(plans), 3.0)
    pose = PoseWithCovarianceStamped()
    pose.pose.pose = pose_xy_yaw(1.75, 2.25, 0.0)
    probe.create_publisher(PoseWithCovarianceStamped, "pose", 10).publish(pose)
    assert spin_until([node, probe], lambda: node.pose is not None, 3.0)
    scans = probe.create_publisher(LaserScan, "scan", 10)
    for _ in range(3):   # readings are counted: two make a cell blocked
        scans.publish(box_scan(1.75, 2.25))
        spin_until([node, probe], lambda: False, 0.2)
    assert spin_until([node, probe], lambda: node.run.replans >= 1, 3.0), "no replan after the box was seen"
    grid = node.run.grid
    assert grid.state[(4, 4)] == 1, "the box cell east of the robot must be blocked"
    assert node.run.discovered >= 1 and len(plans) >= 2
    cells = [(int(a), int(b)) for a, b in node.run.plan.cells]
    assert (4, 4) not in cells, "the new plan must not enter the discovered cell"
    assert cells[0] == (4, 3), "the replan starts in the robot's cell"


def test_direct_drive_turns_drives_and_stops_for_an_unmapped_obstacle(rclpy_context, spin_until):
    """direct_drive: a turn, then a straight command toward the first waypoint; an obstacle ahead that the
    map does not explain stops the robot and blocks the cell in front; bad parameters are refused."""
    from geometry_msgs.msg import Twist
    from rclpy.parameter import Parameter
    with pytest.raises(ValueError, match="direct_drive"):
        CoverageNode(context=rclpy_context, parameter_overrides=[Parameter("direct_drive", value=True)])
    node = CoverageNode(context=rclpy_context, parameter_overrides=[Parameter("drive", value=False),
                                                                   Parameter("direct_drive", value=True)])
    probe = Node("probe", context=rclpy_context)
    probe.create_publisher(PolygonMap, "world_map", GRAPH_QOS).publish(world())
    cmds: list[Twist] = []
    probe.create_subscription(Twist, "cmd_vel", cmds.append, 10)
    assert spin_until([node, probe], lambda: bool(node.regions) and bool(cmds), 5.0)
    assert cmds[-1].linear.x == 0.0 and cmds[-1].angular.z == 0.0, "no run: standing still"
    client = probe.create_client(PlanCoverage, "plan_coverage")
    assert spin_until([node, probe], client.service_is_ready, 5.0)
    pose_pub = probe.create_publisher(PoseWithCovarianceStamped, "pose", 10)

    def put(x, y, yaw):
        msg = PoseWithCovarianceStamped()
        msg.header.stamp = node.get_clock().now().to_msg()   # a fresh pose: an old one stops the robot
        msg.pose.pose = pose_xy_yaw(x, y, yaw)
        pose_pub.publish(msg)
        assert spin_until([node, probe], lambda: node.pose is not None and node.pose[:2] == (x, y), 2.0)
    put(0.6, 0.6, 0.0)
    future = client.call_async(PlanCoverage.Request(region="Room", known_map=True))
    assert spin_until([node, probe], future.done, 5.0) and future.result().error_code == 0
    wp = node.run.waypoints[node.run.drive_index]
    heading = math.atan2(wp[1] - 0.6, wp[0] - 0.6)
    put(0.6, 0.6, heading + 1.0)                      # facing away: turn on the spot
    n = len(cmds)
    assert spin_until([node, probe], lambda: len(cmds) > n + 2, 2.0)
    assert cmds[-1].linear.x == 0.0 and cmds[-1].angular.z < 0.0
    put(0.6, 0.6, heading)                            # facing it: drive
    n = len(cmds)
    assert spin_until([node, probe], lambda: len(cmds) > n + 2, 2.0)
    assert cmds[-1].linear.x > 0.0
    node.ahead_blocked = 0.03                         # an unexplained hit 3 cm ahead of the footprint
    replans = node.run.replans
    n = len(cmds)
    assert spin_until([node, probe], lambda: len(cmds) > n + 2, 2.0)
    assert cmds[-1].linear.x == 0.0
    assert node.run.replans == replans + 1 and node.run.discovered >= 1
