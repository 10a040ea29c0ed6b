"""Numeric inverse kinematics (Lecture 3.2, Rueckwaertstransformation, numerische iterative Loesung).

The lecture names Newton's method for solving ``^0T_n(q) = T_target``. This
module uses its damped form (Levenberg-Marquardt with the damping of
Sugihara 2011, "Solvability-unconcerned inverse kinematics by the
Levenberg-Marquardt method"), which keeps Newton's quadratic convergence near
the solution and stays bounded near singularities::

    e      = (p_target - p(q),  log(R_target R(q)^T))       6-vector [m, rad]
    E      = 1/2 e^T e
    dq     = (J^T J + (E + lambda_bar) I)^-1 J^T e            J: geometric Jacobian
    q     <- clip(q + dq, limits)

``log`` is the rotation vector (axis * angle) of the remaining rotation in base
coordinates, so that its derivative is the angular-velocity row block of the
geometric Jacobian. Joint limits are enforced by clipping (revolute joints
whose range exceeds 2 pi are first wrapped into it); when an attempt stalls
the solver restarts from a uniformly random configuration within the limits
until the time budget is used up.

The inner loop is plain Python on floats (for n <= 6 that is faster than
numpy, whose per-call overhead dominates 6x6 algebra).
"""

from __future__ import annotations

import math
import random
import time
from dataclasses import dataclass
from typing import Optional, Sequence

import numpy as np

from rki_manipulator.core.errors import IKNotConverged, InvalidInput
from rki_manipulator.core.kinematics import fk_jacobian_flat
from rki_manipulator.core.model import RobotModel
from rki_manipulator.core.transforms import as_vector, check_transform

__all__ = ['NumericIKOptions', 'NumericIKResult', 'solve_ik_numeric', 'pose_error']

_PI = math.pi
_TWO_PI = 2.0 * math.pi


@dataclass(frozen=True)
class NumericIKOptions:
    """Settings of :func:`solve_ik_numeric`.

    Attributes:
        position_tolerance: Allowed |p_target - p| [m].
        orientation_tolerance: Allowed rotation angle of R_target R^T [rad].
        max_iterations: Iterations per attempt (seed or restart) [-].
        time_budget: Limit over all attempts, measured as CPU time of the
            calling thread (``time.thread_time``) so that a process that the
            OS deschedules on a loaded machine does not lose its restarts [s].
            The wall time of a call is this plus any time spent descheduled.
        max_restarts: Random restarts after the first attempt [-].
        damping: lambda_bar, the constant part of the damping [m^2] (small
            values give faster convergence, larger values more robustness
            near singularities).
        damping_fade: Error norm |e| below which lambda_bar fades out
            proportionally to |e|^2, so that the last Newton steps are
            (almost) undamped and converge quadratically even close to a
            singularity [m or rad].
        max_step: Largest joint step per iteration [rad or m]; longer steps
            are scaled down.
        stall_iterations: An attempt is abandoned when its error has not
            fallen by ``stall_factor`` within this many iterations [-].
        stall_factor: Required error reduction over ``stall_iterations`` [-].
        seed: Seed of the random restarts (``None``: fixed default, so that
            results are reproducible).
    """

    position_tolerance: float = 1e-6
    orientation_tolerance: float = 1e-6
    max_iterations: int = 60
    time_budget: float = 0.05
    max_restarts: int = 100
    damping: float = 1e-4
    damping_fade: float = 1e-2
    max_step: float = 0.6
    stall_iterations: int = 12
    stall_factor: float = 0.5
    seed: Optional[int] = None

    def __post_init__(self) -> None:
        for key in ('position_tolerance', 'orientation_tolerance', 'time_budget', 'damping', 'damping_fade',
                    'max_step'):
            value = getattr(self, key)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0.0):
                raise InvalidInput(f'NumericIKOptions.{key} must be a finite number > 0, got {value!r}')
        for key in ('max_iterations', 'stall_iterations'):
            if int(getattr(self, key)) < 1:
                raise InvalidInput(f'NumericIKOptions.{key} must be >= 1, got {getattr(self, key)!r}')
        if int(self.max_restarts) < 0:
            raise InvalidInput(f'NumericIKOptions.max_restarts must be >= 0, got {self.max_restarts!r}')
        if not 0.0 < self.stall_factor < 1.0:
            raise InvalidInput(f'NumericIKOptions.stall_factor must be in (0, 1), got {self.stall_factor!r}')


@dataclass(frozen=True)
class NumericIKResult:
    """Outcome of a converged numeric IK.

    Attributes:
        q: Joint configuration within the limits, shape (n,) [rad or m].
        position_error: Remaining |p_target - p(q)| [m].
        orientation_error: Remaining rotation angle [rad].
        iterations: Iterations over all attempts [-].
        restarts: Random restarts that were needed [-].
    """

    q: np.ndarray
    position_error: float
    orientation_error: float
    iterations: int
    restarts: int


