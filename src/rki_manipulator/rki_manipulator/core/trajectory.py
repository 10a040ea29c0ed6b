"""Reference trajectories (Lecture 3.4, Regelung von Industrierobotern).

The lecture prescribes the gripper trajectory ``p_soll(t)`` and turns it into
joint references by the inverse kinematics and the Jacobian::

    q_soll   = f^-1(p_soll)                       (IK, continuous branch)
    q'_soll  = J^-1(q) p'_soll
    q''_soll = J^-1(q) (p''_soll - J'(q) q'_soll)

Here the Cartesian velocity is the spatial velocity ``(v, omega)`` of the
flange (DH frame n) in base coordinates and J the geometric Jacobian, which
is the lecture's ``J`` up to the RPY-rate map ``omega = E(rpy) rpy'`` and
avoids the RPY singularity. ``J' q'`` is computed exactly by
:func:`jacobian_dot_qd` (time derivative of the Jacobian columns, see
there); the tests compare it with finite differences and with Pinocchio's
classical acceleration at ``q'' = 0``.

Paths are sequences of line and arc segments parametrised by arc length s
[m] with an orientation ``R(s) = Rot(axis, angle s / L) R_0``; the timing law
``s(t)`` accelerates with a quintic velocity blend (continuous acceleration)
to the cruise speed and decelerates the same way. All checks (reachability,
joint limits, singularity, branch jumps, speed limits) run while the joint
trajectory is built, i.e. before any motion starts.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple, Optional, Sequence, Union

import numpy as np

from rki_manipulator.core.errors import InvalidInput, SingularConfiguration, Unreachable
from rki_manipulator.core.ik_analytic import closest_solution, supports_analytic_ik
from rki_manipulator.core.ik_numeric import NumericIKOptions, solve_ik_numeric
from rki_manipulator.core.kinematics import fk_jacobian_flat, frame_transforms
from rki_manipulator.core.model import RobotModel
from rki_manipulator.core.transforms import rot_y, rot_z

__all__ = [
    'JointReference',
    'JointTrajectory',
    'LineSegment',
    'ArcSegment',
    'CartesianPath',
    'Timing',
    'smooth_timing',
    'quintic_joint_move',
    'jacobian_dot_qd',
    'cartesian_to_joint',
    'circle_path',
    'lecture_test_path',
]


class JointReference(NamedTuple):
    """Joint reference at one instant (q_soll, q'_soll, q''_soll), each shape (n,)."""

    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray


@dataclass(frozen=True)
class JointTrajectory:
    """Joint references sampled at a fixed step.

    Attributes:
        dt: Sample step [s].
        t: Times, shape (m,) [s].
        q: Positions, shape (m, n) [rad or m].
        qd: Velocities, shape (m, n) [rad/s or m/s].
        qdd: Accelerations, shape (m, n) [rad/s^2 or m/s^2].
        position: Cartesian flange positions p_soll, shape (m, 3) [m], or None.
        rotation: Flange orientations, shape (m, 3, 3), or None.
    """

    dt: float
    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    position: Optional[np.ndarray] = None
    rotation: Optional[np.ndarray] = None

    @property
    def duration(self) -> float:
        """Time of the last sample [s]."""
        return float(self.t[-1])

    def index(self, t: float) -> int:
        """Sample index nearest to t, clamped to the trajectory."""
        return min(max(int(round(t / self.dt)), 0), self.t.shape[0] - 1)

    def reference(self, t: float) -> JointReference:
        """The sample nearest to t (held at the end) as JointReference."""
        k = self.index(t)
        return JointReference(self.q[k], self.qd[k], self.qdd[k])

    def validate(self, robot: RobotModel, jump_factor: float = 2.0) -> None:
        """Refuse a trajectory that jumps or leaves the limits (checked before motion).

        Args:
            robot: Robot model with position and velocity limits.
            jump_factor: A step |q[k+1] - q[k]| larger than
                ``jump_factor * v_max dt`` counts as a jump [-].

        Raises:
            InvalidInput: Wrong shapes, non-finite values, positions or
                velocities outside the limits, or a jump.
        """
        m, n = self.q.shape if self.q.ndim == 2 else (0, 0)
        if n != robot.dof or self.qd.shape != (m, n) or self.qdd.shape != (m, n) or self.t.shape != (m,) or m < 1:
            raise InvalidInput(f'trajectory: expected arrays of shape (m, {robot.dof}) and t of shape (m,), '
                               f'got q {self.q.shape}, qd {self.qd.shape}, qdd {self.qdd.shape}, t {self.t.shape}')
        for name, arr in (('t', self.t), ('q', self.q), ('qd', self.qd), ('qdd', self.qdd)):
            if not np.all(np.isfinite(arr)):
                k = int(np.flatnonzero(~np.all(np.isfinite(arr.reshape(m, -1)), axis=1))[0])
                raise InvalidInput(f'trajectory: {name} is not finite at sample {k} (t = {k * self.dt:.4g} s)')
        lo, hi = robot.lower, robot.upper
        vmax = np.array([j.limits.velocity for j in robot.joints])
        for arr, lim_lo, lim_hi, what in ((self.q, lo, hi, 'position'), (self.qd, -vmax, vmax, 'velocity')):
            bad = (arr < lim_lo - 1e-9) | (arr > lim_hi + 1e-9)
            if bad.any():
                k, i = (int(x[0]) for x in np.nonzero(bad))
                raise InvalidInput(
                    f'trajectory: {what} of joint {i + 1} ({robot.joints[i].name}) = {arr[k, i]:.6g} at '
                    f't = {self.t[k]:.4g} s is outside [{lim_lo[i]:.6g}, {lim_hi[i]:.6g}]')
        if m > 1:
            step = np.abs(np.diff(self.q, axis=0))
            allowed = jump_factor * vmax * self.dt + 1e-9
            bad = step > allowed
            if bad.any():
                k, i = (int(x[0]) for x in np.nonzero(bad))
                raise InvalidInput(
                    f'trajectory: joint {i + 1} ({robot.joints[i].name}) jumps by {step[k, i]:.4g} between '
                    f't = {self.t[k]:.4g} s and {self.t[k + 1]:.4g} s; at most {allowed[i]:.4g} per step '
                    f'({jump_factor} x velocity limit x dt)')


# --------------------------------------------------------------------------
# Joint-space moves
# --------------------------------------------------------------------------


def quintic_joint_move(robot: RobotModel, q0: Sequence[float], q1: Sequence[float], duration: float,
                       dt: float = 1e-3) -> JointTrajectory:
    """Point-to-point move with the quintic s(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5.

    Rest to rest: velocity and acceleration vanish at both ends; the peak
    speed is ``1.875 |q1 - q0| / T``.

    Args:
        robot: Robot model.
        q0: Start configuration, shape (n,) [rad or m].
        q1: Goal configuration, shape (n,) [rad or m].
        duration: Move time T > 0 [s].
        dt: Sample step [s].

    Returns:
        The sampled trajectory (validated).

    Raises:
        InvalidInput: Bad arguments, end points outside the limits, or a
            duration so short that a velocity limit is exceeded (the message
            names the shortest feasible duration).
    """
    a = np.asarray(q0, dtype=float).reshape(-1)
    b = np.asarray(q1, dtype=float).reshape(-1)
    if a.shape != (robot.dof,) or b.shape != (robot.dof,) or not (np.all(np.isfinite(a)) and np.all(np.isfinite(b))):
        raise InvalidInput(f'quintic_joint_move: q0 and q1 need {robot.dof} finite values')
    if not (math.isfinite(duration) and duration > 0.0 and math.isfinite(dt) and 0.0 < dt <= duration):
        raise InvalidInput(f'quintic_joint_move: need 0 < dt <= duration, got dt={dt!r}, duration={duration!r}')
    vmax = np.array([j.limits.velocity for j in robot.joints])
    t_min = float(np.max(1.875 * np.abs(b - a) / vmax))
    if t_min > duration:
        raise InvalidInput(f'quintic_joint_move: duration {duration:.4g} s exceeds a velocity limit; '
                           f'needs at least {t_min:.4g} s')
    m = int(math.ceil(duration / dt - 1e-9)) + 1
    t = np.arange(m) * dt
    tau = np.clip(t / duration, 0.0, 1.0)
    s = tau ** 3 * (10.0 - 15.0 * tau + 6.0 * tau ** 2)
    sd = 30.0 * tau ** 2 * (1.0 - tau) ** 2 / duration
    sdd = 60.0 * tau * (1.0 - tau) * (1.0 - 2.0 * tau) / duration ** 2
    d = b - a
    traj = JointTrajectory(dt, t, a + np.outer(s, d), np.outer(sd, d), np.outer(sdd, d))
    traj.validate(robot)
    return traj


# --------------------------------------------------------------------------
# Cartesian paths
# --------------------------------------------------------------------------


@dataclass(frozen=True)
class LineSegment:
    """Straight segment from p0 to p1 [m]."""

    p0: tuple[float, float, float]
    p1: tuple[float, float, float]

    @property
    def length(self) -> float:
        """Segment length [m]."""
        return float(np.linalg.norm(np.subtract(self.p1, self.p0)))

    def evaluate(self, s: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Point, unit tangent dp/ds and curvature vector d2p/ds2 at arc length s."""
        p0 = np.asarray(self.p0, dtype=float)
        u = (np.asarray(self.p1, dtype=float) - p0) / self.length
        return p0 + s * u, u, np.zeros(3)


@dataclass(frozen=True)
class ArcSegment:
    """Circular arc ``c + r (cos phi e1 + sin phi e2)``, phi from phi0 over sweep [rad].

    Attributes:
        center: Centre c [m].
        radius: r > 0 [m].
        e1: First in-plane unit vector.
        e2: Second in-plane unit vector, orthogonal to e1.
        phi0: Start angle [rad].
        sweep: Signed swept angle [rad] (positive: from e1 towards e2).
    """

    center: tuple[float, float, float]
    radius: float
    e1: tuple[float, float, float]
    e2: tuple[float, float, float]
    phi0: float
    sweep: float

    @property
    def length(self) -> float:
        """Arc length r |sweep| [m]."""
        return self.radius * abs(self.sweep)

    def evaluate(self, s: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Point, unit tangent dp/ds and curvature vector d2p/ds2 at arc length s."""
        sign = 1.0 if self.sweep >= 0.0 else -1.0
        phi = self.phi0 + sign * s / self.radius
        e1, e2 = np.asarray(self.e1, dtype=float), np.asarray(self.e2, dtype=float)
        radial = math.cos(phi) * e1 + math.sin(phi) * e2
        tangent = sign * (-math.sin(phi) * e1 + math.cos(phi) * e2)
        return np.asarray(self.center, dtype=float) + self.radius * radial, tangent, -radial / self.radius


Segment = Union[LineSegment, ArcSegment]


@dataclass(frozen=True)
class CartesianPath:
    """Connected segments with an orientation law R(s) = Rot(axis, angle s / L) R_0.

    Attributes:
        segments: The segments in order; each must start where the previous ends.
        rotation: R_0, flange orientation at s = 0, shape (3, 3).
        rotation_axis: Unit axis (base frame) of the orientation change.
        rotation_angle: Total orientation change over the path [rad].
    """

    segments: tuple[Segment, ...]
    rotation: np.ndarray
    rotation_axis: tuple[float, float, float] = (0.0, 0.0, 1.0)
    rotation_angle: float = 0.0

    def __post_init__(self) -> None:
        if not self.segments:
            raise InvalidInput('CartesianPath: needs at least one segment')
        for k, seg in enumerate(self.segments):
            if not seg.length > 0.0:
                raise InvalidInput(f'CartesianPath: segment {k} has zero length')
        for k in range(1, len(self.segments)):
            end = self.segments[k - 1].evaluate(self.segments[k - 1].length)[0]
            start = self.segments[k].evaluate(0.0)[0]
            gap = float(np.linalg.norm(end - start))
            if gap > 1e-9:
                raise InvalidInput(f'CartesianPath: segment {k} starts {gap:.3g} m away from the end of '
                                   f'segment {k - 1}; a path must not jump')
        r = np.asarray(self.rotation, dtype=float)
        if r.shape != (3, 3) or np.abs(r.T @ r - np.eye(3)).max() > 1e-9 or np.linalg.det(r) < 0.0:
            raise InvalidInput('CartesianPath: rotation must be a proper rotation matrix (3, 3)')
        axis = np.asarray(self.rotation_axis, dtype=float)
        if abs(np.linalg.norm(axis) - 1.0) > 1e-9:
            raise InvalidInput(f'CartesianPath: rotation_axis must be a unit vector, got {self.rotation_axis}')

    @property
    def length(self) -> float:
        """Total length L [m]."""
        return float(sum(s.length for s in self.segments))

    def evaluate(self, s: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Path quantities at arc length s.

        Returns:
            (p [m], dp/ds [-], d2p/ds2 [1/m], R (3, 3), omega per unit s [rad/m]).
        """
        s = min(max(s, 0.0), self.length)
        rest = s
        for seg in self.segments:
            if rest <= seg.length or seg is self.segments[-1]:
                p, d1, d2 = seg.evaluate(min(rest, seg.length))
                break
            rest -= seg.length
        axis = np.asarray(self.rotation_axis, dtype=float)
        rate = self.rotation_angle / self.length
        ang = rate * s
        k = np.array([[0.0, -axis[2], axis[1]], [axis[2], 0.0, -axis[0]], [-axis[1], axis[0], 0.0]])
        rot = np.eye(3) + math.sin(ang) * k + (1.0 - math.cos(ang)) * (k @ k)
        return p, d1, d2, rot @ self.rotation, axis * rate


@dataclass(frozen=True)
class Timing:
    """Timing law s(t) sampled at dt: s [m], s' [m/s], s'' [m/s^2], each shape (m,)."""

    dt: float
    s: np.ndarray
    sd: np.ndarray
    sdd: np.ndarray


def closed_cycle(traj: JointTrajectory) -> JointTrajectory:
    """The trajectory followed by itself backwards (q(T - t), -q'(T - t), q''(T - t)): a cycle whose start
    and end agree (the Cartesian samples, if any, are mirrored the same way)."""
    rev = slice(-2, None, -1)
    q = np.concatenate([traj.q, traj.q[rev]])
    qd = np.concatenate([traj.qd, -traj.qd[rev]])
    qdd = np.concatenate([traj.qdd, traj.qdd[rev]])
    pos = None if traj.position is None else np.concatenate([traj.position, traj.position[rev]])
    rot = None if traj.rotation is None else np.concatenate([traj.rotation, traj.rotation[rev]])
    return JointTrajectory(traj.dt, np.arange(q.shape[0]) * traj.dt, q, qd, qdd, pos, rot)


def smooth_timing(length: float, speed: float, acceleration: float, dt: float = 1e-3,
                  dwell: float = 0.0) -> Timing:
    """Rest-to-rest timing: quintic velocity blend to the cruise speed, cruise, blend to rest.

    During the blend of duration ``T_a = 1.875 v / a_max`` the speed is
    ``v (10 tau^3 - 15 tau^4 + 6 tau^5)``, so acceleration is continuous and
    peaks at a_max. If the path is too short for the cruise speed, the speed is
    lowered so that the two blends just meet.

    Args:
        length: Path length L > 0 [m].
        speed: Cruise speed v > 0 [m/s].
        acceleration: Peak path acceleration a_max > 0 [m/s^2].
        dt: Sample step [s].
        dwell: Rest time appended before and after the motion [s].

    Returns:
        The sampled timing law.

    Raises:
        InvalidInput: A non-positive or non-finite argument.
    """
    for key, v in (('length', length), ('speed', speed), ('acceleration', acceleration), ('dt', dt)):
        if not (math.isfinite(v) and v > 0.0):
            raise InvalidInput(f'smooth_timing: {key} must be finite and > 0, got {v!r}')
    if not (math.isfinite(dwell) and dwell >= 0.0):
        raise InvalidInput(f'smooth_timing: dwell must be finite and >= 0, got {dwell!r}')
    v = speed
    ta = 1.875 * v / acceleration
    if v * ta > length:                       # two blends cover v T_a; shrink v
        v = math.sqrt(length * acceleration / 1.875)
        ta = 1.875 * v / acceleration
    tc = (length - v * ta) / v
    total = 2.0 * ta + tc
    m = int(math.ceil((total + 2.0 * dwell) / dt - 1e-9)) + 1
    t = np.arange(m) * dt - dwell
    s = np.where(t >= total, length, 0.0)       # before the start: 0; after the end: at rest at L
    sd = np.zeros(m)
    sdd = np.zeros(m)
    up = (t > 0.0) & (t < ta)
    tau = t[up] / ta
    s[up] = v * ta * tau ** 4 * (2.5 - 3.0 * tau + tau ** 2)
    sd[up] = v * tau ** 3 * (10.0 - 15.0 * tau + 6.0 * tau ** 2)
    sdd[up] = v / ta * 30.0 * tau ** 2 * (1.0 - tau) ** 2
    cruise = (t >= ta) & (t <= ta + tc)
    s[cruise] = 0.5 * v * ta + v * (t[cruise] - ta)
    sd[cruise] = v
    down = (t > ta + tc) & (t < total)
    tau = (total - t[down]) / ta
    s[down] = length - v * ta * tau ** 4 * (2.5 - 3.0 * tau + tau ** 2)
    sd[down] = v * tau ** 3 * (10.0 - 15.0 * tau + 6.0 * tau ** 2)
    sdd[down] = -v / ta * 30.0 * tau ** 2 * (1.0 - tau) ** 2
    return Timing(dt, s, sd, sdd)


# --------------------------------------------------------------------------
# Cartesian -> joint space (Lecture 3.4)
# --------------------------------------------------------------------------


def jacobian_dot_qd(robot: RobotModel, q: Sequence[float], qd: Sequence[float]) -> np.ndarray:
    """J'(q, q') q' for the geometric Jacobian of the flange (Lecture 3.4, p'' = J' q' + J q'').

    Method: exact time derivative of the Jacobian columns. With z_{i-1},
    o_{i-1} the axis and origin of frame i-1, p the flange origin,
    ``omega_{i-1} = sum_{k<i, revolute} z_{k-1} q'_k`` and the origin
    velocities o'_{i-1}, p' from the same column formula::

        revolute:  d/dt (z x (p - o), z) = (z' x (p - o) + z x (p' - o'), z'),  z' = omega_{i-1} x z
        prismatic: d/dt (z, 0)           = (z', 0)

    and ``J' q' = sum_i (d/dt column_i) q'_i`` (the Cartesian acceleration at q'' = 0).

    Args:
        robot: Robot model.
        q: Joint configuration, shape (n,) [rad or m].
        qd: Joint velocities, shape (n,) [rad/s or m/s].

    Returns:
        (a [m/s^2], alpha [rad/s^2]) at q'' = 0, shape (6,).
    """
    frames = frame_transforms(robot, q)
    qdv = np.asarray(qd, dtype=float)
    n = robot.dof
    z = frames[:n, :3, 2]
    o = frames[:n, :3, 3]
    p = frames[n, :3, 3]
    prism = robot.chain.prismatic
    omega = np.zeros((n + 1, 3))                   # omega of frame i (0..n)
    vel = np.zeros((n + 1, 3))                     # origin velocity of frame i
    origins = frames[:, :3, 3]
    for i in range(1, n + 1):
        k = i - 1
        w_prev = omega[k]
        if prism[k]:
            omega[i] = w_prev
            vel[i] = vel[k] + np.cross(w_prev, origins[i] - origins[k]) + z[k] * qdv[k]
        else:
            omega[i] = w_prev + z[k] * qdv[k]
            vel[i] = vel[k] + np.cross(omega[i], origins[i] - origins[k])
    pd = vel[n]
    out = np.zeros(6)
    for i in range(n):
        zdot = np.cross(omega[i], z[i])
        if prism[i]:
            out[:3] += zdot * qdv[i]
        else:
            out[:3] += (np.cross(zdot, p - o[i]) + np.cross(z[i], pd - vel[i])) * qdv[i]
            out[3:] += zdot * qdv[i]
    return out


def _ik_step(robot: RobotModel, target: np.ndarray, seed: np.ndarray, analytic: bool) -> np.ndarray:
    if analytic:
        return np.array(closest_solution(robot, target, seed).q)
    res = solve_ik_numeric(robot, target, seed, NumericIKOptions(position_tolerance=1e-10,
                                                                 orientation_tolerance=1e-10, max_restarts=0))
    return res.q


def cartesian_to_joint(
    robot: RobotModel,
    path: CartesianPath,
    timing: Timing,
    seed: Optional[Sequence[float]] = None,
    singular_tol: float = 0.02,
    jump_factor: float = 2.0,
) -> JointTrajectory:
    """Joint references for p_soll(t) (Lecture 3.4: q = f^-1(p), q' = J^-1 p', q'' = J^-1 (p'' - J' q')).

    The IK follows one continuous branch: each sample takes the solution
    closest to the previous one (the first one closest to ``seed``).

    Args:
        robot: A 6-joint robot.
        path: Cartesian path with orientation.
        timing: Timing law s(t).
        seed: Configuration selecting the IK branch at the start; default ``robot.home``.
        singular_tol: Smallest allowed singular value of the Jacobian,
            relative to the largest [-].
        jump_factor: Joint steps above ``jump_factor * v_max dt`` are branch jumps [-].

    Returns:
        The validated joint trajectory with the Cartesian targets attached.

    Raises:
        InvalidInput: Robot without 6 joints, bad seed.
        Unreachable: A pose outside the workspace / joint limits, or joint
            speeds beyond the limits (message names time and joint).
        SingularConfiguration: The Jacobian is (near) singular or the IK
            branch jumps (message names the time).
    """
    if robot.dof != 6:
        raise InvalidInput(f'cartesian_to_joint: needs a 6-joint robot, {robot.name!r} has {robot.dof}')
    analytic = supports_analytic_ik(robot) is None
    q_prev = robot.home if seed is None else np.asarray(seed, dtype=float).reshape(-1)
    m = timing.s.shape[0]
    n = robot.dof
    qs, qds, qdds = np.empty((m, n)), np.empty((m, n)), np.empty((m, n))
    ps, rs = np.empty((m, 3)), np.empty((m, 3, 3))
    vmax = np.array([j.limits.velocity for j in robot.joints])
    dt = timing.dt
    for k in range(m):
        tk = k * dt
        p, d1, d2, rot, w_s = path.evaluate(float(timing.s[k]))
        target = np.eye(4)
        target[:3, :3], target[:3, 3] = rot, p
        try:
            q = _ik_step(robot, target, q_prev, analytic)
        except Unreachable as exc:
            raise Unreachable(f'p_soll at t = {tk:.4g} s (p = {np.round(p, 4).tolist()} m) cannot be reached: {exc}',
                              exc.q_nearest, exc.position_error, exc.orientation_error) from exc
        if k > 0:
            step = np.abs(q - q_prev)
            allowed = jump_factor * vmax * dt + 1e-9
            if np.any(step > allowed):
                i = int(np.argmax(step / allowed))
                raise SingularConfiguration(
                    f'IK branch jumps at t = {tk:.4g} s: joint {i + 1} ({robot.joints[i].name}) moves '
                    f'{step[i]:.4g} in one step (allowed {allowed[i]:.4g}); the path passes a singularity',
                    ('jacobian',))
        _, cols = fk_jacobian_flat(robot.chain, q.tolist())
        jac = np.array(cols).T
        sv = np.linalg.svd(jac, compute_uv=False)
        if sv[-1] < singular_tol * sv[0]:
            raise SingularConfiguration(
                f'Jacobian nearly singular at t = {tk:.4g} s (sigma_min / sigma_max = {sv[-1] / sv[0]:.3g} '
                f'< {singular_tol}); q = {np.round(q, 4).tolist()}', ('jacobian',))
        sd, sdd = float(timing.sd[k]), float(timing.sdd[k])
        xd = np.concatenate([d1 * sd, w_s * sd])
        xdd = np.concatenate([d2 * sd * sd + d1 * sdd, w_s * sdd])
        qd = np.linalg.solve(jac, xd)
        over = np.abs(qd) > vmax
        if over.any():
            i = int(np.argmax(np.abs(qd) / vmax))
            raise Unreachable(f'joint {i + 1} ({robot.joints[i].name}) would need {qd[i]:.4g} /s at t = {tk:.4g} s, '
                              f'limit {vmax[i]:.4g} /s; slow the path down', q, 0.0, 0.0)
        qdd = np.linalg.solve(jac, xdd - jacobian_dot_qd(robot, q, qd))
        qs[k], qds[k], qdds[k], ps[k], rs[k] = q, qd, qdd, p, rot
        q_prev = q
    traj = JointTrajectory(dt, np.arange(m) * dt, qs, qds, qdds, ps, rs)
    traj.validate(robot, jump_factor)
    return traj


# --------------------------------------------------------------------------
# Example paths
# --------------------------------------------------------------------------


def tool_down_rotation(yaw: float = 0.0) -> np.ndarray:
    """Flange z axis pointing down (-z_0), turned by yaw about z_0, shape (3, 3)."""
    return rot_z(yaw)[:3, :3] @ rot_y(math.pi)[:3, :3]


def circle_path(center: Sequence[float], radius: float, rotation: np.ndarray,
                normal: Sequence[float] = (0.0, 0.0, 1.0)) -> CartesianPath:
    """Full circle about ``center`` in the plane with the given normal, constant orientation.

    Args:
        center: Circle centre [m].
        radius: Radius > 0 [m].
        rotation: Flange orientation, shape (3, 3).
        normal: Plane normal (need not be unit).

    Returns:
        A one-segment path starting at ``center + radius e1``.
    """
    nrm = np.asarray(normal, dtype=float)
    nrm = nrm / np.linalg.norm(nrm)
    helper = np.array([1.0, 0.0, 0.0]) if abs(nrm[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    e1 = np.cross(helper, nrm)
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(nrm, e1)
    c = tuple(float(x) for x in center)
    arc = ArcSegment(c, float(radius), tuple(e1.tolist()), tuple(e2.tolist()), 0.0, 2.0 * math.pi)  # type: ignore[arg-type]
    return CartesianPath((arc,), rotation)


def lecture_test_path(center: Sequence[float] = (1.75, 0.0, 0.9), width: float = 0.8, depth: float = 0.5,
                      corner_radius: float = 0.2, yaw_change: float = math.radians(20.0)) -> CartesianPath:
    """Lecture-style test path: horizontal rectangle with rounded corners, tool pointing down.

    Like the lecture's comparison path (Lecture 3.4, Buehler 1989) it combines
    straight lines and arcs in a plane of the workspace; the tool turns by
    ``yaw_change`` about the vertical over the lap. It starts and ends in the
    middle of the near (smaller x) long side and runs counter-clockwise.

    Args:
        center: Rectangle centre [m] (default in the KR-160 workspace).
        width: Extent along y_0 [m].
        depth: Extent along x_0 [m].
        corner_radius: Radius of the corner arcs [m], < min(width, depth) / 2.
        yaw_change: Orientation change about z_0 over the path [rad].

    Returns:
        The closed path.

    Raises:
        InvalidInput: Corner radius too large or non-positive sizes.
    """
    cx, cy, cz = (float(x) for x in center)
    r = float(corner_radius)
    if not (width > 0.0 and depth > 0.0 and 0.0 < r < 0.5 * min(width, depth)):
        raise InvalidInput(f'lecture_test_path: need 0 < corner_radius < min(width, depth)/2, got {r}')
    hx, hy = 0.5 * depth, 0.5 * width
    ex, ey = (1.0, 0.0, 0.0), (0.0, 1.0, 0.0)
    x0, x1 = cx - hx, cx + hx
    y0, y1 = cy - hy, cy + hy
    segs: list[Segment] = [
        LineSegment((x0, cy, cz), (x0, y0 + r, cz)),                                  # near side, towards -y
        ArcSegment((x0 + r, y0 + r, cz), r, ex, ey, math.pi, math.pi / 2.0),          # corner (-x,-y)
        LineSegment((x0 + r, y0, cz), (x1 - r, y0, cz)),
        ArcSegment((x1 - r, y0 + r, cz), r, ex, ey, -math.pi / 2.0, math.pi / 2.0),  # corner (+x,-y)
        LineSegment((x1, y0 + r, cz), (x1, y1 - r, cz)),
        ArcSegment((x1 - r, y1 - r, cz), r, ex, ey, 0.0, math.pi / 2.0),              # corner (+x,+y)
        LineSegment((x1 - r, y1, cz), (x0 + r, y1, cz)),
        ArcSegment((x0 + r, y1 - r, cz), r, ex, ey, math.pi / 2.0, math.pi / 2.0),    # corner (-x,+y)
        LineSegment((x0, y1 - r, cz), (x0, cy, cz)),
    ]
    return CartesianPath(tuple(segs), tool_down_rotation(), (0.0, 0.0, 1.0), float(yaw_change))
