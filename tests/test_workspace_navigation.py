"""Workspace test: plan on the world map, then drive the plan on the fused pose with the navigator."""
from __future__ import annotations

import math
from pathlib import Path

import pytest
from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import Odometry
from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rki_msgs.msg import AvoidanceState, BumperState
from rki_msgs.srv import PlanPath

pytestmark = pytest.mark.ros
WORLD = Path(__file__).resolve().parents[1] / "src" / "rki_sim_bridge" / "rki_sim_bridge" / "worlds" / "lecture_building.yaml"
SENSOR = QoSProfile(depth=100, reliability=ReliabilityPolicy.BEST_EFFORT)
GOAL = (10.5, 7.2)  # just beyond Room23's 0.9 m door: the plan must pass it


def pose(x, y) -> PoseStamped:
    p = PoseStamped()
    p.pose.position.x, p.pose.position.y = float(x), float(y)
    return p


def test_room23_to_the_corridor_through_the_door(launched, rclpy_context, spin_until):
    """The navigator drives the planned path out of Room23 into Corridor22 without a bumper contact."""
    launched(f"""
nodes:
  - {{name: mobile_sim, executable: mobile_sim_node, parameters: {{speed_factor: 1.5}}}}
  - {{name: odometry, executable: odometry_node}}
  - {{name: fusion, executable: fusion_node, parameters: {{landmark_file: "{WORLD}", initial_pose: [9.0, 3.0, 1.5707963267948966], initial_floor: 2}}}}
  - {{name: path_planner, executable: path_planner_node}}
  - {{name: navigator, executable: navigator_node}}
""")
    probe = Node("probe", context=rclpy_context)
    truth: list[Odometry] = []
    contacts: list[bool] = []
    states: list[AvoidanceState] = []
    probe.create_subscription(Odometry, "ground_truth", truth.append, SENSOR)
    probe.create_subscription(BumperState, "bumper", lambda m: contacts.append(m.contact), SENSOR)
    probe.create_subscription(AvoidanceState, "avoidance_state", states.append, 100)
    client = probe.create_client(PlanPath, "plan_path")
    assert spin_until([probe], lambda: client.service_is_ready() and bool(states), 30.0), "stack not up"
    res = None
    for _ in range(50):
        future = client.call_async(PlanPath.Request(planner="visibility", start=pose(9.0, 3.0), goal=pose(*GOAL),
                                                    floor=2, robot_radius=0.35))  # footprint + zone + margin
        assert spin_until([probe], future.done, 30.0)
        res = future.result()
        if res.error_code != PlanPath.Response.ERROR_NO_MAP:
            break
        spin_until([probe], lambda: False, 0.2)
    assert res.error_code == PlanPath.Response.ERROR_NONE, res.error_message

    def arrived():
        return bool(truth) and math.dist((truth[-1].pose.pose.position.x, truth[-1].pose.pose.position.y), GOAL) < 0.3
    assert spin_until([probe], arrived, 90.0), \
        f"not at the goal: {truth[-1].pose.pose.position if truth else None}, last state {states[-1] if states else None}"
    assert not any(contacts), "bumper contact on the way"
    wrong = [(s.distance, s.source) for s in states
             if s.source != "" and not math.isfinite(s.distance)
             or s.source not in ("laser", "sonar") and math.isfinite(s.distance)]
    assert not wrong, f"avoidance states whose source does not fit their distance: {wrong[:5]}"
    probe.destroy_node()
