"""Analytic inverse kinematics by Paul's method (Lecture 3.2, Rueckwaertstransformation).

Paul's method multiplies ``^0T_6 = A_1 ... A_6`` from the left with
``A_1^-1``, looks for a matrix element of the right-hand side that does not
depend on q_2 .. q_6, solves it for q_1, and continues with ``A_2^-1`` and so
on. This module carries it out for 6R arms with a spherical wrist in the
standard DH layout of the PUMA 560 and the KR-160 class::

    alpha = (+-90, 0, +-90, +-90, +-90, 0) deg,  a_4 = a_5 = a_6 = 0,  d_5 = 0

(d_1, d_2, d_3, d_4, d_6, a_1, a_2, a_3 and the joint offsets are free).

Steps (theta_i = q_i + offset_i, s.. = sin, c.. = cos, sa_i = sin alpha_i):

1. Wrist centre ``w = p - d_6 z_6``; it is the origin of frames 4 and 5.
2. ``A_1^-1 w = A_2 A_3 (0, 0, d_4, 1)^T``. Its third row reads
   ``-sa_1 (-s1 w_x + c1 w_y) = d_2 + d_3``: it depends on q_1 only, which
   gives two solutions (shoulder ``right``: the wrist centre lies in front of
   axis 1 in the arm plane, ``c1 w_x + s1 w_y >= 0``; ``left``: behind).
3. The first two rows are a planar two-link problem in frame 1:
   ``|(x_1, y_1)|^2 = a_2^2 + a_3^2 + d_4^2 + 2 a_2 (a_3 c3 + sa_3 d_4 s3)``
   gives q_3 (two solutions, elbow ``up``: elbow above the line shoulder -
   wrist centre, ``down``: below); multiplying by ``A_2^-1`` then gives q_2.
4. ``(A_1 A_2 A_3)^-1 ^0T_6 = A_4 A_5 A_6``. Its third column
   ``(sa_5 c4 s5, sa_5 s4 s5, -sa_4 sa_5 c5)`` gives q_5 (two solutions,
   wrist ``noflip``: sin(theta_5) >= 0, ``flip``: < 0) and q_4; multiplying
   by ``A_5^-1 A_4^-1`` gives q_6.

Singular configurations are reported, not hidden: ``shoulder`` (wrist centre
on axis 1, q_1 free), ``elbow`` (arm stretched or folded, the two elbow
solutions merge), ``wrist`` (sin(theta_5) = 0, only q_4 + q_6 is defined; q_4
is then taken from the seed or 0).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple, Optional, Sequence

import numpy as np

from rki_manipulator.core.errors import InvalidInput, SingularConfiguration, Unreachable
from rki_manipulator.core.kinematics import fk_flat
from rki_manipulator.core.model import RobotModel
from rki_manipulator.core.transforms import as_vector, check_transform

__all__ = [
    'IKSolution',
    'AnalyticIKResult',
    'AnalyticIK',
    'supports_analytic_ik',
    'solve_ik_analytic',
    'closest_solution',
]

_PI = math.pi
_TWO_PI = 2.0 * math.pi
_HALF_PI = 0.5 * math.pi
_GEOM_TOL = 1e-9


class IKSolution(NamedTuple):
    """One joint configuration of the analytic IK.

    Attributes:
        q: Joint configuration [rad], each angle in (-pi, pi] or shifted by
            2 pi into the joint limits where that is possible.
        shoulder: ``'right'`` or ``'left'`` (see module docstring).
        elbow: ``'up'`` or ``'down'``.
        wrist: ``'noflip'`` or ``'flip'``.
        within_limits: Whether q lies inside the position limits.
        singular: Singularities this configuration touches
            (subset of ``('shoulder', 'elbow', 'wrist')``).
    """

    q: tuple[float, ...]
    shoulder: str
    elbow: str
    wrist: str
    within_limits: bool
    singular: tuple[str, ...]

    @property
    def label(self) -> str:
        """Short label, e.g. ``'right/up/noflip'``."""
        return f'{self.shoulder}/{self.elbow}/{self.wrist}'


@dataclass(frozen=True)
class AnalyticIKResult:
    """All solutions of one analytic IK call.

    Attributes:
        solutions: Up to eight configurations (fewer at singularities or when
            a branch is out of reach), in the order shoulder, elbow, wrist.
        singularities: Union of the singularities of the solutions.
    """

    solutions: tuple[IKSolution, ...]
    singularities: tuple[str, ...]

    @property
    def is_singular(self) -> bool:
        """True if any singularity was detected."""
        return bool(self.singularities)

    def within_limits(self) -> tuple[IKSolution, ...]:
        """The solutions that respect the position limits."""
        return tuple(s for s in self.solutions if s.within_limits)


def supports_analytic_ik(robot: RobotModel) -> Optional[str]:
    """Check whether the robot has the structure this solver handles.

    Args:
        robot: Robot model.

    Returns:
        ``None`` if supported, otherwise the reason why not.
    """
    if robot.dof != 6:
        return f'needs 6 joints, robot {robot.name!r} has {robot.dof}'
    for i, j in enumerate(robot.joints):
        if j.is_prismatic:
            return f'joint {i + 1} ({j.name}) is prismatic; all joints must be revolute'
    alpha = [j.alpha for j in robot.joints]
    for i in (0, 2, 3, 4):
        if abs(abs(alpha[i]) - _HALF_PI) > _GEOM_TOL:
            return f'alpha_{i + 1} = {math.degrees(alpha[i]):.6g} deg, needs +-90 deg'
    for i in (1, 5):
        if abs(alpha[i]) > _GEOM_TOL:
            return f'alpha_{i + 1} = {math.degrees(alpha[i]):.6g} deg, needs 0 deg'
    js = robot.joints
    if max(abs(js[3].a), abs(js[4].a), abs(js[5].a), abs(js[4].d)) > _GEOM_TOL:
        return 'no spherical wrist: needs a_4 = a_5 = a_6 = d_5 = 0'
    if abs(js[1].a) < _GEOM_TOL:
        return 'needs a_2 != 0 (upper arm length)'
    if math.hypot(js[2].a, js[3].d) < _GEOM_TOL:
        return 'needs a_3 or d_4 != 0 (forearm length)'
    return None


def _wrap(x: float) -> float:
    """Angle into [-pi, pi)."""
    return (x + _PI) % _TWO_PI - _PI


class AnalyticIK:
    """Paul's-method solver with the robot's constants precomputed.

    Args:
        robot: A 6R robot with spherical wrist (see :func:`supports_analytic_ik`).
        singular_tol: Threshold for reporting a singularity [-]: applied to
            sin(theta_5), to 1 - |cos| of the elbow equation and to the
            wrist-centre distance from axis 1 relative to the reach.

    Raises:
        InvalidInput: The robot does not have the supported structure.
    """

    def __init__(self, robot: RobotModel, singular_tol: float = 1e-7) -> None:
        reason = supports_analytic_ik(robot)
        if reason is not None:
            raise InvalidInput(
                f'robot {robot.name!r} has no analytic IK: {reason} '
                '(supported: 6R, spherical wrist, alpha = (+-90, 0, +-90, +-90, +-90, 0) deg)'
            )
        if not singular_tol > 0.0:
            raise InvalidInput(f'singular_tol must be > 0, got {singular_tol}')
        self.robot = robot
        self.singular_tol = float(singular_tol)
        js = robot.joints
        self._off = tuple(j.offset for j in js)
        self._sa = tuple(1.0 if j.alpha > 0.0 else -1.0 for j in js)  # sin(alpha_i) for +-90 deg
        self._d1, self._d4, self._d6 = js[0].d, js[3].d, js[5].d
        self._shoulder_d = js[1].d + js[2].d
        self._a1, self._a2, self._a3 = js[0].a, js[1].a, js[2].a
        self._rho = math.hypot(self._a3, self._d4)
        self._psi = math.atan2(self._sa[2] * self._d4, self._a3)
        self._len_sq = self._a2 ** 2 + self._a3 ** 2 + self._d4 ** 2
        self._reach = abs(self._a1) + abs(self._a2) + self._rho + abs(self._shoulder_d)
        self._lower = robot.chain.lower
        self._upper = robot.chain.upper

    # ------------------------------------------------------------------
    def solve(self, target: np.ndarray, seed: Optional[Sequence[float]] = None) -> AnalyticIKResult:
        """All joint configurations that reach ``target`` (Lecture 3.2, Paul's method).

        Args:
            target: Desired ^0T_6, shape (4, 4) [m].
            seed: Optional configuration [rad]; only used for q_4 at a wrist
                singularity.

        Returns:
            The labelled solutions and the singularities found.

        Raises:
            InvalidInput: Malformed target or seed.
            Unreachable: No branch reaches the target; carries the nearest
                (stretched) configuration and its residual.
        """
        f = check_transform(target)
        q4_seed = 0.0
        if seed is not None:
            q4_seed = as_vector(seed, 6, 'seed')[3]
        return self._solve_flat(f, q4_seed)

    def _solve_flat(self, f: Sequence[float], q4_seed: float = 0.0) -> AnalyticIKResult:
        r11, r12, r13, px, r21, r22, r23, py, r31, r32, r33, pz = f
        sa1, _, sa3, sa4, sa5, _ = self._sa
        off1, off2, off3, off4, off5, off6 = self._off
        tol = self.singular_tol
        a1, a2 = self._a1, self._a2
        cos, sin, atan2, hypot = math.cos, math.sin, math.atan2, math.hypot
        wrap = _wrap
        lower, upper = self._lower, self._upper

        # 1. wrist centre
        d6 = self._d6
        wx = px - d6 * r13
        wy = py - d6 * r23
        wz = pz - d6 * r33

        # 2. q1 from the third row of A_1^-1 w (element free of q2..q6)
        k = -sa1 * self._shoulder_d
        r = hypot(wx, wy)
        shoulder_singular = False
        if r < abs(k):
            if abs(k) - r > 1e-12 * max(1.0, self._reach):
                raise self._unreachable(f, 'wrist centre inside the shoulder-offset cylinder')
            r = abs(k)
        ratio = 0.0 if r == 0.0 else k / r
        ratio = max(-1.0, min(1.0, ratio))
        phi = atan2(wy, wx)
        asn = math.asin(ratio)
        ux_abs = math.sqrt(max(0.0, r * r - k * k))
        if ux_abs < tol * self._reach:
            shoulder_singular = True
        solutions = []
        singular_kinds = set()
        any_reach = False
        for shoulder, th1 in (('right', phi - asn), ('left', phi - _PI + asn)):
            c1 = cos(th1)
            s1 = sin(th1)
            x1 = c1 * wx + s1 * wy - a1
            y1 = sa1 * (wz - self._d1)
            # 3. q3 from the planar two-link equation, then q2 (multiply by A_2^-1)
            kk = (x1 * x1 + y1 * y1 - self._len_sq) / (2.0 * a2 * self._rho)
            elbow_singular = False
            if abs(kk) > 1.0:
                if abs(kk) - 1.0 > 1e-9:
                    continue
                kk = 1.0 if kk > 0.0 else -1.0
            if 1.0 - abs(kk) < tol:
                elbow_singular = True
            any_reach = True
            ac = math.acos(kk)
            for sign in (1.0, -1.0):
                th3 = self._psi + sign * ac
                c3 = cos(th3)
                s3 = sin(th3)
                wxx = self._a3 * c3 + sa3 * self._d4 * s3
                wyy = self._a3 * s3 - sa3 * self._d4 * c3
                th2 = atan2(y1, x1) - atan2(wyy, a2 + wxx)
                c2 = cos(th2)
                s2 = sin(th2)
                # elbow label: elbow point E = a2 (c2, s2) vs. line shoulder -> wrist (frame 1,
                # vertical axis = sa1 * y_1)
                cross = x1 * (sa1 * a2 * s2) - (sa1 * y1) * (a2 * c2)
                up = cross * (1.0 if x1 >= 0.0 else -1.0) >= 0.0
                if elbow_singular:
                    up = sign > 0.0
                # R_03 columns (same column update as the forward kinematics)
                # frame 1: alpha_2 = 0 so R_12 = Rz(th2); alpha_1, alpha_3 = +-90
                # R_01 = Rz(th1) Rx(alpha1): cols (c1, s1, 0), (0, 0, sa1), (sa1 s1, -sa1 c1, 0)
                c23 = cos(th2 + th3)
                s23 = sin(th2 + th3)
                # R_02 R_23 with R_23 = Rz(th3) Rx(alpha3): combined R_01 Rz(th2 + th3) Rx(alpha3)
                # R_01 Rz(t): col1 = c1 ct, s1 ct, sa1 st ; col2 = -c1 st, -s1 st, sa1 ct
                ax, ay, az = c1 * c23, s1 * c23, sa1 * s23          # x_3
                bx, by, bz = -c1 * s23, -s1 * s23, sa1 * c23        # y before twist
                ex, ey, ez = sa1 * s1, -sa1 * c1, 0.0               # z_1 = z_2
                # Rx(alpha3): y_3 = sa3 * z_2, z_3 = -sa3 * b
                yx, yy, yz = sa3 * ex, sa3 * ey, sa3 * ez
                zx, zy, zz = -sa3 * bx, -sa3 * by, -sa3 * bz
                # 4. M = R_03^T R : column 3 and column 1
                m13 = ax * r13 + ay * r23 + az * r33
                m23 = yx * r13 + yy * r23 + yz * r33
                m33 = zx * r13 + zy * r23 + zz * r33
                m11 = ax * r11 + ay * r21 + az * r31
                m21 = yx * r11 + yy * r21 + yz * r31
                m31 = zx * r11 + zy * r21 + zz * r31
                c5 = -sa4 * sa5 * m33
                s5_abs = hypot(m13, m23)
                q1 = th1 - off1
                q2 = th2 - off2
                q3 = th3 - off3
                wsing = s5_abs < tol
                if s5_abs <= 1e-13:
                    # only theta_4 + theta_6 (or the difference) is defined: keep the seed's q_4
                    th4 = q4_seed + off4
                    wrists = ((th4, 0.0 if c5 >= 0.0 else _PI, 'noflip'),)
                else:
                    th4 = atan2(sa5 * m23, sa5 * m13)
                    th5 = atan2(s5_abs, c5)
                    wrists = ((th4, th5, 'noflip'), (th4 + _PI, -th5, 'flip'))
                for th4, th5, wlabel in wrists:
                    c4 = cos(th4)
                    s4 = sin(th4)
                    c5w = cos(th5)
                    s5w = sin(th5)
                    # A_5^-1 A_4^-1: R_6 = (R_34 R_45)^T M ; first column gives theta_6
                    r6_11 = c4 * c5w * m11 + s4 * c5w * m21 + sa4 * s5w * m31
                    r6_21 = sa4 * sa5 * (s4 * m11 - c4 * m21)
                    th6 = atan2(r6_21, r6_11)
                    q = [q1, q2, q3, th4 - off4, th5 - off5, th6 - off6]
                    inside = True
                    for i in range(6):
                        v = wrap(q[i])
                        if v < lower[i]:
                            v += _TWO_PI
                        elif v > upper[i]:
                            v -= _TWO_PI
                        if not lower[i] <= v <= upper[i]:
                            inside = False
                            v = wrap(q[i])
                        q[i] = v
                    sing = []
                    if shoulder_singular:
                        sing.append('shoulder')
                    if elbow_singular:
                        sing.append('elbow')
                    if wsing:
                        sing.append('wrist')
                    if sing:
                        singular_kinds.update(sing)
                    solutions.append(IKSolution(
                        tuple(q), shoulder, 'up' if up else 'down', wlabel, inside, tuple(sing)))
        if not any_reach:
            raise self._unreachable(f, 'wrist centre out of reach of the arm (|cos q3| > 1)')
        order = ('shoulder', 'elbow', 'wrist')
        return AnalyticIKResult(tuple(solutions), tuple(k for k in order if k in singular_kinds))

    def _unreachable(self, f: Sequence[float], why: str) -> Unreachable:
        """Build Unreachable with the residual of the stretched arm pointing at the target."""
        wx = f[3] - self._d6 * f[2]
        wy = f[7] - self._d6 * f[6]
        q = [0.0] * 6
        q[0] = math.atan2(wy, wx) - self._off[0]
        q[2] = self._psi - self._off[2]
        best = fk_flat(self.robot.chain, q)
        pos_err = math.dist((best[3], best[7], best[11]), (f[3], f[7], f[11]))
        return Unreachable(f'target not reachable: {why}', q, pos_err, float('nan'))


_SOLVERS: dict[int, tuple[RobotModel, AnalyticIK]] = {}


def _solver(robot: RobotModel) -> AnalyticIK:
    entry = _SOLVERS.get(id(robot))
    if entry is None or entry[0] is not robot:
        entry = (robot, AnalyticIK(robot))
        _SOLVERS[id(robot)] = entry
    return entry[1]


def solve_ik_analytic(
    robot: RobotModel, target: np.ndarray, seed: Optional[Sequence[float]] = None
) -> AnalyticIKResult:
    """All analytic IK solutions for a supported robot (Lecture 3.2, Paul's method).

    Args:
        robot: 6R robot with spherical wrist.
        target: Desired ^0T_6, shape (4, 4) [m].
        seed: Optional configuration [rad] used for q_4 at a wrist singularity.

    Returns:
        Labelled solutions and singularities.

    Raises:
        InvalidInput: Unsupported robot or malformed target/seed.
        Unreachable: No branch reaches the target.
    """
    return _solver(robot).solve(target, seed)


def closest_solution(
    robot: RobotModel,
    target: np.ndarray,
    seed: Sequence[float],
    allow_singular: bool = True,
) -> IKSolution:
    """The within-limits analytic solution closest to ``seed``.

    Distance is the Euclidean norm of the joint difference; each angle is
    shifted by multiples of 2 pi towards the seed as far as the limits allow.

    Args:
        robot: 6R robot with spherical wrist.
        target: Desired ^0T_6, shape (4, 4) [m].
        seed: Reference configuration, length 6 [rad], inside the limits.
        allow_singular: If False, raise at a singular target instead of
            returning a configuration with an arbitrary split of q_4 / q_6.

    Returns:
        The chosen solution (its q shifted towards the seed).

    Raises:
        InvalidInput: Malformed target, seed of wrong length, NaN, or outside
            the limits.
        Unreachable: No solution inside the joint limits.
        SingularConfiguration: ``allow_singular`` is False and the target is singular.
    """
    qs = as_vector(seed, robot.dof, 'seed')
    _check_within(robot, qs, 'seed')
    result = solve_ik_analytic(robot, target, qs)
    if result.is_singular and not allow_singular:
        raise SingularConfiguration(
            f'target is at a {"/".join(result.singularities)} singularity', result.singularities)
    lower, upper = robot.chain.lower, robot.chain.upper
    best: Optional[IKSolution] = None
    best_dist = float('inf')
    for sol in result.within_limits():
        q = list(sol.q)
        for i in range(6):
            while q[i] - qs[i] > _PI and q[i] - _TWO_PI >= lower[i]:
                q[i] -= _TWO_PI
            while qs[i] - q[i] > _PI and q[i] + _TWO_PI <= upper[i]:
                q[i] += _TWO_PI
        dist = math.sqrt(sum((a - b) ** 2 for a, b in zip(q, qs)))
        if dist < best_dist:
            best_dist = dist
            best = sol._replace(q=tuple(q))
    if best is None:
        labels = ', '.join(s.label for s in result.solutions) or 'none'
        raise Unreachable(f'no analytic solution inside the joint limits (solutions outside: {labels})',
                          result.solutions[0].q if result.solutions else None, 0.0, 0.0)
    return best


def _check_within(robot: RobotModel, q: Sequence[float], what: str) -> None:
    """Raise InvalidInput naming the first joint outside its limits."""
    for i, j in enumerate(robot.joints):
        lo, hi = j.limits.lower, j.limits.upper
        if not lo - 1e-12 <= q[i] <= hi + 1e-12:
            unit = 'm' if j.is_prismatic else 'rad'
            raise InvalidInput(
                f'{what}[{i}] ({j.name}) = {q[i]:.6g} {unit} is outside the joint limits '
                f'[{lo:.6g}, {hi:.6g}] {unit}'
            )
