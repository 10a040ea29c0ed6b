"""topology_node: the topological world model and the route service (lecture 2.3, 2.4).

Loads a semantic building description (nodes, typed edges, facts), publishes
it as rki_msgs/TopoGraph (transient-local, so late subscribers get it) and
answers rki_msgs/PlanRoute with the lecture's depth-first search or the
shortest route.

Teach-in (lecture 2.3, the third way to a world model): while a person drives
the robot, ``add_place`` (rki_msgs/AddPlace) stores the robot's current pose
(``pose``), floor and scan under a name; the place becomes a node of kind
"place" of the map, joined to the region it lies in, with the fact
(place, "in", region), so that a route or a goal may name it ("go to the
coffee machine"). The map is published again after each place. With
``places_file`` the places are kept in a YAML file and loaded at start-up.
"""
from __future__ import annotations

import math
from importlib import resources
from pathlib import Path

import numpy as np
import yaml
from geometry_msgs.msg import PoseWithCovarianceStamped
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy, qos_profile_sensor_data
from rki_msgs.msg import PolygonMap, TopoGraph
from rki_msgs.srv import AddPlace, PlanRoute
from sensor_msgs.msg import LaserScan
from std_msgs.msg import Int32

from rki_mobile.conversions import (edge_to_msg, map_to_msg, node_to_msg, region_at, regions_from_polygon_msg,
                                   yaw_of)
from rki_mobile.core.errors import InvalidInput, NoPathFound, UnknownName
from rki_mobile.core.geometry2d import Pose2D
from rki_mobile.core.lines.teach_in import TeachIn
from rki_mobile.core.topology import TopologicalMap, map_from_dict, topology_from_building
from rki_mobile.ros_params import Param, declare_all
from rki_mobile.spin import run_node

PARAMS = [
    Param("graph_file", "",
          "Topological map (YAML: nodes, edges, facts). Empty: the lecture building shipped with rki_mobile "
          "(unless building_file is set). A missing or malformed file stops start-up with the reason.",
          read_only=True),
    Param("building_file", "",
          "Semantic building description in the world format (regions, doors, elevators, objects) to derive "
          "the map from; used when graph_file is empty.", read_only=True),
    Param("speed", 0.5, "Travel speed for the edge costs derived from a building_file [m/s].", 0.01, 10.0,
          read_only=True),
    Param("frame_id", "map", "Frame of the node and door positions in the published graph.", read_only=True),
    Param("default_method", "shortest",
          "Route method used when a request leaves 'method' empty: 'shortest' (Dijkstra over edge "
          "costs) or 'dfs' (the lecture's depth-first search)."),
    Param("teach_in", True, "Offer add_place (teach-in of named places from pose, floor and scan).",
          read_only=True),
    Param("places_file", "", "YAML file the taught places are kept in (loaded at start-up if it exists, "
          "rewritten after each place); empty keeps them in memory only.", read_only=True),
]
LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)

GRAPH_QOS = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)


def load_graph_file(path: str) -> TopologicalMap:
    """Load a building description; ``""`` loads the lecture building.

    Raises:
        InvalidInput: The file is missing, not YAML, or an entry is wrong (named).
    """
    if not path:
        source = resources.files("rki_mobile") / "data" / "lecture_building_topology.yaml"
        text, name = source.read_text(), "lecture_building_topology.yaml"
    else:
        file = Path(path)
        if not file.is_file():
            raise InvalidInput(f"graph_file '{path}' does not exist")
        text, name = file.read_text(), str(file)
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise InvalidInput(f"{name}: not valid YAML: {exc}") from exc
    return map_from_dict(data, name)


def load_building_file(path: str, speed: float) -> TopologicalMap:
    """Derive the map from a building description in the world format.

    Raises:
        InvalidInput: The file is missing, not YAML, or an entry is wrong (named).
    """
    file = Path(path)
    if not file.is_file():
        raise InvalidInput(f"building_file '{path}' does not exist")
    try:
        data = yaml.safe_load(file.read_text())
    except yaml.YAMLError as exc:
        raise InvalidInput(f"{file}: not valid YAML: {exc}") from exc
    return topology_from_building(data, str(file), speed)


