"""trajectory_node: Cartesian paths and joint moves to joint trajectories (lecture 3.4).

Turns a Cartesian path p_soll(t) into q_soll(t) by inverse kinematics along
one continuous branch, with q'_soll = J^-1 p' and q''_soll = J^-1 (p'' - J' q'),
and publishes it as trajectory_msgs/JointTrajectory (sampled at the control
period); joint-space goals become quintic moves. Paths that leave the
workspace, pass a singularity or exceed a joint limit are refused before any
motion, with the reason logged.
"""
from __future__ import annotations

import math

import numpy as np
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState
from std_msgs.msg import String
from trajectory_msgs.msg import JointTrajectory

from rki_manipulator.conversions import trajectory_to_msg
from rki_manipulator.core.errors import RkiError
from rki_manipulator.core.kinematics import forward_kinematics
from rki_manipulator.core.model import load_robot
from rki_manipulator.core.trajectory import JointTrajectory as JointTrajectoryCore
from rki_manipulator.core.trajectory import (cartesian_to_joint, circle_path, lecture_test_path, quintic_joint_move,
                                             smooth_timing)
from rki_manipulator.ros_params import Param, declare_all
from rki_manipulator.spin import run_node

PATHS = ("lecture_test", "circle")
PARAMS = [
    Param("robot", "kr160", "Robot table (shipped name or YAML path).", read_only=True),
    Param("base_frame", "base", "Frame of Cartesian paths.", read_only=True),
    Param("dt", 1e-3, "Sample period of the published trajectory = the control period [s].", 1e-4, 0.1,
          read_only=True),
    Param("speed", 1.5, "Cruise speed along Cartesian paths [m/s].", 0.01, 5.0),
    Param("acceleration", 8.0, "Peak path acceleration [m/s^2].", 0.1, 50.0),
    Param("seed", [0.0, 20.0, 10.0, 0.0, 60.0, 0.0], "Configuration selecting the IK branch at a path's start [deg].",
          read_only=True),
    Param("path_width", 0.8, "Lecture test path: extent along y [m].", 0.05, 3.0),
    Param("path_depth", 0.6, "Lecture test path: extent along x [m].", 0.05, 3.0),
    Param("path_corner_radius", 0.25, "Lecture test path: corner radius [m].", 0.01, 1.0),
    Param("circle_radius", 0.3, "Circle path: radius [m].", 0.01, 2.0),
    Param("move_duration", 3.0, "Duration of a quintic joint move [s].", 0.05, 60.0),
    Param("start_delay", 0.5, "A trajectory starts this long after the newest joint state's stamp [s] "
          "(header.stamp), so every controller starts it at the same step.", 0.0, 10.0),
    Param("start_path", "", f"Named path to plan and publish once the first joint state has arrived ({', '.join(PATHS)}); empty for none.",
          read_only=True),
]
LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)


