"""Node tests of safety_node: sensor messages in, rki_msgs/SafetyState out, NOT-AUS acknowledgement."""
from __future__ import annotations

import pytest
from rclpy.node import Node
from rki_msgs.msg import SafetySensors, SafetyState
from std_srvs.srv import Trigger

from rki_manipulator.nodes.safety_node import RELIABLE, SafetyNode

pytestmark = pytest.mark.ros
NAMES = ["curtain_opening", "mat_outer", "mat_cell", "mat_work", "estop"]


@pytest.fixture
def cell(rclpy_context, spin_until):
    from rclpy.parameter import Parameter
    # sim time without /clock: the silence check runs on the message stamps alone
    node = SafetyNode(context=rclpy_context, parameter_overrides=[Parameter("use_sim_time", value=True)])
    probe = Node("probe", context=rclpy_context)
    states: list[SafetyState] = []
    probe.create_subscription(SafetyState, "safety_state", states.append, RELIABLE)
    pub = probe.create_publisher(SafetySensors, "safety_sensors", RELIABLE)
    client = probe.create_client(Trigger, "acknowledge")
    assert spin_until([node, probe], lambda: pub.get_subscription_count() > 0, 5.0)

    def send(t: float, **active) -> SafetyState:
        msg = SafetySensors(names=NAMES, active=[bool(active.get(n, False)) for n in NAMES])
        msg.header.stamp.sec, msg.header.stamp.nanosec = int(t), int(round((t % 1) * 1e9))
        n = len(states)
        pub.publish(msg)
        assert spin_until([node, probe], lambda: len(states) > n and abs(
            states[-1].header.stamp.sec + states[-1].header.stamp.nanosec * 1e-9 - t) < 1e-9, 5.0)
        return states[-1]

    def ack() -> Trigger.Response:
        assert spin_until([node, probe], client.service_is_ready, 5.0)
        future = client.call_async(Trigger.Request())
        assert spin_until([node, probe], future.done, 5.0)
        return future.result()
    return node, send, ack, states, lambda: spin_until([node, probe], lambda: bool(states), 2.0)


def test_start_up_holds_the_robot_until_the_sensors_report(rclpy_context, spin_until):
    """Before any sensor message the published state is a protective stop (not a latched NOT-AUS)."""
    node = SafetyNode(context=rclpy_context)
    probe = Node("probe", context=rclpy_context)
    states: list[SafetyState] = []
    probe.create_subscription(SafetyState, "safety_state", states.append, RELIABLE)
    assert spin_until([node, probe], lambda: bool(states), 3.0)
    assert states[0].level == 3 and states[0].speed_override == 0.0 and not states[0].emergency_stop
    assert "waiting" in states[0].reason


def test_levels_follow_the_mats(cell):
    """Nobody: level 0 at full speed; the working-area mat: level 3 and override 0, naming the mat."""
    _, send, _, _, _ = cell
    s = send(1.0)
    assert s.level == 0 and s.speed_override == 1.0
    s = send(1.005, curtain_opening=True)
    assert s.level == 2 and 0.0 < s.speed_override < 1.0
    s = send(1.010, mat_cell=True)
    s = send(1.015, mat_work=True)
    assert s.level == 3 and s.speed_override == 0.0 and "mat_work" in s.sensors
    assert s.reaction == SafetyState.REACTION_PROTECTIVE_STOP and not s.emergency_stop


def test_estop_latches_until_acknowledged_when_released(cell):
    """The NOT-AUS latches; acknowledging while pressed is refused, after release accepted."""
    _, send, ack, _, _ = cell
    send(1.0)
    s = send(1.005, estop=True)
    assert s.emergency_stop and s.speed_override == 0.0 and s.reaction == SafetyState.REACTION_STOP
    assert not ack().success
    s = send(1.010)
    assert s.emergency_stop, "released but not acknowledged: still latched"
    assert ack().success
    assert not send(1.015).emergency_stop


def test_malformed_sensor_message_is_refused(cell, spin_until):
    """A message whose names and states differ in length is refused; the node keeps answering."""
    node, send, _, _, _ = cell
    send(1.0)
    bad = SafetySensors(names=NAMES, active=[False])
    node._on_sensors(bad)  # the callback itself: no exception, nothing evaluated
    assert node.now == pytest.approx(1.0)
    assert send(1.005).level == 0


def test_bad_sensor_configuration_stops_start_up(rclpy_context):
    """Lists of different lengths or an unknown kind raise ValueError naming the problem."""
    from rclpy.parameter import Parameter
    with pytest.raises(ValueError, match="equal lengths"):
        SafetyNode(context=rclpy_context, parameter_overrides=[Parameter("sensor_kinds", value=["estop"])])


