"""Control of industrial robots (Lecture 3.4, Regelung von Industrierobotern).

Five structures with one interface, ``step(t, q, qd, ref) -> ControlOutput``,
called at a fixed rate (1 kHz):

==================  ==========================================================
``feedforward``     Steuerung mit inversem Modell: tau = H^(q_s) q''_s + h^(q_s, q'_s)
``axis``            Achsregelung: per axis P position, PI velocity, (PI current
                    in the drive) cascade, no model
``axis_feedforward``  Achsregelung mit Vorsteuerung ueber das inverse Modell
``decoupled``       Entkopplung und Linearisierung: tau = H^(q) u + h^(q, q'),
                    u = q''_s + state controller on the double integrators
``linear_state``    linear state controller tau = g_0 + G_0 dq + V q_soll - K_x x
                    + K_I,x integral e, designed by pole placement on the model
                    linearised at one configuration (no decoupling, no
                    inverse-model feedforward), the lecture's baseline
==================  ==========================================================

The controllers use the nominal model (the robot table); the simulator in
``rki_sim_bridge.arm_core`` uses a mismatched one. Commands are either joint
torques (``CommandMode.EFFORT``) or motor current set-points
(``CommandMode.CURRENT``) for the drive's PI current controller.

Gain tuning rules (all from the nominal data; see each class):

* ``T_sigma = T_i + T_s`` is the sum of the small time constants: closed
  current loop ``T_i`` (:class:`DriveData`) plus one sample ``T_s``.
* Velocity PI by the symmetric optimum: ``K_P,omega = J_i / (2 T_sigma G K_t)``,
  ``T_N = 4 T_sigma``; ``J_i = H_ii(q_design)`` including I_stell.
* Position P: ``K_v = 1 / (8 T_sigma)`` (magnitude optimum on the closed
  velocity loop, equivalent lag ``4 T_sigma``).
* State controllers (decoupled, linear_state): the same loops written on the
  double integrator (:meth:`StateGains.cascade_equivalent`; for linear_state
  as the closed-loop poles of the linearised plant):
  ``K_D = 1/(2 T_sigma)``, ``K_P = K_D (K_v + 1/T_N)``, ``K_I = K_D K_v / T_N``.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass
from typing import Optional, Sequence

import numpy as np

from rki_manipulator.core.errors import InvalidInput
from rki_manipulator.core.model import RobotModel

__all__ = [
    'CommandMode',
    'DriveData',
    'default_drives',
    'ControlOutput',
    'Controller',
    'FeedforwardController',
    'AxisCascadeController',
    'DecoupledController',
    'LinearStateController',
    'STRUCTURES',
    'StateGains',
    'make_controller',
    'small_time_constant',
    'position_bandwidth',
]


class CommandMode(str, enum.Enum):
    """What a command array means."""

    EFFORT = 'effort'
    """Joint torque / force [N m or N]; the drive converts it to a current set-point."""
    CURRENT = 'current'
    """Motor current set-point [A] of the drive's current controller."""


