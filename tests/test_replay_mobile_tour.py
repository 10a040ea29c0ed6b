"""Golden-bag replay: the mobile tour's sensor data through odometry and fusion, via DDS and via the cores.

bags/mobile_tour holds the simulator's sensor topics and the outputs of
odometry_node (/odom) and fusion_node (/pose) as they were accepted. The
recorded inputs are fed in bag order into the nodes (in this process, over
DDS) and, separately, straight into the cores (Odometry, LocalizationEkf); the
two replays must agree with each other to 1e-9 and with the recorded outputs
within the tolerances below (the recorded run started its nodes a moment after
the simulator, so the first outputs are skipped).
"""
from __future__ import annotations

import math

import numpy as np
import pytest
from nav_msgs.msg import Odometry as OdometryMsg
from geometry_msgs.msg import PoseWithCovarianceStamped
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rki_msgs.msg import LandmarkArray
from sensor_msgs.msg import Imu, JointState

from replay import BAGS, bag_dir, compare, feed, read, stamp_ns

from rki_mobile.conversions import yaw_of
from rki_mobile.core.ekf import EkfConfig, LocalizationEkf
from rki_mobile.core.geometry2d import Pose2D
from rki_mobile.core.landmarks import load_landmark_map
from rki_mobile.core.odometry import Odometry, OdometryConfig, increments_from_poses
from rki_mobile.nodes.fusion_node import FusionNode
from rki_mobile.nodes.odometry_node import OdometryNode

pytestmark = pytest.mark.ros
WORLD = BAGS.parent / "src" / "rki_sim_bridge" / "rki_sim_bridge" / "worlds" / "lecture_building.yaml"
INPUTS = ("/joint_states", "/imu", "/landmarks")
START = (9.0, 3.0, math.pi / 2)
# Against the recording [m or rad]: the recorded nodes took their inputs best-effort under load and skipped a
# few, integrating the next increment over two steps instead (a few 1e-5 m), and the fused pose missed a
# few gyro and landmark updates (up to about 1 cm and 0.01 rad); the replays do not skip.
ODOM_TOL, POSE_TOL = 1e-4, 0.02
SKIP_NS = 2_000_000_000  # outputs of the first 2 s of the recording are not compared


def recorded_outputs():
    msgs = read("mobile_tour", ("/odom", "/pose"))
    odom = {stamp_ns(m): (m.pose.pose.position.x, m.pose.pose.position.y, yaw_of(m.pose.pose))
            for t, _, m in msgs if t == "/odom"}
    pose = {stamp_ns(m): (m.pose.pose.position.x, m.pose.pose.position.y, yaw_of(m.pose.pose))
            for t, _, m in msgs if t == "/pose"}
    t0 = min(odom)
    assert max(abs(v) for v in odom[t0]) < 1e-12, (
        f"the recording starts with odometry at {odom[t0]}, not at its first output (0, 0, 0): the recorder missed "
        "the first messages; re-record with python -m rki_sim_bridge.golden mobile_tour")
    return ({k: v for k, v in odom.items() if k - t0 >= SKIP_NS}, {k: v for k, v in pose.items() if k - t0 >= SKIP_NS})


def recorded_inputs():
    """Inputs from the first stamp the recorded odometry answered (so both start alike)."""
    first_odom = min(stamp_ns(m) for t, _, m in read("mobile_tour", ("/odom",)))
    return [(t, m) for t, _, m in read("mobile_tour", INPUTS) if stamp_ns(m) >= first_odom]


def replay_cores(inputs):
    """Odometry and EKF cores fed in bag order, exactly as the nodes use them."""
    odo = Odometry(OdometryConfig())
    ekf = LocalizationEkf(EkfConfig(gyro_timing_std=0.029, history_s=0.5), load_landmark_map(WORLD),
                          Pose2D(*START), np.diag([0.1, 0.1, 0.05]) ** 2, 0.0, 2, 0.0, 0.001)
    odom, pose, prev = {}, {}, None
    for topic, m in inputs:
        t = stamp_ns(m) * 1e-9
        if topic == "/joint_states":
            step = odo.update(t, m.position[0], m.position[1])
            odom[stamp_ns(m)] = (step.pose.x, step.pose.y, step.pose.theta)
            cur = (t, step.pose.x, step.pose.y, step.pose.theta)
            inc = None if prev is None else increments_from_poses(prev, cur, 0.40, 1e-4, 1e-4)
            prev = cur
            if inc is not None:
                ekf.predict(t, *inc)
                pose[stamp_ns(m)] = (ekf.pose.x, ekf.pose.y, ekf.pose.theta)
        elif topic == "/imu":
            ekf.update_gyro(t, m.angular_velocity.z)
        elif m.landmarks:
            lm = m.landmarks
            ekf.update_landmarks(t, 2, [x.id for x in lm], [x.range for x in lm], [x.bearing for x in lm],
                                 math.sqrt(lm[0].range_variance), math.sqrt(lm[0].bearing_variance))
    return odom, pose


