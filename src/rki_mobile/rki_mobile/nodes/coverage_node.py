"""coverage_node: area-covering paths of lecture 2.4 (Henrich & Graf, boustrophedon) for named regions.

The ``plan_coverage`` service (rki_msgs/PlanCoverage) lays the footprint grid
over a region of the world map (a room of ``world_map``), plans its coverage
with the rules of Henrich & Graf (drive only into non-critical cells; right,
straight, left; escape by the potential method to the nearest region of
non-critical cells) or with the boustrophedon sweep, and publishes the path on
``coverage_path``; with ``drive`` it also hands it to the navigator on
``plan``. While the robot drives, the cells its pose passes are counted as
covered and ``coverage_progress`` (rki_msgs/CoverageProgress) reports them.
The core is ``rki_mobile.core.coverage``; the state of a run (progress,
obstacles found, replans) is its ``run.CoverageRun``.

Obstacles that are not on the map (known mode) or not known at all (unknown
mode, ``known_map`` false: the grid knows only the room's walls) are
discovered while driving: every ``scan`` is judged from the robot's cell
(``scan_reading`` of the core: a neighbour square with at least two beam
ends is seen blocked, one that beams cross is seen free; beams ending within
5 cm of the known map are left out, the map explains them), the readings are
counted per cell, and a cell on the rest of the path that the readings call
blocked makes the node replan from the robot's cell with the rules of
Henrich & Graf, the cells driven so far being critical (the lecture's
memory). The unknown mode of the core's planner, which stops at every cell
to take its scan, runs in ``./run.sh bench coverage``; this node does not
stop, it judges the scans as they come.
"""
from __future__ import annotations

import math

import numpy as np
from geometry_msgs.msg import PoseStamped, PoseWithCovarianceStamped
from nav_msgs.msg import Path
from rclpy.node import Node
from rclpy.qos import qos_profile_sensor_data
from rki_msgs.msg import AvoidanceState, CoverageProgress, PolygonMap as PolygonMapMsg
from rki_msgs.srv import PlanCoverage
from sensor_msgs.msg import LaserScan
from std_msgs.msg import Int32

from rki_mobile.conversions import floor_geometry, pose_xy_yaw, regions_from_polygon_msg, yaw_of
from rki_mobile.core.coverage import boustrophedon, henrich_graf
from rki_mobile.core.coverage.grid import (FREE, CoverageGrid, EmptyRegion, RegionTooSmall, StartCellBlocked,
                                           build_grid)
from rki_mobile.core.coverage.run import DONE, FAILED, RUNNING, CoverageRun, RunConfig
from rki_mobile.core.errors import InvalidInput, RkiError
from rki_mobile.core.planning import PolygonMap
from rki_mobile.nodes.fusion_node import LATCHED
from rki_mobile.nodes.topology_node import GRAPH_QOS
from rki_mobile.pose_history import PoseHistory
from rki_mobile.ros_params import Param, declare_all
from rki_mobile.spin import run_node

METHODS = ("henrich_graf", "boustrophedon")
STATES = {RUNNING: CoverageProgress.STATE_RUNNING, DONE: CoverageProgress.STATE_DONE,
          FAILED: CoverageProgress.STATE_FAILED}