@dataclass(frozen=True)
class DriveData:
    """Electrical data of the n axis drives (DC servo motor + gear + current controller).

    Motor equations (armature circuit)::

        L i' = u - R i - K_e omega_m,   omega_m = G q',   tau_joint = G K_t i

    with ``K_e = K_t`` (SI units). The drive's PI current controller is tuned
    by pole cancellation: ``T_N = L / R`` (the electrical time constant) and
    ``K_P = L / T_i``, so that the closed current loop is a first-order lag
    with time constant ``T_i`` [s].

    Attributes:
        torque_constant: K_t per axis, shape (n,) [N m / A] (motor side).
        gear_ratio: G per axis (signed), shape (n,) [-].
        resistance: Armature resistance R, shape (n,) [Ohm].
        inductance: Armature inductance L, shape (n,) [H].
        max_current: Current limit, shape (n,) [A]; |G| K_t i_max is the
            joint torque limit.
        max_voltage: Voltage limit of the power stage, shape (n,) [V].
        current_loop_time_constant: T_i of the closed current loop [s].
    """

    torque_constant: np.ndarray
    gear_ratio: np.ndarray
    resistance: np.ndarray
    inductance: np.ndarray
    max_current: np.ndarray
    max_voltage: np.ndarray
    current_loop_time_constant: float

    @property
    def n(self) -> int:
        """Number of axes."""
        return int(self.torque_constant.shape[0])

    @property
    def torque_per_ampere(self) -> np.ndarray:
        """G K_t: joint torque per motor current, shape (n,) [N m / A]."""
        return self.gear_ratio * self.torque_constant

    @property
    def electrical_time_constant(self) -> np.ndarray:
        """T_el = L / R, shape (n,) [s]."""
        return self.inductance / self.resistance

    @property
    def max_torque(self) -> np.ndarray:
        """|G| K_t i_max, shape (n,) [N m]."""
        return np.abs(self.torque_per_ampere) * self.max_current


def default_drives(
    robot: RobotModel,
    max_current: float = 30.0,
    resistance: float = 0.4,
    electrical_time_constant: float = 0.004,
    current_loop_time_constant: float = 0.001,
    voltage_margin: float = 1.2,
) -> DriveData:
    """Plausible drives for a robot table (the tables hold only J_m and G).

    Rules: ``K_t = effort_limit / (|G| i_max)`` so that the current limit is
    the table's torque limit; ``L = R T_el``; ``u_max = margin (K_t |G|
    q'_max + R i_max)`` so that full current is available at full speed.
    Joints without actuator data get G = 1.

    Args:
        robot: Robot model.
        max_current: i_max [A].
        resistance: R [Ohm].
        electrical_time_constant: T_el = L / R [s].
        current_loop_time_constant: T_i of the closed current loop [s].
        voltage_margin: Factor on the voltage needed at full speed and current [-].

    Returns:
        The drive data.

    Raises:
        InvalidInput: A non-positive parameter.
    """
    for key, value in (('max_current', max_current), ('resistance', resistance),
                       ('electrical_time_constant', electrical_time_constant),
                       ('current_loop_time_constant', current_loop_time_constant),
                       ('voltage_margin', voltage_margin)):
        if not (math.isfinite(value) and value > 0.0):
            raise InvalidInput(f'default_drives: {key} must be finite and > 0, got {value!r}')
    g = np.array([1.0 if j.actuator is None else j.actuator.gear_ratio for j in robot.joints])
    effort = np.array([j.limits.effort for j in robot.joints])
    vmax = np.array([j.limits.velocity for j in robot.joints])
    n = robot.dof
    kt = effort / (np.abs(g) * max_current)
    r = np.full(n, resistance)
    return DriveData(
        torque_constant=kt,
        gear_ratio=g,
        resistance=r,
        inductance=r * electrical_time_constant,
        max_current=np.full(n, max_current),
        max_voltage=voltage_margin * (kt * np.abs(g) * vmax + r * max_current),
        current_loop_time_constant=current_loop_time_constant,
    )


# --------------------------------------------------------------------------
# Common interface
# --------------------------------------------------------------------------


@dataclass(frozen=True)
class ControlOutput:
    """Result of one controller step.

    Attributes:
        command: Joint torques [N m] or motor currents [A], shape (n,).
        mode: Meaning of ``command``.
        error: Position error q_soll - q, shape (n,) [rad] (NaN in a fault
            without valid measurement).
        saturated: Whether the command was clipped to the torque / current limit.
        fault: Empty when running; otherwise why the controller holds.
    """

    command: np.ndarray
    mode: CommandMode
    error: np.ndarray
    saturated: bool
    fault: str


