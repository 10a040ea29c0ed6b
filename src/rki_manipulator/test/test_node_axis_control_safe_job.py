"""Node tests of axis_control_node's safe_job mode (lecture 3.1 reactions (3), (4) with motion).

The node's callbacks are driven directly at the control period (deterministic, no DDS timing); one test
checks the published ``safe_job_state`` over DDS.
"""
from __future__ import annotations

import json
import math

import numpy as np
import pytest
from rclpy.node import Node
from rclpy.parameter import Parameter
from rki_msgs.msg import SafetyState
from sensor_msgs.msg import JointState
from std_msgs.msg import String

from rki_manipulator.conversions import trajectory_to_msg
from rki_manipulator.core.model import load_robot
from rki_manipulator.core.safety_zones import JobMode
from rki_manipulator.core.trajectory import quintic_joint_move
from rki_manipulator.nodes.axis_control_node import STATE_QOS, AxisControlNode

pytestmark = pytest.mark.ros
Q0 = np.radians([0.0, 20.0, 10.0, 0.0, 60.0, 0.0])
SECTORS = ["mat_work_000", "mat_work_045", "mat_work_090", "mat_work_135", "mat_work_180", "mat_work_225",
           "mat_work_315"]
SPANS = [-22.5, 22.5, 22.5, 67.5, 67.5, 112.5, 112.5, 157.5, 157.5, 202.5, 202.5, 247.5, 292.5, 337.5]
DT = 1e-3


def params(**over):
    values = dict(structure="axis_feedforward", use_safety=True, safety_timeout=0.05, safe_job=True,
                  sector_sensors=SECTORS, sector_spans_deg=SPANS, transfer_speed=1.0, transfer_acceleration=2.0)
    values.update(over)
    return [Parameter(k, value=v) for k, v in values.items()]


def stamped(msg, t):
    ns = int(round(t * 1e9))
    msg.header.stamp.sec, msg.header.stamp.nanosec = ns // 1_000_000_000, ns % 1_000_000_000
    return msg


def safety(t, level=0, sensors=(), estop=False, reason="level 0: nobody detected -> full speed", occupied=(),
           located=True):
    reaction = {0: SafetyState.REACTION_NONE, 2: SafetyState.REACTION_REDUCED_SPEED,
                3: SafetyState.REACTION_PROTECTIVE_STOP}[level]
    if estop:
        reaction = SafetyState.REACTION_STOP
    override = {0: 1.0, 2: 0.2, 3: 0.0}[level] if not estop else 0.0
    return stamped(SafetyState(level=level, reaction=reaction, sensors=list(sensors), speed_override=override,
                               emergency_stop=estop, reason=reason, occupied_sectors=list(occupied),
                               located=located), t)


class Driver:
    """Feeds the node joint states (the arm follows the reference exactly) and safety states."""

    def __init__(self, node: AxisControlNode, robot) -> None:
        self.node, self.robot, self.t = node, robot, 0.0
        self.q = Q0.copy()
        self.cmds: list[list[float]] = []
        node.cmd_pub.publish = lambda m: self.cmds.append(list(m.data))   # capture the commands

    def joint_state(self, q=None) -> None:
        q = self.q if q is None else q
        msg = stamped(JointState(name=[j.name for j in self.robot.joints], position=list(q),
                                 velocity=[0.0] * self.robot.dof), self.t)
        self.node._on_joint_states(msg)

    def run(self, seconds, state=None, every=5):
        """Step for ``seconds``; ``state(t)`` gives the safety message every ``every`` steps (None: silent)."""
        for k in range(int(round(seconds / DT))):
            if state is not None and k % every == 0:
                self.node._on_safety(state(self.t))
            self.joint_state()
            job = self.node.job
            if job is not None:
                self.q = job.reference().q.copy()
            self.t += DT


@pytest.fixture
def job_node(rclpy_context):
    robot = load_robot("kr160")
    node = AxisControlNode(context=rclpy_context, parameter_overrides=params())
    drv = Driver(node, robot)
    job = quintic_joint_move(robot, Q0, Q0 + np.radians([0.0, 8.0, -6.0, 0.0, 5.0, 0.0]), 1.0)
    node._on_trajectory(trajectory_to_msg(job, [j.name for j in robot.joints], "base"))
    drv.run(0.3, lambda t: safety(t))
    assert node.job is not None and node.job.status.station == "A" and node.job.status.override == 1.0
    yield node, drv
    node.destroy_node()


