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


def trajectory_to_msg(traj, joint_names: list[str], frame_id: str):
    """Return trajectory_msgs/JointTrajectory of a core JointTrajectory (header.stamp 0: start on receipt)."""
    from builtin_interfaces.msg import Duration
    from trajectory_msgs.msg import JointTrajectory as JointTrajectoryMsg, JointTrajectoryPoint

    msg = JointTrajectoryMsg()
    msg.header.frame_id = frame_id
    msg.joint_names = list(joint_names)
    points = []
    for k in range(traj.t.shape[0]):
        ns = int(round(float(traj.t[k]) * 1e9))
        points.append(JointTrajectoryPoint(positions=traj.q[k].tolist(), velocities=traj.qd[k].tolist(),
                                           accelerations=traj.qdd[k].tolist(),
                                           time_from_start=Duration(sec=ns // 1_000_000_000,
                                                                    nanosec=ns % 1_000_000_000)))
    msg.points = points
    return msg


def trajectory_from_msg(msg, robot):
    """Return the core JointTrajectory of a trajectory_msgs/JointTrajectory.

    The points must be equally spaced in time, start at 0 and carry positions,
    velocities and accelerations for the robot's joints in its order.

    Raises:
        InvalidInput: Wrong joints, missing fields, uneven spacing, or values the
            trajectory's own validation refuses (limits, jumps, NaN).
    """
    from rki_manipulator.core.trajectory import JointTrajectory

    names = [j.name for j in robot.joints]
    if list(msg.joint_names) != names:
        raise InvalidInput(f"trajectory joints {list(msg.joint_names)} are not the robot's {names}")
    if len(msg.points) < 2:
        raise InvalidInput(f"trajectory has {len(msg.points)} points; at least 2 are needed")
    n = len(names)
    t = np.array([p.time_from_start.sec + p.time_from_start.nanosec * 1e-9 for p in msg.points])
    for k, p in enumerate(msg.points):
        if len(p.positions) != n or len(p.velocities) != n or len(p.accelerations) != n:
            raise InvalidInput(f"trajectory point {k}: positions, velocities and accelerations need {n} values each")
    dt = float(t[1] - t[0])
    if abs(t[0]) > 1e-9 or dt <= 0.0 or np.max(np.abs(np.diff(t) - dt)) > 1e-6:
        raise InvalidInput("trajectory points must start at 0 and be equally spaced in time")
    q = np.array([p.positions for p in msg.points], dtype=float)
    qd = np.array([p.velocities for p in msg.points], dtype=float)
    qdd = np.array([p.accelerations for p in msg.points], dtype=float)
    traj = JointTrajectory(dt, t, q, qd, qdd)
    traj.validate(robot)
    return traj
