"""Golden-bag replay: the arm's joint states and trajectory through axis control, via DDS and via the core.

bags/arm holds, in lockstep order, every joint state of the arm simulator,
the trajectory (the lecture-style path with its approach move) and every
current command the axis controller (axis_feedforward) answered. Each command
follows the joint state it answers. The controller resets when it takes over
the trajectory (at the first state stamped at or after the trajectory's
header.stamp) and is from then on a deterministic function of its inputs, so
replaying the states from that step on, in bag order, into axis_control_node
(in this process, over DDS) and straight into the core controller must
reproduce the recorded commands to 1e-9 A. (The recorder joined a moment after
the simulator, so the hold before the trajectory is not compared.)
"""
from __future__ import annotations

import numpy as np
import pytest
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray
from trajectory_msgs.msg import JointTrajectory

from replay import bag_dir, read

from rki_manipulator.conversions import trajectory_from_msg
from rki_manipulator.core.control import make_controller
from rki_manipulator.core.model import load_robot
from rki_manipulator.core.trajectory import JointReference
from rki_manipulator.nodes.axis_control_node import AxisControlNode, stamp_s
from rki_manipulator.nodes.trajectory_node import LATCHED

pytestmark = pytest.mark.ros
TOL = 1e-9  # [A]
DESIGN_Q = np.radians([0.0, 20.0, 10.0, 0.0, 60.0, 0.0])


def pair(states, commands, traj, offset):
    """Events from the trajectory's start on, state i answered by command i + offset."""
    t_start = stamp_s(traj)
    first = next(i for i, m in enumerate(states) if m.header.stamp.sec + m.header.stamp.nanosec * 1e-9 >= t_start)
    last = min(len(states), len(commands) - offset)
    return [("trajectory", traj, None)] + [("state", states[i], np.asarray(commands[i + offset].data))
                                           for i in range(first, last)]


@pytest.fixture(scope="module")
def recording():
    """Pair states and commands by their order in their own topics (lockstep: one command per state).

    Receive order across topics is not guaranteed, order within a topic is. The constant offset between
    the two streams (the recorder joined them at different moments) is the one for which the first
    50 steps after the trajectory's start replay exactly; the tests then check every step.
    """
    if not (bag_dir("arm") / "metadata.yaml").exists():
        pytest.fail(f"{bag_dir('arm')} is missing; record it with: python -m rki_sim_bridge.golden arm")
    msgs = read("arm", ("/joint_states", "/joint_trajectory", "/current_command"))
    states = [m for t, _, m in msgs if t == "/joint_states"]
    commands = [m for t, _, m in msgs if t == "/current_command"]
    traj = next(m for t, _, m in msgs if t == "/joint_trajectory")
    topics = [t for t, _, _ in msgs if t != "/joint_trajectory"]
    lead = topics.index("/joint_states")  # commands recorded before the first recorded state
    for offset in sorted(range(lead - 100, lead + 101), key=lambda o: abs(o - lead)):
        events = pair(states, commands, traj, offset)
        probe = events[:51]
        want = np.array([c for kind, _, c in probe if kind == "state"])
        if np.max(np.abs(replay_core(probe) - want)) <= TOL:
            assert len(events) > 5000
            return events
    pytest.fail("no alignment of states and commands reproduces the first steps after the trajectory's start")


def replay_core(events):
    """The core controller with the node's rules: hold the first position until a trajectory is taken over."""
    robot = load_robot("kr160")
    ctrl = make_controller("axis_feedforward", robot, DESIGN_Q, dt=1e-3)
    traj = t_start = hold = pending = None
    out = []
    for kind, m, _ in events:
        if kind == "trajectory":
            pending = m
            continue
        t = m.header.stamp.sec + m.header.stamp.nanosec * 1e-9
        q, qd = np.asarray(m.position), np.asarray(m.velocity)
        if pending is not None and t >= stamp_s(pending):
            candidate = trajectory_from_msg(pending, robot)
            pending = None
            if np.max(np.abs(candidate.q[0] - q)) <= 0.01:
                ctrl.reset()
                traj, t_start = candidate, t
        if traj is not None:
            ref = traj.reference(t - t_start)
        else:
            hold = hold or JointReference(q.copy(), np.zeros(6), np.zeros(6))
            ref = hold
        out.append(ctrl.step(t, q, qd, ref).command)
    return np.array(out)


def test_replay_arm_core_reproduces_the_recorded_commands(recording):
    """Straight through the core controller every recorded current command comes out again (1e-9 A)."""
    want = np.array([c for kind, _, c in recording if kind == "state"])
    got = replay_core(recording)
    worst = np.max(np.abs(got - want), axis=1)
    k = int(np.argmax(worst))
    assert worst[k] <= TOL, f"step {k}: replay {got[k]} recorded {want[k]} (|diff| {worst[k]:.3g} A)"


def test_replay_arm_node_reproduces_the_recorded_commands(recording, rclpy_context, spin_until):
    """axis_control_node fed over DDS gives the same commands as the core and the recording."""
    node = AxisControlNode(context=rclpy_context, parameter_overrides=[
        Parameter("structure", value="axis_feedforward"), Parameter("state_every", value=1000)])
    probe = Node("replay", context=rclpy_context)
    reliable = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)
    state_pub = probe.create_publisher(JointState, "joint_states", reliable)
    traj_pub = probe.create_publisher(JointTrajectory, "joint_trajectory", LATCHED)
    got: list[np.ndarray] = []
    probe.create_subscription(Float64MultiArray, "current_command", lambda m: got.append(np.asarray(m.data)), reliable)
    nodes = [node, probe]
    assert spin_until(nodes, lambda: state_pub.get_subscription_count() > 0 and traj_pub.get_subscription_count() > 0)
    for kind, m, _ in recording:
        if kind == "trajectory":
            traj_pub.publish(m)
            assert spin_until(nodes, lambda: node.pending is not None, 5.0)
        else:
            n = len(got)
            state_pub.publish(m)
            assert spin_until(nodes, lambda: len(got) > n, 2.0)
    want = np.array([c for kind, _, c in recording if kind == "state"])
    got_arr = np.array(got)
    assert got_arr.shape == want.shape
    worst = np.max(np.abs(got_arr - want), axis=1)
    k = int(np.argmax(worst))
    assert worst[k] <= TOL, f"step {k}: node {got_arr[k]} recorded {want[k]} (|diff| {worst[k]:.3g} A)"
    assert np.max(np.abs(got_arr - replay_core(recording))) <= TOL