def test_person_beside_station_a_sends_the_arm_to_station_b_and_back(job_node):
    """Located person in sector mat_work_315 (beside A): stop, transfer to B, work there at reduced speed;
    after they left: back to A at full speed."""
    node, drv = job_node
    near = lambda t: safety(t, 3, ["mat_work_315"], reason="level 3: working area (mat_work_315)",  # noqa: E731
                            occupied=["mat_work_315"])
    drv.run(0.5, near)
    assert node.job.mode is JobMode.TRANSFER and node.job.status.target == "B"
    assert node.job.status.reaction.name == "WORK_DISTANT"
    drv.run(12.0, near)
    assert node.job.station is not None and node.job.station.name == "B" and node.job.mode is JobMode.WORK
    assert node.job.status.override == pytest.approx(0.2)
    assert math.degrees(drv.q[0]) == pytest.approx(150.0, abs=15.0)
    drv.run(1.5, lambda t: safety(t, 2, ["mat_cell"], reason="level 2: inside the cell (mat_cell)"))
    assert node.job.mode is JobMode.TRANSFER and node.job.status.target == "A"
    drv.run(12.0, lambda t: safety(t))
    assert node.job.station.name == "A" and node.job.status.override == 1.0 and abs(drv.q[0]) < math.radians(15.0)
    assert node.job.transfers == 2


def test_unlocated_person_holds_without_transfer(job_node):
    """A state whose position is not fully known (located false: the core mat, a silent sensor): stop, no transfer."""
    node, drv = job_node
    drv.run(1.0, lambda t: safety(t, 3, ["mat_work_315", "mat_work_core"], occupied=["mat_work_315"], located=False))
    assert node.job.mode is JobMode.HOLD and node.job.transfers == 0
    assert node.job.status.reaction.name == "PROTECTIVE_STOP" and "unknown" in node.job.status.reason
    node2_reason = "level 3 (mat_work_315); occupied sectors: mat_work_315 (position not fully known)"
    drv.run(0.5, lambda t: safety(t, 3, ["mat_work_315"], reason=node2_reason, occupied=["mat_work_315"],
                                  located=False))
    assert node.job.mode is JobMode.HOLD and node.job.transfers == 0


def test_stale_safety_state_brakes_the_job_and_it_resumes(job_node):
    """No safety state for longer than safety_timeout: controlled stop and hold; fresh states resume the job."""
    node, drv = job_node
    drv.run(0.6, None)                                       # the safety node falls silent
    assert node.job.mode is JobMode.HOLD and "stale" in node.job.status.reason
    q = drv.q.copy()
    drv.run(0.2, None)
    assert np.allclose(drv.q, q, atol=1e-12), "the job moved without a safety state"
    drv.run(0.5, lambda t: safety(t))
    assert node.job.mode is JobMode.WORK and node.job.status.override == 1.0


def test_nan_joint_state_stops_the_job_and_the_node_keeps_running(job_node):
    """A NaN position latches the controller's hold; the job brakes; commands stay finite; the job is kept."""
    node, drv = job_node
    bad = drv.q.copy()
    bad[1] = math.nan
    n = len(drv.cmds)
    drv.joint_state(bad)
    assert len(drv.cmds) == n + 1 and all(math.isfinite(v) for v in drv.cmds[-1])
    assert "not finite" in node.job.status.reason and node.job.status.override == 0.0
    assert "not finite" in node.controller.fault
    drv.run(0.5, lambda t: safety(t))
    assert node.job is not None and node.job.mode is JobMode.HOLD and "controller holds" in node.job.status.reason
    assert all(math.isfinite(v) for c in drv.cmds for v in c)


def test_estop_during_a_transfer_stops_it_fastest(job_node):
    """NOT-AUS while turning to B: the rotation brakes within the emergency ramp and holds (SHUTDOWN)."""
    node, drv = job_node
    drv.run(2.0, lambda t: safety(t, 3, ["mat_work_315"], occupied=["mat_work_315"]))
    assert node.job.mode is JobMode.TRANSFER
    drv.run(0.3, lambda t: safety(t, 3, ["mat_work_315"], estop=True, reason="NOT-AUS latched",
                                  occupied=["mat_work_315"]))
    assert node.job.status.reaction.name == "SHUTDOWN"
    q = drv.q.copy()
    drv.run(0.5, lambda t: safety(t, 3, ["mat_work_315"], estop=True, reason="NOT-AUS latched",
                                  occupied=["mat_work_315"]))
    assert np.allclose(drv.q, q, atol=1e-12) and node.job.mode is JobMode.HOLD


