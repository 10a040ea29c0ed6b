"""Node tests of odometry_node and fusion_node (rclpy in this process, synthetic sensor messages)."""
from __future__ import annotations

import math

import pytest
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseWithCovarianceStamped
from nav_msgs.msg import Odometry
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import qos_profile_sensor_data
from rki_msgs.msg import Landmark, LandmarkArray
from sensor_msgs.msg import Imu, JointState

from rki_mobile.conversions import pose_xy_yaw
from rki_mobile.nodes.fusion_node import FusionNode
from rki_mobile.nodes.odometry_node import OdometryNode

pytestmark = pytest.mark.ros
R = 0.08


def joints(t: float, left: float, right: float, names=("wheel_left_joint", "wheel_right_joint")) -> JointState:
    msg = JointState(name=list(names), position=[left, right])
    msg.header.stamp.sec, msg.header.stamp.nanosec = int(t), int(round((t % 1.0) * 1e9))
    return msg


def stamped(msg, t: float):
    msg.header.stamp.sec, msg.header.stamp.nanosec = int(t), int(round((t % 1.0) * 1e9))
    return msg


@pytest.fixture
def odo(rclpy_context):
    node = OdometryNode(context=rclpy_context)
    probe = Node("probe", context=rclpy_context)
    got: list[Odometry] = []
    probe.create_subscription(Odometry, "odom", got.append, 100)
    pub = probe.create_publisher(JointState, "joint_states", qos_profile_sensor_data)
    return node, probe, got, pub


def send(spin_until, nodes, pub, got, msgs):
    for m in msgs:
        n = len(got)
        pub.publish(m)
        spin_until(nodes, lambda: len(got) > n, 1.0)


def test_straight_drive_integrates_wheel_travel(odo, spin_until):
    """Both wheels turning by 10 rad moves the odometry 0.8 m straight ahead with growing variance."""
    node, probe, got, pub = odo
    assert spin_until([node, probe], lambda: pub.get_subscription_count() > 0)
    send(spin_until, [node, probe], pub, got, [joints(0.02 * k, 0.5 * k, 0.5 * k) for k in range(21)])
    last = got[-1]
    assert last.pose.pose.position.x == pytest.approx(10.0 * R, abs=1e-12)
    assert abs(last.pose.pose.position.y) < 1e-12 and last.header.frame_id == "odom"
    assert last.pose.covariance[0] > got[1].pose.covariance[0] > 0.0
    assert last.twist.twist.linear.x == pytest.approx(0.5 * R / 0.02)


def test_bad_joint_states_are_refused_and_the_pose_kept(odo, spin_until):
    """NaN angles and missing wheel names are refused (counted); the next good message continues smoothly."""
    node, probe, got, pub = odo
    assert spin_until([node, probe], lambda: pub.get_subscription_count() > 0)
    send(spin_until, [node, probe], pub, got, [joints(0.0, 0.0, 0.0), joints(0.02, 1.0, 1.0)])
    pub.publish(joints(0.04, math.nan, 1.0))
    pub.publish(joints(0.05, 1.0, 1.0, names=("a", "b")))
    spin_until([node, probe], lambda: node.rejected == 2, 2.0)
    assert node.rejected == 2
    send(spin_until, [node, probe], pub, got, [joints(0.06, 2.0, 2.0)])
    assert got[-1].pose.pose.position.x == pytest.approx(2.0 * R, abs=1e-12)


def test_source_restart_does_not_jump_the_pose(odo, spin_until):
    """Stamps and angles starting again from zero re-initialise the odometry without moving its pose."""
    node, probe, got, pub = odo
    assert spin_until([node, probe], lambda: pub.get_subscription_count() > 0)
    send(spin_until, [node, probe], pub, got, [joints(5.0 + 0.02 * k, 1.0 * k, 1.0 * k) for k in range(5)])
    x_before = got[-1].pose.pose.position.x
    send(spin_until, [node, probe], pub, got, [joints(0.0, 0.0, 0.0), joints(0.02, 1.0, 1.0)])
    assert got[-2].pose.pose.position.x == pytest.approx(x_before)
    assert got[-1].pose.pose.position.x == pytest.approx(x_before + R)


def test_fusion_corrects_a_wrong_start_with_landmarks(rclpy_context, spin_until, tmp_path):
    """A robot standing at (1, 0) believed at (1.2, 0.1) converges onto the landmarks' answer; NaN gyro is refused."""
    lm_file = tmp_path / "lm.yaml"
    lm_file.write_text("landmarks:\n  - {id: 1, floor: 0, x: 3.0, y: 0.0}\n  - {id: 2, floor: 0, x: 1.0, y: 2.0}\n")
    node = FusionNode(context=rclpy_context, parameter_overrides=[
        Parameter("landmark_file", value=str(lm_file)), Parameter("initial_pose", value=[1.2, 0.1, 0.0]),
        Parameter("initial_sigma", value=[0.3, 0.3, 0.05])])
    probe = Node("probe", context=rclpy_context)
    fused: list[PoseWithCovarianceStamped] = []
    diags: list[DiagnosticArray] = []
    probe.create_subscription(PoseWithCovarianceStamped, "pose", fused.append, 100)
    probe.create_subscription(DiagnosticArray, "/diagnostics", diags.append, 10)
    odom_pub = probe.create_publisher(Odometry, "odom", 50)
    imu_pub = probe.create_publisher(Imu, "imu", qos_profile_sensor_data)
    lm_pub = probe.create_publisher(LandmarkArray, "landmarks", qos_profile_sensor_data)
    assert spin_until([node, probe], lambda: lm_pub.get_subscription_count() > 0 and imu_pub.get_subscription_count() > 0)
    for k in range(50):
        t = 0.02 * k
        odom = Odometry()
        odom.pose.pose = pose_xy_yaw(0.0, 0.0, 0.0)
        odom_pub.publish(stamped(odom, t))
        imu = Imu()
        imu.angular_velocity.z = math.nan if k == 10 else 0.0
        imu_pub.publish(stamped(imu, t + 0.001))
        if k % 5 == 4:
            lm = LandmarkArray(landmarks=[Landmark(id=1, range=2.0, bearing=0.0, range_variance=4e-4,
                                                   bearing_variance=3e-4),
                                          Landmark(id=2, range=2.0, bearing=math.pi / 2, range_variance=4e-4,
                                                   bearing_variance=3e-4)])
            lm_pub.publish(stamped(lm, t + 0.002))
        spin_until([node, probe], lambda: False, 0.01)
    assert spin_until([node, probe], lambda: len(fused) >= 45, 3.0)
    p = fused[-1].pose.pose.position
    assert math.hypot(p.x - 1.0, p.y) < 0.02, (p.x, p.y)
    assert node.rejected == 1
    assert spin_until([node, probe], lambda: bool(diags), 3.0)
