"""Node tests of topology_node's teach-in: a named place from pose, floor and scan becomes a routable node."""
from __future__ import annotations

import math

import pytest
import yaml
from geometry_msgs.msg import Point, PoseWithCovarianceStamped
from rclpy.node import Node
from rclpy.parameter import Parameter
from rki_msgs.msg import MapPolygon, PolygonMap, TopoGraph, TopoNode
from rki_msgs.srv import AddPlace, PlanRoute
from sensor_msgs.msg import LaserScan
from std_msgs.msg import Int32

from rki_mobile.conversions import pose_xy_yaw
from rki_mobile.nodes.topology_node import GRAPH_QOS, LATCHED, TopologyNode

pytestmark = pytest.mark.ros


def rect(x0, y0, x1, y1):
    return [Point(x=float(x), y=float(y)) for x, y in ((x0, y0), (x1, y0), (x1, y1), (x0, y1))]


def call(spin_until, nodes, client, request):
    assert spin_until(nodes, client.service_is_ready, 5.0)
    future = client.call_async(request)
    assert spin_until(nodes, future.done, 5.0)
    return future.result()


def feed(probe, x, y, floor):
    """Publish a pose, the floor, a scan and the world map's region of Room12 (floor 1)."""
    pose = PoseWithCovarianceStamped()
    pose.pose.pose = pose_xy_yaw(x, y, 0.5)
    probe.create_publisher(PoseWithCovarianceStamped, "pose", 10).publish(pose)
    probe.create_publisher(Int32, "floor", LATCHED).publish(Int32(data=floor))
    probe.create_publisher(LaserScan, "scan", 10).publish(
        LaserScan(angle_min=-1.0, angle_increment=0.5, ranges=[1.0, 2.0, math.inf, 3.0, 4.0]))
    wm = PolygonMap(polygons=[MapPolygon(name="Room12", kind=MapPolygon.KIND_REGION, floor=1, closed=True,
                                         vertices=rect(6, 0, 12, 6))])
    probe.create_publisher(PolygonMap, "world_map", GRAPH_QOS).publish(wm)


def test_taught_place_is_a_node_with_a_fact_and_can_be_routed_to(rclpy_context, spin_until, tmp_path):
    """No pose: refused; then 'coffee_machine' in Room12 is added, published, routable and kept in the file."""
    places = tmp_path / "places.yaml"
    topo = TopologyNode(context=rclpy_context, parameter_overrides=[Parameter("places_file", value=str(places))])
    probe = Node("probe", context=rclpy_context)
    graphs: list[TopoGraph] = []
    probe.create_subscription(TopoGraph, "topo_graph", graphs.append, GRAPH_QOS)
    add = probe.create_client(AddPlace, "add_place")
    res = call(spin_until, [topo, probe], add, AddPlace.Request(name="coffee_machine"))
    assert res.error_code == AddPlace.Response.ERROR_NO_POSE, res.error_message
    feed(probe, 8.0, 2.0, 1)
    assert spin_until([topo, probe], lambda: topo.pose is not None and topo.floor == 1 and topo.scan is not None
                      and bool(topo.regions), 5.0)
    res = call(spin_until, [topo, probe], add, AddPlace.Request(name="coffee_machine"))
    assert res.error_code == AddPlace.Response.ERROR_NONE, res.error_message
    assert res.node.name == "coffee_machine" and res.node.kind == TopoNode.KIND_PLACE and res.node.floor == 1
    assert spin_until([topo, probe], lambda: any(n.name == "coffee_machine" for n in graphs[-1].nodes), 5.0)
    assert any(f.subject == "coffee_machine" and f.relation == "in" and f.object == "Room12" for f in graphs[-1].facts)
    route = call(spin_until, [topo, probe], probe.create_client(PlanRoute, "plan_route"),
                 PlanRoute.Request(start="Room23", goal="coffee_machine"))
    assert route.error_code == PlanRoute.Response.ERROR_NONE, route.error_message
    assert list(route.route)[-2:] == ["Room12", "coffee_machine"]
    for name, code in (("coffee_machine", AddPlace.Response.ERROR_DUPLICATE_NAME),
                       ("Room12", AddPlace.Response.ERROR_DUPLICATE_NAME), ("", AddPlace.Response.ERROR_INVALID_INPUT)):
        assert call(spin_until, [topo, probe], add, AddPlace.Request(name=name)).error_code == code, name
    assert call(spin_until, [topo, probe], add, AddPlace.Request(name="x", region="Nowhere")).error_code == \
        AddPlace.Response.ERROR_INVALID_INPUT
    stored = yaml.safe_load(places.read_text())["places"]
    assert [p["name"] for p in stored] == ["coffee_machine"] and stored[0]["region"] == "Room12"
    assert stored[0]["ranges"][2] is None and stored[0]["x"] == pytest.approx(8.0)
    topo.destroy_node()
    again = TopologyNode(context=rclpy_context, parameter_overrides=[Parameter("places_file", value=str(places))])
    assert "coffee_machine" in again.topo.nodes and again.topo.nodes["coffee_machine"].kind == "place"
    again.destroy_node()