class Controller:
    """Common part of the five structures: limits, reference guard, safe hold.

    ``step(t, q, qd, ref)`` first checks the measurement and the reference. A
    non-finite measurement, a non-finite reference, a reference outside the
    position or velocity limits or a reference jump (more than
    ``jump_factor * v_max * dt`` between consecutive steps) latches a fault:
    from then on the controller holds the arm (gravity compensation at the
    last valid position, plus joint damping while the measurement is valid)
    until :meth:`reset`. Whole trajectories are checked before motion with
    :meth:`check_trajectory`.

    Args:
        robot: Nominal robot table (the controller's model).
        drives: Nominal drive data; default :func:`default_drives`.
        dt: Controller period T_s [s].
        jump_factor: Reference jump threshold [-].
    """

    name = 'base'
    mode = CommandMode.EFFORT

    def __init__(self, robot: RobotModel, drives: Optional[DriveData] = None, dt: float = 1e-3,
                 jump_factor: float = 2.0) -> None:
        from rki_manipulator.core.dynamics import PinocchioDynamics

        if not (math.isfinite(dt) and dt > 0.0):
            raise InvalidInput(f'controller dt must be finite and > 0, got {dt!r}')
        self.robot = robot
        self.n = robot.dof
        self.dt = float(dt)
        self.dyn = PinocchioDynamics(robot)
        self.drives = drives if drives is not None else default_drives(robot)
        self.tau_max = np.array([j.limits.effort for j in robot.joints])
        self.i_max = self.drives.max_current.copy()
        self.gkt = self.drives.torque_per_ampere
        self.v_max = np.array([j.limits.velocity for j in robot.joints])
        self.lower, self.upper = robot.lower - 1e-9, robot.upper + 1e-9
        self._jump = jump_factor * self.v_max * self.dt + 1e-9
        self._hold_omega = 20.0
        self.reset()

    def reset(self) -> None:
        """Clear the fault, integrators and the reference memory."""
        self.fault = ''
        self._q_valid: Optional[np.ndarray] = None
        self._q_hold: Optional[np.ndarray] = None
        self._ref_prev: Optional[np.ndarray] = None
        self._reset_state()

    def _reset_state(self) -> None:
        """Reset the structure's own states (integrators)."""

    def check_trajectory(self, trajectory: 'object') -> None:
        """Refuse a trajectory with a jump or outside the limits before motion starts.

        Args:
            trajectory: A :class:`~rki_manipulator.core.trajectory.JointTrajectory`.

        Raises:
            InvalidInput: What is wrong (joint, time, value, limit).
        """
        trajectory.validate(self.robot)  # type: ignore[attr-defined]

    def _check(self, q: np.ndarray, qd: np.ndarray, ref: 'object') -> str:
        if q.shape != (self.n,) or qd.shape != (self.n,):
            return f'measurement: expected shape ({self.n},), got q {q.shape}, qd {qd.shape}'
        if not (np.isfinite(q).all() and np.isfinite(qd).all()):
            return 'measurement: joint position or velocity is not finite (sensor fault)'
        rq, rqd, rqdd = ref  # type: ignore[misc]
        if not (np.isfinite(rq).all() and np.isfinite(rqd).all() and np.isfinite(rqdd).all()):
            return 'reference: not finite'
        if (rq < self.lower).any() or (rq > self.upper).any():
            i = int(np.flatnonzero((rq < self.lower) | (rq > self.upper))[0])
            return (f'reference: q_soll[{i}] = {rq[i]:.6g} outside the limits '
                    f'[{self.robot.lower[i]:.6g}, {self.robot.upper[i]:.6g}]')
        if (np.abs(rqd) > self.v_max * (1.0 + 1e-9)).any():
            i = int(np.argmax(np.abs(rqd) / self.v_max))
            return f'reference: qd_soll[{i}] = {rqd[i]:.6g} beyond the velocity limit {self.v_max[i]:.6g}'
        if self._ref_prev is not None and (np.abs(rq - self._ref_prev) > self._jump).any():
            i = int(np.argmax(np.abs(rq - self._ref_prev) / self._jump))
            return f'reference: q_soll[{i}] jumps by {rq[i] - self._ref_prev[i]:.4g} in one step'
        return ''

    def step(self, t: float, q: np.ndarray, qd: np.ndarray, ref: 'object') -> ControlOutput:
        """One control step.

        Args:
            t: Time [s].
            q: Measured joint positions, shape (n,) [rad].
            qd: Measured joint velocities, shape (n,) [rad/s].
            ref: JointReference (q_soll, qd_soll, qdd_soll), each shape (n,).

        Returns:
            The command and the state for plotting.
        """
        q = np.asarray(q, dtype=float)
        qd = np.asarray(qd, dtype=float)
        if not self.fault:
            reason = self._check(q, qd, ref)
            if reason:
                self.fault = f't = {t:.4g} s: {reason}'
        if self.fault:
            return self._hold(q, qd)
        self._q_valid = q
        self._ref_prev = ref[0]  # type: ignore[index]
        return self._control(t, q, qd, ref)

    def _control(self, t: float, q: np.ndarray, qd: np.ndarray, ref: 'object') -> ControlOutput:
        raise NotImplementedError

    def _output_torque(self, tau: np.ndarray, error: np.ndarray) -> tuple[ControlOutput, np.ndarray]:
        """Clip tau to the limits; convert to currents in current mode."""
        tau_c = np.clip(tau, -self.tau_max, self.tau_max)
        sat = bool((tau_c != tau).any())
        cmd = tau_c / self.gkt if self.mode is CommandMode.CURRENT else tau_c
        return ControlOutput(cmd, self.mode, error, sat, self.fault), tau_c != tau

    def _hold(self, q: np.ndarray, qd: np.ndarray) -> ControlOutput:
        """Safe hold: gravity compensation (+ damping to the hold position while q, qd are valid)."""
        valid = q.shape == (self.n,) and qd.shape == (self.n,) and np.isfinite(q).all() and np.isfinite(qd).all()
        if self._q_hold is None:
            self._q_hold = (q.copy() if valid else
                            (self._q_valid.copy() if self._q_valid is not None else self.robot.home))
        qh = self._q_hold
        if valid:
            w = self._hold_omega
            hd = np.diag(self.dyn.mass_matrix(q))
            tau = self.dyn.gravity(q) + hd * (w * w * (qh - q) - 2.0 * w * qd)
            err = qh - q
        else:
            tau = self.dyn.gravity(qh)
            err = np.full(self.n, np.nan)
        out, _ = self._output_torque(tau, err)
        return out


