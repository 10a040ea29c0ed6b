"""arm_demo_node: measure one run of the arm demo and end it (``./run.sh arm``).

A demo supervisor, not part of the robot: it takes the trajectory the
trajectory node published (``joint_trajectory``, latched) and the axis
control's state (``axis_control_state``), and once the arm time has passed
the trajectory's end by ``settle`` seconds it logs the tool's Cartesian
deviation from the reference (maximum and rms over the trajectory [mm],
steps with a saturated command), writes it with the deviation over time to
``summary_file`` (JSON) and exits: 0 for a finite deviation, 1 if the state
reported NaN or nothing arrived within ``timeout`` wall seconds.
"""
from __future__ import annotations

import math
import time

from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rki_msgs.msg import AxisControlState
from trajectory_msgs.msg import JointTrajectory

from rki_mobile.ros_params import Param, declare_all
from rki_mobile.spin import run_node
from rki_sim_bridge.nodes.demo_report import write_summary

LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)
PARAMS = [
    Param("settle", 0.3, "Arm time after the trajectory's end that still counts [s].", 0.0, 60.0, read_only=True),
    Param("timeout", 120.0, "Give up after this many wall seconds without the end [s].", 1.0, 3600.0,
          read_only=True),
    Param("summary_file", "", "Write the figures and the deviation over time as JSON here; '' writes none.",
          read_only=True),
    Param("series_step", 0.01, "Spacing of the stored deviation series [s] (arm time).", 0.001, 1.0, read_only=True),
]


def stamp_s(msg) -> float:
    return msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9


class ArmDemoNode(Node):
    """Collects the tool deviation of one trajectory and summarises it."""

    def __init__(self, **kwargs) -> None:
        super().__init__("arm_demo", **kwargs)
        self.params = declare_all(self, PARAMS)
        self.exit_code: int | None = None
        self.window = None          # (t0, t1) of the trajectory [s], arm time
        self.samples: list[tuple[float, float, bool]] = []
        self.structure = ""
        self.t_wall = time.monotonic()
        self.create_subscription(JointTrajectory, "joint_trajectory", self._on_trajectory, LATCHED)
        self.create_subscription(AxisControlState, "axis_control_state", self._on_state, 100)
        self.create_timer(0.5, self._check_timeout)

    def _on_trajectory(self, msg: JointTrajectory) -> None:
        if not msg.points:
            return
        last = msg.points[-1].time_from_start
        t0 = stamp_s(msg)
        self.window = (t0, t0 + last.sec + last.nanosec * 1e-9)
        self.samples = [s for s in self.samples if s[0] >= t0]
        self.get_logger().info(f"trajectory of {len(msg.points)} points, {self.window[1] - t0:.2f} s from "
                               f"t = {t0:.2f} s")

    def _on_state(self, msg: AxisControlState) -> None:
        if self.exit_code is not None:
            return
        t = stamp_s(msg)
        self.structure = msg.structure
        if self.window is None or t < self.window[0]:
            return
        if t <= self.window[1] + self.params["settle"]:
            self.samples.append((t, float(msg.tool_deviation), bool(msg.saturated)))
            return
        self._finish()

    def _check_timeout(self) -> None:
        if self.exit_code is None and time.monotonic() - self.t_wall > self.params["timeout"]:
            self.get_logger().error(f"no complete trajectory within {self.params['timeout']:.0f} s "
                                    f"({len(self.samples)} states in its window)")
            self.exit_code = 1

    def _finish(self) -> None:
        dev = [s[1] for s in self.samples]
        finite = bool(dev) and all(math.isfinite(d) for d in dev)
        peak = max(dev) * 1e3 if finite else math.nan
        rms = math.sqrt(sum(d * d for d in dev) / len(dev)) * 1e3 if finite else math.nan
        saturated = sum(s[2] for s in self.samples)
        step, series, t_next = self.params["series_step"], [], -math.inf
        for t, d, _ in self.samples:
            if t >= t_next:
                series.append((round(t - self.window[0], 4), d * 1e3))
                t_next = t + step - 1e-9
        result = {"structure": self.structure, "max_mm": peak, "rms_mm": rms, "saturated_steps": saturated,
                  "states": len(self.samples), "duration_s": self.window[1] - self.window[0],
                  "deviation_mm": series}
        self.get_logger().info(f"{self.structure}: tool deviation max {peak:.3f} mm, rms {rms:.3f} mm over "
                               f"{len(self.samples)} states, {saturated} saturated")
        write_summary(self.params["summary_file"], result, indent=None)
        self.exit_code = 0 if finite else 1


NODE_CLASS = ArmDemoNode


def main(args: list[str] | None = None) -> int:
    """Entry point of ``arm_demo_node``."""
    return run_node(ArmDemoNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
