"""path_planner_node: the geometric planners of lecture 2.4 as one path service.

Builds a polygonal map per floor from the world map (rki_msgs/PolygonMap:
walls and mapped obstacles; obstacles that are not on the map stay unknown to
it) or from the line map (rki_msgs/LineMap: every line a wall), and answers
rki_msgs/PlanPath with the planner asked for: the visibility graph (shortest
path), depth-first search on it, the Voronoi roadmap (maximum clearance, with
the lecture's retraction), exact cell decomposition (trapezoids), approximate
cell decomposition on a uniform grid or a quadtree, or the potential method
(a local minimum is answered as such). The robot's radius grows the
obstacles. Each successful plan is also published on ``plan``.
"""
from __future__ import annotations

import math
import time

import numpy as np
from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import Path
from rclpy.node import Node
from rki_msgs.msg import LineMap, PolygonMap as PolygonMapMsg
from rki_msgs.srv import PlanPath

from rki_mobile.conversions import floor_geometry, pose_xy_yaw
from rki_mobile.core.errors import GoalBlocked, InvalidInput, LocalMinimum, NoPathFound, RkiError, StartBlocked
from rki_mobile.core.planning import PLANNERS, PolygonMap
from rki_mobile.nodes.topology_node import GRAPH_QOS
from rki_mobile.ros_params import Param, declare_all
from rki_mobile.spin import run_node

#: Names accepted in requests besides the planners' own (the names in PlanPath.srv's comment).
ALIASES = {"visibility_graph": "visibility", "dfs": "visibility_dfs", "exact_cells": "cells_exact",
           "potential_field": "potential"}
PARAMS = [
    Param("map_source", "world_map", "Where the map comes from: world_map (rki_msgs/PolygonMap) or line_map "
          "(rki_msgs/LineMap).", read_only=True),
    Param("robot_radius", 0.3, "Radius by which obstacles are grown when a request gives none [m] "
          "(the robot's 0.25 m plus a margin).", 0.0, 5.0),
    Param("default_planner", "visibility", "Planner used when a request leaves it empty.", read_only=False),
    Param("map_margin", 0.5, "Line maps: margin added around the lines' extent as the map bounds [m].", 0.0, 100.0),
    Param("frame_id", "map", "Frame of the maps and paths.", read_only=True),
]


def maps_from_polygon_msg(msg: PolygonMapMsg) -> dict[int, PolygonMap]:
    """One PolygonMap per floor from walls and mapped obstacles (bounds = their extent).

    Raises:
        InvalidInput: A degenerate or self-intersecting polygon (named).
    """
    out = {}
    for floor, (walls, obstacles) in floor_geometry(msg).items():
        if not walls and not obstacles:
            continue
        pts = np.array([c for w in walls for c in (w[:2], w[2:])] + [c for o in obstacles for c in o])
        lo, hi = pts.min(axis=0), pts.max(axis=0)
        try:
            out[floor] = PolygonMap.create((lo[0], lo[1], hi[0], hi[1]), obstacles, walls)
        except InvalidInput as exc:
            raise InvalidInput(f"world_map floor {floor}: {exc}") from exc
    return out


def map_from_line_msg(msg: LineMap, margin: float) -> dict[int, PolygonMap]:
    """A PolygonMap of the line map's floor: every line a wall, bounds = extent + margin."""
    walls = [(ln.start.x, ln.start.y, ln.end.x, ln.end.y) for ln in msg.lines
             if math.hypot(ln.end.x - ln.start.x, ln.end.y - ln.start.y) > 1e-6]
    if not walls:
        return {}
    pts = np.array([c for w in walls for c in (w[:2], w[2:])])
    lo, hi = pts.min(axis=0) - margin, pts.max(axis=0) + margin
    return {msg.floor: PolygonMap.create((lo[0], lo[1], hi[0], hi[1]), [], walls)}


def path_to_msg(path: np.ndarray, frame_id: str, stamp) -> Path:
    """A polyline (N, 2) [m] as nav_msgs/Path, each pose facing along the next segment."""
    msg = Path()
    msg.header.frame_id = frame_id
    msg.header.stamp = stamp
    for i, (x, y) in enumerate(path):
        j = min(i + 1, len(path) - 1)
        k = j - 1 if j == i else i
        yaw = math.atan2(path[j][1] - path[k][1], path[j][0] - path[k][0])
        ps = PoseStamped()
        ps.header = msg.header
        ps.pose = pose_xy_yaw(float(x), float(y), yaw)
        msg.poses.append(ps)
    return msg


