"""topology_node: the topological world model and the route service (lecture 2.3, 2.4).

Loads a semantic building description (nodes, typed edges, facts), publishes
it as rki_msgs/TopoGraph (transient-local, so late subscribers get it) and
answers rki_msgs/PlanRoute with the lecture's depth-first search or the
shortest route. Later stages add the graph derived from the line map.
"""
from __future__ import annotations

from importlib import resources
from pathlib import Path

import yaml
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rki_msgs.msg import TopoGraph
from rki_msgs.srv import PlanRoute

from rki_mobile.conversions import edge_to_msg, map_to_msg
from rki_mobile.core.errors import InvalidInput, NoPathFound, UnknownName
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
]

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
        self.graph_pub = self.create_publisher(TopoGraph, "topo_graph", GRAPH_QOS)
        self.route_srv = self.create_service(PlanRoute, "plan_route", self._on_plan_route)
        self._publish_graph()
        self.get_logger().info(
            f"topological map: {len(self.topo.nodes)} nodes, {len(self.topo.edges)} edges, "
            f"{len(self.topo.facts)} facts; serving 'plan_route'")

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
