"""Node tests of topology_node: rclpy in this process, real topics and services."""
from __future__ import annotations

import pytest
from rclpy.node import Node
from rclpy.parameter import Parameter
from rki_msgs.msg import TopoGraph
from rki_msgs.srv import PlanRoute

from rki_mobile.nodes.topology_node import GRAPH_QOS, TopologyNode

pytestmark = pytest.mark.ros


def call(spin_until, nodes, client, request):
    assert spin_until(nodes, client.service_is_ready, 5.0), "plan_route never became ready"
    future = client.call_async(request)
    assert spin_until(nodes, future.done, 5.0), "plan_route did not answer"
    return future.result()


@pytest.fixture
def pair(rclpy_context):
    topo = TopologyNode(context=rclpy_context)
    probe = Node("probe", context=rclpy_context)
    yield topo, probe
    probe.destroy_node()
    topo.destroy_node()


def test_late_subscriber_gets_the_graph(pair, spin_until):
    """A subscriber created after start-up still receives the transient-local graph."""
    topo, probe = pair
    got: list[TopoGraph] = []
    probe.create_subscription(TopoGraph, "topo_graph", got.append, GRAPH_QOS)
    assert spin_until([topo, probe], lambda: bool(got))
    assert {n.name for n in got[0].nodes} >= {"Room23", "Corridor22", "Elevator2", "Corridor1", "Room12"}
    assert got[0].header.frame_id == "map"


def test_route_service_answers_the_lecture_route(pair, spin_until):
    """plan_route returns Room23 -> Corridor22 -> Elevator2 -> Corridor1 -> Room12 with its edges."""
    topo, probe = pair
    client = probe.create_client(PlanRoute, "plan_route")
    res = call(spin_until, [topo, probe], client, PlanRoute.Request(start="Room23", goal="Room12"))
    assert res.error_code == PlanRoute.Response.ERROR_NONE, res.error_message
    assert list(res.route) == ["Room23", "Corridor22", "Elevator2", "Corridor1", "Room12"]
    assert len(res.edges) == 4 and res.cost > 0


def test_bad_requests_get_error_codes_and_node_survives(pair, spin_until):
    """Unknown names, unknown methods and unreachable goals answer with codes; a good request still works after."""
    topo, probe = pair
    client = probe.create_client(PlanRoute, "plan_route")
    nodes = [topo, probe]
    res = call(spin_until, nodes, client, PlanRoute.Request(start="Nowhere", goal="Room12"))
    assert res.error_code == PlanRoute.Response.ERROR_UNKNOWN_NODE and "Room23" in res.error_message
    res = call(spin_until, nodes, client, PlanRoute.Request(start="Room23", goal="Room12", method="bfs"))
    assert res.error_code == PlanRoute.Response.ERROR_INVALID_INPUT and "dfs" in res.error_message
    res = call(spin_until, nodes, client, PlanRoute.Request(start="Room23", goal="Room12",
                                                            closed_edges=["door_Elevator1_Corridor1"]))
    assert res.error_code == PlanRoute.Response.ERROR_UNREACHABLE and "reachable" in res.error_message
    res = call(spin_until, nodes, client, PlanRoute.Request(start="Room23", goal="Room12", method="dfs"))
    assert res.error_code == PlanRoute.Response.ERROR_NONE and res.route[-1] == "Room12"


def test_default_method_parameter_is_validated(pair):
    """Setting default_method to an unknown value is refused with a reason; a valid one is taken."""
    topo, _ = pair
    result = topo.set_parameters([Parameter("default_method", value="astar")])[0]
    assert not result.successful and "dfs" in result.reason
    assert topo.set_parameters([Parameter("default_method", value="dfs")])[0].successful
    assert topo.params["default_method"] == "dfs"


def test_missing_graph_file_stops_start_up_with_the_path(rclpy_context, tmp_path):
    """A graph_file that does not exist raises ValueError naming the file."""
    missing = tmp_path / "nope.yaml"
    with pytest.raises(ValueError, match="nope.yaml"):
        TopologyNode(context=rclpy_context,
                     parameter_overrides=[Parameter("graph_file", value=str(missing))])


def test_malformed_graph_file_names_the_entry(rclpy_context, tmp_path):
    """A graph_file with a bad edge raises ValueError naming file and entry."""
    bad = tmp_path / "bad.yaml"
    bad.write_text("nodes: [{name: A, kind: room}]\nedges: [{from: A, to: B, type: door, cost: 1}]\n")
    with pytest.raises(ValueError, match=r"bad.yaml: edges\[0\]: unknown node 'B'"):
        TopologyNode(context=rclpy_context, parameter_overrides=[Parameter("graph_file", value=str(bad))])


def test_building_file_gives_the_lecture_route(rclpy_context, spin_until):
    """With building_file = the simulator's world the route service answers the lecture's route."""
    from pathlib import Path
    world = Path(__file__).resolve().parents[2] / "rki_sim_bridge" / "rki_sim_bridge" / "worlds" / "lecture_building.yaml"
    topo = TopologyNode(context=rclpy_context, parameter_overrides=[Parameter("building_file", value=str(world))])
    probe = Node("probe", context=rclpy_context)
    client = probe.create_client(PlanRoute, "plan_route")
    res = call(spin_until, [topo, probe], client, PlanRoute.Request(start="Room23", goal="Room12"))
    assert list(res.route) == ["Room23", "Corridor22", "Elevator2", "Corridor1", "Room12"]
