"""fusion_node: EKF fusing odometry, gyro and landmark fixes (lecture 2.1, 2.2 "Sensorfusion").

State [x, y, θ, b_g, ω] in the map frame: predicted with the odometry
increments (Δd, ΔΘ) taken from consecutive ``odom`` messages and the
per-wheel error model, corrected with the gyro's yaw rate (its bias b_g
estimated) and with range/bearing fixes to landmarks of known position.
Mahalanobis gating rejects outliers; late and out-of-order messages are
re-filtered in stamp order (``rki_mobile.core.ekf``); a silent input is
reported on /diagnostics and the filter goes on with the others. After an
elevator ride (``floor`` changes) the filter continues on the new floor's
landmark map with the same pose.
"""
from __future__ import annotations

import math

import numpy as np
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import PoseWithCovarianceStamped
from nav_msgs.msg import Odometry as OdometryMsg
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy, qos_profile_sensor_data
from rki_msgs.msg import LandmarkArray
from sensor_msgs.msg import Imu
from std_msgs.msg import Int32

from rki_mobile.conversions import yaw_of
from rki_mobile.core.ekf import EkfConfig, LocalizationEkf
from rki_mobile.core.errors import InvalidInput, RkiError
from rki_mobile.core.geometry2d import Pose2D
from rki_mobile.core.landmarks import load_landmark_map
from rki_mobile.core.odometry import increments_from_poses
from rki_mobile.nodes.odometry_node import covariance_6x6
from rki_mobile.ros_params import Param, declare_all
from rki_mobile.spin import run_node

PARAMS = [
    Param("landmark_file", "", "YAML with a 'landmarks' list of {id, floor, x, y} [m] (a world file qualifies); "
          "empty: no landmark updates (warned).", read_only=True),
    Param("initial_pose", [0.0, 0.0, 0.0], "Initial pose [x, y, yaw] in the map frame [m, m, rad].", read_only=True),
    Param("initial_sigma", [0.1, 0.1, 0.05], "Standard deviations of the initial pose [m, m, rad].", read_only=True),
    Param("initial_floor", 0, "Floor at start (replaced by the 'floor' topic when it arrives).", -100, 1000,
          read_only=True),
    Param("track_width", 0.40, "Track width L used to recover the wheel increments from odom [m].", 0.01, 10.0,
          read_only=True),
    Param("k_left", 1e-4, "Left wheel variance per metre rolled [m] (as odometry_node).", 0.0, 1.0, read_only=True),
    Param("k_right", 1e-4, "Right wheel variance per metre rolled [m].", 0.0, 1.0, read_only=True),
    Param("gyro_noise_std", 0.002, "White noise of one gyro reading [rad/s].", 1e-6, 10.0, read_only=True),
    Param("gyro_timing_std", 0.029, "Gyro sample vs. odometry-interval mean rate [rad/s]; about a_max dt/(2 sqrt 3) "
          "(5 rad/s^2 at 50 Hz).", 0.0, 10.0, read_only=True),
    Param("gyro_bias_std", 0.001, "Standard deviation of the initial gyro bias [rad/s].", 1e-9, 1.0, read_only=True),
    Param("gyro_bias_walk", 1e-4, "Random-walk intensity of the gyro bias [rad/s/sqrt(s)].", 0.0, 1.0,
          read_only=True),
    Param("landmark_range_std", 0.02, "Range noise of a landmark fix [m] (used if the message gives none).",
          1e-6, 10.0, read_only=True),
    Param("landmark_bearing_std", math.radians(1.0), "Bearing noise of a landmark fix [rad] (if the message gives "
          "none).", 1e-6, 3.0, read_only=True),
    Param("gate_probability", 0.999, "Chi-square gate: updates with a NIS beyond this quantile are rejected.",
          1e-3, 1.0, read_only=True),
    Param("history_s", 0.5, "Inputs kept for re-filtering late ones [s].", 0.0, 10.0, read_only=True),
    Param("odometry_timeout", 0.5, "Odometry older than this is reported silent [s].", 1e-3, 60.0, read_only=True),
    Param("gyro_timeout", 0.5, "Gyro older than this is reported silent [s].", 1e-3, 60.0, read_only=True),
    Param("landmarks_timeout", 2.0, "Landmark samples older than this are reported silent [s].", 1e-3, 600.0,
          read_only=True),
    Param("map_frame", "map", "Frame of the fused pose.", read_only=True),
    Param("base_frame", "base_link", "Child frame of the fused odometry.", read_only=True),
]
#: (row, column) of the planar (x, y, θ) covariance -> index in the 6x6 row-major ROS layout.
_COV_INDEX = [((i, j), 6 * a + b) for i, a in enumerate((0, 1, 5)) for j, b in enumerate((0, 1, 5))]
LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)