ZNAMES = ["curtain_opening", "mat_outer", "mat_cell", "mat_work_core", "mat_work_000", "mat_work_315", "estop"]


def zone_params(**over):
    from rclpy.parameter import Parameter
    values = dict(use_sim_time=True, distant_work=True, sensor_names=ZNAMES,
                  sensor_kinds=["light_curtain"] + ["pressure_mat"] * 5 + ["estop"],
                  sensor_zones=["cell", "outer", "cell", "working", "working", "working", "cell"],
                  sector_sensors=["mat_work_000", "mat_work_315"], sector_spans_deg=[-22.5, 22.5, 292.5, 337.5])
    values.update(over)
    return [Parameter(k, value=v) for k, v in values.items()]


@pytest.fixture
def zone_cell(rclpy_context, spin_until):
    from sensor_msgs.msg import JointState
    node = SafetyNode(context=rclpy_context, parameter_overrides=zone_params())
    probe = Node("probe", context=rclpy_context)
    states: list[SafetyState] = []
    probe.create_subscription(SafetyState, "safety_state", states.append, RELIABLE)
    pub = probe.create_publisher(SafetySensors, "safety_sensors", RELIABLE)
    jpub = probe.create_publisher(JointState, "joint_states", RELIABLE)
    assert spin_until([node, probe], lambda: pub.get_subscription_count() > 0 and jpub.get_subscription_count() > 0,
                      5.0)

    def send(t: float, q1: float, **active) -> SafetyState:
        js = JointState(position=[q1, 0.3, 0.2, 0.0, 0.8, 0.0])
        js.header.stamp.sec, js.header.stamp.nanosec = int(t), int(round((t % 1) * 1e9))
        jpub.publish(js)
        if q1 == q1:
            assert spin_until([node, probe], lambda: node.q1 is not None and abs(node.q1_stamp - t) < 1e-9, 5.0)
        else:
            assert spin_until([node, probe], lambda: node.q1 is None, 5.0)
        msg = SafetySensors(names=ZNAMES, active=[bool(active.get(n, False)) for n in ZNAMES])
        msg.header.stamp = js.header.stamp
        n = len(states)
        pub.publish(msg)
        assert spin_until([node, probe], lambda: len(states) > n and abs(
            states[-1].header.stamp.sec + states[-1].header.stamp.nanosec * 1e-9 - t) < 1e-9, 5.0)
        return states[-1]
    return node, send


def test_distant_arm_keeps_working_at_reduced_speed_near_arm_stops(zone_cell):
    """Reaction (4) in the node: person on the sector mat beside station A; the arm at B (150 deg) works on at
    reduced speed (REACTION_WORK_DISTANT), the arm at A stops; NaN joint state: stop."""
    import math
    _, send = zone_cell
    b, a = math.radians(150.0), 0.0
    send(1.0, b)
    send(1.005, b, curtain_opening=True)
    send(1.010, b, mat_cell=True)
    s = send(1.015, b, mat_work_315=True)
    assert s.level == 3 and s.reaction == SafetyState.REACTION_WORK_DISTANT and s.speed_override == pytest.approx(0.2)
    assert "station B" in s.reason and "mat_work_315" in s.sensors
    assert list(s.occupied_sectors) == ["mat_work_315"] and s.located   # for axis_control's safe_job
    s = send(1.020, float("nan"), mat_work_315=True)
    assert s.reaction == SafetyState.REACTION_PROTECTIVE_STOP and s.speed_override == 0.0
    assert send(1.022, b, mat_work_315=True).reaction == SafetyState.REACTION_WORK_DISTANT
    s = send(1.025, a, mat_work_315=True)
    assert s.reaction == SafetyState.REACTION_PROTECTIVE_STOP and s.speed_override == 0.0
    s = send(1.030, b, mat_work_315=True, mat_work_core=True)
    assert s.reaction == SafetyState.REACTION_PROTECTIVE_STOP and "unknown" in s.reason
    assert not s.located and "mat_work_315" in s.occupied_sectors   # the core mat has no sector


def test_bad_zone_configuration_stops_start_up(rclpy_context):
    """An unknown sector sensor or a wrong number of span values raise ValueError naming the problem."""
    with pytest.raises(ValueError, match="mat_nowhere"):
        SafetyNode(context=rclpy_context, parameter_overrides=zone_params(
            sector_sensors=["mat_work_000", "mat_nowhere"]))
    with pytest.raises(ValueError, match="sector_spans_deg"):
        SafetyNode(context=rclpy_context, parameter_overrides=zone_params(sector_spans_deg=[0.0, 10.0]))
