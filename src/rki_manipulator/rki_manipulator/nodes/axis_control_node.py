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

With ``safe_job`` (needs ``use_safety``) the node realises the reactions (3)
and (4) of lecture 3.1 with motion: the received trajectory is the *job*
(closed to a cycle by ``job_cycle``), done at the configured stations (the
job turned about joint 1 by each station's offset) by the core
``rki_manipulator.core.safety_zones.SafeJob`` under the newest
``safety_state``: controlled stop when the person comes near the station,
joint-1 transfer to a station clear of the person's sectors (never towards
them) and work there at ``distant_override``, back to the home station once
the person has left; otherwise a turn away by at most ``avoid_angle_deg``
and hold. The person's sectors and whether the position is fully known
come with the state (``occupied_sectors``, ``located``: safety_node with
``distant_work`` and the same sector sensors); a position not fully known
means stop and hold. A missing or stale state, a NaN joint state or a controller fault stop
the job too. What the job does (station, mode, reaction, reason) is
published on ``safe_job_state`` (std_msgs/String, JSON) at every change and
once a second, and each change is logged.
"""
from __future__ import annotations

import json
import math

import numpy as np
from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rki_msgs.msg import AxisControlState, SafetyState
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray, String
from trajectory_msgs.msg import JointTrajectory

from rki_manipulator.conversions import trajectory_from_msg
from rki_manipulator.core.control import STRUCTURES, CommandMode, make_controller
from rki_manipulator.core.errors import RkiError
from rki_manipulator.core.kinematics import forward_kinematics
from rki_manipulator.core.model import load_robot
from rki_manipulator.core.safety import Reaction, TimeScaledTrajectory
from rki_manipulator.core.safety import SafetyState as CoreSafetyState
from rki_manipulator.core.safety_zones import JobMode, SafeJob, ZoneLayout
from rki_manipulator.core.trajectory import JointReference, closed_cycle
from rki_manipulator.nodes.safety_node import REACTIONS as SAFETY_REACTIONS
from rki_manipulator.nodes.trajectory_node import LATCHED
from rki_manipulator.ros_params import Param, declare_all
from rki_manipulator.spin import run_node
from rki_manipulator.zone_params import ZONE_PARAMS, zone_layout

PARAMS = [
    Param("robot", "kr160", "Robot table the controller uses as its model (shipped name or YAML path).",
          read_only=True),
    Param("structure", "axis_feedforward", f"Control structure: {', '.join(STRUCTURES)}.", read_only=True),
    Param("dt", 1e-3, "Control period T_s [s]; the simulator steps with the same period.", 1e-4, 0.1,
          read_only=True),
    Param("design_q", [0.0, 20.0, 10.0, 0.0, 60.0, 0.0],
          "Configuration the axis and linear state controllers are designed (linearised) at [deg].", read_only=True),
    Param("velocity_reference", False, "linear_state only: feed the reference velocity q'_soll as well "
          "(K_D (q'_soll - q') instead of -K_D q'); the default is the set point through the prefilter.",
          read_only=True),
    Param("start_tolerance", 0.01, "Largest distance between the arm and a new trajectory's first point [rad].",
          1e-6, 1.0),
    Param("state_every", 10, "Publish the axis-control state every this many steps [1].", 1, 10000),
    Param("use_safety", False, "Obey rki_msgs/SafetyState on 'safety_state': its speed override scales the "
          "trajectory's time (the tool stays on its path), 0 brakes to standstill and holds, NOT-AUS brakes "
          "fastest.", read_only=True),
    Param("safety_timeout", 0.05, "With use_safety: a safety state older than this (arm time) stops the arm [s].",
          1e-3, 10.0, read_only=True),
    # Reactions (3) and (4) with motion (lecture 3.1): the job at several stations (core SafeJob).
    Param("safe_job", False, "Run the received trajectory as a cyclic job at the stations below under the safety "
          "state (core SafeJob): controlled stop near the person, transfer to a distant station (4), turn away (3), "
          "return home. Needs use_safety.", read_only=True),
    Param("job_cycle", "reverse", "How the job trajectory becomes a cycle: 'reverse' (the trajectory, then the same "
          "backwards) or 'closed' (its first and last samples must already agree).", read_only=True),
    Param("distant_override", 0.2, "Job override while working at a station far from the person (reaction 4) [-].",
          0.01, 1.0, read_only=True),
    Param("transfer_speed", 0.3, "Tool speed bound of transfers and retreats [m/s].", 0.01, 2.0, read_only=True),
    Param("transfer_acceleration", 0.5, "Peak tool acceleration of transfers and retreats [m/s^2].", 0.01, 10.0,
          read_only=True),
    Param("avoid_angle_deg", 25.0, "Largest turn away from the person (reaction 3) [deg].", 0.0, 180.0,
          read_only=True),
    Param("distant_work", True, "With safe_job: allow reaction (4), the transfer to a distant station.",
          read_only=True),
    Param("avoid", True, "With safe_job: allow reaction (3), the turn away from the person.", read_only=True),
    *ZONE_PARAMS,   # the stations and sectors, as in safety_node
]
STATE_QOS = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)


#: rki_msgs/SafetyState reactions -> core reactions (the inverse of safety_node's table).
REACTIONS = {msg: core for core, msg in SAFETY_REACTIONS.items()}


def job_safety_state(msg: SafetyState, t: float) -> CoreSafetyState:
    """The core SafetyState that SafeJob needs, from rki_msgs/SafetyState (occupied sectors, located, level)."""
    reaction = REACTIONS.get(int(msg.reaction), Reaction.PROTECTIVE_STOP)
    level = int(msg.level)
    return CoreSafetyState(t, level, level, reaction, float(min(max(msg.speed_override, 0.0), 1.0)),
                           bool(msg.emergency_stop), tuple(msg.sensors), (), (), msg.reason,
                           tuple(msg.occupied_sectors), bool(msg.located))


def stop_state(t: float, why: str) -> CoreSafetyState:
    """A level-3 state with the position unknown: SafeJob brakes to standstill and holds."""
    return CoreSafetyState(t, 3, 3, Reaction.PROTECTIVE_STOP, 0.0, False, (), (), (), why, (), False)


def stamp_s(msg) -> float:
    """A message's header.stamp [s] (for a trajectory: when it starts; 0 = at once)."""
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
        self.controller = make_controller(p["structure"], self.robot, np.radians(p["design_q"]), dt=p["dt"],
                                          velocity_reference=p["velocity_reference"])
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
        self.layout: ZoneLayout | None = None
        self.job: SafeJob | None = None
        self.job_input: CoreSafetyState | None = None
        self.job_key: tuple | None = None
        self.job_published = -math.inf
        if p["safe_job"]:
            if not p["use_safety"]:
                raise ValueError("safe_job needs use_safety: true (the job runs under the safety state)")
            if p["job_cycle"] not in ("reverse", "closed"):
                raise ValueError(f"job_cycle '{p['job_cycle']}' must be 'reverse' or 'closed'")
            self.layout = zone_layout(p, "safe_job")
            self.job_pub = self.create_publisher(String, "safe_job_state", STATE_QOS)
            self.get_logger().info(
                "safe_job: stations " + ", ".join(f"{s.name} at {math.degrees(s.offset):.1f} deg"
                                                  for s in self.layout.stations)
                + f", sectors {[s.name for s in self.layout.sectors]}, clearance {self.layout.clearance:.3f} m "
                f"(min gap {math.degrees(self.layout.min_gap):.1f} deg)")
        self.get_logger().info(f"structure '{p['structure']}' on '{self.robot.name}', commands on '{topic}'")

    def _on_safety(self, msg: SafetyState) -> None:
        self.safety = msg
        if self.layout is not None:
            self.job_input = job_safety_state(msg, stamp_s(msg))

    def _safety_problem(self, t: float, what: str) -> str:
        """Why the safety state cannot be used at t ("" if it can); logs each new reason once."""
        s = self.safety
        if s is None:
            why = "no safety state received"
        elif t - stamp_s(s) > self.params["safety_timeout"]:
            why = "safety state is stale"
        else:
            why = ""
        if why and why != self.safety_stop_reason:
            self.get_logger().error(f"{why}: braking {what} to standstill")
        self.safety_stop_reason = why
        return why

    def _job_state(self, t: float) -> CoreSafetyState:
        """The SafeJob input in effect at t: the newest safety state, or a stop if it is missing or stale."""
        why = self._safety_problem(t, "the job")
        return stop_state(t, f"{why}: position unknown, controlled stop") if why else self.job_input

    def _override(self, t: float) -> tuple[float, bool]:
        """Speed override target and NOT-AUS flag in effect at t (a missing or stale state stops)."""
        if self._safety_problem(t, "the arm"):
            return 0.0, False
        s = self.safety
        return float(min(max(s.speed_override, 0.0), 1.0)), bool(s.emergency_stop)

    def _on_trajectory(self, msg: JointTrajectory) -> None:
        self.pending = msg  # taken over at the first joint state at or after header.stamp

    def _take_pending(self, t: float, q: np.ndarray) -> None:
        msg, self.pending = self.pending, None
        try:
            traj = trajectory_from_msg(msg, self.robot)
        except RkiError as exc:
            self.get_logger().error(f"trajectory refused: {exc}")
            return
        if self.layout is None:
            if self._far_start(traj.q[0], q, "trajectory"):
                return
        else:
            try:
                cycle = closed_cycle(traj) if self.params["job_cycle"] == "reverse" else traj
                job = SafeJob(self.robot, cycle, self.layout, reduced_override=self.params["distant_override"],
                              transfer_speed=self.params["transfer_speed"],
                              transfer_acceleration=self.params["transfer_acceleration"],
                              avoid_angle=math.radians(self.params["avoid_angle_deg"]),
                              distant_work=self.params["distant_work"], avoid=self.params["avoid"])
            except RkiError as exc:
                self.get_logger().error(f"job refused: {exc}")
                return
            if self._far_start(job.reference().q, q, "job"):   # the job at its home station
                return
            self.controller.reset()
            self.job, self.job_key = job, None
            self.get_logger().info(f"job of {cycle.duration:.2f} s per cycle started at t = {t:.3f} s at station "
                                   f"{job.home.name}")
            return
        self.controller.reset()
        self.trajectory, self.t_start = traj, t
        if self.params["use_safety"]:
            self.scaled = TimeScaledTrajectory(traj)
        self.get_logger().info(f"trajectory of {traj.duration:.2f} s started at t = {t:.3f} s")

    def _far_start(self, start: np.ndarray, q: np.ndarray, what: str) -> bool:
        """True (and logged) if ``start`` is farther than start_tolerance from the arm's position q."""
        gap = float(np.max(np.abs(start - q)))
        if gap <= self.params["start_tolerance"]:
            return False
        self.get_logger().error(f"{what} refused: it starts {gap:.4f} rad away from the arm's position "
                                f"(start_tolerance {self.params['start_tolerance']} rad)")
        return True

    def _on_joint_states(self, msg: JointState) -> None:
        t = stamp_s(msg)
        q = np.asarray(msg.position, dtype=float)
        qd = np.asarray(msg.velocity, dtype=float)
        if q.shape != (self.robot.dof,) or qd.shape != (self.robot.dof,):
            self.get_logger().error(f"joint_states needs {self.robot.dof} positions and velocities; ignored",
                                    throttle_duration_sec=1.0)
            return
        if self.pending is not None and np.all(np.isfinite(q)) and t >= stamp_s(self.pending):
            self._take_pending(t, q)
        if self.job is not None:
            ref = self._step_job(t, q, qd)
        elif self.scaled is not None:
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

    def _step_job(self, t: float, q: np.ndarray, qd: np.ndarray) -> JointReference:
        """One control period of the safe job; a bad measurement or a controller fault brakes it as well."""
        if not (np.all(np.isfinite(q)) and np.all(np.isfinite(qd))):
            state = stop_state(t, "joint state not finite: controlled stop of the job")
        elif self.controller.fault:
            state = stop_state(t, f"controller holds the arm ({self.controller.fault}): controlled stop of the job")
        else:
            state = self._job_state(t)
        job = self.job
        try:
            ref = job.step(state, self.params["dt"])
        except RkiError as exc:  # not expected: the inputs are checked; hold where the job stands
            self.get_logger().error(f"job step failed, holding: {exc}", throttle_duration_sec=1.0)
            return JointReference(job.reference().q, np.zeros_like(q), np.zeros_like(q))
        st = job.status
        key = (st.reaction, st.mode, st.station, st.target, round(st.override, 3))
        if key != self.job_key or t - self.job_published >= 1.0:
            if key != self.job_key:
                self.get_logger().info(f"job: {st.mode.value} at station {st.station or '-'}"
                                       + (f" -> {st.target}" if st.target else "")
                                       + f", reaction {st.reaction.name}, override {st.override:.2f}: {st.reason}")
            self.job_key, self.job_published = key, t
            self.job_pub.publish(String(data=json.dumps({
                "t": round(t, 4), "mode": st.mode.value, "station": st.station, "target": st.target,
                "reaction": st.reaction.name, "override": st.override, "offset_deg": math.degrees(job.offset),
                "q1_deg": math.degrees(job.q1), "transfers": job.transfers, "retreats": job.retreats,
                "moving": bool(job.mode in (JobMode.WORK, JobMode.TRANSFER, JobMode.AVOID)
                               and not job.active.holding),
                "reason": st.reason})))
        return ref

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
