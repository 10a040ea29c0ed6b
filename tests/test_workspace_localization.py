"""Workspace test: simulator, odometry and fusion in separate processes, fused pose against ground truth."""
from __future__ import annotations

import math
from pathlib import Path

import pytest
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseWithCovarianceStamped, Twist
from nav_msgs.msg import Odometry
from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy

pytestmark = pytest.mark.ros
ROOT = Path(__file__).resolve().parents[1]
WORLD = ROOT / "src" / "rki_sim_bridge" / "rki_sim_bridge" / "worlds" / "lecture_building.yaml"
SENSOR = QoSProfile(depth=100, reliability=ReliabilityPolicy.BEST_EFFORT)


@pytest.fixture
def stack(launched):
    return launched(f"""
nodes:
  - {{name: mobile_sim, executable: mobile_sim_node, parameters: {{speed_factor: 4.0}}}}
  - {{name: odometry, executable: odometry_node}}
  - {{name: fusion, executable: fusion_node, parameters: {{landmark_file: "{WORLD}", initial_pose: [9.0, 3.0, 1.5707963267948966], initial_floor: 2}}}}
""")


def test_fused_pose_follows_ground_truth_while_odometry_drifts(stack, rclpy_context, spin_until):
    """Circling in Room23 for 30 s of sim time, the fused pose stays within 0.1 m of ground truth."""
    probe = Node("probe", context=rclpy_context)
    truth: list[Odometry] = []
    fused: list[PoseWithCovarianceStamped] = []
    odom: list[Odometry] = []
    diags: list[DiagnosticArray] = []
    probe.create_subscription(Odometry, "ground_truth", truth.append, SENSOR)
    probe.create_subscription(PoseWithCovarianceStamped, "pose", fused.append, 100)
    probe.create_subscription(Odometry, "odom", odom.append, 100)
    probe.create_subscription(DiagnosticArray, "/diagnostics", diags.append, 10)
    cmd_pub = probe.create_publisher(Twist, "cmd_vel", 1)
    cmd = Twist()
    cmd.linear.x, cmd.angular.z = 0.5, 0.35
    assert spin_until([probe], lambda: bool(fused), 30.0), "no fused pose"

    def drive():
        cmd_pub.publish(cmd)
        return bool(truth) and truth[-1].header.stamp.sec >= 30
    assert spin_until([probe], drive, 60.0)
    by_stamp = {(t.header.stamp.sec, t.header.stamp.nanosec): t.pose.pose.position for t in truth}
    errors = [math.hypot(f.pose.pose.position.x - by_stamp[k].x, f.pose.pose.position.y - by_stamp[k].y)
              for f in fused if (k := (f.header.stamp.sec, f.header.stamp.nanosec)) in by_stamp]
    assert len(errors) > 500
    assert max(errors[-200:]) < 0.1, f"fused error at the end {max(errors[-200:]):.3f} m"
    assert diags and diags[-1].status[0].message == "all inputs live", diags[-1].status[0].message
    probe.destroy_node()
