"""Workspace test: a person walks into the robot cell; the arm slows, stops on its path, and resumes."""
from __future__ import annotations

from pathlib import Path

import pytest
from rclpy.node import Node
from rki_msgs.msg import AxisControlState, SafetyState

pytestmark = pytest.mark.ros
LAUNCH = Path(__file__).resolve().parents[1] / "src" / "rki_sim_bridge" / "launch" / "cell_demo.yaml"


def stamp(msg) -> float:
    return msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9


def test_person_in_the_working_area_stops_the_arm_on_its_path(launched, rclpy_context, spin_until):
    """Level 3 brings the reference to rest within the braking ramp; the tool stays within 1 mm of its path."""
    launched(LAUNCH)
    probe = Node("probe", context=rclpy_context)
    safety: list[SafetyState] = []
    control: list[AxisControlState] = []
    probe.create_subscription(SafetyState, "safety_state", safety.append, 1000)
    probe.create_subscription(AxisControlState, "axis_control_state", control.append, 1000)
    def stops():  # protective stops caused by a sensor (not the start-up hold before the sensors report)
        return [s for s in safety if s.reaction == SafetyState.REACTION_PROTECTIVE_STOP and "mat_work" in s.sensors]
    assert spin_until([probe], lambda: bool(stops()), 90.0), "the person never reached level 3"
    t_stop = stamp(stops()[0])
    assert spin_until([probe], lambda: bool(control) and stamp(control[-1]) > t_stop + 1.0, 60.0)
    resting = [c for c in control if t_stop + 0.5 <= stamp(c) <= t_stop + 1.0]
    assert resting and all(max(abs(v) for v in c.velocity_desired) < 1e-9 for c in resting), \
        "the reference did not come to rest within 0.5 s of the protective stop"
    assert max(c.tool_deviation for c in control if stamp(c) <= t_stop + 1.0) < 1e-3
    assert spin_until([probe], lambda: any(s.level == 0 and stamp(s) > t_stop for s in safety), 60.0)
    assert not any(s.emergency_stop for s in safety), "no NOT-AUS was pressed: nothing may latch"
    probe.destroy_node()
