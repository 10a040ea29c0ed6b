"""Conversions between rki_manipulator's core types and ROS messages.

The only module of rki_manipulator that knows both the core and the message
packages; the core never imports messages.
"""
from __future__ import annotations

import math

import numpy as np
from geometry_msgs.msg import Pose

from rki_manipulator.core.errors import InvalidInput

QUATERNION_NORM_TOL = 1e-3


def pose_to_matrix(pose: Pose) -> np.ndarray:
    """Return the homogeneous transform (4, 4) of a geometry_msgs/Pose.

    A quaternion whose norm differs from 1 by at most QUATERNION_NORM_TOL is
    normalised; a larger deviation means the rotation is not a rotation.

    Raises:
        InvalidInput: A non-finite value or a quaternion far from unit norm.
    """
    p, q = pose.position, pose.orientation
    values = (p.x, p.y, p.z, q.x, q.y, q.z, q.w)
    if not all(math.isfinite(v) for v in values):
        raise InvalidInput(f"pose contains a non-finite value: position ({p.x}, {p.y}, {p.z}), "
                           f"orientation ({q.x}, {q.y}, {q.z}, {q.w})")
    norm = math.sqrt(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w)
    if abs(norm - 1.0) > QUATERNION_NORM_TOL:
        raise InvalidInput(f"orientation quaternion has norm {norm:.6g}; a rotation needs a unit quaternion "
                           f"(|norm - 1| <= {QUATERNION_NORM_TOL})")
    x, y, z, w = q.x / norm, q.y / norm, q.z / norm, q.w / norm
    t = np.eye(4)
    t[:3, :3] = [[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                 [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                 [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]]
    t[:3, 3] = [p.x, p.y, p.z]
    return t


def matrix_to_pose(t: np.ndarray) -> Pose:
    """Return the geometry_msgs/Pose of a homogeneous transform (4, 4)."""
    r = np.asarray(t, dtype=float)[:3, :3]
    tr = r[0, 0] + r[1, 1] + r[2, 2]
    if tr > 0.0:
        s = 2.0 * math.sqrt(tr + 1.0)
        w, x, y, z = 0.25 * s, (r[2, 1] - r[1, 2]) / s, (r[0, 2] - r[2, 0]) / s, (r[1, 0] - r[0, 1]) / s
    elif r[0, 0] > r[1, 1] and r[0, 0] > r[2, 2]:
        s = 2.0 * math.sqrt(1.0 + r[0, 0] - r[1, 1] - r[2, 2])
        w, x, y, z = (r[2, 1] - r[1, 2]) / s, 0.25 * s, (r[0, 1] + r[1, 0]) / s, (r[0, 2] + r[2, 0]) / s
    elif r[1, 1] > r[2, 2]:
        s = 2.0 * math.sqrt(1.0 + r[1, 1] - r[0, 0] - r[2, 2])
        w, x, y, z = (r[0, 2] - r[2, 0]) / s, (r[0, 1] + r[1, 0]) / s, 0.25 * s, (r[1, 2] + r[2, 1]) / s
    else:
        s = 2.0 * math.sqrt(1.0 + r[2, 2] - r[0, 0] - r[1, 1])
        w, x, y, z = (r[1, 0] - r[0, 1]) / s, (r[0, 2] + r[2, 0]) / s, (r[1, 2] + r[2, 1]) / s, 0.25 * s
    pose = Pose()
    pose.position.x, pose.position.y, pose.position.z = (float(v) for v in np.asarray(t)[:3, 3])
    pose.orientation.x, pose.orientation.y, pose.orientation.z, pose.orientation.w = (float(v) for v in (x, y, z, w))
    return pose
