"""navigator_node: path following with the lecture's four-zone obstacle avoidance (lecture 2.1).

Follows a nav_msgs/Path (the path controller R_Bahn) and avoids obstacles that
are not on the map, seen by the sonar ring and the laser (the avoidance
controller R_Hind), blended as R = λ(d) R_Hind + (1 − λ(d)) R_Bahn over the
four zones: collision zone stop, core zone avoidance only, ring zone λ
falling with the distance, outer zone path following only. A bumper contact
stops the robot and starts a short retreat; stale sensor data or a stale pose
stop it; a way blocked for longer than ``blocked_time`` is announced on
``announcement`` and, if it stays blocked, a replan is asked for in the
state. The core is ``rki_mobile.core.navigation.Navigator``; this node steps
it on every pose and every range scan (so a new obstacle in the collision
zone is answered with the scan that shows it) and publishes its decision.
"""
from __future__ import annotations

import math

import numpy as np
from geometry_msgs.msg import PoseWithCovarianceStamped, Twist
from nav_msgs.msg import Path
from rclpy.node import Node
from rclpy.qos import qos_profile_sensor_data
from rki_msgs.msg import AvoidanceState as AvoidanceStateMsg, BumperState, PolygonMap, RangeRing
from sensor_msgs.msg import LaserScan
from std_msgs.msg import Int32, String

from rki_mobile.conversions import yaw_of
from rki_mobile.core.errors import RkiError
from rki_mobile.core.geometry2d import Pose2D
from rki_mobile.core.navigation import MapFilter, Navigator, NavigatorConfig, Zone, laser_readings, sonar_readings
from rki_mobile.nodes.fusion_node import LATCHED
from rki_mobile.nodes.path_planner_node import maps_from_polygon_msg
from rki_mobile.nodes.topology_node import GRAPH_QOS
from rki_mobile.ros_params import Param, declare_all
from rki_mobile.spin import run_node

PARAMS = [
    Param("v_max", 0.5, "Largest commanded speed [m/s].", 0.01, 2.0, read_only=True),
    Param("omega_max", 1.5, "Largest commanded angular speed [rad/s].", 0.01, 10.0, read_only=True),
    Param("blocked_time", 3.0, "Stall time with an obstacle close ahead before the announcement [s].", 0.1, 600.0,
          read_only=True),
    Param("wait_time", 5.0, "Wait after the announcement before asking for a replan [s].", 0.1, 600.0,
          read_only=True),
    Param("announcement", "Bitte machen Sie den Weg frei. / Please clear the way.",
          "Text published on 'announcement' when the way is blocked.", read_only=True),
    Param("laser_mount", [0.0, 0.0, 0.0], "Laser position and yaw in base_link [m, m, rad].", read_only=True),
    Param("sonar_ring_radius", 0.25, "Distance of the sonar transducers from the robot centre [m].", 0.0, 5.0,
          read_only=True),
    Param("use_map_filter", True, "Ignore echoes the world map explains (avoid only unmapped obstacles).",
          read_only=True),
]
COMMAND = 1  # cmd_vel: only the newest command matters


def stamp_s(msg) -> float:
    return msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9


#: Core zones -> rki_msgs/AvoidanceState constants.
ZONES = {Zone.COLLISION: AvoidanceStateMsg.ZONE_COLLISION, Zone.CORE: AvoidanceStateMsg.ZONE_CORE,
         Zone.RING: AvoidanceStateMsg.ZONE_RING, Zone.OUTER: AvoidanceStateMsg.ZONE_OUTER}


