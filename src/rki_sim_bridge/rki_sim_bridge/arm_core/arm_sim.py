"""Fixed-step simulation of a serial arm with drives and joint sensors.

Plant (Lecture 3.3, boxed equation)::

    H(q) q'' = tau_m - tau_f(q') - h(q, q')
    tau_m    = clip(G K_t i, +-tau_max)                       motor torque at the joint
    tau_f    = b q' + tau_c tanh(q' / v_eps)                  viscous + (smoothed) Coulomb friction
    L i'     = u - R i - K_e G q'                             armature circuit per axis
    u        = clip(PI_current(i_soll - i) + K_e G q', +-u_max)  drive's PI current controller with
                                                               back-EMF feedforward

``H`` and ``h`` come from Pinocchio's ABA on the *true* robot: the nominal
table with optional payload at the tool, link-parameter errors and a
torque-constant error (``ArmSimConfig``), so that a controller built on the
nominal table never sees its own model.

Time stepping (``dt`` = 1 ms by default): the electrical part runs
``electrical_substeps`` sub-steps per step (PI controller sampled at
dt/substeps, the linear armature circuit discretised exactly with q' held);
the mean motor torque over the step is then held (zero-order hold) while the
mechanics is integrated with classical RK4 (or semi-implicit Euler).

Commands (:class:`~rki_manipulator.core.control.CommandMode`): ``current``
(motor current set-points [A]) or ``effort`` (joint torques [N m], converted
to set-points ``i_soll = tau / (G K_t^nominal)``). With ``ideal_drive`` the
commanded torque acts directly (no electrical dynamics, no torque-constant
error), e.g. for energy checks.

Sensors (Lecture 3.1, Positions- und Geschwindigkeitssensoren): an optical
encoder on the motor shaft (``encoder_counts`` increments per motor
revolution: joint resolution ``2 pi / (counts |G|)``, quantised) and a
tachogenerator on the motor shaft with white noise (std ``tacho_noise``
[rad/s] motor side, i.e. ``/|G|`` at the joint).

Everything is deterministic given the seed: time is ``step_count * dt``
(float seconds, never the wall clock), noise comes from one
``numpy.random.Generator``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import NamedTuple, Optional, Sequence

import numpy as np
import pinocchio as pin

from rki_manipulator.core.control import CommandMode, DriveData, default_drives
from rki_manipulator.core.dynamics import PinocchioDynamics, with_parameter_errors, with_payload
from rki_manipulator.core.errors import InvalidInput
from rki_manipulator.core.model import RobotModel

__all__ = ['ArmSimConfig', 'ArmSim', 'StepResult', 'SensorReading', 'CommandMode', 'TrackingRun', 'run_tracking']


@dataclass(frozen=True)
class ArmSimConfig:
    """Settings of :class:`ArmSim`.

    Attributes:
        dt: Step of simulated time [s] (1 ms = 1 kHz).
        electrical_substeps: Sub-steps of the current loop per step [-].
        integrator: ``'rk4'`` or ``'semi_implicit'`` (symplectic Euler).
        ideal_drive: Apply effort commands directly as joint torques.
        viscous_friction: b per axis [N m s/rad]; ``None``: 2 % of the
            torque limit at the velocity limit.
        coulomb_friction: tau_c per axis [N m]; ``None``: 1.5 % of the torque limit.
        coulomb_velocity: v_eps of the tanh smoothing [rad/s]; it must stay
            well above tau_c dt / H_ii for the explicit step to be stable.
        payload_mass: Unmodelled payload at the tool [kg].
        payload_com: Payload centre of mass in the last DH frame [m].
        payload_inertia: Payload inertia about its centre of mass,
            (Ixx, Iyy, Izz, Ixy, Ixz, Iyz) [kg m^2].
        mass_error: Bound of the relative link mass / inertia errors [-].
        com_error: Bound of the centre-of-mass shifts [m].
        motor_inertia_error: Bound of the relative rotor inertia errors [-].
        torque_constant_error: Bound of the relative K_t errors [-].
        encoder_counts: Encoder increments per motor revolution [-]
            (0: no quantisation).
        tacho_noise: Tachometer noise std on the motor side [rad/s].
        seed: Seed of the generator for parameter errors and sensor noise.
    """

    dt: float = 1e-3
    electrical_substeps: int = 4
    integrator: str = 'rk4'
    ideal_drive: bool = False
    viscous_friction: Optional[tuple[float, ...]] = None
    coulomb_friction: Optional[tuple[float, ...]] = None
    coulomb_velocity: float = 0.02
    payload_mass: float = 0.0
    payload_com: tuple[float, float, float] = (0.0, 0.0, 0.1)
    payload_inertia: tuple[float, float, float, float, float, float] = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    mass_error: float = 0.0
    com_error: float = 0.0
    motor_inertia_error: float = 0.0
    torque_constant_error: float = 0.0
    encoder_counts: int = 4 * 4096
    tacho_noise: float = 0.05
    seed: int = 0

    def __post_init__(self) -> None:
        if not (math.isfinite(self.dt) and 0.0 < self.dt <= 0.1):
            raise InvalidInput(f'ArmSimConfig.dt must be in (0, 0.1] s, got {self.dt!r}')
        if int(self.electrical_substeps) < 1:
            raise InvalidInput(f'ArmSimConfig.electrical_substeps must be >= 1, got {self.electrical_substeps!r}')
        if self.integrator not in ('rk4', 'semi_implicit'):
            raise InvalidInput(f"ArmSimConfig.integrator must be 'rk4' or 'semi_implicit', got {self.integrator!r}")
        for key in ('coulomb_velocity',):
            if not (math.isfinite(getattr(self, key)) and getattr(self, key) > 0.0):
                raise InvalidInput(f'ArmSimConfig.{key} must be finite and > 0, got {getattr(self, key)!r}')
        for key in ('payload_mass', 'mass_error', 'com_error', 'motor_inertia_error', 'torque_constant_error',
                    'tacho_noise'):
            v = getattr(self, key)
            if not (math.isfinite(v) and v >= 0.0):
                raise InvalidInput(f'ArmSimConfig.{key} must be finite and >= 0, got {v!r}')
        if self.encoder_counts < 0:
            raise InvalidInput(f'ArmSimConfig.encoder_counts must be >= 0, got {self.encoder_counts!r}')


class StepResult(NamedTuple):
    """Outcome of :meth:`ArmSim.step`.

    Attributes:
        accepted: False if the command was refused (state unchanged).
        reason: Why it was refused (empty when accepted).
        t: Simulated time after the call [s].
    """

    accepted: bool
    reason: str
    t: float


class SensorReading(NamedTuple):
    """Joint sensor values at one instant.

    Attributes:
        t: Time [s].
        q: Encoder positions (quantised), shape (n,) [rad].
        qd: Tachometer velocities (noisy), shape (n,) [rad/s].
        current: Motor currents, shape (n,) [A].
    """

    t: float
    q: np.ndarray
    qd: np.ndarray
    current: np.ndarray


class ArmSim:
    """Arm simulation core: mismatched rigid-body dynamics + drives + sensors.

    Args:
        robot: Nominal robot table (what the controllers know).
        config: Simulation settings and model mismatch.
        drives: Nominal drive data; default :func:`default_drives`.
        q0: Initial joint positions, shape (n,) [rad]; default ``robot.home``.
        qd0: Initial joint velocities, shape (n,) [rad/s]; default 0.

    Attributes:
        true_robot: The table the plant integrates (payload and errors applied).
        true_drives: Drive data with the torque-constant errors applied.
    """

    def __init__(
        self,
        robot: RobotModel,
        config: ArmSimConfig = ArmSimConfig(),
        drives: Optional[DriveData] = None,
        q0: Optional[Sequence[float]] = None,
        qd0: Optional[Sequence[float]] = None,
    ) -> None:
        self.robot = robot
        self.config = config
        self.n = n = robot.dof
        rng = np.random.default_rng(config.seed)
        true = with_payload(robot, config.payload_mass, config.payload_com, config.payload_inertia)
        if config.mass_error or config.com_error or config.motor_inertia_error:
            true = with_parameter_errors(true, rng, config.mass_error, config.com_error, config.motor_inertia_error)
        self.true_robot = true
        self.dyn = PinocchioDynamics(true)
        self._model, self._data = self.dyn.model, self.dyn.data
        nominal = drives if drives is not None else default_drives(robot)
        if nominal.n != n:
            raise InvalidInput(f'drives: data for {nominal.n} axes, robot {robot.name!r} has {n}')
        self.nominal_drives = nominal
        kt_true = nominal.torque_constant * (1.0 + config.torque_constant_error * rng.uniform(-1.0, 1.0, n))
        self.true_drives = replace(nominal, torque_constant=kt_true)
        effort = np.array([j.limits.effort for j in robot.joints])
        vmax = np.array([j.limits.velocity for j in robot.joints])
        self.torque_limit = effort
        self.viscous = (np.array(config.viscous_friction, dtype=float) if config.viscous_friction is not None
                        else 0.02 * effort / vmax)
        self.coulomb = (np.array(config.coulomb_friction, dtype=float) if config.coulomb_friction is not None
                        else 0.015 * effort)
        if self.viscous.shape != (n,) or self.coulomb.shape != (n,):
            raise InvalidInput(f'friction coefficients: expected {n} values per list')
        self._inv_veps = 1.0 / config.coulomb_velocity
        # Drive constants (true motor), PI current controller tuned on the nominal L, R.
        d = self.true_drives
        h = config.dt / config.electrical_substeps
        self._h = h
        self._sub = int(config.electrical_substeps)
        self._gkt_true = d.gear_ratio * d.torque_constant
        self._gkt_nom = nominal.gear_ratio * nominal.torque_constant
        self._ke_g = d.torque_constant * d.gear_ratio              # back-EMF per joint speed [V s/rad]
        self._ke_g_nom = nominal.torque_constant * nominal.gear_ratio   # the drive's EMF feedforward
        self._a = np.exp(-h * d.resistance / d.inductance)          # exact armature discretisation
        self._b = (1.0 - self._a) / d.resistance
        self._kp_i = nominal.inductance / nominal.current_loop_time_constant
        self._ki_i = self._kp_i * nominal.resistance / nominal.inductance * h   # K_P / T_N * h
        self._i_max = nominal.max_current
        self._u_max = nominal.max_voltage
        # Sensors.
        g_abs = np.abs(nominal.gear_ratio)
        self._enc_res = (2.0 * math.pi / (config.encoder_counts * g_abs)) if config.encoder_counts else None
        self._tacho_std = config.tacho_noise / g_abs
        self._rng = np.random.default_rng([config.seed, 1])
        self.reset(q0, qd0)

    # ------------------------------------------------------------------ state

    def reset(self, q0: Optional[Sequence[float]] = None, qd0: Optional[Sequence[float]] = None) -> None:
        """Set the state; currents start at the values that hold the arm still against gravity.

        Args:
            q0: Joint positions, shape (n,) [rad]; default ``robot.home``.
            qd0: Joint velocities, shape (n,) [rad/s]; default 0.

        Raises:
            InvalidInput: Wrong length or non-finite values.
        """
        q = self.robot.home if q0 is None else np.asarray(q0, dtype=float).reshape(-1)
        qd = np.zeros(self.n) if qd0 is None else np.asarray(qd0, dtype=float).reshape(-1)
        for name, v in (('q0', q), ('qd0', qd)):
            if v.shape != (self.n,) or not np.all(np.isfinite(v)):
                raise InvalidInput(f'{name}: expected {self.n} finite values, got {v!r}')
        self.q = q.copy()
        self.qd = qd.copy()
        self.step_count = 0
        hold = self.dyn.gravity(self.q)
        self.current = hold / self._gkt_true
        self._i_int = self.current * self.true_drives.resistance + (self._ke_g - self._ke_g_nom) * self.qd
        self.tau_motor = hold.copy() if self.config.ideal_drive else self._gkt_true * self.current
        self.last_refusal = ''

    @property
    def t(self) -> float:
        """Simulated time [s]."""
        return self.step_count * self.config.dt

    # ------------------------------------------------------------------ dynamics

    def friction(self, qd: np.ndarray) -> np.ndarray:
        """tau_f = b q' + tau_c tanh(q' / v_eps), shape (n,) [N m]."""
        return self.viscous * qd + self.coulomb * np.tanh(qd * self._inv_veps)

    def _accel(self, q: np.ndarray, qd: np.ndarray, tau: np.ndarray) -> np.ndarray:
        return pin.aba(self._model, self._data, q, qd, tau - self.friction(qd))

    def step(self, command: np.ndarray, mode: CommandMode | str = CommandMode.EFFORT) -> StepResult:
        """Advance the simulation by one step dt with the command held.

        Args:
            command: Joint torques [N m] (``effort``) or motor current
                set-points [A] (``current``), shape (n,).
            mode: Meaning of ``command``.

        Returns:
            Whether the command was accepted (a refused command leaves the
            state and time unchanged) and the time.
        """
        cmd = np.asarray(command, dtype=float)
        if cmd.shape != (self.n,):
            return self._refuse(f'command: expected shape ({self.n},), got {cmd.shape}')
        if not np.isfinite(cmd).all():
            bad = int(np.flatnonzero(~np.isfinite(cmd))[0])
            return self._refuse(f'command[{bad}] ({self.robot.joints[bad].name}) is {cmd[bad]}; '
                                'commands must be finite')
        if mode == CommandMode.EFFORT or mode == 'effort':
            if self.config.ideal_drive:
                tau = np.clip(cmd, -self.torque_limit, self.torque_limit)
                self.tau_motor = tau
                self._integrate(tau)
                self.step_count += 1
                return StepResult(True, '', self.t)
            i_soll = cmd / self._gkt_nom
        elif mode == CommandMode.CURRENT or mode == 'current':
            if self.config.ideal_drive:
                return self._refuse('current commands need the electrical drive model (ideal_drive is set)')
            i_soll = cmd
        else:
            return self._refuse(f"mode: {mode!r} is not a command mode; valid: 'effort', 'current'")
        self.tau_motor = self._drive(np.clip(i_soll, -self._i_max, self._i_max))
        self._integrate(self.tau_motor)
        self.step_count += 1
        return StepResult(True, '', self.t)

    def _refuse(self, reason: str) -> StepResult:
        self.last_refusal = reason
        return StepResult(False, reason, self.t)

    def _drive(self, i_soll: np.ndarray) -> np.ndarray:
        """Electrical sub-steps; returns the mean joint torque over the step [N m]."""
        i = self.current
        integ = self._i_int
        emf = self._ke_g * self.qd
        emf_ff = self._ke_g_nom * self.qd
        kp, ki, umax, a, b = self._kp_i, self._ki_i, self._u_max, self._a, self._b
        i_sum = np.zeros(self.n)
        for _ in range(self._sub):
            e = i_soll - i
            u_lin = kp * e + integ + emf_ff
            u = np.clip(u_lin, -umax, umax)
            # conditional integration (anti-windup): freeze where the voltage saturates outward
            integ = np.where(u == u_lin, integ + ki * e, integ)
            i_new = a * i + b * (u - emf)
            i_sum += 0.5 * (i + i_new)
            i = i_new
        self.current = i
        self._i_int = integ
        tau = self._gkt_true * (i_sum / self._sub)
        return np.clip(tau, -self.torque_limit, self.torque_limit)

    def _integrate(self, tau: np.ndarray) -> None:
        dt = self.config.dt
        q, qd = self.q, self.qd
        if self.config.integrator == 'semi_implicit':
            qd_new = qd + dt * self._accel(q, qd, tau)
            self.q = q + dt * qd_new
            self.qd = qd_new
            return
        f = self._accel
        a1 = f(q, qd, tau)
        v2 = qd + 0.5 * dt * a1
        a2 = f(q + 0.5 * dt * qd, v2, tau)
        v3 = qd + 0.5 * dt * a2
        a3 = f(q + 0.5 * dt * v2, v3, tau)
        v4 = qd + dt * a3
        a4 = f(q + dt * v3, v4, tau)
        self.q = q + (dt / 6.0) * (qd + 2.0 * v2 + 2.0 * v3 + v4)
        self.qd = qd + (dt / 6.0) * (a1 + 2.0 * a2 + 2.0 * a3 + a4)

    # ------------------------------------------------------------------ sensors

    def read_sensors(self) -> SensorReading:
        """Encoder positions (quantised) and tachometer velocities (noisy) (Lecture 3.1).

        Returns:
            The reading at the current time.
        """
        res = self._enc_res
        q = self.q if res is None else np.round(self.q / res) * res
        qd = self.qd + self._tacho_std * self._rng.standard_normal(self.n)
        return SensorReading(self.t, q, qd, self.current.copy())

    def energy(self) -> float:
        """Kinetic (incl. rotors) plus potential energy of the true plant [J]."""
        return self.dyn.kinetic_energy(self.q, self.qd) + self.dyn.potential_energy(self.q)

    @property
    def encoder_resolution(self) -> Optional[np.ndarray]:
        """Joint-side encoder resolution, shape (n,) [rad], or None without quantisation."""
        return None if self._enc_res is None else self._enc_res.copy()


class TrackingRun(NamedTuple):
    """Record of :func:`run_tracking`.

    Attributes:
        t: Times, shape (m,) [s].
        q: True joint positions, shape (m, n) [rad].
        command: Commands sent, shape (m, n) [N m or A].
        step_time: Wall time of each controller step, shape (m,) [s].
        refused: Number of steps the simulator refused.
        fault: Controller fault ('' if none).
        saturated_steps: Steps where the controller clipped its output.
    """

    t: np.ndarray
    q: np.ndarray
    command: np.ndarray
    step_time: np.ndarray
    refused: int
    fault: str
    saturated_steps: int


def run_tracking(sim: ArmSim, controller: 'object', trajectory: 'object', settle: float = 0.0) -> TrackingRun:
    """Closed loop: sensors -> controller.step -> sim.step at the sim's rate, along a trajectory.

    The trajectory is checked by the controller before motion
    (``controller.check_trajectory``) and the simulator is reset to its first
    sample. Only the controller step is timed (``time.perf_counter``, for the
    loop-time statistics; simulated time never uses the wall clock).

    Args:
        sim: Simulator (reset here).
        controller: A :class:`~rki_manipulator.core.control.Controller`.
        trajectory: A :class:`~rki_manipulator.core.trajectory.JointTrajectory` with the sim's dt.
        settle: Extra time after the end of the trajectory [s].

    Returns:
        The recorded run.

    Raises:
        InvalidInput: The trajectory is refused or its dt differs from the sim's.
    """
    import time

    controller.check_trajectory(trajectory)  # type: ignore[attr-defined]
    if abs(trajectory.dt - sim.config.dt) > 1e-12:  # type: ignore[attr-defined]
        raise InvalidInput(f'trajectory dt {trajectory.dt} s differs from the simulator dt {sim.config.dt} s')  # type: ignore[attr-defined]
    sim.reset(trajectory.q[0], trajectory.qd[0])  # type: ignore[attr-defined]
    controller.reset()  # type: ignore[attr-defined]
    m = trajectory.t.shape[0] + int(round(settle / sim.config.dt))  # type: ignore[attr-defined]
    n = sim.n
    qs = np.empty((m, n))
    cmds = np.empty((m, n))
    times = np.empty(m)
    refused = 0
    sat = 0
    perf = time.perf_counter
    step = controller.step  # type: ignore[attr-defined]
    reference = trajectory.reference  # type: ignore[attr-defined]
    for k in range(m):
        t = k * sim.config.dt
        reading = sim.read_sensors()
        ref = reference(t)
        t0 = perf()
        out = step(t, reading.q, reading.qd, ref)
        times[k] = perf() - t0
        if not sim.step(out.command, out.mode).accepted:
            refused += 1
        sat += out.saturated
        qs[k] = sim.q
        cmds[k] = out.command
    return TrackingRun(np.arange(1, m + 1) * sim.config.dt, qs, cmds, times, refused,
                       controller.fault, sat)  # type: ignore[attr-defined]
