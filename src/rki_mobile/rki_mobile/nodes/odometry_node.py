"""odometry_node: wheel odometry from the wheel joint states (lecture 2.2, "Odometrie").

From the wheel angles: Δd_l, Δd_r, Δd = (Δd_r + Δd_l)/2, ΔΘ = (Δd_r − Δd_l)/L,
and the lecture's arc approximation x_n = x_{n−1} + Δd cos(Θ_{n−1} + ΔΘ_n/2)
(or the exact arc); publishes nav_msgs/Odometry in odom -> base_link with the
pose covariance of the per-wheel error model var(Δd_i) = k_i |Δd_i|. The first
message initialises, a restarted source (stamps going back) re-initialises
without a jump of the pose, and a malformed message is refused with a
throttled warning naming the field, the estimate unchanged.
"""
from __future__ import annotations

import math

import numpy as np
from nav_msgs.msg import Odometry as OdometryMsg
from rclpy.node import Node
from rclpy.qos import qos_profile_sensor_data
from sensor_msgs.msg import JointState

from rki_mobile.conversions import pose_xy_yaw
from rki_mobile.core.errors import InvalidInput
from rki_mobile.core.odometry import INTEGRATIONS, Odometry, OdometryConfig
from rki_mobile.ros_params import Param, declare_all
from rki_mobile.spin import run_node

try:  # tf2_msgs is part of a ROS install but not of the PyPI wheels
    from geometry_msgs.msg import TransformStamped
    from tf2_msgs.msg import TFMessage
except ImportError:  # pragma: no cover - depends on the installation
    TFMessage = None

PARAMS = [
    Param("wheel_radius", 0.08, "Nominal wheel radius r [m]; a wrong value scales every distance.", 0.001, 10.0,
          read_only=True),
    Param("track_width", 0.40, "Nominal track width L [m]; a wrong value scales every heading change.", 0.01, 10.0,
          read_only=True),
    Param("integration", "arc_approx", "arc_approx (the lecture's formula) or exact_arc.", read_only=True),
    Param("k_left", 1e-4, "Left wheel variance per metre rolled [m]: var(Δd_l) = k_left |Δd_l|.", 0.0, 1.0,
          read_only=True),
    Param("k_right", 1e-4, "Right wheel variance per metre rolled [m].", 0.0, 1.0, read_only=True),
    Param("angle_period", 0.0, "Period modulo which the encoders report angles [rad]; 0 = unbounded.", 0.0, 1e6,
          read_only=True),
    Param("max_gap", 0.25, "A step longer than this is flagged as a gap [s] (still integrated).", 1e-3, 60.0,
          read_only=True),
    Param("reset_jump", 0.5, "Stamps going back by at least this mean the source restarted [s].", 1e-3, 1e6,
          read_only=True),
    Param("wheel_joints", ["wheel_left_joint", "wheel_right_joint"], "Names of the left and right wheel joints.",
          read_only=True),
    Param("odom_frame", "odom", "Frame of the odometry pose.", read_only=True),
    Param("base_frame", "base_link", "Frame of the robot body (child frame).", read_only=True),
    Param("publish_tf", True, "Publish odom -> base_link on /tf where tf2_msgs is installed.", read_only=True),
]


def covariance_6x6(p3: np.ndarray) -> list[float]:
    """Embed a planar (x, y, θ) covariance in the 6x6 row-major layout of ROS (x y z roll pitch yaw)."""
    c = np.zeros((6, 6))
    idx = [0, 1, 5]
    c[np.ix_(idx, idx)] = p3
    c[2, 2] = c[3, 3] = c[4, 4] = 1e6  # not estimated: large variance (REP 105 convention)
    return c.ravel().tolist()


