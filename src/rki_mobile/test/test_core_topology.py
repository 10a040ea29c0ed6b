"""Core tests of the topological map and route planning (no ROS)."""
from __future__ import annotations

import ast
import math
from importlib import resources
from pathlib import Path

import pytest
import yaml

from rki_mobile.core.errors import InvalidInput, NoPathFound, UnknownName
from rki_mobile.core.topology import TopoEdge, TopologicalMap, TopoNode, map_from_dict

CORE = Path(__file__).resolve().parents[1] / "rki_mobile" / "core"


def lecture_building() -> TopologicalMap:
    text = (resources.files("rki_mobile") / "data" / "lecture_building_topology.yaml").read_text()
    return map_from_dict(yaml.safe_load(text), "lecture_building_topology.yaml")


def chain(*names: str, extra: tuple[tuple[str, str, float], ...] = ()) -> TopologicalMap:
    topo = TopologicalMap()
    for n in sorted(set(names) | {x for e in extra for x in e[:2]}):
        topo.add_node(TopoNode(n, "room", 0))
    for a, b in zip(names, names[1:]):
        topo.add_edge(TopoEdge(a, b, "door", 1.0))
    for a, b, c in extra:
        topo.add_edge(TopoEdge(a, b, "door", c))
    return topo


def test_lecture_route_room23_to_room12():
    """The shortest route is the lecture's Room23 -> Corridor22 -> Elevator2 -> Corridor1 -> Room12."""
    route = lecture_building().route_shortest("Room23", "Room12")
    assert route.nodes == ("Room23", "Corridor22", "Elevator2", "Corridor1", "Room12")
    assert [e.type for e in route.edges] == ["door", "elevator", "elevator", "door"]
    assert route.cost == pytest.approx(sum(e.cost for e in route.edges))


def test_dfs_backtracks_out_of_a_dead_end():
    """DFS enters the dead end first (edge order), marks it, backtracks and then reaches the goal."""
    topo = TopologicalMap()
    for n in "ABCDG":
        topo.add_node(TopoNode(n, "room", 0))
    for a, b in (("A", "B"), ("B", "C"), ("B", "D"), ("D", "G")):
        topo.add_edge(TopoEdge(a, b, "door", 1.0))
    route = topo.route_dfs("A", "G")
    assert route.nodes == ("A", "B", "D", "G")
    assert route.expanded == 5  # A, B, C (dead end), D, G


def test_dfs_route_need_not_be_shortest():
    """DFS follows edge order and returns a longer route where Dijkstra finds the short one."""
    topo = chain("A", "B", "C", "G", extra=(("A", "G", 1.0),))
    assert topo.route_dfs("A", "G").nodes == ("A", "B", "C", "G")
    assert topo.route_shortest("A", "G").nodes == ("A", "G")


def test_dfs_never_revisits_a_marked_node():
    """On a cycle DFS terminates and each node appears at most once in the route."""
    topo = chain("A", "B", "C", "D", extra=(("D", "A", 1.0), ("B", "D", 1.0)))
    route = topo.route_dfs("A", "D")
    assert len(set(route.nodes)) == len(route.nodes)


def test_shortest_uses_costs_not_hops():
    """Dijkstra prefers two cheap edges over one expensive edge."""
    topo = chain("A", "B", "C", extra=(("A", "C", 5.0),))
    route = topo.route_shortest("A", "C")
    assert route.nodes == ("A", "B", "C") and route.cost == pytest.approx(2.0)


def test_closed_door_forces_the_connecting_door():
    """With Room12's corridor door closed the route enters Room12 through Room11."""
    route = lecture_building().route_shortest("Room23", "Room12", closed=["door_Room12_Corridor1"])
    assert route.nodes[-2:] == ("Room11", "Room12")


def test_unreachable_goal_lists_reachable_nodes():
    """A goal behind closed edges raises NoPathFound naming what is reachable."""
    topo = lecture_building()
    with pytest.raises(NoPathFound, match="reachable: .*Room21"):
        topo.route_shortest("Room23", "Room12", closed=["door_Elevator1_Corridor1"])
    with pytest.raises(NoPathFound, match="closed edges"):
        topo.route_dfs("Room23", "Room12", closed=["door_Elevator1_Corridor1"])


def test_unknown_node_lists_valid_names():
    """An unknown start name raises UnknownName with the known names in the message."""
    with pytest.raises(UnknownName, match="unknown node 'Room99'.*Room12"):
        lecture_building().route_shortest("Room99", "Room12")


def test_unknown_closed_edge_is_rejected():
    """A closed-edge name that matches no edge is an error, not silently ignored."""
    with pytest.raises(UnknownName, match="unknown edge 'nope'"):
        lecture_building().route_shortest("Room23", "Room12", closed=["nope"])


def test_goal_may_name_an_object_of_the_semantic_layer():
    """'Paul's table' resolves to the room it stands in (lecture 2.3)."""
    route = lecture_building().route("Room23", "Paul's table", "shortest")
    assert route.nodes[-1] == "Room24"


