"""Homogeneous transformations and roll/pitch/yaw angles (Lecture 3.2).

Conventions, as in the lecture:

* ``T = [[R, t], [0, 1]]`` maps coordinates of the new frame into the old one.
* Basic rotations ``T_rot(x, phi)``, ``T_rot(y, theta)``, ``T_rot(z, varphi)``.
* Roll, pitch, yaw ("Rollen, Nicken, Gieren") are the angles of
  ``T_rot = T_rot(z, varphi) * T_rot(y, theta) * T_rot(x, phi)``:
  roll ``phi`` about x, pitch ``theta`` about y, yaw ``varphi`` about z.
  They are returned in the order (roll, pitch, yaw) = (p_4, p_5, p_6).
"""

from __future__ import annotations

import math
from typing import Sequence

import numpy as np

from rki_manipulator.core.errors import InvalidInput, SingularConfiguration

__all__ = [
    'trans',
    'rot_x',
    'rot_y',
    'rot_z',
    'dh_transform',
    'rpy_to_matrix',
    'matrix_to_rpy',
    'rpy_rate_matrix',
    'rpy_rate_matrix_inverse',
    'inverse_transform',
    'rotation_error',
    'check_transform',
    'as_vector',
]

GIMBAL_EPS = 1e-12
"""|cos(pitch)| below which roll and yaw are not separable [-]."""


def trans(t1: float, t2: float, t3: float) -> np.ndarray:
    """Translation T_trans(t1, t2, t3) (Lecture 3.2, Translationen).

    Args:
        t1: Translation along x [m].
        t2: Translation along y [m].
        t3: Translation along z [m].

    Returns:
        Homogeneous matrix, shape (4, 4).
    """
    t = np.eye(4)
    t[:3, 3] = (t1, t2, t3)
    return t


def rot_x(phi: float) -> np.ndarray:
    """Basic rotation T_rot(x, phi) (Lecture 3.2, Basisrotationen).

    Args:
        phi: Angle about x [rad].

    Returns:
        Homogeneous matrix, shape (4, 4).
    """
    c, s = math.cos(phi), math.sin(phi)
    return np.array([[1.0, 0.0, 0.0, 0.0], [0.0, c, -s, 0.0], [0.0, s, c, 0.0], [0.0, 0.0, 0.0, 1.0]])


def rot_y(theta: float) -> np.ndarray:
    """Basic rotation T_rot(y, theta) (Lecture 3.2, Basisrotationen).

    Args:
        theta: Angle about y [rad].

    Returns:
        Homogeneous matrix, shape (4, 4).
    """
    c, s = math.cos(theta), math.sin(theta)
    return np.array([[c, 0.0, s, 0.0], [0.0, 1.0, 0.0, 0.0], [-s, 0.0, c, 0.0], [0.0, 0.0, 0.0, 1.0]])


def rot_z(varphi: float) -> np.ndarray:
    """Basic rotation T_rot(z, varphi) (Lecture 3.2, Basisrotationen).

    Args:
        varphi: Angle about z [rad].

    Returns:
        Homogeneous matrix, shape (4, 4).
    """
    c, s = math.cos(varphi), math.sin(varphi)
    return np.array([[c, -s, 0.0, 0.0], [s, c, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0], [0.0, 0.0, 0.0, 1.0]])


def dh_transform(phi: float, d: float, a: float, alpha: float) -> np.ndarray:
    """A_n of one link (Lecture 3.2, Denavit-Hartenberg-Transformation).

    ``A_n = T_rot(z, phi_n) T_trans(0, 0, d_n) T_trans(a_n, 0, 0) T_rot(x, alpha_n)``
    written out as the lecture's closed form::

        [[cos phi, -sin phi cos alpha,  sin phi sin alpha, a cos phi],
         [sin phi,  cos phi cos alpha, -cos phi sin alpha, a sin phi],
         [0,        sin alpha,          cos alpha,         d        ],
         [0,        0,                  0,                 1        ]]

    Args:
        phi: Rotation about z_{n-1} [rad].
        d: Translation along z_{n-1} [m].
        a: Translation along x_n [m].
        alpha: Twist about x_n [rad].

    Returns:
        Homogeneous matrix ^{n-1}T_n, shape (4, 4).
    """
    cp, sp = math.cos(phi), math.sin(phi)
    ca, sa = math.cos(alpha), math.sin(alpha)
    return np.array(
        [
            [cp, -sp * ca, sp * sa, a * cp],
            [sp, cp * ca, -cp * sa, a * sp],
            [0.0, sa, ca, d],
            [0.0, 0.0, 0.0, 1.0],
        ]
    )