def _rotation_vector(m11: float, m12: float, m13: float, m21: float, m22: float, m23: float,
                     m31: float, m32: float, m33: float) -> tuple[float, float, float, float]:
    """log of a rotation matrix: (wx, wy, wz, angle) with w = axis * angle [rad]."""
    vx = m32 - m23
    vy = m13 - m31
    vz = m21 - m12
    s2 = math.sqrt(vx * vx + vy * vy + vz * vz)  # = 2 sin(angle)
    c = 0.5 * (m11 + m22 + m33 - 1.0)
    angle = math.atan2(0.5 * s2, c)
    if s2 > 1e-6:
        k = angle / s2
        return vx * k, vy * k, vz * k, angle
    if c > 0.0:
        return 0.5 * vx, 0.5 * vy, 0.5 * vz, angle
    # angle close to pi: axis from the diagonal of (R + I) / 2 = a a^T
    ax = math.sqrt(max(0.0, 0.5 * (m11 + 1.0)))
    ay = math.sqrt(max(0.0, 0.5 * (m22 + 1.0)))
    az = math.sqrt(max(0.0, 0.5 * (m33 + 1.0)))
    if ax >= ay and ax >= az:
        ay = math.copysign(ay, m12 + m21)
        az = math.copysign(az, m13 + m31)
    elif ay >= az:
        ax = math.copysign(ax, m12 + m21)
        az = math.copysign(az, m23 + m32)
    else:
        ax = math.copysign(ax, m13 + m31)
        ay = math.copysign(ay, m23 + m32)
    return ax * angle, ay * angle, az * angle, angle


def _error(t: Sequence[float], f: Sequence[float]) -> tuple[float, float, float, float, float, float, float, float]:
    """Pose error (ex, ey, ez, wx, wy, wz, |e_p|, angle) of actual ``f`` towards target ``t``."""
    ex = t[3] - f[3]
    ey = t[7] - f[7]
    ez = t[11] - f[11]
    # M = R_t R^T (rows of R_t times rows of R)
    a1, a2, a3, b1, b2, b3, c1, c2, c3 = t[0], t[1], t[2], t[4], t[5], t[6], t[8], t[9], t[10]
    r1, r2, r3, s1, s2, s3, u1, u2, u3 = f[0], f[1], f[2], f[4], f[5], f[6], f[8], f[9], f[10]
    wx, wy, wz, ang = _rotation_vector(
        a1 * r1 + a2 * r2 + a3 * r3, a1 * s1 + a2 * s2 + a3 * s3, a1 * u1 + a2 * u2 + a3 * u3,
        b1 * r1 + b2 * r2 + b3 * r3, b1 * s1 + b2 * s2 + b3 * s3, b1 * u1 + b2 * u2 + b3 * u3,
        c1 * r1 + c2 * r2 + c3 * r3, c1 * s1 + c2 * s2 + c3 * s3, c1 * u1 + c2 * u2 + c3 * u3,
    )
    return ex, ey, ez, wx, wy, wz, math.sqrt(ex * ex + ey * ey + ez * ez), ang


def pose_error(robot: RobotModel, q: Sequence[float], target: np.ndarray) -> tuple[float, float]:
    """Position and orientation error of ``^0T_n(q)`` against ``target``.

    Args:
        robot: Robot model.
        q: Joint configuration, length n [rad or m].
        target: Desired pose, shape (4, 4).

    Returns:
        (|p_target - p| [m], rotation angle of R_target R^T [rad]).
    """
    t = check_transform(target)
    f, _ = fk_jacobian_flat(robot.chain, as_vector(q, robot.dof, 'q'))
    e = _error(t, f)
    return e[6], e[7]


def _solve_spd(a: list[list[float]], b: list[float]) -> list[float]:
    """Solve A x = b for symmetric positive definite A (Cholesky, in place on copies)."""
    n = len(b)
    low = [[0.0] * n for _ in range(n)]
    for i in range(n):
        row_i = low[i]
        ai = a[i]
        for j in range(i):
            row_j = low[j]
            s = ai[j]
            for k in range(j):
                s -= row_i[k] * row_j[k]
            row_i[j] = s / row_j[j]
        s = ai[i]
        for k in range(i):
            s -= row_i[k] * row_i[k]
        row_i[i] = math.sqrt(s) if s > 0.0 else 1e-300
    y = [0.0] * n
    for i in range(n):
        row_i = low[i]
        s = b[i]
        for k in range(i):
            s -= row_i[k] * y[k]
        y[i] = s / row_i[i]
    x = [0.0] * n
    for i in range(n - 1, -1, -1):
        s = y[i]
        for k in range(i + 1, n):
            s -= low[k][i] * x[k]
        x[i] = s / low[i][i]
    return x