def replay_nodes(rclpy_context, spin_until, inputs):
    """odometry_node and fusion_node in this process, fed over DDS in bag order."""
    odo = OdometryNode(context=rclpy_context)
    fus = FusionNode(context=rclpy_context, parameter_overrides=[
        Parameter("landmark_file", value=str(WORLD)), Parameter("initial_pose", value=list(START)),
        Parameter("initial_floor", value=2)])
    probe = Node("replay", context=rclpy_context)
    reliable = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)
    pubs = {"/joint_states": probe.create_publisher(JointState, "joint_states", reliable),
            "/imu": probe.create_publisher(Imu, "imu", reliable),
            "/landmarks": probe.create_publisher(LandmarkArray, "landmarks", reliable)}
    odom, pose = {}, {}
    probe.create_subscription(OdometryMsg, "odom", lambda m: odom.__setitem__(
        stamp_ns(m), (m.pose.pose.position.x, m.pose.pose.position.y, yaw_of(m.pose.pose))), 1000)
    probe.create_subscription(PoseWithCovarianceStamped, "pose", lambda m: pose.__setitem__(
        stamp_ns(m), (m.pose.pose.position.x, m.pose.pose.position.y, yaw_of(m.pose.pose))), 1000)
    nodes = [odo, fus, probe]
    assert spin_until(nodes, lambda: all(p.get_subscription_count() > 0 for p in pubs.values()), 5.0)
    counters = fus.ekf.counters

    def fused_updates(name):
        return lambda: sum(c.accepted + c.gated + c.too_old for n, c in counters.items() if n == name)
    for topic, m in inputs:
        if topic == "/joint_states":  # wait for odometry's answer and for fusion's prediction from it
            n, k = len(odom), fus.ekf.predictions
            pubs[topic].publish(m)
            spin_until(nodes, lambda: len(odom) > n and (fus.ekf.predictions > k or len(odom) == 1), 1.0)
        elif topic == "/imu":
            feed(spin_until, nodes, pubs[topic], m, fused_updates("gyro"))
        elif m.landmarks:
            feed(spin_until, nodes, pubs[topic], m, lambda: sum(
                c.accepted + c.gated + c.too_old for n, c in counters.items() if n.startswith("landmark")))
    spin_until(nodes, lambda: False, 0.3)
    return odom, pose


@pytest.fixture(scope="module")
def inputs():
    if not (bag_dir("mobile_tour") / "metadata.yaml").exists():
        pytest.fail(f"{bag_dir('mobile_tour')} is missing; record it with: python -m rki_sim_bridge.golden mobile_tour")
    return recorded_inputs()


def test_replay_mobile_tour_cores_match_the_recorded_outputs(inputs):
    """Straight through the cores: odometry within 0.1 mm of the recording, the fused pose within 2 cm and 0.02 rad."""
    rec_odom, rec_pose = recorded_outputs()
    odom, pose = replay_cores(inputs)
    compare("odometry (cores)", odom, rec_odom, ODOM_TOL, ("x", "y", "yaw"), 3000)
    compare("fused pose (cores)", pose, rec_pose, POSE_TOL, ("x", "y", "yaw"), 3000)


def test_replay_mobile_tour_nodes_match_the_cores_and_the_recording(inputs, rclpy_context, spin_until):
    """Through the nodes over DDS: the same outputs as the cores (1e-9) and as the recording."""
    core_odom, core_pose = replay_cores(inputs)
    odom, pose = replay_nodes(rclpy_context, spin_until, inputs)
    compare("odometry (nodes vs cores)", odom, core_odom, 1e-9, ("x", "y", "yaw"), 3000)
    compare("fused pose (nodes vs cores)", pose, core_pose, 1e-9, ("x", "y", "yaw"), 3000)
    rec_odom, rec_pose = recorded_outputs()
    compare("odometry (nodes vs recording)", odom, rec_odom, ODOM_TOL, ("x", "y", "yaw"), 3000)
    compare("fused pose (nodes vs recording)", pose, rec_pose, POSE_TOL, ("x", "y", "yaw"), 3000)
