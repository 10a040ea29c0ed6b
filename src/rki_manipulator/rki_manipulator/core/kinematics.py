"""Forward kinematics and Jacobians of a DH chain (Lecture 3.2 and 3.4).

* ``A_n(q_n)`` is the DH transform of link n (Lecture 3.2,
  Denavit-Hartenberg-Transformation), ``^0T_n = A_1 ... A_n`` the
  Vorwaertstransformation, ``^mT_n = A_{m+1} ... A_n`` any intermediate frame.
* ``p = f(q)`` stacks the position p_1..p_3 [m] of the last frame and its
  roll/pitch/yaw angles p_4..p_6 [rad] (Lecture 3.2, p = f(q)).
* The geometric Jacobian maps q' to the spatial velocity (v, omega) of the
  last frame's origin in base coordinates; the analytic Jacobian is
  ``J(q) = df/dq`` of Lecture 3.4 (p' = J q'), i.e. for the RPY angles.

The single-configuration functions use plain ``math`` on Python floats: for
6 joints that is several times faster than chaining 4x4 numpy products. The
readable numpy version of the same formula is :func:`link_transforms`.
"""

from __future__ import annotations

import math
from typing import Sequence

import numpy as np

from rki_manipulator.core.errors import InvalidInput
from rki_manipulator.core.model import RobotModel, _Chain
from rki_manipulator.core.transforms import (
    _rpy_from_elements,
    dh_transform,
    rpy_rate_matrix_inverse,
)

__all__ = [
    'link_transforms',
    'frame_transforms',
    'relative_transform',
    'forward_kinematics',
    'forward_kinematics_batch',
    'pose_vector',
    'geometric_jacobian',
    'analytic_jacobian',
]

_cos = math.cos
_sin = math.sin


def _as_q(robot: RobotModel, q: Sequence[float]) -> list[float]:
    """Validate q (length n, finite) and return it as Python floats."""
    if isinstance(q, np.ndarray):
        values = q.reshape(-1).tolist() if q.ndim <= 1 else None
    else:
        try:
            values = [float(x) for x in q]
        except (TypeError, ValueError):
            values = None
    if values is None or len(values) != robot.dof:
        raise InvalidInput(f'q: expected {robot.dof} joint values for robot {robot.name!r}, got {q!r}')
    for i, x in enumerate(values):
        if not math.isfinite(x):
            raise InvalidInput(f'q[{i}] ({robot.joints[i].name}) is {x}; joint values must be finite')
    return values


def link_transforms(robot: RobotModel, q: Sequence[float]) -> list[np.ndarray]:
    """The link matrices A_1(q_1) .. A_n(q_n) (Lecture 3.2, Denavit-Hartenberg-Transformation).

    Args:
        robot: Robot model.
        q: Joint configuration, length n [rad or m].

    Returns:
        n matrices ^{i-1}T_i, each shape (4, 4).
    """
    qv = _as_q(robot, q)
    return [dh_transform(*j.dh_parameters(qi)) for j, qi in zip(robot.joints, qv)]


def frame_transforms(robot: RobotModel, q: Sequence[float]) -> np.ndarray:
    """All frames ^0T_0 = E, ^0T_1, .., ^0T_n (Lecture 3.2, ^0T_n = A_1 ... A_n).

    Args:
        robot: Robot model.
        q: Joint configuration, length n [rad or m].

    Returns:
        Array of shape (n+1, 4, 4); entry i is ^0T_i.
    """
    out = np.empty((robot.dof + 1, 4, 4))
    out[0] = np.eye(4)
    for i, a in enumerate(link_transforms(robot, q)):
        out[i + 1] = out[i] @ a
    return out


def relative_transform(robot: RobotModel, q: Sequence[float], m: int, n: int) -> np.ndarray:
    """^mT_n = A_{m+1} ... A_n (Lecture 3.2).

    Args:
        robot: Robot model.
        q: Joint configuration, length n [rad or m].
        m: Index of the reference frame, 0 <= m <= n.
        n: Index of the described frame, m <= n <= dof.

    Returns:
        Homogeneous matrix, shape (4, 4).

    Raises:
        InvalidInput: Indices outside 0 <= m <= n <= dof.
    """
    if not 0 <= m <= n <= robot.dof:
        raise InvalidInput(f'frame indices m={m}, n={n}: need 0 <= m <= n <= {robot.dof}')
    t = np.eye(4)
    for a in link_transforms(robot, q)[m:n]:
        t = t @ a
    return t