class NavigatorNode(Node):
    """Publishes cmd_vel from the plan, the pose and the range sensors."""

    def __init__(self, **kwargs) -> None:
        super().__init__("navigator", **kwargs)
        p = self.params = declare_all(self, PARAMS)
        if len(p["laser_mount"]) != 3:
            raise ValueError("laser_mount needs x, y, yaw")
        self.nav = Navigator(NavigatorConfig(v_max=p["v_max"], omega_max=p["omega_max"],
                                             blocked_time=p["blocked_time"], wait_time=p["wait_time"],
                                             announcement=p["announcement"]))
        self.maps = {}
        self.floor = None
        self.now = 0.0
        self.last_mode = None
        self.cmd_pub = self.create_publisher(Twist, "cmd_vel", COMMAND)
        self.state_pub = self.create_publisher(AvoidanceStateMsg, "avoidance_state", 10)
        self.announce_pub = self.create_publisher(String, "announcement", 10)
        self.create_subscription(Path, "plan", self._on_plan, GRAPH_QOS)
        self.create_subscription(PoseWithCovarianceStamped, "pose", self._on_pose, 10)
        self.create_subscription(RangeRing, "sonar", self._on_sonar, qos_profile_sensor_data)
        self.create_subscription(LaserScan, "scan", self._on_scan, qos_profile_sensor_data)
        self.create_subscription(BumperState, "bumper", self._on_bumper, qos_profile_sensor_data)
        self.create_subscription(PolygonMap, "world_map", self._on_world_map, GRAPH_QOS)
        self.create_subscription(Int32, "floor", self._on_floor, LATCHED)

    # ------------------------------------------------------------------ inputs
    def _warn(self, what: str, exc: Exception) -> None:
        self.get_logger().warning(f"{what} refused: {exc}", throttle_duration_sec=2.0)

    def _on_world_map(self, msg: PolygonMap) -> None:
        try:
            self.maps = maps_from_polygon_msg(msg)
        except RkiError as exc:
            self._warn("world_map", exc)
            return
        self._apply_map_filter()

    def _on_floor(self, msg: Int32) -> None:
        self.floor = int(msg.data)
        self._apply_map_filter()

    def _apply_map_filter(self) -> None:
        pmap = self.maps.get(self.floor)
        if self.params["use_map_filter"] and pmap is not None:
            self.nav.set_map_filter(MapFilter(pmap.clearance))

    def _on_plan(self, msg: Path) -> None:
        path = np.array([[ps.pose.position.x, ps.pose.position.y] for ps in msg.poses], dtype=float)
        try:
            self.nav.set_path(path, self.maps.get(self.floor), stamp=self.now)
        except RkiError as exc:
            self.get_logger().error(f"plan refused, robot stays stopped: {exc}")
            self._step(self.now)
            return
        self.get_logger().info(f"following a plan of {len(path)} poses")

    def _on_pose(self, msg: PoseWithCovarianceStamped) -> None:
        t = stamp_s(msg)
        p = msg.pose.pose
        try:
            self.nav.update_pose(t, Pose2D(p.position.x, p.position.y, yaw_of(p)))
        except RkiError as exc:
            self._warn("pose", exc)
            return
        self._step(t)

    def _on_sonar(self, msg: RangeRing) -> None:
        if not msg.ranges:
            return
        r0 = msg.ranges[0]
        try:
            self.nav.update_readings(sonar_readings(stamp_s(msg), np.asarray(msg.mount_angles, dtype=float),
                                                    np.array([r.range for r in msg.ranges], dtype=float),
                                                    self.params["sonar_ring_radius"], r0.field_of_view,
                                                    r0.min_range, r0.max_range))
        except RkiError as exc:
            self._warn("sonar", exc)
            return
        self._step(stamp_s(msg))

    def _on_scan(self, msg: LaserScan) -> None:
        mx, my, myaw = self.params["laser_mount"]
        try:
            self.nav.update_readings(laser_readings(stamp_s(msg), msg.angle_min, msg.angle_increment,
                                                    np.asarray(msg.ranges, dtype=float), msg.range_min,
                                                    msg.range_max, mx, my, myaw))
        except RkiError as exc:
            self._warn("scan", exc)
            return
        self._step(stamp_s(msg))

    def _on_bumper(self, msg: BumperState) -> None:
        self.now = max(self.now, stamp_s(msg))  # "now" is the newest stamp of any input
        try:
            self.nav.update_bumper(stamp_s(msg), np.asarray(msg.sectors, dtype=bool))
        except RkiError as exc:
            self._warn("bumper", exc)
            return
        if msg.contact:
            self._step(stamp_s(msg))

    # ------------------------------------------------------------------ output
    def _step(self, t: float) -> None:
        if not math.isfinite(t):
            return
        self.now = max(self.now, t)
        try:
            s = self.nav.step(self.now)
        except RkiError as exc:
            self._warn("step", exc)
            self.cmd_pub.publish(Twist())
            return
        cmd = Twist()
        cmd.linear.x, cmd.angular.z = float(s.v), float(s.omega)
        self.cmd_pub.publish(cmd)
        out = AvoidanceStateMsg(zone=ZONES[s.zone], distance=float(s.d), bearing=float(s.bearing), weight=float(s.lam),
                                source="", blocked=bool(s.blocked))
        ns = int(round(self.now * 1e9))
        out.header.stamp.sec, out.header.stamp.nanosec = ns // 1_000_000_000, ns % 1_000_000_000
        out.header.frame_id = "base_link"
        out.cmd_avoid.linear.x, out.cmd_avoid.angular.z = float(s.v_avoid), float(s.omega_avoid)
        out.cmd_path.linear.x, out.cmd_path.angular.z = float(s.v_path), float(s.omega_path)
        out.cmd_out = cmd
        self.state_pub.publish(out)
        if s.announcement:
            self.announce_pub.publish(String(data=s.announcement))
            self.get_logger().warning(f"way blocked: announced '{s.announcement}'")
        if s.mode != self.last_mode:
            self.get_logger().info(f"mode {s.mode.value}" + (f": {s.reason}" if s.reason else ""))
            self.last_mode = s.mode


NODE_CLASS = NavigatorNode


def main(args: list[str] | None = None) -> int:
    """Entry point of ``navigator_node``."""
    return run_node(NavigatorNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
