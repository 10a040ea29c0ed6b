"""axis_control_node: the lecture's five control structures at the control period (lecture 3.4).

On every joint state it looks up the reference q_soll, q'_soll, q''_soll of
the active trajectory at the state's stamp, runs the chosen structure and
publishes the command: joint torques on ``effort_command`` or motor currents
on ``current_command`` (std_msgs/Float64MultiArray, the forward-command
convention of ros2_control). Structures (parameter ``structure``):
``feedforward`` (open loop with the inverse model), ``axis`` (P position, PI
velocity, PI current cascade per axis), ``axis_feedforward`` (the cascade
plus inverse-model feedforward), ``decoupled`` (tau = H u + h with a state
controller on the n double integrators) and ``linear_state`` (a linear state
controller without decoupling, the lecture's baseline). Before a trajectory
arrives the arm holds the position it had at start-up. A NaN joint state, a
reference that jumps or leaves the limits latches a safe hold (gravity
compensation) and says why.
"""
from __future__ import annotations

import numpy as np
from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rki_msgs.msg import AxisControlState, SafetyState
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray
from trajectory_msgs.msg import JointTrajectory

from rki_manipulator.conversions import trajectory_from_msg
from rki_manipulator.core.control import STRUCTURES, CommandMode, make_controller
from rki_manipulator.core.errors import RkiError
from rki_manipulator.core.kinematics import forward_kinematics
from rki_manipulator.core.model import load_robot
from rki_manipulator.core.safety import TimeScaledTrajectory
from rki_manipulator.core.trajectory import JointReference
from rki_manipulator.nodes.trajectory_node import LATCHED
from rki_manipulator.ros_params import Param, declare_all
from rki_manipulator.spin import run_node

PARAMS = [
    Param("robot", "kr160", "Robot table the controller uses as its model (shipped name or YAML path).",
          read_only=True),
    Param("structure", "axis_feedforward", f"Control structure: {', '.join(STRUCTURES)}.", read_only=True),
    Param("dt", 1e-3, "Control period T_s [s]; the simulator steps with the same period.", 1e-4, 0.1,
          read_only=True),
    Param("design_q", [0.0, 20.0, 10.0, 0.0, 60.0, 0.0],
          "Configuration the axis and linear state controllers are designed (linearised) at [deg].", read_only=True),
    Param("start_tolerance", 0.01, "Largest distance between the arm and a new trajectory's first point [rad].",
          1e-6, 1.0),
    Param("state_every", 10, "Publish the axis-control state every this many steps [1].", 1, 10000),
    Param("use_safety", False, "Obey rki_msgs/SafetyState on 'safety_state': its speed override scales the "
          "trajectory's time (the tool stays on its path), 0 brakes to standstill and holds, NOT-AUS brakes "
          "fastest.", read_only=True),
    Param("safety_timeout", 0.05, "With use_safety: a safety state older than this (arm time) stops the arm [s].",
          1e-3, 10.0, read_only=True),
]
STATE_QOS = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)


def start_time(msg: JointTrajectory) -> float:
    """When a trajectory starts [s]: its header.stamp, or at once (0) if that is zero."""
    return msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9


