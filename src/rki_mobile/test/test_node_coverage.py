"""Node tests of coverage_node: plans for named regions, progress from the pose, refusals with reasons."""
from __future__ import annotations

import math

import pytest
from geometry_msgs.msg import Point, PoseWithCovarianceStamped
from nav_msgs.msg import Path
from rclpy.node import Node
from rki_msgs.msg import CoverageProgress, MapPolygon, PolygonMap
from rki_msgs.srv import PlanCoverage

from rki_mobile.conversions import pose_xy_yaw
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
    assert len(res.path.poses) >= p.cells_reachable and res.path.header.frame_id == "map"
    assert spin_until([node, probe], lambda: bool(plans), 3.0), "the path was not handed to the navigator"
    assert len(plans[-1].poses) == len(res.path.poses)
    pub = probe.create_publisher(PoseWithCovarianceStamped, "pose", 10)
    half = len(res.path.poses) // 2
    for i, ps in enumerate(res.path.poses):
        msg = PoseWithCovarianceStamped()
        msg.pose.pose = pose_xy_yaw(ps.pose.position.x, ps.pose.position.y, 0.0)
        pub.publish(msg)
        spin_until([node, probe], lambda: node.pose is not None and
                   math.isclose(node.pose[0], ps.pose.position.x), 1.0)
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
    res = call(region="Room", known_map=False, use_start=True, start=start(1, 1))
    assert res.error_code == r.ERROR_INVALID_INPUT and "known_map" in res.error_message
    res = call(region="Room", known_map=True, use_start=True, start=start(1, 1))
    assert res.error_code == r.ERROR_NONE, "a good request after the refusals"