class PathPlannerNode(Node):
    """Serves plan_path on the current map."""

    def __init__(self, **kwargs) -> None:
        super().__init__("path_planner", **kwargs)
        self.params = declare_all(self, PARAMS)
        if self.params["map_source"] not in ("world_map", "line_map"):
            raise ValueError(f"map_source '{self.params['map_source']}' must be world_map or line_map")
        self.maps: dict[int, PolygonMap] = {}
        if self.params["map_source"] == "world_map":
            self.create_subscription(PolygonMapMsg, "world_map", self._on_world_map, GRAPH_QOS)
        else:
            self.create_subscription(LineMap, "line_map", self._on_line_map, GRAPH_QOS)
        self.plan_pub = self.create_publisher(Path, "plan", GRAPH_QOS)
        self.create_service(PlanPath, "plan_path", self._on_plan_path)
        self.get_logger().info(f"planners: {', '.join(PLANNERS)}; map from '{self.params['map_source']}'")

    def _on_world_map(self, msg: PolygonMapMsg) -> None:
        try:
            self.maps = maps_from_polygon_msg(msg)
        except RkiError as exc:
            self.get_logger().error(f"world_map refused, keeping the previous map: {exc}")
            return
        self.get_logger().info(f"map: floors {sorted(self.maps)}")

    def _on_line_map(self, msg: LineMap) -> None:
        try:
            self.maps.update(map_from_line_msg(msg, self.params["map_margin"]))
        except RkiError as exc:
            self.get_logger().error(f"line_map refused, keeping the previous map: {exc}",
                                    throttle_duration_sec=5.0)

    def _on_plan_path(self, req: PlanPath.Request, res: PlanPath.Response) -> PlanPath.Response:
        name = req.planner or self.params["default_planner"]
        name = ALIASES.get(name, name)
        codes = PlanPath.Response
        if name not in PLANNERS:
            return self._refuse(res, codes.ERROR_UNKNOWN_PLANNER, f"unknown planner '{req.planner}'; valid: "
                                f"{', '.join(list(PLANNERS) + list(ALIASES))}")
        if req.floor not in self.maps:
            return self._refuse(res, codes.ERROR_NO_MAP, f"no map of floor {req.floor} (yet); maps of floors "
                                f"{sorted(self.maps)}")
        start = (req.start.pose.position.x, req.start.pose.position.y)
        goal = (req.goal.pose.position.x, req.goal.pose.position.y)
        radius = req.robot_radius if req.robot_radius > 0.0 else self.params["robot_radius"]
        t0 = time.perf_counter()
        try:
            result = PLANNERS[name](self.maps[req.floor], start, goal, radius)
        except StartBlocked as exc:
            code = codes.ERROR_GOAL_BLOCKED if isinstance(exc, GoalBlocked) else codes.ERROR_START_BLOCKED
            return self._refuse(res, code, str(exc))
        except LocalMinimum as exc:
            return self._refuse(res, codes.ERROR_LOCAL_MINIMUM, str(exc))
        except NoPathFound as exc:
            return self._refuse(res, codes.ERROR_NO_PATH, str(exc))
        except InvalidInput as exc:
            return self._refuse(res, codes.ERROR_INVALID_INPUT, str(exc))
        res.planning_time = time.perf_counter() - t0
        res.error_code = codes.ERROR_NONE
        res.path = path_to_msg(result.path, self.params["frame_id"], self.get_clock().now().to_msg())
        res.length, res.min_clearance = float(result.length), float(result.min_clearance)
        self.plan_pub.publish(res.path)
        self.get_logger().info(f"{name}: {len(result.path)} poses, {result.length:.2f} m, clearance "
                               f"{result.min_clearance:.2f} m, {res.planning_time * 1e3:.0f} ms")
        return res

    def _refuse(self, res: PlanPath.Response, code: int, message: str) -> PlanPath.Response:
        res.error_code, res.error_message = code, message
        self.get_logger().warning(f"plan_path refused: {message}", throttle_duration_sec=1.0)
        return res


NODE_CLASS = PathPlannerNode


def main(args: list[str] | None = None) -> int:
    """Entry point of ``path_planner_node``."""
    return run_node(PathPlannerNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