class OdometryNode(Node):
    """Integrates wheel joint states to nav_msgs/Odometry."""

    def __init__(self, **kwargs) -> None:
        super().__init__("odometry", **kwargs)
        p = self.params = declare_all(self, PARAMS)
        if p["integration"] not in INTEGRATIONS:
            raise ValueError(f"integration '{p['integration']}' is not one of {list(INTEGRATIONS)}")
        if len(p["wheel_joints"]) != 2:
            raise ValueError(f"wheel_joints must name the left and the right wheel, got {p['wheel_joints']}")
        self.odometry = Odometry(OdometryConfig(p["wheel_radius"], p["track_width"], p["integration"], p["k_left"],
                                                p["k_right"], p["angle_period"], p["max_gap"], p["reset_jump"]))
        self.pub = self.create_publisher(OdometryMsg, "odom", 10)
        self.create_subscription(JointState, "joint_states", self._on_joint_states, qos_profile_sensor_data)
        self.rejected = 0
        self.tf_pub = None
        if p["publish_tf"] and TFMessage is not None:
            self.tf_pub = self.create_publisher(TFMessage, "/tf", 10)
        elif p["publish_tf"]:
            self.get_logger().info("tf2_msgs is not installed: odom -> base_link is published on 'odom' only")

    def _wheel_angles(self, msg: JointState) -> tuple[float, float]:
        left, right = self.params["wheel_joints"]
        if msg.name:
            names = list(msg.name)
            if left not in names or right not in names:
                raise InvalidInput(f"joint_states.name {names} lacks the wheel joints {left!r}, {right!r}")
            i, j = names.index(left), names.index(right)
        else:
            i, j = 0, 1
        if len(msg.position) <= max(i, j):
            raise InvalidInput(f"joint_states.position has {len(msg.position)} values, the wheels need index {max(i, j)}")
        return msg.position[i], msg.position[j]

    def _on_joint_states(self, msg: JointState) -> None:
        stamp = msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9
        try:
            left, right = self._wheel_angles(msg)
            step = self.odometry.update(stamp, left, right)
        except InvalidInput as exc:
            self.rejected += 1
            self.get_logger().warning(f"joint_states refused ({self.rejected} so far): {exc}",
                                      throttle_duration_sec=2.0)
            return
        if step.status == "reset":
            self.get_logger().warning("wheel source restarted (stamps went back): re-initialised, pose kept")
        elif step.status == "gap":
            self.get_logger().warning(f"gap of {step.dt:.3f} s in joint_states; increments integrated",
                                      throttle_duration_sec=5.0)
        out = OdometryMsg()
        out.header.stamp = msg.header.stamp
        out.header.frame_id = self.params["odom_frame"]
        out.child_frame_id = self.params["base_frame"]
        out.pose.pose = pose_xy_yaw(step.pose.x, step.pose.y, step.pose.theta)
        out.pose.covariance = covariance_6x6(self.odometry.covariance)
        out.twist.twist.linear.x, out.twist.twist.angular.z = float(step.v), float(step.omega)
        if step.dt > 0.0:
            tw = np.zeros((6, 6))
            tw[0, 0] = step.cov_u[0, 0] / step.dt ** 2
            tw[5, 5] = step.cov_u[1, 1] / step.dt ** 2
            tw[0, 5] = tw[5, 0] = step.cov_u[0, 1] / step.dt ** 2
            tw[1, 1] = 1e-6  # no sideways motion of a differential drive
            tw[2, 2] = tw[3, 3] = tw[4, 4] = 1e6
            out.twist.covariance = tw.ravel().tolist()
        self.pub.publish(out)
        if self.tf_pub is not None:
            tf = TransformStamped()
            tf.header = out.header
            tf.child_frame_id = out.child_frame_id
            tf.transform.translation.x, tf.transform.translation.y = step.pose.x, step.pose.y
            tf.transform.rotation = out.pose.pose.orientation
            self.tf_pub.publish(TFMessage(transforms=[tf]))


NODE_CLASS = OdometryNode


def main(args: list[str] | None = None) -> int:
    """Entry point of ``odometry_node``."""
    return run_node(OdometryNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
