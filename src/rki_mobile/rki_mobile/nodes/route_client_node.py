"""route_client_node: ask the route service for a route and print it, then exit.

A one-shot client for scripts and demos: it waits for the topological map
(rki_msgs/TopoGraph, transient-local) and for the ``plan_route`` service,
requests the route from ``start`` to ``goal`` and logs the answer. It exits
with 0 when a route was found and 1 otherwise (error, or nothing answered
within ``timeout_s``).
"""
from __future__ import annotations

from rclpy.node import Node
from rki_msgs.msg import TopoGraph
from rki_msgs.srv import PlanRoute

from rki_mobile.nodes.topology_node import GRAPH_QOS
from rki_mobile.ros_params import Param, declare_all
from rki_mobile.spin import run_node

PARAMS = [
    Param("start", "Room23", "Name of the start node of the route.", read_only=True),
    Param("goal", "Room12", "Name of the goal node, or of an object of the semantic map.", read_only=True),
    Param("method", "shortest", "Route method: 'shortest' or 'dfs'.", read_only=True),
    Param("timeout_s", 10.0, "Give up (exit 1) when graph and answer have not arrived within this time [s].",
          0.1, 600.0, read_only=True),
]


class RouteClientNode(Node):
    """Requests one route and records the outcome in ``exit_code``."""

    def __init__(self, **kwargs) -> None:
        super().__init__("route_client", **kwargs)
        self.params = declare_all(self, PARAMS)
        self.exit_code: int | None = None
        self.graph: TopoGraph | None = None
        self.client = self.create_client(PlanRoute, "plan_route")
        self.create_subscription(TopoGraph, "topo_graph", self._on_graph, GRAPH_QOS)
        self._future = None
        self._t0 = self.get_clock().now()
        self.create_timer(0.05, self._tick)

    def _on_graph(self, msg: TopoGraph) -> None:
        if self.graph is None:
            kinds = sorted({e.type for e in msg.edges})
            self.get_logger().info(f"received topological map: {len(msg.nodes)} nodes, {len(msg.edges)} edges "
                                   f"(edge types {kinds}), {len(msg.facts)} facts")
        self.graph = msg

    def _tick(self) -> None:
        if self.exit_code is not None:
            return
        elapsed = (self.get_clock().now() - self._t0).nanoseconds * 1e-9
        if elapsed > self.params["timeout_s"]:
            missing = "the topological map" if self.graph is None else "an answer from 'plan_route'"
            self.get_logger().error(f"no {missing} within {self.params['timeout_s']} s")
            self.exit_code = 1
            return
        if self.graph is None or self._future is not None or not self.client.service_is_ready():
            return
        request = PlanRoute.Request(start=self.params["start"], goal=self.params["goal"],
                                    method=self.params["method"])
        self._future = self.client.call_async(request)
        self._future.add_done_callback(self._on_answer)

    def _on_answer(self, future) -> None:
        response: PlanRoute.Response = future.result()
        if response.error_code == PlanRoute.Response.ERROR_NONE:
            self.get_logger().info(f"route {self.params['start']} -> {self.params['goal']}: "
                                   f"{' -> '.join(response.route)} (cost {response.cost:.1f} s)")
            self.exit_code = 0
        else:
            self.get_logger().error(f"route refused (error {response.error_code}): {response.error_message}")
            self.exit_code = 1


NODE_CLASS = RouteClientNode


def main(args: list[str] | None = None) -> int:
    """Entry point of ``route_client_node``."""
    return run_node(RouteClientNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