def small_time_constant(drives: DriveData, dt: float) -> float:
    """T_sigma = T_i + T_s, the sum of the small time constants of an axis [s]."""
    return drives.current_loop_time_constant + dt


def position_bandwidth(drives: DriveData, dt: float) -> float:
    """K_v = 1 / (8 T_sigma), gain of the position P controller [1/s]."""
    return 1.0 / (8.0 * small_time_constant(drives, dt))


# --------------------------------------------------------------------------
# (1) Steuerung mit inversem Modell
# --------------------------------------------------------------------------


class FeedforwardController(Controller):
    """Open-loop control with the inverse model (Lecture 3.4, Steuerung).

    ``tau_soll = H^(q_soll) q''_soll + h^(q_soll, q'_soll)`` (Lecture 3.4, Gl. (2))
    is applied without feedback; q and q' are only checked (safety).
    """

    name = 'feedforward'
    mode = CommandMode.EFFORT

    def _control(self, t: float, q: np.ndarray, qd: np.ndarray, ref: 'object') -> ControlOutput:
        rq, rqd, rqdd = ref  # type: ignore[misc]
        tau = self.dyn.inverse_dynamics(rq, rqd, rqdd)
        out, _ = self._output_torque(tau, rq - q)
        return out


# --------------------------------------------------------------------------
# (2), (3) Achsregelung (Kaskade) ohne / mit Vorsteuerung
# --------------------------------------------------------------------------


