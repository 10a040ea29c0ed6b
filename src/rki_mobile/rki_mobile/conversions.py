"""Conversions between rki_mobile's core types and ROS messages.

This is the only module of rki_mobile that knows both the core and the message
packages; nodes call it, the core never does.
"""
from __future__ import annotations

import math

import numpy as np
from geometry_msgs.msg import Point, Pose
from rki_msgs.msg import (MapPolygon, PolygonMap, SemanticFact, TopoEdge as TopoEdgeMsg, TopoGraph,
                          TopoNode as TopoNodeMsg)

from rki_mobile.core.errors import InvalidInput
from rki_mobile.core.planning.polygon_map import points_in_polygon
from rki_mobile.core.topology import Fact, TopoEdge, TopologicalMap, TopoNode

_NODE_KIND = {"room": TopoNodeMsg.KIND_ROOM, "corridor": TopoNodeMsg.KIND_CORRIDOR,
              "elevator": TopoNodeMsg.KIND_ELEVATOR, "door": TopoNodeMsg.KIND_DOOR,
              "place": TopoNodeMsg.KIND_PLACE}
_EDGE_TYPE = {"door": TopoEdgeMsg.TYPE_DOOR, "passage": TopoEdgeMsg.TYPE_PASSAGE,
              "elevator": TopoEdgeMsg.TYPE_ELEVATOR}


def pose_xy_yaw(x: float, y: float, yaw: float) -> Pose:
    """Return a planar pose [m, m, rad] as geometry_msgs/Pose."""
    pose = Pose()
    pose.position.x, pose.position.y = float(x), float(y)
    pose.orientation.z, pose.orientation.w = math.sin(yaw / 2.0), math.cos(yaw / 2.0)
    return pose


def yaw_of(pose: Pose) -> float:
    """Return the yaw [rad] of a pose's quaternion."""
    q = pose.orientation
    return math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))


def node_to_msg(node: TopoNode) -> TopoNodeMsg:
    """Convert a core TopoNode to rki_msgs/TopoNode."""
    return TopoNodeMsg(name=node.name, kind=_NODE_KIND[node.kind], floor=node.floor,
                       pose=pose_xy_yaw(node.x, node.y, 0.0))


def edge_to_msg(edge: TopoEdge) -> TopoEdgeMsg:
    """Convert a core TopoEdge to rki_msgs/TopoEdge."""
    return TopoEdgeMsg(from_node=edge.a, to_node=edge.b, type=_EDGE_TYPE[edge.type], name=edge.name,
                       cost=float(edge.cost), via=Point(x=float(edge.via[0]), y=float(edge.via[1])),
                       width=float(edge.width), open=edge.open)


def fact_to_msg(fact: Fact) -> SemanticFact:
    """Convert a core Fact to rki_msgs/SemanticFact."""
    msg = SemanticFact(subject=fact.subject, relation=fact.relation, object=fact.object,
                       has_pose=fact.pose is not None)
    if fact.pose is not None:
        msg.pose = pose_xy_yaw(*fact.pose)
    return msg


def map_to_msg(topo: TopologicalMap, frame_id: str) -> TopoGraph:
    """Convert a TopologicalMap to rki_msgs/TopoGraph (stamp left for the caller)."""
    msg = TopoGraph()
    msg.header.frame_id = frame_id
    msg.nodes = [node_to_msg(n) for n in topo.nodes.values()]
    msg.edges = [edge_to_msg(e) for e in topo.edges]
    msg.facts = [fact_to_msg(f) for f in topo.facts]
    return msg


def map_from_msg(msg: TopoGraph) -> TopologicalMap:
    """Convert rki_msgs/TopoGraph to a TopologicalMap.

    Raises:
        rki_mobile.core.errors.InvalidInput: an unknown kind/type or a dangling edge.
    """
    kinds = {v: k for k, v in _NODE_KIND.items()}
    types = {v: k for k, v in _EDGE_TYPE.items()}
    topo = TopologicalMap()
    for n in msg.nodes:
        topo.add_node(TopoNode(n.name, kinds.get(n.kind, f"<kind {n.kind}>"), n.floor,
                               n.pose.position.x, n.pose.position.y))
    for e in msg.edges:
        topo.add_edge(TopoEdge(e.from_node, e.to_node, types.get(e.type, f"<type {e.type}>"), e.cost,
                               e.name, (e.via.x, e.via.y), e.width, e.open))
    for f in msg.facts:
        topo.facts.append(Fact(f.subject, f.relation, f.object,
                               (f.pose.position.x, f.pose.position.y, yaw_of(f.pose)) if f.has_pose else None))
    return topo


def polygon_segments(poly: MapPolygon) -> list[tuple[float, float, float, float]]:
    """The segments (x0, y0, x1, y1) of a polygon or polyline of rki_msgs/PolygonMap, zero-length ones dropped."""
    pts = [(v.x, v.y) for v in poly.vertices]
    if poly.closed and len(pts) > 2:
        pts = pts + pts[:1]
    return [(a[0], a[1], b[0], b[1]) for a, b in zip(pts, pts[1:]) if a != b]


def floor_geometry(msg: PolygonMap) -> dict[int, tuple[list, list]]:
    """Per floor of the world map: (wall segments (x0, y0, x1, y1), obstacle polygons [(x, y), ...]).

    Obstacles are passed on as they are (a degenerate one is the consumer's to refuse).

    Raises:
        InvalidInput: a polygon has a non-finite vertex (the message names it).
    """
    geometry: dict[int, tuple[list, list]] = {}
    for poly in msg.polygons:
        pts = [(v.x, v.y) for v in poly.vertices]
        if not all(math.isfinite(c) for v in pts for c in v):
            raise InvalidInput(f"polygon '{poly.name}' of the world map has non-finite vertices")
        walls, obstacles = geometry.setdefault(int(poly.floor), ([], []))
        if poly.kind == MapPolygon.KIND_WALL:
            walls.extend(polygon_segments(poly))
        elif poly.kind == MapPolygon.KIND_OBSTACLE:
            obstacles.append(pts)
    return geometry


def regions_from_polygon_msg(msg: PolygonMap) -> list[tuple[str, int, np.ndarray]]:
    """(name, floor, polygon (K, 2)) of every named region of the world map."""
    return [(p.name, int(p.floor), np.array([(v.x, v.y) for v in p.vertices], dtype=float))
            for p in msg.polygons if p.kind == MapPolygon.KIND_REGION and p.name and len(p.vertices) >= 3]


def region_at(regions, floor: int, x: float, y: float, names=None) -> str | None:
    """The first region of ``regions_from_polygon_msg`` on ``floor`` containing (x, y) (only among ``names``)."""
    for name, f, poly in regions:
        if f == floor and (names is None or name in names) and points_in_polygon(np.array([[x, y]]), poly)[0]:
            return name
    return None
