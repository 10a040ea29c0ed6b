"""Node tests of arm_sim_node: lockstep stepping, bad commands, parameters."""
from __future__ import annotations

import math

import pytest
from rclpy.node import Node
from rclpy.parameter import Parameter
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray

from rki_sim_bridge.nodes.arm_sim_node import COMMAND_QOS, STATE_QOS, ArmSimNode

pytestmark = pytest.mark.ros


def setup(ctx, **params):
    sim = ArmSimNode(context=ctx, parameter_overrides=[Parameter(k, value=v) for k, v in params.items()])
    probe = Node("probe", context=ctx)
    states: list[JointState] = []
    probe.create_subscription(JointState, "joint_states", states.append, STATE_QOS)
    pub = probe.create_publisher(Float64MultiArray, "effort_command", COMMAND_QOS)
    return sim, probe, states, pub


def t_of(s: JointState) -> float:
    return s.header.stamp.sec + s.header.stamp.nanosec * 1e-9


def test_one_step_per_command_in_lockstep(rclpy_context, spin_until):
    """Each effort command advances the simulation by exactly dt and yields one joint state."""
    sim, probe, states, pub = setup(rclpy_context, robot="puma560")
    assert spin_until([sim, probe], lambda: bool(states) and pub.get_subscription_count() > 0, 5.0)
    states.clear()
    for k in range(5):
        pub.publish(Float64MultiArray(data=[0.0] * 6))
        assert spin_until([sim, probe], lambda: len(states) == k + 1, 5.0)
    assert [round(t_of(s) * 1e3) for s in states] == [1, 2, 3, 4, 5]
    assert states[-1].name == [j.name for j in sim.robot.joints]


def test_gravity_pulls_an_unactuated_arm(rclpy_context, spin_until):
    """With zero torque the PUMA's shoulder joint starts to fall (velocity grows) step after step."""
    sim, probe, states, pub = setup(rclpy_context, robot="puma560", **{"sim.tacho_noise": 0.0})
    assert spin_until([sim, probe], lambda: pub.get_subscription_count() > 0, 5.0)
    states.clear()
    for k in range(50):
        pub.publish(Float64MultiArray(data=[0.0] * 6))
        spin_until([sim, probe], lambda: len(states) == k + 1, 5.0)
    speeds = [abs(s.velocity[1]) for s in states]
    assert speeds[-1] > speeds[10] > 0.0


def test_nan_command_is_refused_and_the_previous_one_held(rclpy_context, spin_until):
    """A NaN in a command is refused with a reason; the simulator still steps with the last valid command."""
    sim, probe, states, pub = setup(rclpy_context, robot="puma560")
    assert spin_until([sim, probe], lambda: pub.get_subscription_count() > 0, 5.0)
    states.clear()
    pub.publish(Float64MultiArray(data=[0.0, math.nan, 0.0, 0.0, 0.0, 0.0]))
    pub.publish(Float64MultiArray(data=[1.0, 2.0]))
    assert spin_until([sim, probe], lambda: len(states) == 2, 5.0)
    assert sim.refused == 2 and all(math.isfinite(v) for v in states[-1].position)


@pytest.mark.parametrize("params, message", [
    ({"robot": "r2d2"}, "r2d2"),
    ({"q0": [0.0, 1.0]}, "q0"),
    ({"sim.dt": -1.0}, "dt"),
])
def test_bad_parameters_stop_start_up(rclpy_context, params, message):
    """Unknown robots, wrong q0 lengths and invalid sim settings raise ValueError naming them."""
    with pytest.raises(ValueError, match=message):
        ArmSimNode(context=rclpy_context, parameter_overrides=[Parameter(k, value=v) for k, v in params.items()])