class AxisCascadeController(Controller):
    """Per-axis cascade: P position, PI velocity, PI current (Lecture 3.4, Achsregler).

    Per axis i, designed as a single axis (coupling ignored, as in the lecture)
    on the plant ``i -> q'_i: G K_t / (J_i s)`` with ``J_i = H^_ii(q_design)``::

        omega_soll = K_v (q_soll - q) [+ q'_soll]
        i_soll     = K_P,w (omega_soll - q') + K_P,w / T_N integral(omega_soll - q') [+ tau_soll / (G K_t)]

    and the PI current controller of the drive (simulator) closes the inner
    loop. Tuning: ``K_P,w = J_i / (2 T_sigma G K_t)``, ``T_N = 4 T_sigma``
    (symmetric optimum), ``K_v = 1 / (8 T_sigma)``. With ``feedforward`` the
    inverse model's ``tau_soll`` and the velocity ``q'_soll`` are fed forward
    (Achsregelung mit Vorsteuerung ueber das inverse Modell). Anti-windup by
    conditional integration while the current limit is hit.

    Args:
        robot: Nominal robot table.
        feedforward: Add the inverse-model feedforward.
        design_q: Configuration for J_i [rad]; default ``robot.home``.
        drives: Nominal drive data.
        dt: Controller period [s].
    """

    mode = CommandMode.CURRENT

    def __init__(self, robot: RobotModel, feedforward: bool = False, design_q: Optional[Sequence[float]] = None,
                 drives: Optional[DriveData] = None, dt: float = 1e-3) -> None:
        self.feedforward = feedforward
        self.name = 'axis_feedforward' if feedforward else 'axis'
        super().__init__(robot, drives, dt)
        qd0 = robot.home if design_q is None else np.asarray(design_q, dtype=float)
        j = np.diag(self.dyn.mass_matrix(qd0))
        t_sigma = small_time_constant(self.drives, self.dt)
        self.kp_w = j / (2.0 * t_sigma * np.abs(self.gkt))          # [A s/rad]
        self.t_n = 4.0 * t_sigma
        self.k_v = position_bandwidth(self.drives, self.dt)
        self._ki_dt = self.kp_w / self.t_n * self.dt
        self._sign = np.sign(self.gkt)

    def _reset_state(self) -> None:
        self.integral = np.zeros(self.n)                            # [A]

    def _control(self, t: float, q: np.ndarray, qd: np.ndarray, ref: 'object') -> ControlOutput:
        rq, rqd, rqdd = ref  # type: ignore[misc]
        e = rq - q
        w_soll = self.k_v * e
        i_ff = 0.0
        if self.feedforward:
            w_soll = w_soll + rqd
            i_ff = self.dyn.inverse_dynamics(rq, rqd, rqdd) / self.gkt
        ew = w_soll - qd
        i_p = self._sign * self.kp_w * ew
        i_soll = i_p + self.integral + i_ff
        i_c = np.clip(i_soll, -self.i_max, self.i_max)
        sat = i_c != i_soll
        # conditional integration: stop where the limit is hit and the error pushes further out
        step_i = self._sign * self._ki_dt * ew
        self.integral = np.where(sat & (np.sign(step_i) == np.sign(i_soll)), self.integral, self.integral + step_i)
        return ControlOutput(i_c, self.mode, e, bool(sat.any()), self.fault)


# --------------------------------------------------------------------------
# (4) Entkopplung und Linearisierung, (5) linearer Zustandsregler
# --------------------------------------------------------------------------


