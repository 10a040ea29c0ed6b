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

Goals (the lecture's "Zielvorgabemodul", ``rki_mobile.core.navigation.GoalManager``):
the ``navigate_to`` service takes a room, an object of the semantic map
("Paul's table") or a pose; the node takes the topological route from
``topo_graph``, plans each floor's leg on ``world_map`` (visibility graph on
the grown map), drives it, calls the elevator through ``call_elevator``
between floors, replans around an obstacle that blocks the way, and reports
progress and the outcome on ``navigation_status``. A path on ``plan``
replaces a running goal.
"""
from __future__ import annotations

import math

import numpy as np
from geometry_msgs.msg import PoseStamped, PoseWithCovarianceStamped, Twist
from nav_msgs.msg import Path
from rclpy.node import Node
from rclpy.qos import qos_profile_sensor_data
from rki_msgs.msg import (AvoidanceState as AvoidanceStateMsg, BumperState, NavigationStatus,
                          PolygonMap, RangeRing, TopoGraph)
from rki_msgs.srv import CallElevator, NavigateTo
from sensor_msgs.msg import LaserScan
from std_msgs.msg import Int32, String

from rki_mobile.conversions import map_from_msg, pose_xy_yaw, region_at, regions_from_polygon_msg, yaw_of
from rki_mobile.core.errors import RkiError, UnknownName
from rki_mobile.core.geometry2d import Pose2D
from rki_mobile.core.navigation import (ElevatorCall, GoalConfig, GoalManager, GoalPose, GoalState, MapFilter,
                                        Mode, Navigator, NavigatorConfig, Zone, laser_readings, sonar_readings)
from rki_mobile.core.planning import PLANNERS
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
    Param("off_path", 0.15, "Farther than this from the path, obstacles of the world map count for the zones too "
          "[m]; a negative value: never (for paths that run close along mapped walls, e.g. coverage).", -1.0, 100.0,
          read_only=True),
    Param("robot_radius", 0.25, "Goals: the robot's footprint radius R [m].", 0.01, 5.0, read_only=True),
    Param("plan_margin", 0.1, "Goals: clearance of planned legs beyond R [m] (R + margin <= half the narrowest "
          "door).", 0.0, 5.0, read_only=True),
    Param("planner", "visibility", "Goals: geometric planner of each leg (a name of rki_mobile's PLANNERS).",
          read_only=True),
    Param("route_method", "shortest", "Goals: topological route method, shortest or dfs.", read_only=True),
    Param("max_replans", 3, "Goals: replans per leg around a blocking obstacle before the goal fails.", 0, 100,
          read_only=True),
    Param("elevator_timeout", 60.0, "Goals: time allowed beyond the elevator's announced arrival [s].", 1.0,
          3600.0, read_only=True),
    Param("status_rate", 5.0, "Goals: rate of navigation_status while a goal runs [Hz].", 0.1, 100.0,
          read_only=True),
]
COMMAND = 1  # cmd_vel: only the newest command matters


def stamp_s(msg) -> float:
    return msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9


#: Core zones -> rki_msgs/AvoidanceState constants.
ZONES = {Zone.COLLISION: AvoidanceStateMsg.ZONE_COLLISION, Zone.CORE: AvoidanceStateMsg.ZONE_CORE,
         Zone.RING: AvoidanceStateMsg.ZONE_RING, Zone.OUTER: AvoidanceStateMsg.ZONE_OUTER}


#: Modes whose changes are logged at debug level only.
QUIET_MODES = (Mode.FOLLOW, Mode.BLEND, Mode.AVOID)

#: Goal manager states -> rki_msgs/NavigationStatus constants.
GOAL_STATES = {GoalState.IDLE: NavigationStatus.STATE_IDLE, GoalState.DRIVING: NavigationStatus.STATE_DRIVING,
               GoalState.SETTLING: NavigationStatus.STATE_ELEVATOR, GoalState.RIDING: NavigationStatus.STATE_ELEVATOR,
               GoalState.REACHED: NavigationStatus.STATE_REACHED, GoalState.FAILED: NavigationStatus.STATE_FAILED}


class NavigatorNode(Node):
    """Publishes cmd_vel from the plan or a goal, the pose and the range sensors."""

    def __init__(self, **kwargs) -> None:
        super().__init__("navigator", **kwargs)
        p = self.params = declare_all(self, PARAMS)
        if len(p["laser_mount"]) != 3:
            raise ValueError("laser_mount needs x, y, yaw")
        self.nav = Navigator(NavigatorConfig(v_max=p["v_max"], omega_max=p["omega_max"],
                                             blocked_time=p["blocked_time"], wait_time=p["wait_time"],
                                             announcement=p["announcement"],
                                             off_path=math.inf if p["off_path"] < 0 else p["off_path"]))
        if p["planner"] not in PLANNERS:
            raise ValueError(f"planner '{p['planner']}' unknown; valid: {', '.join(PLANNERS)}")
        if p["route_method"] not in ("shortest", "dfs"):
            raise ValueError(f"route_method must be shortest or dfs, got '{p['route_method']}'")
        self.goal_config = GoalConfig(robot_radius=p["robot_radius"], plan_margin=p["plan_margin"],
                                      planner=p["planner"], route_method=p["route_method"],
                                      max_replans=p["max_replans"], elevator_timeout=p["elevator_timeout"],
                                      elevator_retry=0.25, elevator_attempts=20)
        self.maps = {}
        self.regions: list[tuple[str, int, np.ndarray]] = []
        self.topo = None
        self.floor = None
        self.now = 0.0
        self.last_mode = None
        self.stale_stops = 0
        self.goal: GoalManager | None = None      # set while a goal is active
        self.goal_status = None
        self.goal_published = 0                    # paths of the goal manager published so far
        self.goal_last = None                      # (floor, x, y) for the distance driven
        self.goal_distance = 0.0
        self.route_index = 0
        self._elevator_future = None
        self._elevator_floor = None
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
        self.create_subscription(TopoGraph, "topo_graph", self._on_topo_graph, GRAPH_QOS)
        self.status_pub = self.create_publisher(NavigationStatus, "navigation_status", 10)
        self.goal_path_pub = self.create_publisher(Path, "goal_path", GRAPH_QOS)
        self.elevator = self.create_client(CallElevator, "call_elevator")
        self.create_service(NavigateTo, "navigate_to", self._on_navigate_to)
        self.create_timer(1.0 / p["status_rate"], self._publish_status)

    # ------------------------------------------------------------------ inputs
    def _warn(self, what: str, exc: Exception) -> None:
        self.get_logger().warning(f"{what} refused: {exc}", throttle_duration_sec=2.0)

    def _on_world_map(self, msg: PolygonMap) -> None:
        try:
            self.maps = maps_from_polygon_msg(msg)
        except RkiError as exc:
            self._warn("world_map", exc)
            return
        self.regions = regions_from_polygon_msg(msg)
        self._apply_map_filter()

    def _on_topo_graph(self, msg: TopoGraph) -> None:
        try:
            self.topo = map_from_msg(msg)
        except RkiError as exc:
            self._warn("topo_graph", exc)
            return
        self.get_logger().info(f"topological map: {len(self.topo.nodes)} nodes, {len(self.topo.edges)} edges")

    def _on_floor(self, msg: Int32) -> None:
        self.floor = int(msg.data)
        self._apply_map_filter()

    def _apply_map_filter(self) -> None:
        pmap = self.maps.get(self.floor)
        if self.params["use_map_filter"] and pmap is not None:
            self.nav.set_map_filter(MapFilter(pmap.clearance))

    def _on_plan(self, msg: Path) -> None:
        path = np.array([[ps.pose.position.x, ps.pose.position.y] for ps in msg.poses], dtype=float)
        if self.goal is not None and self.goal.state not in (GoalState.REACHED, GoalState.FAILED):
            self.get_logger().warning(f"goal '{self.goal.goal_text}' cancelled: a path arrived on 'plan'")
            self.goal.reason = "cancelled by a path on 'plan'"
            self.goal.state = GoalState.FAILED
            self._publish_status()
        self.goal = None
        try:
            self.nav.set_path(path, self.maps.get(self.floor), stamp=self.now)
        except RkiError as exc:
            self.get_logger().error(f"plan refused, robot stays stopped: {exc}")
            self._step(self.now)
            return
        self.get_logger().info(f"following a plan of {len(path)} poses")

    # ------------------------------------------------------------------ goals
    def _locate(self, floor: int, x: float, y: float) -> str | None:
        """The topological node containing (x, y): the world map's region there, else the nearest node."""
        name = region_at(self.regions, floor, x, y, self.topo.nodes if self.topo is not None else ())
        if name is not None:
            return name
        best = math.inf
        for n in (self.topo.nodes.values() if self.topo is not None else ()):
            if n.floor == floor and math.hypot(n.x - x, n.y - y) < best:
                best, name = math.hypot(n.x - x, n.y - y), n.name
        return name

    def _call_elevator(self, floor: int) -> ElevatorCall:
        """GoalManager's elevator callback, made asynchronous: the manager retries until the answer is in."""
        fut = self._elevator_future
        if fut is None or self._elevator_floor != floor:
            if not self.elevator.service_is_ready():
                return ElevatorCall(False, "service 'call_elevator' is not available", math.nan)
            self._elevator_future = self.elevator.call_async(CallElevator.Request(floor=int(floor)))
            self._elevator_floor = floor
            return ElevatorCall(False, "call sent, waiting for the answer", math.nan)
        if not fut.done():
            return ElevatorCall(False, "waiting for the answer of 'call_elevator'", math.nan)
        self._elevator_future = None
        res = fut.result()
        if res is None:
            return ElevatorCall(False, "call_elevator failed without an answer", math.nan)
        if res.error_code != CallElevator.Response.ERROR_NONE:
            return ElevatorCall(False, f"elevator refused (code {res.error_code}): {res.error_message}", math.nan)
        return ElevatorCall(True, "", self.now + float(res.eta))

    def _on_navigate_to(self, req: NavigateTo.Request, res: NavigateTo.Response) -> NavigateTo.Response:
        def refuse(code: int, text: str) -> NavigateTo.Response:
            res.error_code, res.error_message = code, text
            self.get_logger().error(f"goal refused: {text}")
            return res

        def not_ready(text: str) -> NavigateTo.Response:   # a client may retry: not an error of the node
            res.error_code, res.error_message = res.ERROR_INVALID_INPUT, text
            self.get_logger().warning(f"goal refused: {text}", throttle_duration_sec=5.0)
            return res
        if self.topo is None:
            return not_ready("no topological map yet (topo_graph)")
        if not self.maps:
            return not_ready("no world map yet (world_map)")
        if self.floor is None:
            return not_ready("the robot's floor is unknown yet (floor)")
        if self.nav.pose is None:
            return not_ready("no robot pose yet (pose)")
        if self.goal is not None and self.goal.state in (GoalState.SETTLING, GoalState.RIDING):
            return refuse(res.ERROR_BUSY, f"riding the elevator for goal '{self.goal.goal_text}'; "
                                          "a new goal is taken after the ride")
        if req.target:
            target = req.target
            try:
                self.topo.resolve(target)
            except UnknownName as exc:
                return refuse(res.ERROR_UNKNOWN_TARGET, str(exc))
        else:
            x, y = req.pose.pose.position.x, req.pose.pose.position.y
            if not (math.isfinite(x) and math.isfinite(y)):
                return refuse(res.ERROR_INVALID_INPUT, f"goal pose must be finite, got ({x}, {y})")
            target = GoalPose(float(x), float(y), int(req.floor))
        if self.goal is not None and self.goal.state not in (GoalState.REACHED, GoalState.FAILED):
            self.get_logger().warning(f"goal '{self.goal.goal_text}' replaced by '{target}'")
        gm = GoalManager(self.topo, self.maps, self.nav, self._call_elevator, locate=self._locate,
                         config=self.goal_config)
        status = gm.set_goal(target, self.now, self.floor)
        if gm.state == GoalState.FAILED:
            self.nav.clear_path()
            code = res.ERROR_INVALID_INPUT if "finite" in gm.reason or "outside" in gm.reason \
                else res.ERROR_UNREACHABLE
            return refuse(code, gm.reason)
        self.goal, self.goal_status, self.goal_published = gm, status, 0
        self.goal_distance, self.goal_last, self.route_index = 0.0, None, 0
        self._elevator_future = None
        res.error_code, res.route = res.ERROR_NONE, list(gm.route)
        self.get_logger().info(f"goal '{target}': route {' -> '.join(gm.route)}")
        self._publish_goal_paths()
        self._publish_status()
        return res

    def _publish_goal_paths(self) -> None:
        gm = self.goal
        while gm is not None and self.goal_published < len(gm.planned):
            floor, path = gm.planned[self.goal_published]
            self.goal_published += 1
            msg = Path()
            msg.header.frame_id = "map"
            ns = int(round(self.now * 1e9))
            msg.header.stamp.sec, msg.header.stamp.nanosec = ns // 1_000_000_000, ns % 1_000_000_000
            for x, y in path:
                ps = PoseStamped()
                ps.header = msg.header
                ps.pose = pose_xy_yaw(float(x), float(y), 0.0)
                msg.poses.append(ps)
            self.goal_path_pub.publish(msg)
            self.get_logger().info(f"leg path on floor {floor}: {len(path)} poses")

    def _track_goal(self, status) -> None:
        pose = self.nav.pose
        if pose is not None and self.floor is not None:
            if self.goal_last is not None and self.goal_last[0] == self.floor:
                self.goal_distance += math.hypot(pose.x - self.goal_last[1], pose.y - self.goal_last[2])
            self.goal_last = (self.floor, pose.x, pose.y)
            here = self._locate(self.floor, pose.x, pose.y)
            route = self.goal.route
            if here in route[self.route_index:]:
                self.route_index = route.index(here, self.route_index)
        old = self.goal_status
        self.goal_status = status
        if old is None or old.state != status.state or old.leg != status.leg:
            text = f"goal '{status.goal}': {status.state.value}"
            if status.state == GoalState.FAILED:
                self.get_logger().error(f"{text}: {status.reason}")
            else:
                self.get_logger().info(f"{text} ({status.message})")
            self._publish_status()

    def _publish_status(self) -> None:
        gm, st = self.goal, self.goal_status
        if gm is None or st is None:
            return
        msg = NavigationStatus()
        ns = int(round(self.now * 1e9))
        msg.header.stamp.sec, msg.header.stamp.nanosec = ns // 1_000_000_000, ns % 1_000_000_000
        msg.header.frame_id = "map"
        msg.state = GOAL_STATES[gm.state]
        if gm.state == GoalState.DRIVING and st.nav is not None and st.nav.blocked:
            msg.state = NavigationStatus.STATE_BLOCKED
        msg.goal = gm.goal_text
        msg.route = list(gm.route)
        msg.route_index = int(self.route_index)
        msg.distance_driven = float(self.goal_distance)
        msg.distance_remaining = float(st.remaining) if math.isfinite(st.remaining) else 0.0
        msg.message = gm.reason if gm.state == GoalState.FAILED else st.message
        self.status_pub.publish(msg)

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
        goal_active = self.goal is not None and self.goal.state not in (GoalState.REACHED, GoalState.FAILED)
        try:
            if goal_active:
                status = self.goal.step(self.now, self.floor if self.floor is not None else 0)
                s = status.nav
                v, omega = status.v, status.omega
            else:
                s = self.nav.step(self.now)
                v, omega = s.v, s.omega
        except RkiError as exc:
            self._warn("step", exc)
            self.cmd_pub.publish(Twist())
            return
        if goal_active:
            self._track_goal(status)
            self._publish_goal_paths()
        cmd = Twist()
        cmd.linear.x, cmd.angular.z = float(v), float(omega)
        self.cmd_pub.publish(cmd)
        out = AvoidanceStateMsg(zone=ZONES[s.zone], distance=float(s.d), bearing=float(s.bearing), weight=float(s.lam),
                                source=s.source, blocked=bool(s.blocked))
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
            text = f"mode {s.mode.value}" + (f": {s.reason}" if s.reason else "")
            if s.mode == Mode.STALE:
                self.stale_stops += 1
                self.get_logger().warning(f"{text} (stop {self.stale_stops} for stale data)",
                                          throttle_duration_sec=5.0)
            elif s.mode in QUIET_MODES:   # the zones change many times a minute
                self.get_logger().debug(text)
            else:
                self.get_logger().info(text)
            self.last_mode = s.mode


NODE_CLASS = NavigatorNode


def main(args: list[str] | None = None) -> int:
    """Entry point of ``navigator_node``."""
    return run_node(NavigatorNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