def fk_flat(chain: _Chain, q: Sequence[float]) -> tuple[float, ...]:
    """^0T_n as 12 floats, scalar fast path (Lecture 3.2, ^0T_n = A_1 ... A_n).

    Each step applies ``A_i``: with the old axes (c1, c2, c3) and
    ``u = cos phi c1 + sin phi c2``, ``v = -sin phi c1 + cos phi c2`` the new
    axes are ``(u, cos alpha v + sin alpha c3, -sin alpha v + cos alpha c3)``
    and the origin moves by ``a u + d c3``.

    Args:
        chain: Precomputed chain constants (``robot.chain``).
        q: Joint configuration as Python floats, length n.

    Returns:
        (r11, r12, r13, px, r21, r22, r23, py, r31, r32, r33, pz).
    """
    x1 = y2 = z3 = 1.0
    y1 = z1 = x2 = z2 = x3 = y3 = 0.0
    px = py = pz = 0.0
    prismatic, const, offset, la, lca, lsa = (
        chain.prismatic, chain.const, chain.offset, chain.a, chain.cos_alpha, chain.sin_alpha)
    for i in range(len(prismatic)):
        if prismatic[i]:
            th = const[i]
            d = q[i] + offset[i]
        else:
            th = q[i] + offset[i]
            d = const[i]
        ct = _cos(th)
        st = _sin(th)
        ca = lca[i]
        sa = lsa[i]
        a = la[i]
        ux = ct * x1 + st * x2
        uy = ct * y1 + st * y2
        uz = ct * z1 + st * z2
        vx = ct * x2 - st * x1
        vy = ct * y2 - st * y1
        vz = ct * z2 - st * z1
        px += a * ux + d * x3
        py += a * uy + d * y3
        pz += a * uz + d * z3
        x1, y1, z1 = ux, uy, uz
        x2, x3 = ca * vx + sa * x3, ca * x3 - sa * vx
        y2, y3 = ca * vy + sa * y3, ca * y3 - sa * vy
        z2, z3 = ca * vz + sa * z3, ca * z3 - sa * vz
    return (x1, x2, x3, px, y1, y2, y3, py, z1, z2, z3, pz)


def fk_jacobian_flat(chain: _Chain, q: Sequence[float]) -> tuple[tuple[float, ...], list[tuple[float, ...]]]:
    """^0T_n and the geometric Jacobian columns, scalar fast path.

    Column i of the geometric Jacobian (base frame, at the origin p of frame n)
    is ``(z_{i-1} x (p - o_{i-1}), z_{i-1})`` for a revolute and
    ``(z_{i-1}, 0)`` for a prismatic joint.

    Args:
        chain: Precomputed chain constants (``robot.chain``).
        q: Joint configuration as Python floats, length n.

    Returns:
        (flat transform as in :func:`fk_flat`, list of n columns
        (vx, vy, vz, wx, wy, wz)).
    """
    x1 = y2 = z3 = 1.0
    y1 = z1 = x2 = z2 = x3 = y3 = 0.0
    px = py = pz = 0.0
    prismatic, const, offset, la, lca, lsa = (
        chain.prismatic, chain.const, chain.offset, chain.a, chain.cos_alpha, chain.sin_alpha)
    axes = []
    for i in range(len(prismatic)):
        axes.append((x3, y3, z3, px, py, pz))
        if prismatic[i]:
            th = const[i]
            d = q[i] + offset[i]
        else:
            th = q[i] + offset[i]
            d = const[i]
        ct = _cos(th)
        st = _sin(th)
        ca = lca[i]
        sa = lsa[i]
        a = la[i]
        ux = ct * x1 + st * x2
        uy = ct * y1 + st * y2
        uz = ct * z1 + st * z2
        vx = ct * x2 - st * x1
        vy = ct * y2 - st * y1
        vz = ct * z2 - st * z1
        px += a * ux + d * x3
        py += a * uy + d * y3
        pz += a * uz + d * z3
        x1, y1, z1 = ux, uy, uz
        x2, x3 = ca * vx + sa * x3, ca * x3 - sa * vx
        y2, y3 = ca * vy + sa * y3, ca * y3 - sa * vy
        z2, z3 = ca * vz + sa * z3, ca * z3 - sa * vz
    cols = []
    for i, (zx, zy, zz, ox, oy, oz) in enumerate(axes):
        if prismatic[i]:
            cols.append((zx, zy, zz, 0.0, 0.0, 0.0))
        else:
            dx = px - ox
            dy = py - oy
            dz = pz - oz
            cols.append((zy * dz - zz * dy, zz * dx - zx * dz, zx * dy - zy * dx, zx, zy, zz))
    return (x1, x2, x3, px, y1, y2, y3, py, z1, z2, z3, pz), cols


def _flat_to_matrix(f: Sequence[float]) -> np.ndarray:
    return np.array([f[0:4], f[4:8], f[8:12], (0.0, 0.0, 0.0, 1.0)])


def forward_kinematics(robot: RobotModel, q: Sequence[float]) -> np.ndarray:
    """Vorwaertstransformation ^0T_n(q) = A_1(q_1) ... A_n(q_n) (Lecture 3.2).

    Args:
        robot: Robot model.
        q: Joint configuration, length n [rad or m].

    Returns:
        Pose of the last frame in base coordinates, shape (4, 4) [m].

    Raises:
        InvalidInput: Wrong length or non-finite q.
    """
    return _flat_to_matrix(fk_flat(robot.chain, _as_q(robot, q)))


