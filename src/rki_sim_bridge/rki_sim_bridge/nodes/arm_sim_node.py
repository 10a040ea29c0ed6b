"""arm_sim_node: the simulated manipulator, H(q) q'' = tau - h(q, q') at 1 kHz (lecture 3.1, 3.3).

Integrates the arm's rigid-body dynamics (Pinocchio forward dynamics of a
model that deliberately differs from the controllers' table: payload,
parameter errors, friction) with a current-controlled drive per axis, and
publishes what a real arm's joint sensors give: encoder positions, tachometer
velocities and the motor torques. The core is ``rki_sim_bridge.arm_core``.

Stepping: in ``lockstep`` mode (default) the simulator advances one step dt
for every command it receives (std_msgs/Float64MultiArray on
``effort_command`` [N m] or ``current_command`` [A]) and then publishes the new
joint state, so a controller in another process closes the loop at exactly
1 kHz of simulated time however fast the machine is; until the first command
it republishes the current state every ``republish_period`` seconds. In free
mode it steps on a timer at ``speed_factor`` times real time, holding the
last command.
"""
from __future__ import annotations

import time

import numpy as np
from rclpy._rclpy_pybind11 import RCLError
from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray

from rki_manipulator.core.control import CommandMode, default_drives
from rki_manipulator.core.model import load_robot
from rki_sim_bridge.arm_core.arm_sim import ArmSim, ArmSimConfig
from rki_sim_bridge.conversions import stamp
from rki_mobile.ros_params import Param, declare_all
from rki_sim_bridge.sim_params import declare_dataclass
from rki_mobile.spin import run_node

PARAMS = [
    Param("robot", "kr160", "Robot table (lecture_3dof, stanford, puma560, kr160, or a YAML path); the plant is "
          "this table with the mismatch below applied.", read_only=True),
    Param("q0", [0.0], "Initial joint positions [rad or m]; one value (the default) starts at the table's home.",
          read_only=True),
    Param("lockstep", True, "Advance one step per received command (true) or on a timer at speed_factor (false).",
          read_only=True),
    Param("speed_factor", 1.0, "Free mode only: simulated seconds per wall second; 0 as fast as possible.",
          0.0, 1000.0, read_only=True),
    Param("republish_period", 0.1, "Lockstep: republish the unchanged state this often until a command comes [s].",
          0.001, 10.0, read_only=True),
    Param("publish_clock", True, "Publish /clock with the simulated time.", read_only=True),
]

# The plant differs from the controllers' model by default, so that no controller sees its own model
# (issue: "realistic model mismatch"): a 20 kg payload and bounded parameter errors.
ARM_DEFAULTS = {"sim.payload_mass": 20.0, "sim.mass_error": 0.05, "sim.com_error": 0.01,
                "sim.motor_inertia_error": 0.05, "sim.torque_constant_error": 0.03}

STATE_QOS = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
COMMAND_QOS = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)


class ArmSimNode(Node):
    """The simulated arm."""

    def __init__(self, **kwargs) -> None:
        super().__init__("arm_sim", **kwargs)
        self.params = declare_all(self, PARAMS)
        self.config: ArmSimConfig = declare_dataclass(self, ArmSimConfig, "sim.", ARM_DEFAULTS)
        self.robot = load_robot(self.params["robot"])
        q0 = self.params["q0"]
        if len(q0) not in (1, self.robot.dof):
            raise ValueError(f"q0 must have {self.robot.dof} values (or one for home), got {len(q0)}")
        self.sim = ArmSim(self.robot, self.config, default_drives(self.robot),
                          q0=None if len(q0) == 1 else np.asarray(q0, dtype=float))
        self.names = [j.name for j in self.robot.joints]
        self._torque_per_ampere = self.sim.nominal_drives.torque_per_ampere
        self.state_pub = self.create_publisher(JointState, "joint_states", STATE_QOS)
        self.clock_pub = self.create_publisher(Clock, "/clock", 10) if self.params["publish_clock"] else None
        self.create_subscription(Float64MultiArray, "effort_command",
                                 lambda m: self._on_command(m, CommandMode.EFFORT), COMMAND_QOS)
        self.create_subscription(Float64MultiArray, "current_command",
                                 lambda m: self._on_command(m, CommandMode.CURRENT), COMMAND_QOS)
        self.command = np.zeros(self.robot.dof)
        self.mode = CommandMode.EFFORT
        self.commands = 0
        self.refused = 0
        self._reading = self.sim.read_sensors()
        if self.params["lockstep"]:
            self.create_timer(self.params["republish_period"], self._republish)
        else:
            speed = self.params["speed_factor"]
            self._wall0, self._sim0 = time.monotonic(), self.sim.t
            self.create_timer(1e-4 if speed == 0.0 else self.config.dt, self._free_step)
        self._publish()
        self.get_logger().info(
            f"arm '{self.robot.name}' ({self.robot.dof} axes), dt {self.config.dt * 1e3:g} ms, payload "
            f"{self.config.payload_mass:g} kg, {'lockstep' if self.params['lockstep'] else 'free running'}")

    def _on_command(self, msg: Float64MultiArray, mode: CommandMode) -> None:
        try:
            self._take_command(msg, mode)
        except RCLError:
            if self.context.ok():
                raise  # during shutdown the publishers are gone, which is fine

    def _take_command(self, msg: Float64MultiArray, mode: CommandMode) -> None:
        cmd = np.asarray(msg.data, dtype=float)
        if cmd.shape != (self.robot.dof,) or not np.all(np.isfinite(cmd)):
            self.refused += 1
            self.get_logger().error(f"{mode.value}_command refused: expected {self.robot.dof} finite values, got "
                                    f"{list(msg.data)}; holding the previous command", throttle_duration_sec=1.0)
            cmd = self.command
            mode = self.mode
        self.command, self.mode = cmd, mode
        self.commands += 1
        if self.params["lockstep"]:
            self._step()

    def _step(self) -> None:
        result = self.sim.step(self.command, self.mode)
        if not result.accepted:
            self.get_logger().error(f"step refused: {result.reason}", throttle_duration_sec=1.0)
            return
        self._reading = self.sim.read_sensors()
        self._publish()

    def _free_step(self) -> None:
        speed = self.params["speed_factor"]
        steps = 10 if speed == 0.0 else int((self._sim0 + speed * (time.monotonic() - self._wall0) - self.sim.t)
                                             / self.config.dt)
        try:
            for _ in range(max(0, min(steps, 100))):
                self._step()
        except RCLError:
            if self.context.ok():
                raise

    def _republish(self) -> None:
        if self.commands == 0:
            self._publish()

    def _publish(self) -> None:
        r = self._reading
        msg = JointState(name=self.names, position=r.q.tolist(), velocity=r.qd.tolist(),
                         effort=(r.current * self._torque_per_ampere).tolist())
        msg.header.stamp = stamp(r.t)
        self.state_pub.publish(msg)
        if self.clock_pub is not None:
            self.clock_pub.publish(Clock(clock=msg.header.stamp))


NODE_CLASS = ArmSimNode


def main(args: list[str] | None = None) -> int:
    """Entry point of ``arm_sim_node``."""
    return run_node(ArmSimNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
