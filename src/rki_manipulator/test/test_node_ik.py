"""Node tests of ik_node: rclpy in this process, real services and topics."""
from __future__ import annotations

import math

import numpy as np
import pytest
from geometry_msgs.msg import Pose, PoseStamped
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import qos_profile_sensor_data
from rki_msgs.srv import ComputeFK, SolveIK
from sensor_msgs.msg import JointState

from rki_manipulator.conversions import matrix_to_pose, pose_to_matrix
from rki_manipulator.core.kinematics import forward_kinematics
from rki_manipulator.core.model import load_robot
from rki_manipulator.nodes.ik_node import IkNode

pytestmark = pytest.mark.ros
Q_KR = [0.3, -0.6, 0.4, 0.5, -0.7, 0.9]


def make(rclpy_context, robot: str = "kr160"):
    node = IkNode(context=rclpy_context, parameter_overrides=[Parameter("robot", value=robot)])
    probe = Node("probe", context=rclpy_context)
    return node, probe


def call(spin_until, nodes, client, request):
    assert spin_until(nodes, client.service_is_ready, 5.0)
    future = client.call_async(request)
    assert spin_until(nodes, future.done, 10.0)
    return future.result()


def test_pose_matrix_round_trip():
    """matrix_to_pose and pose_to_matrix invert each other on a random rotation."""
    t = forward_kinematics(load_robot("puma560"), [0.1, 0.2, -0.3, 0.4, 0.5, -0.6])
    assert np.allclose(pose_to_matrix(matrix_to_pose(t)), t, atol=1e-12)


def test_analytic_solutions_all_reach_the_target(rclpy_context, spin_until):
    """solve_ik (auto) on kr160 answers several labelled branches, each reaching the target, best near the seed."""
    node, probe = make(rclpy_context)
    robot = load_robot("kr160")
    target = matrix_to_pose(forward_kinematics(robot, Q_KR))
    client = probe.create_client(SolveIK, "solve_ik")
    res = call(spin_until, [node, probe], client, SolveIK.Request(target=target, seed=Q_KR))
    assert res.error_code == SolveIK.Response.ERROR_NONE, res.error_message
    assert len(res.solutions) >= 2 and len({s.label for s in res.solutions}) == len(res.solutions)
    for s in res.solutions:
        t = forward_kinematics(robot, s.positions)
        assert np.allclose(t, pose_to_matrix(target), atol=1e-9), s.label
    assert np.allclose(res.solutions[res.best_index].positions, Q_KR, atol=1e-9)


def test_numeric_method_for_the_stanford_arm(rclpy_context, spin_until):
    """The Stanford arm (prismatic joint) is solved numerically with a residual within tolerance."""
    node, probe = make(rclpy_context, "stanford")
    robot = load_robot("stanford")
    q = robot.clip(np.array([0.3, -0.4, 0.5, 0.2, 0.6, -0.3]))
    target = matrix_to_pose(forward_kinematics(robot, q))
    client = probe.create_client(SolveIK, "solve_ik")
    res = call(spin_until, [node, probe], client, SolveIK.Request(target=target, method="auto"))
    assert res.error_code == SolveIK.Response.ERROR_NONE, res.error_message
    assert res.solutions[0].label == "numeric" and res.solutions[0].position_error <= 1e-6


@pytest.mark.parametrize("change, code, words", [
    (lambda r: setattr(r.target.position, "x", math.nan), SolveIK.Response.ERROR_INVALID_INPUT, "non-finite"),
    (lambda r: setattr(r.target.orientation, "w", 3.0), SolveIK.Response.ERROR_INVALID_INPUT, "unit quaternion"),
    (lambda r: setattr(r, "seed", [10.0, 0, 0, 0, 0, 0]), SolveIK.Response.ERROR_INVALID_INPUT, "outside its limits"),
    (lambda r: setattr(r, "method", "magic"), SolveIK.Response.ERROR_UNKNOWN_METHOD, "valid: auto"),
    (lambda r: setattr(r.target.position, "x", 20.0), SolveIK.Response.ERROR_UNREACHABLE, "nearest"),
])
def test_bad_requests_get_codes_and_the_node_survives(rclpy_context, spin_until, change, code, words):
    """Malformed or impossible requests answer an error code and message; a good request still works."""
    node, probe = make(rclpy_context)
    robot = load_robot("kr160")
    good = matrix_to_pose(forward_kinematics(robot, Q_KR))
    client = probe.create_client(SolveIK, "solve_ik")
    req = SolveIK.Request(target=matrix_to_pose(forward_kinematics(robot, Q_KR)))
    change(req)
    res = call(spin_until, [node, probe], client, req)
    assert res.error_code == code and words in res.error_message, res.error_message
    if code == SolveIK.Response.ERROR_UNREACHABLE:
        assert len(res.nearest_positions) == 6 and res.position_residual > 1.0
    res = call(spin_until, [node, probe], client, SolveIK.Request(target=good))
    assert res.error_code == SolveIK.Response.ERROR_NONE


def test_compute_fk_gives_frames_and_p(rclpy_context, spin_until):
    """compute_fk returns the tool pose, n link frames and p = f(q); a wrong length is refused."""
    node, probe = make(rclpy_context)
    robot = load_robot("kr160")
    client = probe.create_client(ComputeFK, "compute_fk")
    res = call(spin_until, [node, probe], client, ComputeFK.Request(positions=Q_KR))
    assert res.error_code == ComputeFK.Response.ERROR_NONE and len(res.frames) == 6
    assert np.allclose(pose_to_matrix(res.tool), forward_kinematics(robot, Q_KR), atol=1e-12)
    res = call(spin_until, [node, probe], client, ComputeFK.Request(positions=[0.0, 1.0]))
    assert res.error_code == ComputeFK.Response.ERROR_INVALID_INPUT and "6 finite values" in res.error_message


def test_joint_states_give_the_tool_pose(rclpy_context, spin_until):
    """A JointState on joint_states is answered with the FK tool pose on tool_pose, stamp kept."""
    node, probe = make(rclpy_context)
    got: list[PoseStamped] = []
    probe.create_subscription(PoseStamped, "tool_pose", got.append, 10)
    pub = probe.create_publisher(JointState, "joint_states", qos_profile_sensor_data)
    msg = JointState(position=Q_KR)
    msg.header.stamp.sec = 7

    def publish_and_check():
        pub.publish(msg)
        return bool(got)
    assert spin_until([node, probe], publish_and_check, 5.0)
    assert got[0].header.stamp.sec == 7 and got[0].header.frame_id == "base"
    assert np.allclose(pose_to_matrix(got[0].pose), forward_kinematics(load_robot("kr160"), Q_KR), atol=1e-12)


def test_unknown_robot_stops_start_up(rclpy_context):
    """An unknown robot name raises ValueError naming the shipped robots."""
    with pytest.raises(ValueError, match="kr160"):
        make(rclpy_context, "r2d2")
