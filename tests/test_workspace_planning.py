"""Workspace test: the path planner plans on the simulator's world map, each in its own process."""
from __future__ import annotations


import pytest
from geometry_msgs.msg import PoseStamped
from rclpy.node import Node
from rki_msgs.srv import PlanPath

pytestmark = pytest.mark.ros


@pytest.fixture
def stack(launched):
    return launched("""
nodes:
  - {name: mobile_sim, executable: mobile_sim_node}
  - {name: path_planner, executable: path_planner_node}
""")


def pose(x, y) -> PoseStamped:
    p = PoseStamped()
    p.pose.position.x, p.pose.position.y = float(x), float(y)
    return p


def test_room23_to_the_elevator_door_on_the_world_map(stack, rclpy_context, spin_until):
    """From Room23 to the elevator's door the visibility graph passes the 0.9 m door with clearance >= 0.3 m."""
    probe = Node("probe", context=rclpy_context)
    client = probe.create_client(PlanPath, "plan_path")
    assert spin_until([probe], client.service_is_ready, 30.0)
    res = None
    for _ in range(50):  # the planner may not have the transient-local map yet
        future = client.call_async(PlanPath.Request(planner="visibility", start=pose(9.0, 3.0), goal=pose(7.25, 7.3),
                                                    floor=2))
        assert spin_until([probe], future.done, 30.0)
        res = future.result()
        if res.error_code != PlanPath.Response.ERROR_NO_MAP:
            break
        spin_until([probe], lambda: False, 0.2)
    assert res.error_code == PlanPath.Response.ERROR_NONE, res.error_message
    xs = [p.pose.position for p in res.path.poses]
    assert any(abs(p.x - 10.5) < 0.2 for p in xs), "the path should pass Room23's door at x = 10.5"
    assert res.min_clearance >= 0.3 - 0.02 and 5.0 < res.length < 12.0
    probe.destroy_node()
