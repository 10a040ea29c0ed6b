"""Workspace test: arm simulator, trajectory and axis control as separate processes, closing the loop at 1 kHz."""
from __future__ import annotations

import math
from pathlib import Path

import pytest
from rclpy.node import Node
from rki_msgs.msg import AxisControlState

pytestmark = pytest.mark.ros
LAUNCH = Path(__file__).resolve().parents[1] / "src" / "rki_sim_bridge" / "launch" / "arm_demo.yaml"


@pytest.fixture
def arm_set(launched):
    """The arm demo's nodes without its supervisor (which ends the set) and its recorder."""
    import yaml
    spec = yaml.safe_load(LAUNCH.read_text())
    spec["nodes"] = [n for n in spec["nodes"] if n["name"] not in ("arm_demo", "recorder")]
    assert {n["name"] for n in spec["nodes"]} == {"arm_sim", "trajectory", "axis_control"}
    return launched(yaml.safe_dump(spec))


def test_lecture_path_tracked_within_a_millimetre(arm_set, rclpy_context, spin_until):
    """Under axis control with feedforward the tool follows the lecture path within 1 mm, in lockstep sim time."""
    probe = Node("probe", context=rclpy_context)
    states: list[AxisControlState] = []
    probe.create_subscription(AxisControlState, "axis_control_state", states.append, 1000)

    def moving():
        return any(any(abs(v) > 1e-3 for v in s.velocity_desired) for s in states)
    assert spin_until([probe], moving, 60.0), "no trajectory was started"
    t_move = next(s for s in states if any(abs(v) > 1e-3 for v in s.velocity_desired)).header.stamp.sec

    def finished():
        return bool(states) and states[-1].header.stamp.sec >= t_move + 9
    assert spin_until([probe], finished, 120.0), f"simulation stalled at t = {states[-1].header.stamp.sec} s"
    deviations = [s.tool_deviation for s in states if s.header.stamp.sec >= t_move - 1]
    stamps = [s.header.stamp.sec + s.header.stamp.nanosec * 1e-9 for s in states]
    assert all(math.isfinite(d) for d in deviations)
    assert max(deviations) < 1e-3, f"max tool deviation {max(deviations) * 1e3:.3f} mm"
    steps = [round((b - a) * 1e3) for a, b in zip(stamps, stamps[1:])]
    assert set(steps) == {10}, "the axis-control state must come every 10 steps of 1 ms, none lost"
    probe.destroy_node()
