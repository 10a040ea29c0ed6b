"""Node tests of path_planner_node: maps from rki_msgs/PolygonMap, every planner through the service."""
from __future__ import annotations

import math

import pytest
from geometry_msgs.msg import Point, PoseStamped
from nav_msgs.msg import Path
from rclpy.node import Node
from rki_msgs.msg import MapPolygon, PolygonMap
from rki_msgs.srv import PlanPath

from rki_mobile.nodes.path_planner_node import ALIASES, PathPlannerNode
from rki_mobile.nodes.topology_node import GRAPH_QOS

pytestmark = pytest.mark.ros


def square(x0, y0, x1, y1):
    return [Point(x=float(x), y=float(y)) for x, y in ((x0, y0), (x1, y0), (x1, y1), (x0, y1))]


def room_map(u_shape: bool = False) -> PolygonMap:
    """A 10 m x 10 m room (floor 0) with a square block in the middle, or a U-shaped trap."""
    msg = PolygonMap()
    msg.polygons.append(MapPolygon(name="outer", kind=MapPolygon.KIND_WALL, floor=0, closed=True,
                                   vertices=square(0, 0, 10, 10)))
    if u_shape:
        for name, rect in (("u_back", (6, 3, 6.5, 7)), ("u_top", (4, 6.5, 6.5, 7)), ("u_bottom", (4, 3, 6.5, 3.5))):
            msg.polygons.append(MapPolygon(name=name, kind=MapPolygon.KIND_OBSTACLE, floor=0, closed=True,
                                           vertices=square(*rect)))
    else:
        msg.polygons.append(MapPolygon(name="block", kind=MapPolygon.KIND_OBSTACLE, floor=0, closed=True,
                                       vertices=square(4, 4, 6, 6)))
    msg.polygons.append(MapPolygon(name="box", kind=MapPolygon.KIND_UNMAPPED_OBSTACLE, floor=0, closed=True,
                                   vertices=square(1, 4.5, 2, 5.5)))
    return msg


def pose(x, y) -> PoseStamped:
    p = PoseStamped()
    p.pose.position.x, p.pose.position.y = float(x), float(y)
    return p


@pytest.fixture
def planner(rclpy_context, spin_until):
    def make(u_shape=False):
        node = PathPlannerNode(context=rclpy_context)
        probe = Node("probe", context=rclpy_context)
        pub = probe.create_publisher(PolygonMap, "world_map", GRAPH_QOS)
        pub.publish(room_map(u_shape))
        assert spin_until([node, probe], lambda: 0 in node.maps, 5.0)
        client = probe.create_client(PlanPath, "plan_path")
        plans: list[Path] = []
        probe.create_subscription(Path, "plan", plans.append, GRAPH_QOS)

        def call(**kw):
            assert spin_until([node, probe], client.service_is_ready, 5.0)
            future = client.call_async(PlanPath.Request(**kw))
            assert spin_until([node, probe], future.done, 30.0)
            return future.result()
        return node, call, plans, lambda: spin_until([node, probe], lambda: bool(plans), 2.0)
    return make


@pytest.mark.parametrize("name", ["visibility", "visibility_dfs", "voronoi", "cells_exact", "grid", "quadtree"])
def test_every_roadmap_and_cell_planner_finds_a_clear_path(planner, name):
    """Each planner connects (2, 2) and (8, 8) around the block with clearance >= the robot radius."""
    _, call, plans, wait = planner()
    res = call(planner=name, start=pose(2, 2), goal=pose(8, 8), floor=0, robot_radius=0.3)
    assert res.error_code == PlanPath.Response.ERROR_NONE, res.error_message
    first, last = res.path.poses[0].pose.position, res.path.poses[-1].pose.position
    assert (first.x, first.y) == pytest.approx((2, 2)) and (last.x, last.y) == pytest.approx((8, 8))
    assert res.min_clearance >= 0.3 - 0.02 and res.length >= 6.0 * math.sqrt(2) - 1e-9
    assert wait() and len(plans[-1].poses) == len(res.path.poses)


def test_visibility_graph_length_is_the_closed_form_and_the_unmapped_box_is_ignored(planner):
    """For a point robot the shortest path runs via two block corners; the start inside the unmapped box is free."""
    _, call, _, _ = planner()
    res = call(planner="visibility_graph", start=pose(1.5, 5), goal=pose(8.5, 5), floor=0, robot_radius=1e-6)
    expected = 2 * math.hypot(2.5, 1.0) + 2.0  # (1.5,5) -> (4,6) -> (6,6) -> (8.5,5)
    assert res.error_code == 0, res.error_message
    assert res.length == pytest.approx(expected, abs=1e-4)


def test_potential_method_reports_a_local_minimum(planner):
    """Straight into the U-shaped trap the potential method answers ERROR_LOCAL_MINIMUM saying where."""
    _, call, _, _ = planner(u_shape=True)
    res = call(planner="potential_field", start=pose(2, 5), goal=pose(8.5, 5), floor=0, robot_radius=0.2)
    assert res.error_code == PlanPath.Response.ERROR_LOCAL_MINIMUM, res.error_message
    assert "minimum" in res.error_message


@pytest.mark.parametrize("kw, code, words", [
    ({"planner": "rrt"}, PlanPath.Response.ERROR_UNKNOWN_PLANNER, "valid: visibility"),
    ({"floor": 3}, PlanPath.Response.ERROR_NO_MAP, "floors [0]"),
    ({"start": pose(5, 5)}, PlanPath.Response.ERROR_START_BLOCKED, ""),
    ({"goal": pose(5.1, 5.1)}, PlanPath.Response.ERROR_GOAL_BLOCKED, ""),
    ({"start": pose(math.nan, 1)}, PlanPath.Response.ERROR_INVALID_INPUT, ""),
    ({"goal": pose(20, 20)}, PlanPath.Response.ERROR_INVALID_INPUT, ""),
])
def test_bad_requests_answer_error_codes(planner, kw, code, words):
    """Unknown planners, missing floors, blocked or NaN or outside points get an error code; the node stays up."""
    _, call, _, _ = planner()
    req = {"planner": "visibility", "start": pose(2, 2), "goal": pose(8, 8), "floor": 0, **kw}
    res = call(**req)
    assert res.error_code == code and words in res.error_message, res.error_message
    assert call(planner="visibility", start=pose(2, 2), goal=pose(8, 8), floor=0).error_code == 0


def test_aliases_name_real_planners():
    """Every alias accepted in requests maps onto a planner of the core."""
    from rki_mobile.core.planning import PLANNERS
    assert set(ALIASES.values()) <= set(PLANNERS)