def stamp_s(msg) -> float:
    return msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9


class FusionNode(Node):
    """Publishes the fused pose with covariance."""

    def __init__(self, **kwargs) -> None:
        super().__init__("fusion", **kwargs)
        p = self.params = declare_all(self, PARAMS)
        if len(p["initial_pose"]) != 3 or len(p["initial_sigma"]) != 3:
            raise ValueError("initial_pose and initial_sigma need three values each (x, y, yaw)")
        landmarks = {}
        if p["landmark_file"]:
            landmarks = load_landmark_map(p["landmark_file"])
        config = EkfConfig(gyro_noise_std=p["gyro_noise_std"], gyro_timing_std=p["gyro_timing_std"],
                           gyro_bias_walk=p["gyro_bias_walk"], landmark_range_std=p["landmark_range_std"],
                           landmark_bearing_std=p["landmark_bearing_std"], gate_probability=p["gate_probability"],
                           history_s=p["history_s"], odometry_timeout=p["odometry_timeout"],
                           gyro_timeout=p["gyro_timeout"], landmarks_timeout=p["landmarks_timeout"])
        sig = np.asarray(p["initial_sigma"], dtype=float)
        self.ekf = LocalizationEkf(config, landmarks, Pose2D(*(float(v) for v in p["initial_pose"])),
                                   np.diag(sig * sig), 0.0, int(p["initial_floor"]), 0.0, p["gyro_bias_std"])
        self._prev_odom: tuple[float, float, float, float] | None = None  # stamp, x, y, yaw
        self.now = 0.0
        self.rejected = 0
        self._pose_msg = PoseWithCovarianceStamped()
        self._pose_msg.header.frame_id = p["map_frame"]
        self._odom_msg = OdometryMsg()
        self._odom_msg.header.frame_id, self._odom_msg.child_frame_id = p["map_frame"], p["base_frame"]
        self._cov = covariance_6x6(np.zeros((3, 3)))
        self.pose_pub = self.create_publisher(PoseWithCovarianceStamped, "pose", 10)
        self.odom_pub = self.create_publisher(OdometryMsg, "odometry/filtered", 10)
        self.diag_pub = self.create_publisher(DiagnosticArray, "/diagnostics", 10)
        self.create_subscription(OdometryMsg, "odom", self._on_odom, 50)
        self.create_subscription(Imu, "imu", self._on_imu, qos_profile_sensor_data)
        self.create_subscription(LandmarkArray, "landmarks", self._on_landmarks, qos_profile_sensor_data)
        self.create_subscription(Int32, "floor", self._on_floor, LATCHED)
        self.create_subscription(PoseWithCovarianceStamped, "initialpose", self._on_initial_pose, 1)
        self.create_timer(1.0, self._publish_diagnostics)
        if not landmarks:
            self.get_logger().warning("no landmark_file: fusing odometry and gyro only")
        else:
            counts = {f: len(v) for f, v in landmarks.items()}
            self.get_logger().info(f"landmark map: {counts} landmarks per floor")

    # ------------------------------------------------------------------ inputs
    def _saw(self, msg) -> None:
        """Advance "now" (the newest stamp of any input) that liveness is judged against."""
        t = stamp_s(msg)
        if math.isfinite(t):
            self.now = max(self.now, t)

    def _refuse(self, what: str, exc: Exception) -> None:
        self.rejected += 1
        self.get_logger().warning(f"{what} refused ({self.rejected} so far): {exc}", throttle_duration_sec=2.0)

    def _on_odom(self, msg: OdometryMsg) -> None:
        self._saw(msg)
        t = stamp_s(msg)
        x, y, yaw = msg.pose.pose.position.x, msg.pose.pose.position.y, yaw_of(msg.pose.pose)
        if not all(math.isfinite(v) for v in (t, x, y, yaw)):
            self._refuse("odom", InvalidInput(f"non-finite pose ({x}, {y}, {yaw}) or stamp"))
            return
        prev, self._prev_odom = self._prev_odom, (t, x, y, yaw)
        step = None if prev is None else increments_from_poses(prev, self._prev_odom, self.params["track_width"],
                                                                 self.params["k_left"], self.params["k_right"])
        if step is None:
            return  # first message, a restart or a gap: take it as the new reference
        dt, dd, dth, cov_u = step
        try:
            self.ekf.predict(t, dt, dd, dth, cov_u)
        except RkiError as exc:
            self._refuse("odom", exc)
            return
        self._publish(msg.header.stamp)

    def _on_imu(self, msg: Imu) -> None:
        self._saw(msg)
        try:
            self.ekf.update_gyro(stamp_s(msg), msg.angular_velocity.z)
        except RkiError as exc:
            self._refuse("imu", exc)

    def _on_landmarks(self, msg: LandmarkArray) -> None:
        self._saw(msg)
        if not msg.landmarks:
            return
        lm = msg.landmarks
        rs = math.sqrt(lm[0].range_variance) if lm[0].range_variance > 0 else None
        bs = math.sqrt(lm[0].bearing_variance) if lm[0].bearing_variance > 0 else None
        try:
            self.ekf.update_landmarks(stamp_s(msg), self.ekf.floor, [m.id for m in lm], [m.range for m in lm],
                                      [m.bearing for m in lm], rs, bs)
        except RkiError as exc:
            self._refuse("landmarks", exc)

    def _on_floor(self, msg: Int32) -> None:
        if msg.data != self.ekf.floor:
            self.ekf.reset(self.ekf.pose, self.ekf.pose_covariance, self.ekf.stamp, msg.data)
            self.get_logger().info(f"now on floor {msg.data}: continuing with its landmark map")

    def _on_initial_pose(self, msg: PoseWithCovarianceStamped) -> None:
        p = msg.pose.pose
        c = np.asarray(msg.pose.covariance, dtype=float).reshape(6, 6)[np.ix_([0, 1, 5], [0, 1, 5])]
        try:
            self.ekf.reset(Pose2D(p.position.x, p.position.y, yaw_of(p)), c, max(self.ekf.stamp, stamp_s(msg)))
        except RkiError as exc:
            self._refuse("initialpose", exc)
            return
        self.get_logger().info(f"re-initialised at ({p.position.x:.2f}, {p.position.y:.2f})")

    # ------------------------------------------------------------------ outputs
    def _publish(self, stamp) -> None:
        """Publish the fused pose (and its odometry, if anyone listens), reusing the message objects."""
        pose, cov = self.ekf.pose, self.ekf.pose_covariance
        out = self._pose_msg
        out.header.stamp = stamp
        p = out.pose.pose
        p.position.x, p.position.y = float(pose.x), float(pose.y)
        p.orientation.z, p.orientation.w = math.sin(pose.theta / 2.0), math.cos(pose.theta / 2.0)
        c = self._cov
        for (i, j), k in _COV_INDEX:
            c[k] = float(cov[i, j])
        out.pose.covariance = c
        self.pose_pub.publish(out)
        if self.odom_pub.get_subscription_count() > 0:
            odom = self._odom_msg
            odom.header.stamp = stamp
            odom.pose = out.pose
            odom.twist.twist.angular.z = float(self.ekf.state[4])
            self.odom_pub.publish(odom)

    def _publish_diagnostics(self) -> None:
        now = self.now
        if self.get_parameter("use_sim_time").value:  # the clock goes on even when every input stops
            now = max(now, self.get_clock().now().nanoseconds * 1e-9)
        status = self.ekf.input_status(now)
        silent = [n for n, s in status.items() if not s.live]
        d = DiagnosticStatus(name="fusion: inputs", hardware_id="rki_mobile",
                             level=DiagnosticStatus.OK if not silent else DiagnosticStatus.WARN,
                             message="all inputs live" if not silent else f"silent: {', '.join(silent)}")
        bias, bias_std = self.ekf.gyro_bias
        d.values = [KeyValue(key=f"{n}.age_s", value=f"{s.age:.3f}") for n, s in status.items()]
        d.values += [KeyValue(key=f"{n}.{k}", value=str(getattr(c, k))) for n, c in self.ekf.counters.items()
                     for k in ("accepted", "gated", "too_old")]
        d.values += [KeyValue(key="gyro_bias", value=f"{bias:.6f} +- {bias_std:.6f} rad/s"),
                     KeyValue(key="rejected_messages", value=str(self.rejected))]
        arr = DiagnosticArray(status=[d])
        arr.header.stamp = self.get_clock().now().to_msg()
        self.diag_pub.publish(arr)
        if silent:
            self.get_logger().warning(f"silent inputs: {', '.join(silent)}", throttle_duration_sec=10.0)


NODE_CLASS = FusionNode


def main(args: list[str] | None = None) -> int:
    """Entry point of ``fusion_node``."""
    return run_node(FusionNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