def _validate_seed(robot: RobotModel, seed: Sequence[float]) -> list[float]:
    q = as_vector(seed, robot.dof, 'seed')
    for i, j in enumerate(robot.joints):
        lo, hi = j.limits.lower, j.limits.upper
        if not lo - 1e-12 <= q[i] <= hi + 1e-12:
            unit = 'm' if j.is_prismatic else 'rad'
            raise InvalidInput(
                f'seed[{i}] ({j.name}) = {q[i]:.6g} {unit} is outside the joint limits '
                f'[{lo:.6g}, {hi:.6g}] {unit}; pass a seed within the limits (e.g. robot.home)'
            )
        q[i] = min(hi, max(lo, q[i]))
    return q


def solve_ik_numeric(
    robot: RobotModel,
    target: np.ndarray,
    seed: Optional[Sequence[float]] = None,
    options: NumericIKOptions = NumericIKOptions(),
) -> NumericIKResult:
    """Damped Newton IK with joint limits and random restarts (Lecture 3.2, numerische Loesung).

    Args:
        robot: Robot model (any number of joints; with n < 6 only targets
            that the arm can reach exactly converge).
        target: Desired ^0T_n, shape (4, 4) [m].
        seed: Start configuration within the limits, length n [rad or m];
            default: ``robot.home`` (clipped into the limits).
        options: Tolerances, budgets and damping.

    Returns:
        The converged configuration and its residual.

    Raises:
        InvalidInput: Malformed target (NaN, not a rigid transform) or seed
            (wrong length, NaN, outside the limits).
        IKNotConverged: Tolerances not reached within the budget; carries the
            best configuration found and its residual.
    """
    t = check_transform(target)
    q0 = robot.home.tolist() if seed is None else _validate_seed(robot, seed)
    chain = robot.chain
    n = robot.dof
    lower, upper = chain.lower, chain.upper
    prismatic = chain.prismatic
    wraps = [not prismatic[i] and upper[i] - lower[i] >= _TWO_PI for i in range(n)]
    tol_p, tol_r = options.position_tolerance, options.orientation_tolerance
    lam_bar = options.damping
    damp_ref = 0.5 * options.damping_fade ** 2
    max_step = options.max_step
    stall_n, stall_f = options.stall_iterations, options.stall_factor
    rng = random.Random(0x5EED if options.seed is None else options.seed)
    clock = time.thread_time
    deadline = clock() + options.time_budget
    fk_jac = fk_jacobian_flat
    err_fn = _error
    solve = _solve_spd

    best_q = list(q0)
    best_cost = math.inf
    best_err = (math.inf, math.inf)
    iterations = 0
    restarts = 0
    q = list(q0)
    while True:
        history: list[float] = []
        for _ in range(options.max_iterations):
            f, cols = fk_jac(chain, q)
            ex, ey, ez, wx, wy, wz, ep, er = err_fn(t, f)
            iterations += 1
            cost = 0.5 * (ex * ex + ey * ey + ez * ez + wx * wx + wy * wy + wz * wz)
            if cost < best_cost:
                best_cost, best_q, best_err = cost, list(q), (ep, er)
            if ep <= tol_p and er <= tol_r:
                return NumericIKResult(np.array(q), ep, er, iterations, restarts)
            history.append(cost)
            if len(history) > stall_n and cost > stall_f * history[-1 - stall_n]:
                break
            # normal equations (J^T J + (E + lambda_bar) I) dq = J^T e
            lam = cost + (lam_bar if cost >= damp_ref else lam_bar * cost / damp_ref)
            a = [[0.0] * n for _ in range(n)]
            g = [0.0] * n
            for i in range(n):
                ci = cols[i]
                c0, c1, c2, c3, c4, c5 = ci
                g[i] = c0 * ex + c1 * ey + c2 * ez + c3 * wx + c4 * wy + c5 * wz
                ai = a[i]
                for j in range(i):
                    cj = cols[j]
                    v = c0 * cj[0] + c1 * cj[1] + c2 * cj[2] + c3 * cj[3] + c4 * cj[4] + c5 * cj[5]
                    ai[j] = v
                    a[j][i] = v
                ai[i] = c0 * c0 + c1 * c1 + c2 * c2 + c3 * c3 + c4 * c4 + c5 * c5 + lam
            dq = solve(a, g)
            big = max(abs(x) for x in dq)
            scale = max_step / big if big > max_step else 1.0
            for i in range(n):
                v = q[i] + scale * dq[i]
                if v < lower[i]:
                    if wraps[i] and v + _TWO_PI <= upper[i]:
                        v += _TWO_PI
                    else:
                        v = lower[i]
                elif v > upper[i]:
                    if wraps[i] and v - _TWO_PI >= lower[i]:
                        v -= _TWO_PI
                    else:
                        v = upper[i]
                q[i] = v
        if restarts >= options.max_restarts or clock() > deadline:
            break
        restarts += 1
        q = [rng.uniform(lower[i], upper[i]) for i in range(n)]
    raise IKNotConverged(
        f'numeric IK for {robot.name!r} did not reach {tol_p:g} m / {tol_r:g} rad '
        f'({iterations} iterations, {restarts} restarts, budget {options.time_budget:g} s)',
        best_q, best_err[0], best_err[1], iterations, restarts,
    )
