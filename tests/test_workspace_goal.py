"""Workspace test: the goal interface of navigator_node drives the lecture's route with the elevator ride."""
from __future__ import annotations

import math
from pathlib import Path

import pytest
from nav_msgs.msg import Odometry
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rki_msgs.msg import BumperState, NavigationStatus
from rki_msgs.srv import NavigateTo
from std_msgs.msg import String

pytestmark = pytest.mark.ros
WORLD = Path(__file__).resolve().parents[1] / "src" / "rki_sim_bridge" / "rki_sim_bridge" / "worlds" / "lecture_building.yaml"
SENSOR = QoSProfile(depth=100, reliability=ReliabilityPolicy.BEST_EFFORT)
LATCHED = QoSProfile(depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL)
LECTURE_ROUTE = ["Room23", "Corridor22", "Elevator2", "Corridor1", "Room12"]


def test_go_to_room12_from_room23_rides_the_elevator(launched, rclpy_context, spin_until):
    """Bad goals are refused with a reason; "Room12" is reached over the lecture's route without a contact."""
    launched(f"""
nodes:
  - {{name: mobile_sim, executable: mobile_sim_node, parameters: {{speed_factor: 2.0}}}}
  - {{name: odometry, executable: odometry_node}}
  - {{name: fusion, executable: fusion_node, parameters: {{landmark_file: "{WORLD}", initial_pose: [9.0, 3.0, 1.5707963267948966], initial_floor: 2}}}}
  - {{name: topology, executable: topology_node}}
  - {{name: navigator, executable: navigator_node}}
""")
    probe = Node("probe", context=rclpy_context)
    truth: list[Odometry] = []
    contacts: list[bool] = []
    status: list[NavigationStatus] = []
    regions: list[str] = []
    probe.create_subscription(String, "region", lambda m: regions.append(m.data), LATCHED)
    probe.create_subscription(Odometry, "ground_truth", truth.append, SENSOR)
    probe.create_subscription(BumperState, "bumper", lambda m: contacts.append(m.contact), SENSOR)
    probe.create_subscription(NavigationStatus, "navigation_status", status.append, 100)
    client = probe.create_client(NavigateTo, "navigate_to")
    assert spin_until([probe], lambda: client.service_is_ready() and bool(truth), 30.0), "stack not up"

    def call(**kw) -> NavigateTo.Response:
        future = client.call_async(NavigateTo.Request(**kw))
        assert spin_until([probe], future.done, 30.0)
        return future.result()

    res = call(target="Room99")
    for _ in range(50):   # the node refuses until the maps, the floor and a pose are in
        if res.error_code != NavigateTo.Response.ERROR_INVALID_INPUT or "yet" not in res.error_message:
            break
        spin_until([probe], lambda: False, 0.2)
        res = call(target="Room99")
    assert res.error_code == NavigateTo.Response.ERROR_UNKNOWN_TARGET, res.error_message
    assert "Room99" in res.error_message
    nan_goal = NavigateTo.Request(floor=2)
    nan_goal.pose.pose.position.x = math.nan
    future = client.call_async(nan_goal)
    assert spin_until([probe], future.done, 30.0)
    assert future.result().error_code == NavigateTo.Response.ERROR_INVALID_INPUT

    res = call(target="Room12")
    assert res.error_code == NavigateTo.Response.ERROR_NONE, res.error_message
    assert list(res.route) == LECTURE_ROUTE

    def ended():
        return bool(status) and status[-1].state in (NavigationStatus.STATE_REACHED, NavigationStatus.STATE_FAILED)
    assert spin_until([probe], ended, 150.0), f"no outcome; last status {status[-1] if status else None}"
    last = status[-1]
    assert last.state == NavigationStatus.STATE_REACHED, last.message
    assert any(s.state == NavigationStatus.STATE_ELEVATOR for s in status), "no elevator ride reported"
    assert last.route_index == len(LECTURE_ROUTE) - 1
    assert last.distance_driven > 12.0
    assert regions and regions[-1] == "Room12", f"the simulator has the robot in {regions[-1:]}"
    assert "Elevator1" in regions, f"regions passed: {regions}"
    assert not any(contacts), "bumper contact on the way"