def test_job_leaving_the_joint_limits_at_a_station_is_refused(rclpy_context):
    """A job whose station offsets would exceed the joint-1 limits is refused with the reason; the arm holds."""
    robot = load_robot("kr160")
    node = AxisControlNode(context=rclpy_context, parameter_overrides=params())
    drv = Driver(node, robot)
    q_far = Q0 + np.radians([30.0, 0.0, 0.0, 0.0, 0.0, 0.0])
    drv.q = q_far.copy()
    job = quintic_joint_move(robot, q_far, q_far + np.radians([5.0, 0.0, 0.0, 0.0, 0.0, 0.0]), 1.0)
    node._on_trajectory(trajectory_to_msg(job, [j.name for j in robot.joints], "base"))
    drv.run(0.05, lambda t: safety(t))
    assert node.job is None and node.trajectory is None
    assert len(drv.cmds) == 50 and all(math.isfinite(v) for c in drv.cmds for v in c)
    node.destroy_node()


@pytest.mark.parametrize("over, match", [
    (dict(use_safety=False), "use_safety"),
    (dict(station_names=["A", "B", "C"]), "station_names"),
    (dict(station_offsets_deg=[0.0, 200.0]), "station 'B'"),
    (dict(sector_spans_deg=[0.0, 10.0]), "sector_spans_deg"),
    (dict(sector_sensors=[""]), "sector_sensors"),
    (dict(clearance=2.0), "clearance"),
    (dict(job_cycle="loop"), "job_cycle"),
])
def test_bad_safe_job_configuration_stops_start_up(rclpy_context, over, match):
    """Unknown or inconsistent station / sector parameters raise ValueError naming the problem."""
    with pytest.raises(ValueError, match=match):
        AxisControlNode(context=rclpy_context, parameter_overrides=params(**over))


def test_job_state_is_published(rclpy_context, spin_until):
    """The safe_job_state topic carries the station, mode and reaction as JSON."""
    robot = load_robot("kr160")
    node = AxisControlNode(context=rclpy_context, parameter_overrides=params())
    probe = Node("probe", context=rclpy_context)
    got: list[dict] = []
    probe.create_subscription(String, "safe_job_state", lambda m: got.append(json.loads(m.data)), STATE_QOS)
    assert spin_until([node, probe], lambda: node.job_pub.get_subscription_count() > 0, 5.0)
    drv = Driver(node, robot)
    job = quintic_joint_move(robot, Q0, Q0 + np.radians([0.0, 5.0, 0.0, 0.0, 0.0, 0.0]), 1.0)
    node._on_trajectory(trajectory_to_msg(job, [j.name for j in robot.joints], "base"))
    drv.run(0.1, lambda t: safety(t))
    drv.run(0.3, lambda t: safety(t, 3, ["mat_work_315"], occupied=["mat_work_315"]))
    assert spin_until([node, probe], lambda: any(j["mode"] == "transfer" for j in got), 5.0)
    first = got[0]
    assert first["station"] == "A" and first["mode"] == "work" and first["reaction"] == "NONE"
    tr = next(j for j in got if j["mode"] == "transfer")
    assert tr["target"] == "B" and tr["reaction"] == "WORK_DISTANT" and "mat_work_315" in tr["reason"]
    probe.destroy_node()
    node.destroy_node()


def test_no_clear_station_makes_the_arm_turn_away_and_hold(rclpy_context):
    """Reaction (3) in the node: persons beside A (mat_work_045) and beside B (mat_work_135): no station is
    clear, so the arm at A turns away from the one near it (clockwise, within offset_range) and holds."""
    robot = load_robot("kr160")
    node = AxisControlNode(context=rclpy_context, parameter_overrides=params(offset_range_deg=[-30.0, 171.5],
                                                                            avoid_angle_deg=20.0))
    drv = Driver(node, robot)
    job = quintic_joint_move(robot, Q0, Q0 + np.radians([0.0, 8.0, -6.0, 0.0, 5.0, 0.0]), 1.0)
    node._on_trajectory(trajectory_to_msg(job, [j.name for j in robot.joints], "base"))
    drv.run(0.3, lambda t: safety(t))
    both = lambda t: safety(t, 3, ["mat_work_045", "mat_work_135"], occupied=["mat_work_045", "mat_work_135"],  # noqa: E731
                            reason="level 3: working area (mat_work_045, mat_work_135)")
    drv.run(0.6, both)
    assert node.job.mode is JobMode.AVOID and node.job.status.reaction.name == "AVOID"
    q1_start, q1 = drv.q[0], []
    for _ in range(100):
        drv.run(0.1, both)
        q1.append(drv.q[0])
    assert node.job.mode is JobMode.HOLD and node.job.status.reaction.name == "AVOID" and node.job.transfers == 0
    assert np.all(np.diff(q1) <= 1e-12), "the arm turned back towards the person"
    assert q1_start - q1[-1] >= math.radians(20.0) - 1e-9
    node.destroy_node()
