"""Node tests of trajectory_node and axis_control_node (rclpy in this process)."""
from __future__ import annotations

import math

import numpy as np
import pytest
from rclpy.node import Node
from rclpy.parameter import Parameter
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray, String
from trajectory_msgs.msg import JointTrajectory

from rki_manipulator.conversions import trajectory_from_msg, trajectory_to_msg
from rki_manipulator.core.model import load_robot
from rki_manipulator.core.trajectory import quintic_joint_move
from rki_manipulator.nodes.axis_control_node import STATE_QOS, AxisControlNode
from rki_manipulator.nodes.trajectory_node import LATCHED, TrajectoryNode

pytestmark = pytest.mark.ros
Q0 = np.radians([0.0, 20.0, 10.0, 0.0, 60.0, 0.0])


def joint_state(robot, q, t=0.0) -> JointState:
    msg = JointState(name=[j.name for j in robot.joints], position=list(q), velocity=[0.0] * robot.dof)
    msg.header.stamp.sec, msg.header.stamp.nanosec = int(t), int(round((t % 1) * 1e9))
    return msg


def test_trajectory_message_round_trip():
    """trajectory_to_msg and trajectory_from_msg keep every sample."""
    robot = load_robot("kr160")
    traj = quintic_joint_move(robot, Q0, Q0 + 0.1, 1.0)
    back = trajectory_from_msg(trajectory_to_msg(traj, [j.name for j in robot.joints], "base"), robot)
    assert np.allclose(back.q, traj.q) and np.allclose(back.qdd, traj.qdd) and back.dt == pytest.approx(traj.dt)


def test_named_path_is_published_with_an_approach_move(rclpy_context, spin_until):
    """After the first joint state, the lecture path is planned from the arm's position and published."""
    robot = load_robot("kr160")
    node = TrajectoryNode(context=rclpy_context, parameter_overrides=[Parameter("start_path", value="lecture_test")])
    probe = Node("probe", context=rclpy_context)
    got: list[JointTrajectory] = []
    probe.create_subscription(JointTrajectory, "joint_trajectory", got.append, LATCHED)
    pub = probe.create_publisher(JointState, "joint_states", 10)
    assert spin_until([node, probe], lambda: pub.get_subscription_count() > 0, 5.0)
    pub.publish(joint_state(robot, Q0, 1.0))
    assert spin_until([node, probe], lambda: node._outbox is not None, 30.0)
    pub.publish(joint_state(robot, Q0, 1.001))  # the plan goes out with the next state, stamped from it
    assert spin_until([node, probe], lambda: bool(got), 5.0)
    traj = trajectory_from_msg(got[0], robot)
    assert np.allclose(traj.q[0], Q0, atol=1e-12) and traj.duration > 3.0
    assert got[0].header.stamp.sec + got[0].header.stamp.nanosec * 1e-9 == pytest.approx(1.001 + 0.5)


def test_unreachable_circle_is_refused_before_motion(rclpy_context, spin_until):
    """A circle far outside the workspace is refused with a reason and nothing is published."""
    robot = load_robot("kr160")
    node = TrajectoryNode(context=rclpy_context, parameter_overrides=[Parameter("circle_radius", value=2.0)])
    probe = Node("probe", context=rclpy_context)
    got: list[JointTrajectory] = []
    probe.create_subscription(JointTrajectory, "joint_trajectory", got.append, LATCHED)
    pub = probe.create_publisher(String, "named_path", 10)
    js = probe.create_publisher(JointState, "joint_states", 10)
    assert spin_until([node, probe], lambda: pub.get_subscription_count() > 0 and js.get_subscription_count() > 0)
    js.publish(joint_state(robot, Q0))
    spin_until([node, probe], lambda: node.q is not None, 2.0)
    pub.publish(String(data="circle"))
    spin_until([node, probe], lambda: bool(got), 3.0)
    assert not got


def make_controller_pair(ctx, structure):
    node = AxisControlNode(context=ctx, parameter_overrides=[Parameter("structure", value=structure)])
    probe = Node("probe", context=ctx)
    cmds: list[Float64MultiArray] = []
    topic = "current_command" if structure in ("axis", "axis_feedforward") else "effort_command"
    probe.create_subscription(Float64MultiArray, topic, cmds.append, 10)
    js = probe.create_publisher(JointState, "joint_states", STATE_QOS)
    traj_pub = probe.create_publisher(JointTrajectory, "joint_trajectory", LATCHED)
    return node, probe, cmds, js, traj_pub


@pytest.mark.parametrize("structure", ["feedforward", "axis", "axis_feedforward", "decoupled", "linear_state"])
def test_each_structure_answers_a_joint_state_with_a_command(rclpy_context, spin_until, structure):
    """Every structure publishes one finite command per joint state on its command topic."""
    robot = load_robot("kr160")
    node, probe, cmds, js, _ = make_controller_pair(rclpy_context, structure)
    assert spin_until([node, probe], lambda: js.get_subscription_count() > 0, 5.0)
    for k in range(3):
        js.publish(joint_state(robot, Q0, 0.001 * k))
        assert spin_until([node, probe], lambda: len(cmds) == k + 1, 5.0)
    assert all(len(c.data) == 6 and all(math.isfinite(v) for v in c.data) for c in cmds)


def test_far_trajectory_is_refused_and_nan_state_holds(rclpy_context, spin_until):
    """A trajectory starting far from the arm is refused; a NaN joint state latches a hold with a reason."""
    robot = load_robot("kr160")
    node, probe, cmds, js, traj_pub = make_controller_pair(rclpy_context, "decoupled")
    assert spin_until([node, probe], lambda: js.get_subscription_count() > 0, 5.0)
    far = quintic_joint_move(robot, Q0 + 0.5, Q0 + 0.6, 1.0)
    traj_pub.publish(trajectory_to_msg(far, [j.name for j in robot.joints], "base"))
    spin_until([node, probe], lambda: False, 0.3)
    js.publish(joint_state(robot, Q0, 0.0))
    assert spin_until([node, probe], lambda: len(cmds) == 1, 5.0)
    assert node.trajectory is None
    bad = joint_state(robot, Q0, 0.001)
    bad.position[2] = math.nan
    js.publish(bad)
    assert spin_until([node, probe], lambda: len(cmds) == 2, 5.0)
    assert "joint position or velocity is not finite" in node.controller.fault
    assert all(math.isfinite(v) for v in cmds[-1].data)


def test_velocity_reference_is_for_linear_state_only(rclpy_context):
    """velocity_reference switches linear_state's reference; for another structure it is refused with a reason."""
    node = AxisControlNode(context=rclpy_context, parameter_overrides=[
        Parameter("structure", value="linear_state"), Parameter("velocity_reference", value=True)])
    assert node.controller.velocity_reference
    node.destroy_node()
    with pytest.raises(ValueError, match="velocity_reference applies to linear_state only"):
        AxisControlNode(context=rclpy_context, parameter_overrides=[
            Parameter("structure", value="axis"), Parameter("velocity_reference", value=True)])
