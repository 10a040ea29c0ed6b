"""Differential-drive kinematics with velocity/acceleration limits and wheel effects.

Lecture 2.2, Odometrie: a robot with two driven wheels of radius r on a track
of width L. The motor controller turns a body command (v, omega) into wheel
rates with the *nominal* geometry,

    phi_dot_r = (v + omega L / 2) / r,    phi_dot_l = (v - omega L / 2) / r,

while the body moves with the *true* geometry (radii r_l, r_r, which may
differ from r, and the true track width) and with optional longitudinal slip:

    v_body = (r_r phi_dot_r (1 - s_r) + r_l phi_dot_l (1 - s_l)) / 2,
    omega_body = (r_r phi_dot_r (1 - s_r) - r_l phi_dot_l (1 - s_l)) / L_true.

Over one internal step h the body twist is constant, so the pose is integrated
exactly on the circular arc (the lecture's odometry uses the arc too, with the
chord approximation; here the simulator has no approximation):

    x+ = x + v/omega (sin(theta + omega h) - sin theta),
    y+ = y - v/omega (cos(theta + omega h) - cos theta),
    theta+ = theta + omega h,

and the straight-line limit for |omega h| -> 0 by series expansion.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from .errors import InvalidConfig

__all__ = ["DiffDriveConfig", "CommandResult", "arc_step", "sanitize_command",
           "limit_twist", "wheel_rates", "body_twist"]


def _check(cond: bool, name: str, value: float, valid: str) -> None:
    if not cond:
        raise InvalidConfig(f"{name}={value!r} is invalid; valid: {valid}")


@dataclass(frozen=True)
class DiffDriveConfig:
    """Geometry and limits of the differential drive.

    Attributes:
        wheel_radius: Nominal wheel radius r used by the controller and odometry [m].
        track_width: Nominal distance L between the wheel contact points [m].
        left_radius_scale: True left radius / nominal radius [-] (1.0 = no mismatch).
        right_radius_scale: True right radius / nominal radius [-].
        track_width_scale: True track width / nominal track width [-].
        slip_std: Standard deviation of the per-step longitudinal slip fraction of each
            wheel [-]; 0 disables slip. Slip is clipped to [-0.5, 0.5].
        max_linear_speed: |v| limit [m/s].
        max_angular_speed: |omega| limit [rad/s].
        max_linear_accel: |dv/dt| limit [m/s^2] (inf = none).
        max_angular_accel: |domega/dt| limit [rad/s^2] (inf = none).
        max_wheel_rate: Per-wheel rate limit [rad/s]; a command that would exceed it is
            scaled down preserving its curvature v/omega.
        cmd_timeout: A command older than this is replaced by (0, 0) [s].
        reject_factor: Finite commands beyond reject_factor times the speed limits are
            rejected as absurd (e.g. mm/s sent as m/s) instead of clamped [-].
    """

    wheel_radius: float = 0.08
    track_width: float = 0.40
    left_radius_scale: float = 1.0
    right_radius_scale: float = 1.0
    track_width_scale: float = 1.0
    slip_std: float = 0.0
    max_linear_speed: float = 1.0
    max_angular_speed: float = 2.5
    max_linear_accel: float = 1.5
    max_angular_accel: float = 5.0
    max_wheel_rate: float = 20.0
    cmd_timeout: float = 0.5
    reject_factor: float = 10.0

    def __post_init__(self) -> None:
        for name in ("wheel_radius", "track_width", "left_radius_scale", "right_radius_scale",
                     "track_width_scale", "max_linear_speed", "max_angular_speed",
                     "max_wheel_rate", "cmd_timeout", "reject_factor"):
            v = getattr(self, name)
            _check(isinstance(v, (int, float)) and math.isfinite(v) and v > 0, name, v,
                   "finite and > 0")
        for name in ("max_linear_accel", "max_angular_accel"):
            v = getattr(self, name)
            _check(isinstance(v, (int, float)) and not math.isnan(v) and v > 0, name, v,
                   "> 0 (inf allowed)")
        _check(math.isfinite(self.slip_std) and 0.0 <= self.slip_std <= 0.5, "slip_std",
               self.slip_std, "0 <= slip_std <= 0.5")
        _check(self.reject_factor >= 1.0, "reject_factor", self.reject_factor, ">= 1")

    @property
    def left_radius(self) -> float:
        """True left wheel radius [m]."""
        return self.wheel_radius * self.left_radius_scale

    @property
    def right_radius(self) -> float:
        """True right wheel radius [m]."""
        return self.wheel_radius * self.right_radius_scale

    @property
    def true_track_width(self) -> float:
        """True track width [m]."""
        return self.track_width * self.track_width_scale


@dataclass(frozen=True)
class CommandResult:
    """Outcome of a velocity command.

    Attributes:
        accepted: False if the command was rejected (the previous one stays in force).
        v: Linear velocity that will be tracked [m/s].
        omega: Angular velocity that will be tracked [rad/s].
        reason: Empty if taken unchanged, else why it was clamped or rejected.
    """

    accepted: bool
    v: float
    omega: float
    reason: str = ""


def sanitize_command(v: float, omega: float, cfg: DiffDriveConfig) -> CommandResult:
    """Validate a body-velocity command, clamping it into the drive limits.

    Non-finite values and values beyond ``reject_factor`` times the limits are rejected;
    other out-of-range values are clamped: first |v| and |omega| to their limits, then
    both scaled together so that no wheel exceeds ``max_wheel_rate`` (this keeps the
    commanded curvature).

    Args:
        v: Commanded linear velocity [m/s].
        omega: Commanded angular velocity [rad/s].
        cfg: Drive configuration.

    Returns:
        The command to track and a reason string if it was changed or rejected.
    """
    try:
        v, omega = float(v), float(omega)
    except (TypeError, ValueError):
        return CommandResult(False, 0.0, 0.0, f"command ({v!r}, {omega!r}) is not numeric")
    if not (math.isfinite(v) and math.isfinite(omega)):
        return CommandResult(False, 0.0, 0.0, f"non-finite command v={v}, omega={omega}")
    if abs(v) > cfg.reject_factor * cfg.max_linear_speed or \
            abs(omega) > cfg.reject_factor * cfg.max_angular_speed:
        return CommandResult(False, 0.0, 0.0, (
            f"absurd command v={v:g} m/s, omega={omega:g} rad/s (limits "
            f"{cfg.max_linear_speed:g} m/s, {cfg.max_angular_speed:g} rad/s; rejected beyond "
            f"{cfg.reject_factor:g}x)"))
    reasons = []
    vc = min(max(v, -cfg.max_linear_speed), cfg.max_linear_speed)
    wc = min(max(omega, -cfg.max_angular_speed), cfg.max_angular_speed)
    if vc != v:
        reasons.append(f"v {v:g} clamped to {vc:g} m/s")
    if wc != omega:
        reasons.append(f"omega {omega:g} clamped to {wc:g} rad/s")
    wr, wl = wheel_rates(vc, wc, cfg)
    peak = max(abs(wr), abs(wl))
    if peak > cfg.max_wheel_rate:
        k = cfg.max_wheel_rate / peak
        vc, wc = vc * k, wc * k
        reasons.append(f"scaled by {k:.3f} to respect the wheel-rate limit "
                       f"{cfg.max_wheel_rate:g} rad/s")
    return CommandResult(True, vc, wc, "; ".join(reasons))


def limit_twist(v: float, omega: float, v_target: float, omega_target: float, h: float,
                cfg: DiffDriveConfig) -> tuple[float, float]:
    """One step of the acceleration limits towards a target twist.

    Args:
        v: Current linear velocity [m/s].
        omega: Current angular velocity [rad/s].
        v_target: Target linear velocity [m/s].
        omega_target: Target angular velocity [rad/s].
        h: Step length [s].
        cfg: Drive configuration.

    Returns:
        (v, omega) after the step [m/s, rad/s].
    """
    dv = cfg.max_linear_accel * h
    dw = cfg.max_angular_accel * h
    v_new = v + min(max(v_target - v, -dv), dv)
    w_new = omega + min(max(omega_target - omega, -dw), dw)
    return v_new, w_new


def wheel_rates(v: float, omega: float, cfg: DiffDriveConfig) -> tuple[float, float]:
    """Wheel rates the controller sets for a body twist (nominal geometry, Lecture 2.2).

    Args:
        v: Linear velocity [m/s].
        omega: Angular velocity [rad/s].
        cfg: Drive configuration.

    Returns:
        (right, left) wheel rates [rad/s].
    """
    half = 0.5 * omega * cfg.track_width
    return (v + half) / cfg.wheel_radius, (v - half) / cfg.wheel_radius


def body_twist(rate_r: float, rate_l: float, cfg: DiffDriveConfig, slip_r: float = 0.0,
               slip_l: float = 0.0) -> tuple[float, float]:
    """Body twist produced by wheel rates with the true geometry and slip (Lecture 2.2).

    Args:
        rate_r: Right wheel rate [rad/s].
        rate_l: Left wheel rate [rad/s].
        cfg: Drive configuration.
        slip_r: Right longitudinal slip fraction [-].
        slip_l: Left longitudinal slip fraction [-].

    Returns:
        (v, omega) of the body [m/s, rad/s].
    """
    vr = cfg.right_radius * rate_r * (1.0 - slip_r)
    vl = cfg.left_radius * rate_l * (1.0 - slip_l)
    return 0.5 * (vr + vl), (vr - vl) / cfg.true_track_width


def arc_step(x: float, y: float, theta: float, v: float, omega: float,
             h: float) -> tuple[float, float, float]:
    """Exact pose after moving with constant twist for h seconds (circular arc).

    Args:
        x: Start x [m].
        y: Start y [m].
        theta: Start heading [rad].
        v: Linear velocity [m/s].
        omega: Angular velocity [rad/s].
        h: Duration [s].

    Returns:
        (x, y, theta) at the end; theta is not wrapped [m, m, rad].
    """
    dth = omega * h
    if abs(dth) < 1e-6:
        # sin/cos differences by series: exact to O(dth^3) relative, i.e. < 1e-18 m here.
        s = v * h
        c = 1.0 - dth * dth / 6.0
        hx = s * (math.cos(theta) * c - math.sin(theta) * 0.5 * dth)
        hy = s * (math.sin(theta) * c + math.cos(theta) * 0.5 * dth)
        return x + hx, y + hy, theta + dth
    r = v / omega
    th1 = theta + dth
    return (x + r * (math.sin(th1) - math.sin(theta)),
            y - r * (math.cos(th1) - math.cos(theta)), th1)
