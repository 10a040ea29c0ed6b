"""Wheel odometry of a differential-drive robot (Lecture 2.2, Odometrie).

Between two encoder readings the wheels travel ``Δd_l = r Δφ_l`` and
``Δd_r = r Δφ_r``; the lecture's increments are

    Δd = (Δd_r + Δd_l) / 2,        ΔΘ = (Δd_r − Δd_l) / L,        Θ_n = Θ_{n−1} + ΔΘ_n.

The position cannot be recovered exactly because the path between two readings
is unknown. The lecture assumes a circular arc and approximates the chord
A–B by a segment of length Δd in the mean direction ("Kreisbogen-Näherung"):

    x_n ≈ x_{n−1} + Δd cos(Θ_{n−1} + ΔΘ_n / 2),
    y_n ≈ y_{n−1} + Δd sin(Θ_{n−1} + ΔΘ_n / 2).

On the arc itself the chord has length ``c = 2 R sin(ΔΘ/2) = Δd sinc(ΔΘ/2)``
(``R = Δd/ΔΘ``, ``sinc(u) = sin(u)/u``), again in the mean direction, so the
exact-arc integration (option ``integration="exact_arc"``) differs from the
lecture's only by the chord length; the lecture's per-step error is

    e = Δd (1 − sinc(ΔΘ/2)) ≈ Δd ΔΘ² / 24  [m]   (along the chord).

Error model (the standard differential-drive model, e.g. Siegwart/Nourbakhsh,
"Introduction to Autonomous Mobile Robots", 5.2.4): the wheel travels are
independent with variances growing with the distance rolled,

    Σ_w = diag(k_r |Δd_r|, k_l |Δd_l|)  [m²],

mapped to the increments by ``J_u = [[1/2, 1/2], [1/L, −1/L]]``,
``Q_u = J_u Σ_w J_uᵀ`` (covariance of (Δd, ΔΘ)), and to the pose by the
Jacobians of the integration step, ``P⁺ = F P Fᵀ + G Q_u Gᵀ`` with

    F = ∂(x⁺, y⁺, Θ⁺)/∂(x, y, Θ) = [[1, 0, −c sin φ], [0, 1, c cos φ], [0, 0, 1]],
    G = ∂(x⁺, y⁺, Θ⁺)/∂(Δd, ΔΘ),   φ = Θ + ΔΘ/2,

where c is the chord length of the chosen integration (Δd for the lecture's).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .errors import InvalidInput, NotPositiveDefinite, finite_float
from .geometry2d import Pose2D, wrap_angle

__all__ = ["OdometryConfig", "OdometryStep", "Odometry", "INTEGRATIONS", "wheel_increments",
           "integrate_step", "chord_factor", "increment_covariance"]

INTEGRATIONS: tuple[str, ...] = ("arc_approx", "exact_arc")
"""Valid values of :attr:`OdometryConfig.integration`."""


@dataclass(frozen=True)
class OdometryConfig:
    """Geometry, integration scheme and error model of the wheel odometry.

    Attributes:
        wheel_radius: Nominal wheel radius r [m], > 0; a wrong value scales every
            distance by the same factor.
        track_width: Nominal distance L between the wheel contact points [m], > 0; a
            wrong value scales every heading change.
        integration: ``"arc_approx"`` (the lecture's formula, chord = Δd) or
            ``"exact_arc"`` (chord of the circular arc, Δd sinc(ΔΘ/2)).
        k_left: Variance of the left wheel travel per metre rolled [m²/m = m], >= 0:
            ``var(Δd_l) = k_left |Δd_l|``. Too small makes the covariance overconfident.
        k_right: The same for the right wheel [m].
        angle_period: Period modulo which the encoder reports wheel angles [rad]
            (e.g. 2 pi for an absolute encoder); 0 = unbounded (counted) angles. With a
            period P an increment is unwrapped into [−P/2, P/2), so a wheel must turn
            less than P/2 between two readings.
        max_gap: A time step above this is flagged as a gap [s], > 0; the increments are
            still integrated (the wheels measured them) but the twist is only the mean
            over the gap.
        reset_jump: A stamp that goes back by at least this is taken as a restart of the
            source (e.g. the simulator) [s], > 0: the odometry re-initialises on that
            reading without a jump of the pose. A smaller step back is rejected as an
            out-of-order reading.
    """

    wheel_radius: float = 0.08
    track_width: float = 0.40
    integration: str = "arc_approx"
    k_left: float = 1e-4
    k_right: float = 1e-4
    angle_period: float = 0.0
    max_gap: float = 0.25
    reset_jump: float = 0.5

    def __post_init__(self) -> None:
        for name in ("wheel_radius", "track_width", "max_gap", "reset_jump"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0.0):
                raise InvalidInput(f"OdometryConfig.{name}={v!r} is invalid; valid: finite "
                                   "and > 0")
        for name in ("k_left", "k_right", "angle_period"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v >= 0.0):
                raise InvalidInput(f"OdometryConfig.{name}={v!r} is invalid; valid: finite "
                                   "and >= 0")
        if self.integration not in INTEGRATIONS:
            raise InvalidInput(f"OdometryConfig.integration={self.integration!r} is invalid; "
                               f"valid: {list(INTEGRATIONS)}")


@dataclass(frozen=True)
class OdometryStep:
    """Result of one encoder reading.

    Attributes:
        stamp: Stamp of the reading [s].
        dt: Time since the previous accepted reading [s] (0 for "init" and "reset").
        d_left: Left wheel travel Δd_l [m].
        d_right: Right wheel travel Δd_r [m].
        delta_d: Travel of the axle centre Δd [m].
        delta_theta: Heading change ΔΘ [rad].
        cov_u: Covariance of (Δd, ΔΘ), shape (2, 2) [m², m rad; m rad, rad²].
        pose: Pose after the step (odometry frame) [m, m, rad], theta wrapped to [-pi, pi).
        v: Linear velocity estimate Δd/dt [m/s] (0 without a time step).
        omega: Angular velocity estimate ΔΘ/dt [rad/s].
        status: ``"init"`` (first reading), ``"reset"`` (source restarted), ``"ok"`` or
            ``"gap"`` (dt > max_gap; the increments were integrated).
    """

    stamp: float
    dt: float
    d_left: float
    d_right: float
    delta_d: float
    delta_theta: float
    cov_u: np.ndarray
    pose: Pose2D
    v: float
    omega: float
    status: str

    @property
    def gap(self) -> bool:
        """True if the step spanned more than ``max_gap``."""
        return self.status == "gap"


def wheel_increments(d_left: float, d_right: float, track_width: float) -> tuple[float, float]:
    """The lecture's increments (Lecture 2.2, Odometrie).

    Args:
        d_left: Left wheel travel Δd_l [m].
        d_right: Right wheel travel Δd_r [m].
        track_width: Track width L [m].

    Returns:
        (Δd, ΔΘ) = ((Δd_r + Δd_l)/2, (Δd_r − Δd_l)/L) [m, rad].
    """
    return 0.5 * (d_right + d_left), (d_right - d_left) / track_width


def chord_factor(delta_theta: float, integration: str) -> tuple[float, float]:
    """Chord length per unit travel and its derivative with respect to ΔΘ.

    Args:
        delta_theta: Heading change ΔΘ [rad].
        integration: ``"arc_approx"`` (factor 1) or ``"exact_arc"`` (sinc(ΔΘ/2)).

    Returns:
        (s, ds/dΔΘ) [-, 1/rad] with chord = s Δd.
    """
    if integration == "arc_approx":
        return 1.0, 0.0
    u = 0.5 * delta_theta
    if abs(u) < 1e-4:
        # Series: sinc(u) = 1 - u²/6 + u⁴/120, d/du = -u/3 + u³/30 (error < 1e-17).
        u2 = u * u
        return 1.0 - u2 / 6.0 + u2 * u2 / 120.0, 0.5 * (-u / 3.0 + u2 * u / 30.0)
    s = math.sin(u) / u
    return s, 0.5 * (math.cos(u) - s) / u


def integrate_step(x: float, y: float, theta: float, delta_d: float, delta_theta: float,
                   integration: str = "arc_approx") -> tuple[float, float, float]:
    """One pose update from the increments (Lecture 2.2, Odometrie, Kreisbogen).

    ``arc_approx`` is the lecture's ``x_n = x_{n−1} + Δd cos(Θ_{n−1} + ΔΘ_n/2)`` (and y
    with sin); ``exact_arc`` moves along the chord of the circular arc of length
    ``Δd`` and turning angle ``ΔΘ``, i.e. by ``Δd sinc(ΔΘ/2)`` in the same direction.

    Args:
        x: Previous x [m].
        y: Previous y [m].
        theta: Previous heading Θ_{n−1} [rad].
        delta_d: Δd [m].
        delta_theta: ΔΘ [rad].
        integration: One of :data:`INTEGRATIONS`.

    Returns:
        (x_n, y_n, Θ_n) [m, m, rad]; Θ_n is not wrapped.
    """
    s, _ = chord_factor(delta_theta, integration)
    phi = theta + 0.5 * delta_theta
    c = s * delta_d
    return x + c * math.cos(phi), y + c * math.sin(phi), theta + delta_theta


def increment_covariance(d_left: float, d_right: float, track_width: float, k_left: float,
                         k_right: float) -> np.ndarray:
    """Covariance of (Δd, ΔΘ) under the per-wheel model var(Δd_i) = k_i |Δd_i|.

    ``Q_u = J_u diag(k_r |Δd_r|, k_l |Δd_l|) J_uᵀ`` with ``J_u = [[1/2, 1/2], [1/L, −1/L]]``
    (columns: right, left), i.e.

        var(Δd) = (σ_r² + σ_l²)/4,  var(ΔΘ) = (σ_r² + σ_l²)/L²,  cov = (σ_r² − σ_l²)/(2L).

    Args:
        d_left: Δd_l [m].
        d_right: Δd_r [m].
        track_width: L [m].
        k_left: Left variance per metre [m].
        k_right: Right variance per metre [m].

    Returns:
        Q_u, shape (2, 2) [m², m rad; m rad, rad²].
    """
    sr = k_right * abs(d_right)
    sl = k_left * abs(d_left)
    c = (sr - sl) / (2.0 * track_width)
    return np.array([[0.25 * (sr + sl), c], [c, (sr + sl) / (track_width * track_width)]])


@dataclass
class _Counters:
    """Diagnostics of an :class:`Odometry` (number of readings of each kind)."""

    accepted: int = 0
    gaps: int = 0
    resets: int = 0
    rejected: int = 0


class Odometry:
    """Dead reckoning from wheel angles with covariance and twist (Lecture 2.2, Odometrie).

    Feed it encoder readings ``(stamp, angle_left, angle_right)`` in time order. The
    first reading only initialises; a restart of the source (stamp back by at least
    ``reset_jump``) re-initialises on that reading and keeps the pose; an invalid
    reading (non-finite value, duplicate or slightly older stamp) raises
    :class:`InvalidInput` naming the field and leaves the estimate unchanged.

    Attributes:
        config: The configuration.
        counters: Numbers of accepted, gap, reset and rejected readings.
    """

    def __init__(self, config: OdometryConfig | None = None, pose: Pose2D | None = None,
                 covariance: np.ndarray | None = None) -> None:
        """Create the odometry at a pose.

        Args:
            config: Configuration (defaults if None).
            pose: Initial pose in the odometry frame [m, m, rad] (origin if None).
            covariance: Initial pose covariance, shape (3, 3) [m², rad²] (zero if None).

        Raises:
            InvalidInput: If the pose is not finite or the covariance is not symmetric
                positive semi-definite.
        """
        self.config = config or OdometryConfig()
        self.counters = _Counters()
        self._last: tuple[float, float, float] | None = None   # stamp, angle_l, angle_r
        self._x = self._y = self._theta = 0.0
        self._P = np.zeros((3, 3))
        self._v = self._omega = 0.0
        self.reset(pose, covariance)

    # ------------------------------------------------------------------ state
    @property
    def pose(self) -> Pose2D:
        """Current pose [m, m, rad], theta wrapped to [-pi, pi)."""
        return Pose2D(self._x, self._y, wrap_angle(self._theta))

    @property
    def covariance(self) -> np.ndarray:
        """Pose covariance of (x, y, Θ), shape (3, 3) [m², m rad, rad²] (a copy)."""
        return self._P.copy()

    @property
    def twist(self) -> tuple[float, float]:
        """(v, omega) of the last step [m/s, rad/s]."""
        return self._v, self._omega

    @property
    def stamp(self) -> float | None:
        """Stamp of the last accepted reading [s] (None before the first)."""
        return None if self._last is None else self._last[0]

    def reset(self, pose: Pose2D | None = None, covariance: np.ndarray | None = None) -> None:
        """Set the pose; the next reading initialises the wheel angles.

        Args:
            pose: New pose [m, m, rad] (origin if None).
            covariance: New covariance, shape (3, 3) (zero if None).

        Raises:
            InvalidInput: If the pose is not finite or the covariance invalid.
        """
        pose = pose or Pose2D()
        x = finite_float("pose.x", pose.x)
        y = finite_float("pose.y", pose.y)
        th = finite_float("pose.theta", pose.theta)
        if covariance is None:
            P = np.zeros((3, 3))
        else:
            P = np.array(covariance, dtype=float)
            if P.shape != (3, 3) or not np.all(np.isfinite(P)):
                raise NotPositiveDefinite("covariance", f"must be a finite 3x3 matrix, got "
                                          f"shape {P.shape}")
            if not np.allclose(P, P.T, atol=1e-12):
                raise NotPositiveDefinite("covariance", "is not symmetric")
            eig = np.linalg.eigvalsh(P)
            if eig[0] < -1e-12:
                raise NotPositiveDefinite("covariance", "is not positive semi-definite",
                                          tuple(float(e) for e in eig))
        self._x, self._y, self._theta, self._P = x, y, th, P
        self._v = self._omega = 0.0
        self._last = None

    # ------------------------------------------------------------------ update
    def update(self, stamp: float, angle_left: float, angle_right: float) -> OdometryStep:
        """Integrate one encoder reading.

        Args:
            stamp: Time of the reading [s].
            angle_left: Left wheel angle [rad] (modulo ``angle_period`` if that is set).
            angle_right: Right wheel angle [rad].

        Returns:
            The increments, their covariance, the new pose and twist, and the status.

        Raises:
            InvalidInput: If a value is not finite ("stamp", "angle_left", "angle_right"),
                or the stamp equals the previous one or goes back by less than
                ``reset_jump`` ("stamp"). The estimate is unchanged.
        """
        try:
            t = finite_float("stamp", stamp)
            al = finite_float("angle_left", angle_left)
            ar = finite_float("angle_right", angle_right)
            last = self._last
            if last is not None:
                dt = t - last[0]
                if dt <= 0.0 and -dt < self.config.reset_jump:
                    what = "duplicates" if dt == 0.0 else "is older than"
                    raise InvalidInput(
                        f"stamp={t!r} {what} the previous reading ({last[0]!r} s); valid: "
                        f"later than it, or at least reset_jump={self.config.reset_jump} s "
                        "earlier (source restart)")
        except InvalidInput:
            self.counters.rejected += 1
            raise
        c = self.config
        if last is None or dt < 0.0:
            status = "init" if last is None else "reset"
            if status == "reset":
                self.counters.resets += 1
            self._last = (t, al, ar)
            self._v = self._omega = 0.0
            return OdometryStep(t, 0.0, 0.0, 0.0, 0.0, 0.0, np.zeros((2, 2)), self.pose, 0.0, 0.0,
                                status)
        dphi_l = al - last[1]
        dphi_r = ar - last[2]
        if c.angle_period > 0.0:
            half = 0.5 * c.angle_period
            dphi_l = (dphi_l + half) % c.angle_period - half
            dphi_r = (dphi_r + half) % c.angle_period - half
        d_l = c.wheel_radius * dphi_l
        d_r = c.wheel_radius * dphi_r
        dd, dth = wheel_increments(d_l, d_r, c.track_width)
        Q = increment_covariance(d_l, d_r, c.track_width, c.k_left, c.k_right)
        s, ds = chord_factor(dth, c.integration)
        phi = self._theta + 0.5 * dth
        cp, sp = math.cos(phi), math.sin(phi)
        chord = s * dd
        F = np.array([[1.0, 0.0, -chord * sp], [0.0, 1.0, chord * cp], [0.0, 0.0, 1.0]])
        G = np.array([[s * cp, dd * ds * cp - 0.5 * chord * sp],
                      [s * sp, dd * ds * sp + 0.5 * chord * cp],
                      [0.0, 1.0]])
        P = F @ self._P @ F.T + G @ Q @ G.T
        self._P = 0.5 * (P + P.T)
        self._x += chord * cp
        self._y += chord * sp
        self._theta = wrap_angle(self._theta + dth)
        self._v, self._omega = dd / dt, dth / dt
        self._last = (t, al, ar)
        status = "gap" if dt > c.max_gap else "ok"
        self.counters.accepted += 1
        if status == "gap":
            self.counters.gaps += 1
        return OdometryStep(t, dt, d_l, d_r, dd, dth, Q, self.pose, self._v, self._omega, status)


def increments_from_poses(prev: tuple[float, float, float, float], cur: tuple[float, float, float, float],
                          track_width: float, k_left: float, k_right: float, max_dt: float = 1.0
                          ) -> tuple[float, float, float, np.ndarray] | None:
    """Odometry increments between two odometry poses (stamp [s], x [m], y [m], yaw [rad]).

    The inverse of the lecture's arc approximation for one step: Δd is the
    distance moved, signed by the direction along the previous heading, ΔΘ the
    heading change; their covariance follows the per-wheel model with
    Δd_r,l = Δd ± ΔΘ L/2 (lecture 2.2, "Odometrie"). A fusion filter that
    receives odometry as poses (nav_msgs/Odometry) predicts with these.

    Returns:
        (dt [s], Δd [m], ΔΘ [rad], cov_u (2, 2)), or None when the poses do not
        form one step: time not increasing (a restart) or a gap above ``max_dt``.
    """
    dt = cur[0] - prev[0]
    if not (dt > 0.0) or dt > max_dt:
        return None
    c, s = math.cos(prev[3]), math.sin(prev[3])
    dx, dy = cur[1] - prev[1], cur[2] - prev[2]
    dth = wrap_angle(cur[3] - prev[3])
    dd = math.copysign(math.hypot(dx, dy), c * dx + s * dy)
    half = 0.5 * dth * track_width
    cov_u = increment_covariance(dd - half, dd + half, track_width, k_left, k_right) + np.diag([1e-12, 1e-12])
    return dt, dd, dth, cov_u