class TopologyNode(Node):
    """Publishes the topological map and serves routes on it."""

    def __init__(self, **kwargs) -> None:
        super().__init__("topology", **kwargs)
        self.params = declare_all(self, PARAMS)
        self.add_on_set_parameters_callback(self._on_set_parameters)
        if self.params["graph_file"] or not self.params["building_file"]:
            self.topo = load_graph_file(self.params["graph_file"])
        else:
            self.topo = load_building_file(self.params["building_file"], self.params["speed"])
        self.base = self.topo
        self.teach = TeachIn()
        self.pose = None
        self.scan = None
        self.floor = None
        self.regions: list[tuple[str, int, np.ndarray]] = []
        self.graph_pub = self.create_publisher(TopoGraph, "topo_graph", GRAPH_QOS)
        self.route_srv = self.create_service(PlanRoute, "plan_route", self._on_plan_route)
        if self.params["teach_in"]:
            self._load_places()
            self.create_subscription(PoseWithCovarianceStamped, "pose", self._on_pose, 10)
            self.create_subscription(LaserScan, "scan", self._on_scan, qos_profile_sensor_data)
            self.create_subscription(Int32, "floor", self._on_floor, LATCHED)
            self.create_subscription(PolygonMap, "world_map", self._on_world_map, GRAPH_QOS)
            self.create_service(AddPlace, "add_place", self._on_add_place)
        self._publish_graph()
        self.get_logger().info(
            f"topological map: {len(self.topo.nodes)} nodes, {len(self.topo.edges)} edges, "
            f"{len(self.topo.facts)} facts; serving 'plan_route'")

    # ------------------------------------------------------------------ teach-in
    def _on_pose(self, msg: PoseWithCovarianceStamped) -> None:
        p = msg.pose.pose
        self.pose = (Pose2D(p.position.x, p.position.y, yaw_of(p)),
                     msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9)

    def _on_scan(self, msg: LaserScan) -> None:
        self.scan = msg

    def _on_floor(self, msg: Int32) -> None:
        self.floor = int(msg.data)

    def _on_world_map(self, msg: PolygonMap) -> None:
        self.regions = regions_from_polygon_msg(msg)

    def _region_at(self, floor: int, x: float, y: float) -> str:
        """The world map's region containing (x, y), else the nearest room/corridor node of the floor."""
        name = region_at(self.regions, floor, x, y, self.base.nodes)
        if name is not None:
            return name
        near = [(math.hypot(n.x - x, n.y - y), n.name) for n in self.base.nodes.values()
                if n.floor == floor and n.kind in ("room", "corridor")]
        return min(near)[1] if near else ""

    def _on_add_place(self, req: AddPlace.Request, res: AddPlace.Response) -> AddPlace.Response:
        def refuse(code: int, text: str) -> AddPlace.Response:
            res.error_code, res.error_message = code, text
            self.get_logger().error(f"place '{req.name}' refused: {text}")
            return res
        if self.pose is None or self.floor is None:
            return refuse(res.ERROR_NO_POSE, "no robot pose or floor yet (topics pose, floor)")
        pose, stamp = self.pose
        if req.name in self.base.nodes or req.name in {p.name for p in self.teach.places}:
            return refuse(res.ERROR_DUPLICATE_NAME, f"'{req.name}' is already a node of the map")
        region = req.region or self._region_at(self.floor, pose.x, pose.y)
        if region and region not in self.base.nodes:
            return refuse(res.ERROR_INVALID_INPUT, f"region '{region}' is not a node of the map")
        if not region:
            return refuse(res.ERROR_INVALID_INPUT, f"no region found for ({pose.x:.2f}, {pose.y:.2f}) on floor "
                                                   f"{self.floor}; name one")
        scan = self.scan
        ranges = list(scan.ranges) if scan is not None else []
        try:
            place = self.teach.record(req.name, pose, ranges, scan.angle_min if scan else 0.0,
                                      scan.angle_increment if scan else 0.0, stamp, self.floor, region)
            topo = self.teach.to_topological_map(self.base)
        except InvalidInput as exc:
            if req.name in {p.name for p in self.teach.places}:
                self.teach.remove(req.name)
            return refuse(res.ERROR_INVALID_INPUT, str(exc))
        self.topo = topo
        self._save_places()
        self._publish_graph()
        res.error_code = res.ERROR_NONE
        res.node = node_to_msg(self.topo.nodes[place.name])
        self.get_logger().info(f"place '{place.name}' taught at ({pose.x:.2f}, {pose.y:.2f}, "
                               f"{math.degrees(pose.theta):.0f} deg) on floor {self.floor} in {region}"
                               f"{'' if scan else ' (no scan yet)'}")
        return res

    def _load_places(self) -> None:
        path = self.params["places_file"]
        if not path or not Path(path).is_file():
            return
        try:
            data = yaml.safe_load(Path(path).read_text()) or {}
            for e in data.get("places", []):
                self.teach.record(str(e["name"]), Pose2D(float(e["x"]), float(e["y"]), float(e["yaw"])),
                                  [math.inf if r is None else float(r) for r in e.get("ranges", [])],
                                  float(e.get("angle_min", 0.0)),
                                  float(e.get("angle_increment", 0.0)), float(e.get("stamp", 0.0)),
                                  int(e["floor"]), str(e.get("region", "")))
            self.topo = self.teach.to_topological_map(self.base)
        except (yaml.YAMLError, KeyError, TypeError, ValueError) as exc:
            raise ValueError(f"places_file '{path}': {exc.__class__.__name__}: {exc}") from exc
        self.get_logger().info(f"{len(self.teach.places)} taught places loaded from {path}")

    def _save_places(self) -> None:
        path = self.params["places_file"]
        if not path:
            return
        places = [{"name": p.name, "floor": p.floor, "x": p.pose.x, "y": p.pose.y, "yaw": p.pose.theta,
                   "region": p.region, "stamp": p.stamp, "angle_min": p.angle_min,
                   "angle_increment": p.angle_increment,
                   "ranges": [float(r) if math.isfinite(r) else None for r in p.ranges]} for p in self.teach.places]
        tmp = Path(path).with_suffix(".tmp")
        tmp.write_text(yaml.safe_dump({"places": places}, sort_keys=False))
        tmp.replace(path)

    def _publish_graph(self) -> None:
        msg = map_to_msg(self.topo, self.params["frame_id"])
        msg.header.stamp = self.get_clock().now().to_msg()
        self.graph_pub.publish(msg)

    def _on_set_parameters(self, params):
        from rcl_interfaces.msg import SetParametersResult
        for p in params:
            if p.name == "default_method" and p.value not in ("shortest", "dfs"):
                return SetParametersResult(successful=False,
                                           reason=f"default_method '{p.value}' must be 'shortest' or 'dfs'")
        for p in params:
            self.params[p.name] = p.value
        return SetParametersResult(successful=True)

    def _on_plan_route(self, request: PlanRoute.Request, response: PlanRoute.Response) -> PlanRoute.Response:
        method = request.method or self.params["default_method"]
        try:
            route = self.topo.route(request.start, request.goal, method, list(request.closed_edges))
        except UnknownName as exc:
            response.error_code, response.error_message = PlanRoute.Response.ERROR_UNKNOWN_NODE, str(exc)
        except InvalidInput as exc:
            response.error_code, response.error_message = PlanRoute.Response.ERROR_INVALID_INPUT, str(exc)
        except NoPathFound as exc:
            response.error_code, response.error_message = PlanRoute.Response.ERROR_UNREACHABLE, str(exc)
        else:
            response.error_code = PlanRoute.Response.ERROR_NONE
            response.route = list(route.nodes)
            response.edges = [edge_to_msg(e) for e in route.edges]
            response.cost = float(route.cost)
            self.get_logger().info(f"route {request.start} -> {request.goal} ({method}): "
                                   f"{' -> '.join(route.nodes)}, cost {route.cost:.1f} s")
            return response
        self.get_logger().warning(f"route {request.start!r} -> {request.goal!r} refused: {response.error_message}",
                                  throttle_duration_sec=1.0)
        return response


NODE_CLASS = TopologyNode


def main(args: list[str] | None = None) -> int:
    """Entry point of ``topology_node``."""
    return run_node(TopologyNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