def rpy_to_matrix(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """Rotation from roll/pitch/yaw (Lecture 3.2, Rollen, Nicken, Gieren).

    ``R = R_z(yaw) R_y(pitch) R_x(roll)``.

    Args:
        roll: phi, about x [rad].
        pitch: theta, about y [rad].
        yaw: varphi, about z [rad].

    Returns:
        Rotation matrix, shape (3, 3).
    """
    cf, sf = math.cos(roll), math.sin(roll)
    ct, st = math.cos(pitch), math.sin(pitch)
    cv, sv = math.cos(yaw), math.sin(yaw)
    return np.array(
        [
            [cv * ct, cv * st * sf - sv * cf, cv * st * cf + sv * sf],
            [sv * ct, sv * st * sf + cv * cf, sv * st * cf - cv * sf],
            [-st, ct * sf, ct * cf],
        ]
    )


def matrix_to_rpy(rotation: np.ndarray) -> tuple[float, float, float]:
    """Roll/pitch/yaw of a rotation matrix (inverse of :func:`rpy_to_matrix`).

    From the lecture's product: ``r31 = -sin theta``, ``r21/r11 = tan varphi``,
    ``r32/r33 = tan phi``. Pitch is returned in [-pi/2, pi/2]. At
    ``cos theta = 0`` (gimbal lock) only roll -/+ yaw is defined; yaw is then
    set to 0.

    Args:
        rotation: Rotation matrix, shape (3, 3) (or a (4, 4) transform).

    Returns:
        (roll, pitch, yaw) [rad].
    """
    r = rotation
    r11, r21, r31 = float(r[0][0]), float(r[1][0]), float(r[2][0])
    return _rpy_from_elements(r11, r21, r31, float(r[2][1]), float(r[2][2]), float(r[0][1]), float(r[1][1]))


def _rpy_from_elements(
    r11: float, r21: float, r31: float, r32: float, r33: float, r12: float, r22: float
) -> tuple[float, float, float]:
    """Scalar core of :func:`matrix_to_rpy`."""
    cpitch = math.hypot(r11, r21)
    pitch = math.atan2(-r31, cpitch)
    if cpitch > GIMBAL_EPS:
        return math.atan2(r32, r33), pitch, math.atan2(r21, r11)
    # Gimbal lock: r12 = sin(roll - yaw) (pitch=+90 deg) or -sin(roll + yaw) (pitch=-90 deg).
    return math.atan2(-r31 * r12, r22), pitch, 0.0


def rpy_rate_matrix(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """E(rpy) with omega = E * d/dt(roll, pitch, yaw).

    The angular velocity of ``R_z(yaw) R_y(pitch) R_x(roll)`` is
    ``yaw' e_z + pitch' R_z e_y + roll' R_z R_y e_x``.

    Args:
        roll: [rad].
        pitch: [rad].
        yaw: [rad].

    Returns:
        Matrix, shape (3, 3) (columns for roll', pitch', yaw').
    """
    del roll
    ct, st = math.cos(pitch), math.sin(pitch)
    cv, sv = math.cos(yaw), math.sin(yaw)
    return np.array([[cv * ct, -sv, 0.0], [sv * ct, cv, 0.0], [-st, 0.0, 1.0]])


def rpy_rate_matrix_inverse(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """E(rpy)^-1 with d/dt(roll, pitch, yaw) = E^-1 omega.

    Args:
        roll: [rad].
        pitch: [rad].
        yaw: [rad].

    Returns:
        Matrix, shape (3, 3).

    Raises:
        SingularConfiguration: At cos(pitch) = 0, where E is singular.
    """
    del roll
    ct, st = math.cos(pitch), math.sin(pitch)
    if abs(ct) < GIMBAL_EPS:
        raise SingularConfiguration(
            f'roll/pitch/yaw rates undefined at pitch = {pitch:.6g} rad (cos(pitch) = 0, gimbal lock)', ('rpy',)
        )
    cv, sv = math.cos(yaw), math.sin(yaw)
    return np.array([[cv / ct, sv / ct, 0.0], [-sv, cv, 0.0], [cv * st / ct, sv * st / ct, 1.0]])


def inverse_transform(t: np.ndarray) -> np.ndarray:
    """Inverse of a homogeneous transform, [[R^T, -R^T t], [0, 1]].

    Args:
        t: Homogeneous matrix, shape (4, 4).

    Returns:
        Inverse, shape (4, 4).
    """
    out = np.eye(4)
    rt = t[:3, :3].T
    out[:3, :3] = rt
    out[:3, 3] = -rt @ t[:3, 3]
    return out


def rotation_error(r_actual: np.ndarray, r_target: np.ndarray) -> float:
    """Angle of the rotation R_actual^T R_target [rad] (0 .. pi).

    Args:
        r_actual: Rotation, shape (3, 3) (or transform (4, 4)).
        r_target: Rotation, shape (3, 3) (or transform (4, 4)).

    Returns:
        Geodesic distance [rad].
    """
    ra = np.asarray(r_actual)[:3, :3]
    rb = np.asarray(r_target)[:3, :3]
    m = ra.T @ rb
    c = 0.5 * (m[0, 0] + m[1, 1] + m[2, 2] - 1.0)
    s = 0.5 * math.sqrt((m[2, 1] - m[1, 2]) ** 2 + (m[0, 2] - m[2, 0]) ** 2 + (m[1, 0] - m[0, 1]) ** 2)
    return math.atan2(s, c)


ORTHONORMAL_TOL = 1e-6
"""Allowed max |R^T R - I| entry for a target rotation [-]."""


def check_transform(t: object, what: str = 'target') -> list[float]:
    """Validate a homogeneous transform and return its 12 upper entries.

    Args:
        t: Candidate transform, shape (4, 4).
        what: Name used in the error message.

    Returns:
        Row-major ``[r11, r12, r13, px, r21, ..., pz]`` as Python floats.

    Raises:
        InvalidInput: Wrong shape, non-finite entries, a bottom row other than
            (0, 0, 0, 1), or a rotation that is not orthonormal with det +1.
    """
    try:
        arr = np.asarray(t, dtype=float)
    except (TypeError, ValueError) as exc:
        raise InvalidInput(f'{what}: expected a 4x4 homogeneous matrix of numbers ({exc})') from exc
    if arr.shape != (4, 4):
        raise InvalidInput(f'{what}: expected shape (4, 4), got {arr.shape}')
    rows = arr.tolist()
    flat = rows[0] + rows[1] + rows[2]
    for x in flat + rows[3]:
        if not math.isfinite(x):
            raise InvalidInput(f'{what}: contains a non-finite entry ({x}); all 16 entries must be finite')
    if max(abs(rows[3][0]), abs(rows[3][1]), abs(rows[3][2]), abs(rows[3][3] - 1.0)) > ORTHONORMAL_TOL:
        raise InvalidInput(f'{what}: bottom row is {rows[3]}, must be [0, 0, 0, 1]')
    c = ((flat[0], flat[4], flat[8]), (flat[1], flat[5], flat[9]), (flat[2], flat[6], flat[10]))
    worst = 0.0
    for i in range(3):
        for j in range(i, 3):
            dot = c[i][0] * c[j][0] + c[i][1] * c[j][1] + c[i][2] * c[j][2]
            worst = max(worst, abs(dot - (1.0 if i == j else 0.0)))
    if worst > ORTHONORMAL_TOL:
        raise InvalidInput(
            f'{what}: rotation part is not orthonormal (max |R^T R - I| = {worst:.3g} > {ORTHONORMAL_TOL:g}); '
            'pass a proper rotation matrix'
        )
    det = (
        c[0][0] * (c[1][1] * c[2][2] - c[1][2] * c[2][1])
        - c[1][0] * (c[0][1] * c[2][2] - c[0][2] * c[2][1])
        + c[2][0] * (c[0][1] * c[1][2] - c[0][2] * c[1][1])
    )
    if det < 0.0:
        raise InvalidInput(f'{what}: rotation part has det {det:.3g} (a reflection); det must be +1')
    return flat


def as_vector(values: Sequence[float], length: int, what: str) -> list[float]:
    """Validate a finite vector of the given length.

    Args:
        values: Candidate vector.
        length: Required length.
        what: Name used in the error message.

    Returns:
        The entries as Python floats.

    Raises:
        InvalidInput: Wrong length or non-finite entries.
    """
    try:
        arr = np.asarray(values, dtype=float).reshape(-1)
    except (TypeError, ValueError) as exc:
        raise InvalidInput(f'{what}: expected {length} numbers ({exc})') from exc
    if arr.shape != (length,):
        raise InvalidInput(f'{what}: expected {length} values, got {arr.size}')
    out = arr.tolist()
    for i, x in enumerate(out):
        if not math.isfinite(x):
            raise InvalidInput(f'{what}: entry {i} is {x}; all entries must be finite')
    return out