class StateGains:
    """Gains of the state controller with integral action on a double integrator.

    ``u = q''_soll + K_D (q'_soll - q') + K_P e + K_I integral e`` with
    ``e = q_soll - q``. :meth:`cascade_equivalent` writes the axis cascade's
    loops (velocity PI with K_D = 1/(2 T_sigma), T_N = 4 T_sigma by the
    symmetric optimum, position P with K_v = 1/(8 T_sigma)) in this form,
    normalised to unit inertia::

        K_D = 1 / (2 T_sigma),  K_P = K_D (K_v + 1 / T_N),  K_I = K_D K_v / T_N

    so that the decoupled and linear state controllers get the same loop
    bandwidths as the cascade and differ from it only in how they use the model.

    Attributes:
        kd: K_D [1/s].
        kp: K_P [1/s^2].
        ki: K_I [1/s^3].
    """

    def __init__(self, kd: float, kp: float, ki: float) -> None:
        for key, v in (('kd', kd), ('kp', kp), ('ki', ki)):
            if not (math.isfinite(v) and v >= 0.0):
                raise InvalidInput(f'StateGains.{key} must be finite and >= 0, got {v!r}')
        if ki > 0.0 and not kd * kp > ki:
            raise InvalidInput(f'StateGains: K_D K_P = {kd * kp:.4g} must exceed K_I = {ki:.4g} '
                               '(Hurwitz condition of s^3 + K_D s^2 + K_P s + K_I)')
        self.kd, self.kp, self.ki = float(kd), float(kp), float(ki)

    @classmethod
    def cascade_equivalent(cls, t_sigma: float) -> 'StateGains':
        """Gains equivalent to the symmetric-optimum cascade for small time constant T_sigma [s]."""
        kd = 1.0 / (2.0 * t_sigma)
        t_n = 4.0 * t_sigma
        k_v = 1.0 / (8.0 * t_sigma)
        return cls(kd, kd * (k_v + 1.0 / t_n), kd * k_v / t_n)


class DecoupledController(Controller):
    """Full decoupling and linearisation by the inverse model (Lecture 3.4, Entkopplung).

    ``tau = H^(q) u + h^(q, q')`` (Lecture 3.4, Gl. (1) with q''_soll -> u) turns
    the robot into n double integrators ``q''_i = u_i`` if the model is exact;
    on them a state controller with integral action::

        u = q''_soll + K_D (q'_soll - q') + K_P (q_soll - q) + K_I integral(q_soll - q)

    Gains: :meth:`StateGains.cascade_equivalent` (the same loop bandwidths as
    the axis cascade). Anti-windup: the integral stops while the torque limit
    is hit.

    Args:
        robot: Nominal robot table.
        gains: State controller gains; default cascade-equivalent.
        drives: Nominal drive data.
        dt: Controller period [s].
    """

    name = 'decoupled'
    mode = CommandMode.EFFORT

    def __init__(self, robot: RobotModel, gains: Optional[StateGains] = None, drives: Optional[DriveData] = None,
                 dt: float = 1e-3) -> None:
        super().__init__(robot, drives, dt)
        self.gains = gains if gains is not None else StateGains.cascade_equivalent(
            small_time_constant(self.drives, self.dt))

    def _reset_state(self) -> None:
        self.integral = np.zeros(self.n)                            # [rad s]

    def _control(self, t: float, q: np.ndarray, qd: np.ndarray, ref: 'object') -> ControlOutput:
        rq, rqd, rqdd = ref  # type: ignore[misc]
        g = self.gains
        e = rq - q
        u = rqdd + g.kd * (rqd - qd) + g.kp * e + g.ki * self.integral
        tau = self.dyn.mass_matrix(q) @ u + self.dyn.nonlinear_effects(q, qd)
        out, sat = self._output_torque(tau, e)
        self.integral = np.where(sat, self.integral, self.integral + e * self.dt)
        return out