def test_unknown_method_is_invalid_input():
    """A route method other than dfs/shortest raises InvalidInput naming the valid ones."""
    with pytest.raises(InvalidInput, match="valid: dfs, shortest"):
        lecture_building().route("Room23", "Room12", "astar")


@pytest.mark.parametrize("data, message", [
    ({"edges": []}, "missing key 'nodes'"),
    ({"nodes": [{"name": "A"}], "edges": []}, r"nodes\[0\]: missing key 'kind'"),
    ({"nodes": [{"name": "A", "kind": "hall"}], "edges": []}, r"nodes\[0\]: .*kind 'hall'"),
    ({"nodes": [{"name": "A", "kind": "room"}], "edges": [{"from": "A", "to": "B", "type": "door", "cost": 1}]},
     r"edges\[0\]: unknown node 'B'"),
    ({"nodes": [{"name": "A", "kind": "room"}, {"name": "B", "kind": "room"}],
      "edges": [{"from": "A", "to": "B", "type": "door", "cost": -1}]}, r"edges\[0\]: .*cost -1"),
    ({"nodes": [{"name": "A", "kind": "room", "x": "nan"}], "edges": []}, r"nodes\[0\]: .*not finite"),
    ({"nodes": [{"name": "A", "kind": "room"}, {"name": "A", "kind": "room"}], "edges": []},
     r"nodes\[1\]: duplicate"),
])
def test_bad_description_names_the_entry(data, message):
    """A malformed building description raises InvalidInput naming the source and the entry."""
    with pytest.raises(InvalidInput, match=message) as err:
        map_from_dict(data, "b.yaml")
    assert str(err.value).startswith("b.yaml")


def test_core_imports_no_ros():
    """No module of rki_mobile.core imports rclpy or a message package."""
    for file in CORE.glob("*.py"):
        for node in ast.walk(ast.parse(file.read_text())):
            names = [a.name for a in node.names] if isinstance(node, ast.Import) else (
                [node.module or ""] if isinstance(node, ast.ImportFrom) else [])
            for name in names:
                root = name.split(".")[0]
                assert root != "rclpy" and not root.endswith("_msgs") and not root.endswith("_srvs"), \
                    f"{file.name} imports {name}"


def test_building_description_gives_the_lecture_route_through_one_elevator_node():
    """Regions become nodes, both cabins one 'Elevator2' node, and the doors typed edges with costs."""
    from rki_mobile.core.topology import topology_from_building
    building = {
        "regions": [{"name": "Room23", "type": "room", "floor": 2, "rect": [6, 0, 12, 6]},
                    {"name": "Corridor22", "type": "corridor", "floor": 2, "rect": [0, 6, 36, 8]},
                    {"name": "CabinA", "type": "elevator", "floor": 2, "rect": [6, 8, 8, 10]},
                    {"name": "CabinB", "type": "elevator", "floor": 1, "rect": [6, 8, 8, 10]},
                    {"name": "Corridor1", "type": "corridor", "floor": 1, "rect": [0, 6, 36, 8]},
                    {"name": "Room12", "type": "room", "floor": 1, "rect": [6, 0, 12, 6]}],
        "doors": [{"name": "d23", "regions": ["Room23", "Corridor22"], "position": [9, 6], "width": 0.9},
                  {"name": "dA", "regions": ["CabinA", "Corridor22"], "position": [7, 8], "width": 1.1},
                  {"name": "dB", "regions": ["CabinB", "Corridor1"], "position": [7, 8], "width": 1.1},
                  {"name": "d12", "regions": ["Room12", "Corridor1"], "position": [9, 6], "width": 0.9}],
        "elevators": [{"name": "Elevator2", "regions": ["CabinB", "CabinA"], "delay": 8.0}],
        "objects": [{"name": "Paul's table", "region": "Room23", "pose": [9, 3, 0]}],
    }
    topo = topology_from_building(building, "b.yaml", speed=0.5)
    route = topo.route_shortest("Room23", "Room12")
    assert route.nodes == ("Room23", "Corridor22", "Elevator2", "Corridor1", "Room12")
    assert [e.type for e in route.edges] == ["door", "elevator", "elevator", "door"]
    d23 = route.edges[0]
    assert d23.cost == pytest.approx((3.0 + math.hypot(9.0, 1.0)) / 0.5)
    assert route.edges[1].cost == pytest.approx((math.hypot(11.0, 1.0) + 1.0) / 0.5 + 4.0)  # + half the delay
    assert topo.resolve("Paul's table") == "Room23"


def test_building_door_to_unknown_region_is_named():
    """A door naming a region that does not exist raises UnknownName listing the regions."""
    from rki_mobile.core.topology import topology_from_building
    with pytest.raises(UnknownName, match="unknown region 'Nowhere'"):
        topology_from_building({"regions": [{"name": "A", "type": "room", "rect": [0, 0, 1, 1]}],
                                "doors": [{"regions": ["A", "Nowhere"], "position": [1, 0]}]}, "b.yaml")