def forward_kinematics_batch(robot: RobotModel, qs: np.ndarray) -> np.ndarray:
    """^0T_n for many configurations at once (vectorised Lecture 3.2 product).

    Args:
        robot: Robot model.
        qs: Configurations, shape (m, n) [rad or m].

    Returns:
        Poses, shape (m, 4, 4).

    Raises:
        InvalidInput: Wrong shape or non-finite entries.
    """
    qs = np.asarray(qs, dtype=float)
    if qs.ndim != 2 or qs.shape[1] != robot.dof:
        raise InvalidInput(f'qs: expected shape (m, {robot.dof}), got {qs.shape}')
    if not np.all(np.isfinite(qs)):
        raise InvalidInput('qs: contains non-finite joint values')
    ch = robot.chain
    m = qs.shape[0]
    one, zero = np.ones(m), np.zeros(m)
    x1, y1, z1 = one.copy(), zero.copy(), zero.copy()
    x2, y2, z2 = zero.copy(), one.copy(), zero.copy()
    x3, y3, z3 = zero.copy(), zero.copy(), one.copy()
    px, py, pz = zero.copy(), zero.copy(), zero.copy()
    for i in range(robot.dof):
        if ch.prismatic[i]:
            th = np.full(m, ch.const[i])
            d = qs[:, i] + ch.offset[i]
        else:
            th = qs[:, i] + ch.offset[i]
            d = np.full(m, ch.const[i])
        ct, st = np.cos(th), np.sin(th)
        ca, sa, a = ch.cos_alpha[i], ch.sin_alpha[i], ch.a[i]
        ux, uy, uz = ct * x1 + st * x2, ct * y1 + st * y2, ct * z1 + st * z2
        vx, vy, vz = ct * x2 - st * x1, ct * y2 - st * y1, ct * z2 - st * z1
        px = px + a * ux + d * x3
        py = py + a * uy + d * y3
        pz = pz + a * uz + d * z3
        x1, y1, z1 = ux, uy, uz
        x2, x3 = ca * vx + sa * x3, ca * x3 - sa * vx
        y2, y3 = ca * vy + sa * y3, ca * y3 - sa * vy
        z2, z3 = ca * vz + sa * z3, ca * z3 - sa * vz
    out = np.zeros((m, 4, 4))
    out[:, 0, 0], out[:, 0, 1], out[:, 0, 2], out[:, 0, 3] = x1, x2, x3, px
    out[:, 1, 0], out[:, 1, 1], out[:, 1, 2], out[:, 1, 3] = y1, y2, y3, py
    out[:, 2, 0], out[:, 2, 1], out[:, 2, 2], out[:, 2, 3] = z1, z2, z3, pz
    out[:, 3, 3] = 1.0
    return out


def pose_vector(robot: RobotModel, q: Sequence[float]) -> np.ndarray:
    """p = f(q): position and roll/pitch/yaw of the last frame (Lecture 3.2).

    Args:
        robot: Robot model.
        q: Joint configuration, length n [rad or m].

    Returns:
        (p_1, p_2, p_3 [m], p_4 = roll, p_5 = pitch, p_6 = yaw [rad]), shape (6,).
    """
    f = fk_flat(robot.chain, _as_q(robot, q))
    roll, pitch, yaw = _rpy_from_elements(f[0], f[4], f[8], f[9], f[10], f[1], f[5])
    return np.array([f[3], f[7], f[11], roll, pitch, yaw])


def geometric_jacobian(robot: RobotModel, q: Sequence[float]) -> np.ndarray:
    """Geometric Jacobian of the last frame in base coordinates.

    ``(v, omega) = J_g(q) q'`` where v is the velocity of the origin of frame n
    and omega the angular velocity; column i is ``(z_{i-1} x (p_n - o_{i-1}),
    z_{i-1})`` (revolute) or ``(z_{i-1}, 0)`` (prismatic), z and o taken
    from ^0T_{i-1} (Lecture 3.2 frames).

    Args:
        robot: Robot model.
        q: Joint configuration, length n [rad or m].

    Returns:
        Jacobian, shape (6, n): rows (v [m/s], omega [rad/s]) per unit q'.
    """
    _, cols = fk_jacobian_flat(robot.chain, _as_q(robot, q))
    return np.array(cols).T


def analytic_jacobian(robot: RobotModel, q: Sequence[float]) -> np.ndarray:
    """J(q) = df/dq for p = f(q) with RPY angles (Lecture 3.4, p' = J(q) q').

    ``J = blockdiag(E_3, E_rpy^-1) J_g`` where E_rpy maps RPY rates to the
    angular velocity (see :func:`~rki_manipulator.core.transforms.rpy_rate_matrix`).

    Args:
        robot: Robot model.
        q: Joint configuration, length n [rad or m].

    Returns:
        Jacobian, shape (6, n): rows (p_1'..p_3' [m/s], roll', pitch', yaw' [rad/s]).

    Raises:
        SingularConfiguration: At pitch = +/-90 deg, where the RPY rates are undefined.
    """
    flat, cols = fk_jacobian_flat(robot.chain, _as_q(robot, q))
    jg = np.array(cols).T
    roll, pitch, yaw = _rpy_from_elements(flat[0], flat[4], flat[8], flat[9], flat[10], flat[1], flat[5])
    ja = jg.copy()
    ja[3:] = rpy_rate_matrix_inverse(roll, pitch, yaw) @ jg[3:]
    return ja