class LinearStateController(Controller):
    """Linear state controller without decoupling (Lecture 3.4, the baseline of the comparison).

    Lecture 3.4 compares the full decoupling and linearisation by the inverse
    model (:class:`DecoupledController`) with "einem linearen Zustandsregler
    ohne vollstaendige Entkopplung des Roboters" and reports up to 5 mm path
    deviation for the latter (Buehler 1989, a direct-drive arm). This class is
    that linear state controller: a fixed linear controller designed on the
    robot model linearised once, with no inverse model evaluated along the path.

    Plant used for the design: ``H^(q) q'' + h^(q, q') = tau`` linearised at
    rest at ``q_0 = design_q`` (``q' = 0``, operating input ``tau_0 = g_0``)::

        H_0 dq'' + G_0 dq = dtau,   H_0 = H^(q_0), g_0 = g^(q_0), G_0 = dg^/dq (q_0), dq = q - q_0

    (the Coriolis and centrifugal forces are quadratic in q' and vanish in the
    linearisation at rest). State ``x = (q, q')``, integral state
    ``integral (q_soll - q) dt``.

    Design rule (pole placement on this linear plant): the closed linearised
    loop shall consist of n identical, mutually decoupled third-order loops with the
    characteristic polynomial ``s^3 + K_D s^2 + K_P s + K_I``, the same poles
    as the decoupled controller (gains :meth:`StateGains.cascade_equivalent`,
    i.e. the bandwidths of the axis cascade). The unique state feedback that
    achieves this on the linearised plant is ``K_x = [H_0 K_P, H_0 K_D]``
    (n x 2n) with ``K_I,x = H_0 K_I`` (n x n) on the integral state.

    The reference enters as in the textbook state controller with a constant
    prefilter, ``u = -K x + V w``: the reference is the controlled variable's
    set point ``w = q_soll`` (the prefilter ``V = H_0 K_P`` makes the static
    gain one), the same signal the axis controllers without feedforward get::

        tau = g_0 + G_0 (q - q_0) + H_0 (K_P (q_soll - q) - K_D q' + K_I integral (q_soll - q) dt)

    With ``velocity_reference=True`` the reference velocity is fed as well,
    ``K_D (q'_soll - q')`` in place of ``- K_D q'``, i.e. a state controller on
    the reference state ``x_soll = (q_soll, q'_soll)``. That is a trajectory
    feedforward of the first derivative (the poles are the same); it removes
    most of the error during acceleration and is offered for comparison.

    All matrices are constant; the controller is affine in x, the reference
    and the integral state. Anti-windup: the integral stops while the torque
    limit is hit.

    Omitted, because they are what the decoupling of the lecture's Gl. (1)
    supplies and a linear state controller does not have:

    * the reference acceleration ``q''_soll`` fed through the inertia
      (``H^ q''_soll``, the inverse-model feedforward),
    * the variation of H^(q) along the path (``(H(q) - H_0) q''``),
    * the Coriolis and centrifugal forces ``C(q, q') q'``,
    * the gravity beyond its linearisation (``g(q) - g_0 - G_0 (q - q_0)``).

    The loop has to reject these as disturbances, which is what makes it worse
    than the decoupled controller on fast paths. Far from ``q_0`` the plant's
    inertia differs from H_0 (on the KR 160, with q_0 at the bench path's
    start, the eigenvalues of ``H_0^-1 H(q)`` lie between about 0.75 and 1.9
    along the path and between about 0.3 and 3.3 in random configurations
    within the joint limits), which changes the loop gain by the inverse
    factor; linearise near the working region. The lecture's 5 mm come from a
    direct-drive arm (no gear, so no reflected rotor inertia I_stell in H and
    the full coupling on the motors) with its own gains; on the geared KR 160
    I_stell is 12 to 20 % of H's diagonal for axes 1 to 3 and most of it for
    the wrist.

    Args:
        robot: Nominal robot table.
        design_q: Linearisation point q_0 [rad]; default ``robot.home``.
        gains: Closed-loop polynomial coefficients K_D, K_P, K_I; default cascade-equivalent.
        drives: Nominal drive data.
        dt: Controller period [s].
        velocity_reference: Feed the reference velocity q'_soll too (see above); default False.
    """

    name = 'linear_state'
    mode = CommandMode.EFFORT

    def __init__(self, robot: RobotModel, design_q: Optional[Sequence[float]] = None,
                 gains: Optional[StateGains] = None, drives: Optional[DriveData] = None, dt: float = 1e-3,
                 velocity_reference: bool = False) -> None:
        super().__init__(robot, drives, dt)
        q0 = (robot.home if design_q is None else np.asarray(design_q, dtype=float)).copy()
        self.q0 = q0
        self.h0 = self.dyn.mass_matrix(q0)
        self.g0 = self.dyn.gravity(q0)
        eps = 1e-6
        cols = []
        for i in range(self.n):
            dq = np.zeros(self.n)
            dq[i] = eps
            cols.append((self.dyn.gravity(q0 + dq) - self.dyn.gravity(q0 - dq)) / (2.0 * eps))
        self.gq0 = np.array(cols).T
        self.gains = gains if gains is not None else StateGains.cascade_equivalent(
            small_time_constant(self.drives, self.dt))
        g = self.gains
        self.k_x = np.hstack([g.kp * self.h0, g.kd * self.h0])     # [N m/rad, N m s/rad]
        self.k_i = g.ki * self.h0                                   # [N m/(rad s)]
        self.velocity_reference = bool(velocity_reference)

    def _reset_state(self) -> None:
        self.integral = np.zeros(self.n)                            # [rad s]

    def _control(self, t: float, q: np.ndarray, qd: np.ndarray, ref: 'object') -> ControlOutput:
        rq, rqd, _ = ref  # type: ignore[misc]   # q''_soll is not used: no inverse-model feedforward
        e = rq - q
        x_err = np.concatenate([e, (rqd - qd) if self.velocity_reference else -qd])
        tau = self.g0 + self.gq0 @ (q - self.q0) + self.k_x @ x_err + self.k_i @ self.integral
        out, sat = self._output_torque(tau, e)
        self.integral = np.where(sat, self.integral, self.integral + e * self.dt)
        return out