class AxisControlNode(Node):
    """Runs one control structure on the arm's joint states."""

    def __init__(self, **kwargs) -> None:
        super().__init__("axis_control", **kwargs)
        self.params = declare_all(self, PARAMS)
        p = self.params
        if p["structure"] not in STRUCTURES:
            raise ValueError(f"structure '{p['structure']}' is not one of {', '.join(STRUCTURES)}")
        self.robot = load_robot(p["robot"])
        if len(p["design_q"]) != self.robot.dof:
            raise ValueError(f"design_q needs {self.robot.dof} values [deg]")
        self.controller = make_controller(p["structure"], self.robot, np.radians(p["design_q"]), dt=p["dt"])
        self.names = [j.name for j in self.robot.joints]
        self.trajectory = None
        self.t_start: float | None = None
        self.pending: JointTrajectory | None = None
        self.hold: JointReference | None = None
        self.steps = 0
        self.last_fault = ""
        topic = "current_command" if self.controller.mode is CommandMode.CURRENT else "effort_command"
        self.cmd_pub = self.create_publisher(Float64MultiArray, topic, QoSProfile(depth=10,
                                             reliability=ReliabilityPolicy.RELIABLE))
        self.state_pub = self.create_publisher(AxisControlState, "axis_control_state", 10)
        self.create_subscription(JointState, "joint_states", self._on_joint_states, STATE_QOS)
        self.create_subscription(JointTrajectory, "joint_trajectory", self._on_trajectory, LATCHED)
        self.scaled: TimeScaledTrajectory | None = None
        self.safety: SafetyState | None = None
        self.safety_stop_reason = ""
        if p["use_safety"]:
            self.create_subscription(SafetyState, "safety_state", self._on_safety, STATE_QOS)
        self.get_logger().info(f"structure '{p['structure']}' on '{self.robot.name}', commands on '{topic}'")

    def _on_safety(self, msg: SafetyState) -> None:
        self.safety = msg

    def _override(self, t: float) -> tuple[float, bool]:
        """Speed override target and NOT-AUS flag in effect at t (a missing or stale state stops)."""
        s = self.safety
        if s is None:
            why = "no safety state received"
        elif t - (s.header.stamp.sec + s.header.stamp.nanosec * 1e-9) > self.params["safety_timeout"]:
            why = "safety state is stale"
        else:
            self.safety_stop_reason = ""
            return float(min(max(s.speed_override, 0.0), 1.0)), bool(s.emergency_stop)
        if why != self.safety_stop_reason:
            self.get_logger().error(f"{why}: braking to standstill")
            self.safety_stop_reason = why
        return 0.0, False

    def _on_trajectory(self, msg: JointTrajectory) -> None:
        self.pending = msg  # taken over at the first joint state at or after header.stamp

    def _take_pending(self, t: float, q: np.ndarray) -> None:
        msg, self.pending = self.pending, None
        try:
            traj = trajectory_from_msg(msg, self.robot)
        except RkiError as exc:
            self.get_logger().error(f"trajectory refused: {exc}")
            return
        gap = float(np.max(np.abs(traj.q[0] - q)))
        if gap > self.params["start_tolerance"]:
            self.get_logger().error(f"trajectory refused: it starts {gap:.4f} rad away from the arm's position "
                                    f"(start_tolerance {self.params['start_tolerance']} rad)")
            return
        self.controller.reset()
        self.trajectory, self.t_start = traj, t
        if self.params["use_safety"]:
            self.scaled = TimeScaledTrajectory(traj)
        self.get_logger().info(f"trajectory of {traj.duration:.2f} s started at t = {t:.3f} s")

    def _on_joint_states(self, msg: JointState) -> None:
        t = msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9
        q = np.asarray(msg.position, dtype=float)
        qd = np.asarray(msg.velocity, dtype=float)
        if q.shape != (self.robot.dof,) or qd.shape != (self.robot.dof,):
            self.get_logger().error(f"joint_states needs {self.robot.dof} positions and velocities; ignored",
                                    throttle_duration_sec=1.0)
            return
        if self.pending is not None and np.all(np.isfinite(q)) and t >= start_time(self.pending):
            self._take_pending(t, q)
        if self.scaled is not None:
            target, emergency = self._override(t)
            ref = self.scaled.step(target, self.params["dt"], emergency)
        elif self.trajectory is not None:
            ref = self.trajectory.reference(t - self.t_start)
        else:
            if self.hold is None and np.all(np.isfinite(q)):
                self.hold = JointReference(q.copy(), np.zeros_like(q), np.zeros_like(q))
            ref = self.hold if self.hold is not None else JointReference(self.robot.home, np.zeros_like(q),
                                                                        np.zeros_like(q))
        out = self.controller.step(t, q, qd, ref)
        self.cmd_pub.publish(Float64MultiArray(data=out.command.tolist()))
        if out.fault and out.fault != self.last_fault:
            self.get_logger().error(f"holding the arm: {out.fault}")
        self.last_fault = out.fault
        self.steps += 1
        if self.steps % self.params["state_every"] == 0:
            self._publish_state(msg, ref, q, qd, out)

    def _publish_state(self, msg: JointState, ref: JointReference, q, qd, out) -> None:
        state = AxisControlState(structure=self.params["structure"], joint_names=self.names)
        state.header.stamp = msg.header.stamp
        state.position_desired, state.position = ref.q.tolist(), q.tolist()
        state.velocity_desired, state.velocity = ref.qd.tolist(), qd.tolist()
        state.acceleration_desired = ref.qdd.tolist()
        state.position_error = out.error.tolist()
        effort = out.command * self.controller.gkt if out.mode is CommandMode.CURRENT else out.command
        state.effort = effort.tolist()
        state.saturated = bool(out.saturated)
        if np.all(np.isfinite(q)):
            state.tool_deviation = float(np.linalg.norm(forward_kinematics(self.robot, ref.q)[:3, 3]
                                                        - forward_kinematics(self.robot, q)[:3, 3]))
        else:
            state.tool_deviation = float("nan")
        self.state_pub.publish(state)


NODE_CLASS = AxisControlNode


def main(args: list[str] | None = None) -> int:
    """Entry point of ``axis_control_node``."""
    return run_node(AxisControlNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