class TrajectoryNode(Node):
    """Plans joint trajectories on request and publishes them (transient local)."""

    def __init__(self, **kwargs) -> None:
        super().__init__("trajectory", **kwargs)
        self.params = declare_all(self, PARAMS)
        self.robot = load_robot(self.params["robot"])
        if len(self.params["seed"]) != self.robot.dof:
            raise ValueError(f"seed needs {self.robot.dof} values [deg], got {self.params['seed']}")
        self.names = [j.name for j in self.robot.joints]
        self.q: np.ndarray | None = None
        self.t_state: float | None = None
        self._outbox = None
        self.pub = self.create_publisher(JointTrajectory, "joint_trajectory", LATCHED)
        self.create_subscription(String, "named_path", self._on_named_path, 10)
        self.create_subscription(JointState, "joint_goal", self._on_joint_goal, 10)
        self.create_subscription(JointState, "joint_states", self._on_joint_states, 10)
        self.get_logger().info(f"robot '{self.robot.name}': named paths {', '.join(PATHS)} on 'named_path', "
                               "quintic moves on 'joint_goal'")
        self._start_path = self.params["start_path"]  # planned once the arm's position is known

    def _on_joint_states(self, msg: JointState) -> None:
        if len(msg.position) == self.robot.dof and all(math.isfinite(v) for v in msg.position):
            self.q = np.asarray(msg.position, dtype=float)
            self.t_state = msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9
            if self._outbox is not None:  # planned while this state was queued: stamp it from a fresh state
                self._send(*self._outbox)
            if self._start_path:
                name, self._start_path = self._start_path, ""
                self._on_named_path(String(data=name))

    def with_approach(self, traj):
        """Prepend a quintic move from the arm's current position to the trajectory's start, if needed."""
        if self.q is None or float(np.max(np.abs(traj.q[0] - self.q))) < 1e-4:
            return traj
        approach = quintic_joint_move(self.robot, self.q, traj.q[0], self.params["move_duration"], traj.dt)
        t = np.concatenate([approach.t, approach.t[-1] + traj.t[1:]])
        return JointTrajectoryCore(traj.dt, t, np.vstack([approach.q, traj.q[1:]]),
                                   np.vstack([approach.qd, traj.qd[1:]]), np.vstack([approach.qdd, traj.qdd[1:]]))

    def plan_named(self, name: str):
        """Return the core JointTrajectory of a named Cartesian path.

        Raises:
            RkiError: Unknown name, or the path is unreachable/singular/too fast.
        """
        p = self.params
        seed = np.radians(p["seed"])
        start = forward_kinematics(self.robot, seed)
        if name == "lecture_test":
            path = lecture_test_path(width=p["path_width"], depth=p["path_depth"],
                                     corner_radius=p["path_corner_radius"])
        elif name == "circle":
            path = circle_path(start[:3, 3] - np.array([p["circle_radius"], 0.0, 0.0]), p["circle_radius"],
                               start[:3, :3])
        else:
            from rki_manipulator.core.errors import InvalidInput
            raise InvalidInput(f"unknown path '{name}'; valid: {', '.join(PATHS)}")
        timing = smooth_timing(path.length, p["speed"], p["acceleration"], p["dt"], dwell=0.1)
        return self.with_approach(cartesian_to_joint(self.robot, path, timing, seed))

    def _publish(self, traj, what: str) -> None:
        """Send at the next joint state (fresh stamp); without joint states at once, to start on receipt."""
        if self.t_state is None:
            self._send(traj, what)
        else:
            self._outbox = (traj, what)

    def _send(self, traj, what: str) -> None:
        self._outbox = None
        msg = trajectory_to_msg(traj, self.names, self.params["base_frame"])
        if self.t_state is not None:  # start time in the arm's clock; 0 would mean "on receipt"
            ns = int(round((self.t_state + self.params["start_delay"]) * 1e9))
            msg.header.stamp.sec, msg.header.stamp.nanosec = ns // 1_000_000_000, ns % 1_000_000_000
        self.pub.publish(msg)
        self.get_logger().info(f"{what}: {traj.t.shape[0]} samples over {traj.duration:.2f} s published")

    def _on_named_path(self, msg: String) -> None:
        try:
            traj = self.plan_named(msg.data)
        except RkiError as exc:
            self.get_logger().error(f"path '{msg.data}' refused before motion: {exc}")
            return
        self._publish(traj, f"path '{msg.data}'")

    def _on_joint_goal(self, msg: JointState) -> None:
        if self.q is None:
            self.get_logger().error("joint goal refused: no joint_states received yet, start unknown")
            return
        try:
            goal = np.asarray(msg.position, dtype=float)
            traj = quintic_joint_move(self.robot, self.q, goal, self.params["move_duration"], self.params["dt"])
        except (RkiError, ValueError) as exc:
            self.get_logger().error(f"joint goal {list(msg.position)} refused before motion: {exc}")
            return
        self._publish(traj, "quintic joint move")


NODE_CLASS = TrajectoryNode


def main(args: list[str] | None = None) -> int:
    """Entry point of ``trajectory_node``."""
    return run_node(TrajectoryNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