PARAMS = [
    Param("robot_radius", 0.25, "Robot footprint radius r [m]; cells must hold the disc (2 r <= cell size).",
          0.01, 5.0, read_only=True),
    Param("cell_size", 0.5, "Grid cell side when a request gives none [m] (the footprint, 2 r).", 0.02, 10.0,
          read_only=True),
    Param("margin", 0.03, "Safety margin of FREE cells [m]: passages narrower than about 2 (r + margin) are "
          "blocked.", 0.0, 1.0, read_only=True),
    Param("default_method", "henrich_graf", "Method when a request leaves it empty: henrich_graf or boustrophedon.",
          read_only=False),
    Param("drive", True, "Also publish the planned path on 'plan' so that navigator_node drives it.",
          read_only=True),
    Param("direct_drive", False, "Drive the path itself on cmd_vel at 20 Hz of the node's clock (turn on the spot, "
          "then straight, as the lecture's grid robot), stopping for obstacles the map does not explain and without "
          "a pose younger than 0.5 s; for coverage close along walls, where the navigator's zones would stop the "
          "robot. Use with drive false (and use_sim_time with a simulator).", read_only=True),
    Param("v_max", 0.4, "direct_drive: cruise speed [m/s].", 0.01, 2.0, read_only=True),
    Param("omega_max", 1.2, "direct_drive: largest turn rate [rad/s].", 0.01, 10.0, read_only=True),
    Param("stop_distance", 0.08, "direct_drive: an unexplained obstacle nearer than this to the footprint ahead "
          "stops the robot and blocks the cell in front [m].", 0.01, 1.0, read_only=True),
    Param("reach_tolerance", 0.3, "Distance at which a waypoint counts as passed [m] (the last one: at most "
          "0.1 m); the run is done when the last is reached or every reachable cell was driven.",
          0.01, 5.0, read_only=True),
    Param("waypoint_margin", 0.15, "Driven waypoints keep at least r + this from the map's walls and obstacles "
          "[m] (the navigator's collision zone is 0.05 m).", 0.0, 1.0, read_only=True),
    Param("laser_mount", [0.0, 0.0, 0.0], "Laser position and yaw in base_link [m, m, rad].", read_only=True),
    Param("max_replans", 30, "Replans after discovered obstacles per run [1].", 0, 1000, read_only=True),
    Param("progress_rate", 2.0, "Rate of coverage_progress while a run is active [Hz].", 0.1, 100.0,
          read_only=True),
    Param("frame_id", "map", "Frame of the world map and the paths.", read_only=True),
]


def clip_segment(seg, box) -> tuple[float, float, float, float] | None:
    """The part of segment (x0, y0, x1, y1) inside box (xmin, ymin, xmax, ymax) (Liang-Barsky), or None."""
    x0, y0, x1, y1 = seg
    dx, dy = x1 - x0, y1 - y0
    t0, t1 = 0.0, 1.0
    for p, q in ((-dx, x0 - box[0]), (dx, box[2] - x0), (-dy, y0 - box[1]), (dy, box[3] - y0)):
        if abs(p) < 1e-15:
            if q < 0:
                return None
            continue
        t = q / p
        if p < 0:
            t0 = max(t0, t)
        else:
            t1 = min(t1, t)
    if t1 - t0 < 1e-9:
        return None
    return (x0 + t0 * dx, y0 + t0 * dy, x0 + t1 * dx, y0 + t1 * dy)


def clip_polygon(poly: np.ndarray, box) -> np.ndarray:
    """Polygon (K, 2) clipped to box (Sutherland-Hodgman); fewer than 3 vertices when nothing is left."""
    out = [tuple(v) for v in poly]
    for axis, limit, keep_low in ((0, box[0], False), (0, box[2], True), (1, box[1], False), (1, box[3], True)):
        if not out:
            break
        inside = (lambda v: v[axis] <= limit) if keep_low else (lambda v: v[axis] >= limit)
        src, out = out, []
        for i, cur in enumerate(src):
            prev = src[i - 1]
            if inside(cur) != inside(prev):
                t = (limit - prev[axis]) / (cur[axis] - prev[axis])
                out.append((prev[0] + t * (cur[0] - prev[0]), prev[1] + t * (cur[1] - prev[1])))
            if inside(cur):
                out.append(cur)
    return np.array(out, dtype=float).reshape(-1, 2)


def room_map(walls: list, obstacles: list, region: np.ndarray) -> PolygonMap:
    """The map of one region with its doors closed: bounds = its bounding box.

    Walls and obstacles are clipped to the box; walls that lie on the box's sides
    are the bounds themselves and are dropped (a zero-thickness wall along a cell
    side would otherwise block the whole outer ring of cells).
    """
    lo, hi = region.min(axis=0), region.max(axis=0)
    box = (float(lo[0]), float(lo[1]), float(hi[0]), float(hi[1]))
    tol = 1e-6
    kept_walls = []
    for w in walls:
        c = clip_segment(w, box)
        if c is None:
            continue
        x0, y0, x1, y1 = c
        on_side = any(abs(x0 - bx) < tol and abs(x1 - bx) < tol for bx in (box[0], box[2])) or \
            any(abs(y0 - by) < tol and abs(y1 - by) < tol for by in (box[1], box[3]))
        if not on_side:
            kept_walls.append(c)
    kept_obstacles = []
    for o in obstacles:
        c = clip_polygon(np.asarray(o, dtype=float), box)
        if len(c) >= 3 and abs(float(np.sum(c[:, 0] * np.roll(c[:, 1], -1) - np.roll(c[:, 0], -1) * c[:, 1]))) > 1e-9:
            kept_obstacles.append(c)
    return PolygonMap.create(box, kept_obstacles, kept_walls)