STRUCTURES = ('feedforward', 'axis', 'axis_feedforward', 'decoupled', 'linear_state')
"""Names of the five structures of Lecture 3.4, in the lecture's order."""


def make_controller(structure: str, robot: RobotModel, design_q: Optional[Sequence[float]] = None,
                    drives: Optional[DriveData] = None, dt: float = 1e-3,
                    velocity_reference: bool = False) -> Controller:
    """Build one of the five structures by name.

    Args:
        structure: One of :data:`STRUCTURES`.
        robot: Nominal robot table.
        design_q: Design / linearisation configuration [rad] (axis and linear_state).
        drives: Nominal drive data.
        dt: Controller period [s].
        velocity_reference: linear_state only: feed q'_soll as well (:class:`LinearStateController`).

    Returns:
        The controller.

    Raises:
        InvalidInput: Unknown structure name, or velocity_reference for another structure.
    """
    if velocity_reference and structure != 'linear_state':
        raise InvalidInput(f'velocity_reference applies to linear_state only, not to {structure!r} '
                           '(the other structures have their reference fixed by the lecture)')
    if structure == 'feedforward':
        return FeedforwardController(robot, drives, dt)
    if structure == 'axis':
        return AxisCascadeController(robot, False, design_q, drives, dt)
    if structure == 'axis_feedforward':
        return AxisCascadeController(robot, True, design_q, drives, dt)
    if structure == 'decoupled':
        return DecoupledController(robot, None, drives, dt)
    if structure == 'linear_state':
        return LinearStateController(robot, design_q, None, drives, dt, velocity_reference)
    raise InvalidInput(f'unknown control structure {structure!r}; valid: {", ".join(STRUCTURES)}')