def path_msg(points: np.ndarray, frame_id: str, stamp) -> Path:
    """nav_msgs/Path through points (N, 2), each pose facing the next point."""
    msg = Path()
    msg.header.frame_id = frame_id
    msg.header.stamp = stamp
    for i, (x, y) in enumerate(points):
        nxt = points[min(i + 1, len(points) - 1)]
        prv = points[max(i - 1, 0)]
        d = nxt - np.array([x, y]) if i + 1 < len(points) else np.array([x, y]) - prv
        ps = PoseStamped()
        ps.header = msg.header
        ps.pose = pose_xy_yaw(float(x), float(y), math.atan2(d[1], d[0]) if np.any(d) else 0.0)
        msg.poses.append(ps)
    return msg


class CoverageNode(Node):
    """Plans coverage of named regions and follows the robot's progress through the cells."""

    def __init__(self, **kwargs) -> None:
        super().__init__("coverage", **kwargs)
        p = self.params = declare_all(self, PARAMS)
        if 2 * p["robot_radius"] > p["cell_size"]:
            raise ValueError(f"cell_size {p['cell_size']} m must hold the robot disc of 2 r = "
                             f"{2 * p['robot_radius']} m")
        if p["margin"] >= p["cell_size"] / 4:
            raise ValueError(f"margin {p['margin']} m must be below cell_size / 4 = {p['cell_size'] / 4} m")
        self.geometry: dict[int, tuple[list, list]] = {}   # floor -> (walls, mapped obstacles)
        self.regions: list[tuple[str, int, np.ndarray]] = []
        self.floor = None
        self.pose = None                 # (x, y, yaw) of the newest pose
        self.history = PoseHistory(200, 0.1)
        self.t_blocked_replan = -math.inf
        self.last_obstacle = None        # (stamp, distance, bearing) of the navigator's last obstacle
        self.run: CoverageRun | None = None   # the active run
        self.path_pub = self.create_publisher(Path, "coverage_path", GRAPH_QOS)
        self.plan_pub = self.create_publisher(Path, "plan", GRAPH_QOS) if p["drive"] else None
        if p["drive"] and p["direct_drive"]:
            raise ValueError("drive and direct_drive are both true: the navigator and this node would both "
                             "command the robot; set one")
        self.cmd_pub = None
        if p["direct_drive"]:
            from geometry_msgs.msg import Twist
            self._twist = Twist
            self.cmd_pub = self.create_publisher(Twist, "cmd_vel", 1)
            self.create_timer(0.05, self._drive)
        self.t_pose = None
        self.scans_received = 0
        self.ahead_blocked = None    # (stamp, distance) of the nearest unexplained hit ahead
        self.progress_pub = self.create_publisher(CoverageProgress, "coverage_progress", 10)
        self.create_subscription(PolygonMapMsg, "world_map", self._on_world_map, GRAPH_QOS)
        self.create_subscription(Int32, "floor", self._on_floor, LATCHED)
        self.create_subscription(PoseWithCovarianceStamped, "pose", self._on_pose, 10)
        self.create_subscription(LaserScan, "scan", self._on_scan, qos_profile_sensor_data)
        self.create_subscription(AvoidanceState, "avoidance_state", self._on_avoidance, 10)
        self.create_service(PlanCoverage, "plan_coverage", self._on_plan_coverage)
        self.create_timer(1.0 / p["progress_rate"], self._publish_progress)

    # ------------------------------------------------------------------ inputs
    def _on_world_map(self, msg: PolygonMapMsg) -> None:
        try:
            geometry = floor_geometry(msg)
        except ValueError as exc:
            self.get_logger().error(f"world_map refused: {exc}")
            return
        self.geometry = geometry
        self.regions = regions_from_polygon_msg(msg)
        self.get_logger().info(f"world map: {len(self.regions)} regions on floors {sorted(self.geometry)}")

    def _on_floor(self, msg: Int32) -> None:
        self.floor = int(msg.data)

    def _on_pose(self, msg: PoseWithCovarianceStamped) -> None:
        p = msg.pose.pose
        x, y, yaw = p.position.x, p.position.y, yaw_of(p)
        if not all(math.isfinite(v) for v in (x, y, yaw)):
            self.get_logger().warning(f"pose refused: not finite ({x}, {y}, {yaw})", throttle_duration_sec=2.0)
            return
        self.pose = (x, y, yaw)
        self.t_pose = msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9
        self.history.add(self.t_pose, x, y, yaw)
        run = self.run
        if run is not None and run.on_pose(x, y):
            n, c = int(np.count_nonzero(run.target)), run.counts()["covered"]
            self.get_logger().info(f"coverage of {run.region} done: {c}/{n} cells driven ({c / n:.1%}), "
                                   f"{run.driven:.1f} m")
            self._publish_progress()

    # ------------------------------------------------------------------ service
    def _region(self, name: str) -> tuple[int, np.ndarray] | None:
        for n, floor, poly in self.regions:
            if n == name:
                return floor, poly
        return None

    def _on_plan_coverage(self, req: PlanCoverage.Request, res: PlanCoverage.Response) -> PlanCoverage.Response:
        def refuse(code: int, text: str) -> PlanCoverage.Response:
            res.error_code, res.error_message = code, text
            self.get_logger().error(f"coverage refused: {text}")
            return res

        p = self.params
        method = req.method or p["default_method"]
        if method not in METHODS:
            return refuse(res.ERROR_INVALID_INPUT, f"unknown method '{method}'; valid: {', '.join(METHODS)}")
        if not self.regions:
            return refuse(res.ERROR_INVALID_INPUT, "no world map yet (world_map)")
        found = self._region(req.region)
        if found is None:
            names = sorted({n for n, _, _ in self.regions})
            return refuse(res.ERROR_UNKNOWN_REGION, f"unknown region '{req.region}'; known: {', '.join(names)}")
        floor, poly = found
        walls, obstacles = self.geometry.get(floor, ([], []))
        cell_size = p["cell_size"] if req.cell_size <= 0 else float(req.cell_size)
        if not math.isfinite(cell_size):
            return refuse(res.ERROR_INVALID_INPUT, f"cell_size must be finite, got {req.cell_size}")
        if req.use_start:
            pos = req.start.pose.position
            start, strict = (pos.x, pos.y), True
            if not (math.isfinite(pos.x) and math.isfinite(pos.y)):
                return refuse(res.ERROR_INVALID_INPUT, f"start must be finite, got ({pos.x}, {pos.y})")
        else:
            if self.pose is None:
                return refuse(res.ERROR_INVALID_INPUT, "no robot pose yet (pose); give a start with use_start")
            if self.floor is not None and self.floor != floor:
                return refuse(res.ERROR_START_BLOCKED, f"the robot is on floor {self.floor}, region "
                              f"'{req.region}' on floor {floor}; drive there first")
            start, strict = self.pose[:2], False
        try:
            pmap = room_map(walls, obstacles if req.known_map else [], poly)
            grid = build_grid(pmap, poly, cell_size, p["robot_radius"], margin=p["margin"])
        except RegionTooSmall as exc:
            return refuse(res.ERROR_REGION_TOO_SMALL, str(exc))
        except EmptyRegion as exc:
            return refuse(res.ERROR_REGION_TOO_SMALL if "no cell" in str(exc) or "FREE" in str(exc)
                          else res.ERROR_INVALID_INPUT, f"region '{req.region}': {exc}")
        except InvalidInput as exc:
            return refuse(res.ERROR_INVALID_INPUT, str(exc))
        try:
            start = self._start_point(grid, start, strict)
            plan = (henrich_graf.plan(grid, start) if method == "henrich_graf" else boustrophedon.plan(grid, start))
        except StartCellBlocked as exc:
            return refuse(res.ERROR_START_BLOCKED, str(exc))
        except RkiError as exc:
            return refuse(res.ERROR_INVALID_INPUT, str(exc))
        self.run = run = CoverageRun(req.region, grid, pmap, plan, start,
                                     RunConfig(reach_tolerance=p["reach_tolerance"],
                                               waypoint_margin=p["waypoint_margin"], max_replans=p["max_replans"]))
        m, unreachable = run.metrics, run.unreachable
        msg = self._send_path()
        res.error_code = res.ERROR_NONE
        res.path = msg
        res.progress = self._progress()
        res.progress.cells_covered = m.covered_cells      # what the plan covers; the topic reports driving
        res.progress.fraction = m.coverage
        res.progress.path_length = m.path_length
        note = f"; {unreachable} FREE cells are unreachable from the start" if unreachable else ""
        res.error_message = note.lstrip("; ")
        self.get_logger().info(
            f"coverage of {req.region} ({method}, {'known' if req.known_map else 'unknown'} map, "
            f"{grid.shape[1]} x {grid.shape[0]} cells of {cell_size} m): "
            f"{m.path_cells} path cells for {m.reachable_cells} reachable, coverage {m.coverage:.3f}, "
            f"{m.turns} turns, {m.escapes} escapes{note}" + (", driving" if self.plan_pub else ""))
        return res

    def _send_path(self) -> Path:
        """Publish the run's driving waypoints (corner fills, pushed off the map's boundaries and found obstacles)."""
        msg = path_msg(self.run.waypoints, self.params["frame_id"], self.get_clock().now().to_msg())
        self.path_pub.publish(msg)
        if self.plan_pub is not None:
            self.plan_pub.publish(msg)
        return msg

    def _drive(self) -> None:
        """direct_drive: follow the waypoints (turn on the spot, then straight) on the pose; stop when unsure."""
        run, p = self.run, self.params
        cmd = self._twist()
        if run is None or run.state != RUNNING or self.pose is None:
            self.cmd_pub.publish(cmd)
            return
        now = self.get_clock().now().nanoseconds * 1e-9   # sim time with use_sim_time, like the stamps
        if self.t_pose is None or now - self.t_pose > 0.5:
            self.get_logger().warning("direct drive: no fresh pose; stopped", throttle_duration_sec=2.0)
            self.cmd_pub.publish(cmd)
            return
        x, y, yaw = self.pose
        wps = run.waypoints
        k = min(run.drive_index, len(wps) - 1)
        gx, gy = wps[k]
        dist = math.hypot(gx - x, gy - y)
        if dist < 0.04:
            run.drive_index += 1
            self.cmd_pub.publish(cmd)
            return
        err = (math.atan2(gy - y, gx - x) - yaw + math.pi) % (2 * math.pi) - math.pi
        gap = self.ahead_blocked if self.ahead_blocked is not None else math.inf
        if abs(err) > 0.15:
            cmd.angular.z = max(-p["omega_max"], min(p["omega_max"], 3.0 * err))
        elif gap < p["stop_distance"]:
            grid = run.grid
            here = grid.cell_of((x, y))
            d = grid.robot_radius + max(gap, 0.0) + 0.05   # the obstacle; if still in this cell, the next one
            q = grid.cell_of((x + d * math.cos(yaw), y + d * math.sin(yaw)))
            while q == here and d < grid.robot_radius + gap + grid.cell_size:
                d += 0.1
                q = grid.cell_of((x + d * math.cos(yaw), y + d * math.sin(yaw)))
            self.cmd_pub.publish(cmd)
            if here is not None and q is not None and q != here and grid.state[q] == FREE \
                    and grid.state[here] == FREE:
                self.get_logger().warning(f"direct drive: obstacle {gap:.2f} m ahead, not on the map; cell "
                                          f"{tuple(int(v) for v in q)} taken as blocked")
                self._replan([q], here)
            return
        else:
            cmd.linear.x = min(p["v_max"], 1.2 * dist + 0.05, max(0.05, gap))
            cmd.angular.z = max(-p["omega_max"], min(p["omega_max"], 4.0 * err))
        self.cmd_pub.publish(cmd)

    def _on_scan(self, msg: LaserScan) -> None:
        self.scans_received += 1
        run = self.run
        if run is None or run.state != RUNNING or self.pose is None:
            return
        at = self.history.at(msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9)
        if at is None:   # no pose near the scan's stamp: placing it would invent obstacles
            return
        x, y, yaw, _ = at
        try:
            result = run.on_laser((x, y, yaw), tuple(self.params["laser_mount"]), msg.ranges, msg.angle_min,
                                  msg.angle_increment, msg.range_min, msg.range_max)
        except RkiError as exc:
            self.get_logger().warning(f"scan refused: {exc}", throttle_duration_sec=2.0)
            return
        if self.cmd_pub is not None and result.front_gap is not None:   # direct drive: stop for it
            self.ahead_blocked = result.front_gap
        if result.blocked:
            self._replan(result.blocked, run.grid.cell_of((x, y)))

    def _on_avoidance(self, msg: AvoidanceState) -> None:
        """The navigator announces a blocked way: the cell where the obstacle is becomes blocked, replan."""
        run = self.run
        t = msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9
        if math.isfinite(msg.distance) and math.isfinite(msg.bearing):
            self.last_obstacle = (t, msg.distance, msg.bearing)
        if run is None or run.state != RUNNING or not msg.blocked or self.pose is None:
            return
        seen = self.last_obstacle
        if t - self.t_blocked_replan < 5.0 or seen is None or t - seen[0] > 10.0:
            return   # the obstacle was seen last more than 10 s ago: nothing to mark
        _, distance, bearing = seen
        grid: CoverageGrid = run.grid
        x, y, yaw = self.pose
        here = grid.cell_of((x, y))
        reach = grid.robot_radius + max(0.0, distance) + 0.1
        q = grid.cell_of((x + reach * math.cos(yaw + bearing), y + reach * math.sin(yaw + bearing)))
        if here is None or q is None or q == here or grid.state[q] != FREE or grid.state[here] != FREE:
            return
        self.t_blocked_replan = t
        self.get_logger().warning(f"coverage of {run.region}: the navigator reports the way blocked "
                                  f"{distance:.2f} m ahead; cell {tuple(int(v) for v in q)} taken as blocked")
        self._replan([q], here)

    def _replan(self, cells: list, here) -> None:
        """Mark discovered cells blocked and plan the rest from the robot's cell, driven cells critical."""
        run = self.run
        if not run.replan(cells, here):
            self.get_logger().error(f"coverage of {run.region}: {len(cells)} more cells found blocked after "
                                    f"{run.replans} replans; stopping")
            if self.plan_pub is not None:
                self.plan_pub.publish(path_msg(np.array([self.pose[:2]]), self.params["frame_id"],
                                               self.get_clock().now().to_msg()))
            return
        self._send_path()
        self.get_logger().info(f"coverage of {run.region}: obstacle found in cells "
                               f"{[tuple(int(v) for v in q) for q in cells]}; replan {run.replans}: "
                               f"{len(run.plan.cells)} path cells, {run.cells_to_go} cells to go")

    def _start_point(self, grid: CoverageGrid, start, strict: bool) -> tuple[float, float]:
        """The start itself, or (not strict: the robot's own pose) the nearest FREE cell's centre."""
        try:
            grid.start_cell(start)
            return (float(start[0]), float(start[1]))
        except StartCellBlocked:
            if strict:
                raise
        free = np.argwhere(grid.free)
        if not len(free):
            raise StartCellBlocked(f"region has no FREE cell for the start ({start[0]:.2f}, {start[1]:.2f})",
                                   (float(start[0]), float(start[1])), None)
        centres = grid.centres(free)
        d = np.hypot(centres[:, 0] - start[0], centres[:, 1] - start[1])
        k = int(np.argmin(d))
        if d[k] > 2.0 * grid.cell_size:
            raise StartCellBlocked(f"the robot at ({start[0]:.2f}, {start[1]:.2f}) is {d[k]:.2f} m from the nearest "
                                   f"FREE cell of the region; drive into the region first",
                                   (float(start[0]), float(start[1])), None)
        self.get_logger().info(f"robot at ({start[0]:.2f}, {start[1]:.2f}) is not in a FREE cell; "
                               f"starting from the nearest one, {d[k]:.2f} m away")
        return (float(centres[k, 0]), float(centres[k, 1]))

    # ------------------------------------------------------------------ progress
    def _progress(self) -> CoverageProgress:
        run = self.run
        msg = CoverageProgress()
        msg.header.stamp = self.get_clock().now().to_msg()
        msg.header.frame_id = self.params["frame_id"]
        if run is None:
            msg.state = CoverageProgress.STATE_IDLE
            return msg
        m, n = run.metrics, run.counts()
        msg.region = run.region
        msg.state = STATES[run.state]
        msg.cells_reachable = n["reachable"]
        msg.cells_covered = n["covered"]
        msg.cells_blocked = n["blocked"]   # mapped and discovered
        msg.cells_unreachable = n["unreachable"]
        msg.fraction = msg.cells_covered / max(1, msg.cells_reachable)
        msg.escapes = int(m.escapes)
        msg.turns = int(m.turns)
        msg.path_length = n["driven"]
        return msg

    def _publish_progress(self) -> None:
        if self.run is not None:
            self.progress_pub.publish(self._progress())


NODE_CLASS = CoverageNode


def main(args: list[str] | None = None) -> int:
    """Entry point of ``coverage_node``."""
    return run_node(CoverageNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
