"""Node tests of line_map_node: scans placed with the interpolated pose, lines fused into W, bad input."""
from __future__ import annotations

import math

import numpy as np
import pytest
from geometry_msgs.msg import PoseWithCovarianceStamped
from rclpy.node import Node
from rclpy.qos import qos_profile_sensor_data
from rki_msgs.msg import LineMap, LineSegmentArray
from sensor_msgs.msg import LaserScan
from visualization_msgs.msg import MarkerArray

from rki_mobile.conversions import pose_xy_yaw
from rki_mobile.nodes.line_map_node import LineMapNode
from rki_mobile.nodes.topology_node import GRAPH_QOS

pytestmark = pytest.mark.ros
N_BEAMS = 181


def stamp(msg, t: float) -> None:
    ns = int(round(t * 1e9))
    msg.header.stamp.sec, msg.header.stamp.nanosec = ns // 1_000_000_000, ns % 1_000_000_000


def corridor_scan(x: float, t: float, noise: float, rng) -> LaserScan:
    """A robot at (x, 1) facing +x between walls y = 0 and y = 2 (a 20 m corridor), 181 beams over 180 deg."""
    msg = LaserScan(angle_min=-math.pi / 2, angle_max=math.pi / 2, angle_increment=math.pi / (N_BEAMS - 1),
                    range_min=0.05, range_max=8.0)
    stamp(msg, t)
    msg.header.frame_id = "base_link"
    phi = msg.angle_min + msg.angle_increment * np.arange(N_BEAMS)
    with np.errstate(divide="ignore"):
        r_wall = np.where(np.sin(phi) > 1e-9, 1.0 / np.sin(phi), np.where(np.sin(phi) < -1e-9, -1.0 / np.sin(phi),
                                                                          np.inf))
    r = np.minimum(r_wall, (20.0 - x) / np.maximum(np.cos(phi), 1e-9))
    r = r + rng.normal(0.0, noise, N_BEAMS)
    r[r > msg.range_max] = math.inf
    msg.ranges = [float(v) for v in r]
    return msg


def pose_msg(x: float, t: float, sigma: float = 0.01) -> PoseWithCovarianceStamped:
    msg = PoseWithCovarianceStamped()
    stamp(msg, t)
    msg.header.frame_id = "map"
    msg.pose.pose = pose_xy_yaw(x, 1.0, 0.0)
    cov = [0.0] * 36
    cov[0] = cov[7] = sigma ** 2
    cov[35] = 1e-4
    msg.pose.covariance = cov
    return msg


def connected(rclpy_context, spin_until, outputs=(), **params):
    """line_map_node and a probe publishing pose and scan, with lists of the ``outputs`` (topic, type, QoS)."""
    from rclpy.parameter import Parameter
    node = LineMapNode(context=rclpy_context, parameter_overrides=[Parameter(k, value=v) for k, v in params.items()])
    probe = Node("probe", context=rclpy_context)
    pose_pub = probe.create_publisher(PoseWithCovarianceStamped, "pose", 50)
    scan_pub = probe.create_publisher(LaserScan, "scan", qos_profile_sensor_data)
    got = {}
    for topic, kind, qos in outputs:
        got[topic] = []
        probe.create_subscription(kind, topic, got[topic].append, qos)
    assert spin_until([node, probe], lambda: pose_pub.get_subscription_count() > 0
                      and scan_pub.get_subscription_count() > 0, 5.0)
    return node, probe, pose_pub, scan_pub, got


def test_corridor_walls_become_two_lines_seen_many_times(rclpy_context, spin_until):
    """Scans along a corridor give two long map lines at y = 0 and y = 2; NaN scans and scans without pose are skipped."""
    node, probe, pose_pub, scan_pub, got = connected(rclpy_context, spin_until, [
        ("line_map", LineMap, GRAPH_QOS), ("scan_lines", LineSegmentArray, qos_profile_sensor_data),
        ("line_map_markers", MarkerArray, GRAPH_QOS)])
    maps, per_scan, markers = got["line_map"], got["scan_lines"], got["line_map_markers"]
    rng = np.random.default_rng(4)
    scan_pub.publish(corridor_scan(1.0, 0.5, 0.005, rng))            # no pose yet: waits, then skipped, counted
    assert spin_until([node, probe], lambda: node.arrived == 1 and len(node.pending) == 1, 2.0)
    assert spin_until([node, probe], lambda: node.builder.counts["no_pose"] == 1 and not node.pending, 2.0)
    bad = corridor_scan(8.8, 4.9, 0.005, rng)
    bad.ranges = [math.nan] * N_BEAMS                                  # all NaN: nothing extracted, no crash
    for k in range(40):
        t = 1.0 + 0.1 * k
        x = 1.0 + 0.2 * k
        pose_pub.publish(pose_msg(x - 0.02, t - 0.01))
        pose_pub.publish(pose_msg(x + 0.02, t + 0.01))
        spin_until([node, probe], lambda: len(node.history) >= 2 * (k + 1), 2.0)
        scan_pub.publish(corridor_scan(x, t, 0.005, rng))
        spin_until([node, probe], lambda: node.arrived >= k + 2, 2.0)
    scan_pub.publish(bad)
    assert spin_until([node, probe], lambda: node.arrived >= 42, 2.0)
    assert node.builder.counts["no_pose"] == 1 and node.builder.counts["refused"] == 0
    assert node.builder.counts["integrated"] == 41 and node.builder.counts["lines"] >= 80   # the NaN scan adds no line
    assert spin_until([node, probe], lambda: bool(maps) and maps[-1].scans_integrated == 41, 3.0)
    lines = maps[-1].lines
    long = [ln for ln in lines if math.hypot(ln.end.x - ln.start.x, ln.end.y - ln.start.y) > 5.0]
    assert len(long) == 2, [(ln.start, ln.end, ln.observations) for ln in lines]
    ys = sorted(0.5 * (ln.start.y + ln.end.y) for ln in long)
    assert ys == pytest.approx([0.0, 2.0], abs=0.03)
    for ln in long:
        assert ln.observations >= 20
        assert ln.a ** 2 + ln.b ** 2 == pytest.approx(1.0)
        assert ln.a * ln.start.x + ln.b * ln.start.y == pytest.approx(ln.c)
    assert per_scan and per_scan[-1].extractor == "line_tracking" and per_scan[-1].header.frame_id == "map"
    assert spin_until([node, probe], lambda: bool(markers), 3.0)
    assert len(markers[-1].markers[0].points) == 2 * len(lines)


def test_uncertain_pose_is_not_integrated(rclpy_context, spin_until):
    """With a pose std above max_pose_sigma the per-scan lines are published but W stays empty."""
    node, probe, pose_pub, scan_pub, _ = connected(rclpy_context, spin_until)
    pose_pub.publish(pose_msg(2.0, 1.0, sigma=0.5))
    pose_pub.publish(pose_msg(2.0, 1.04, sigma=0.5))
    assert spin_until([node, probe], lambda: len(node.history) == 2, 2.0)
    scan_pub.publish(corridor_scan(2.0, 1.02, 0.005, np.random.default_rng(1)))
    assert spin_until([node, probe], lambda: node.builder.counts["uncertain"] == 1, 2.0)
    assert node.builder.counts["integrated"] == 0 and not node.builder.maps


def test_line_topology_finds_the_door_between_two_rooms(rclpy_context, spin_until):
    """Two collinear wall lines with a 0.9 m gap between the regions of world_map become a door edge."""
    from geometry_msgs.msg import Point
    from rki_msgs.msg import MapPolygon, PolygonMap, TopoEdge, TopoGraph

    from rki_mobile.core.lines import LineMap as CoreLineMap, LineSegment, MatchConfig

    def rect(x0, y0, x1, y1):
        return [Point(x=float(x), y=float(y)) for x, y in ((x0, y0), (x1, y0), (x1, y1), (x0, y1))]
    node = LineMapNode(context=rclpy_context)
    probe = Node("probe", context=rclpy_context)
    graphs: list[TopoGraph] = []
    probe.create_subscription(TopoGraph, "line_topology", graphs.append, GRAPH_QOS)
    wm = PolygonMap(polygons=[
        MapPolygon(name="RoomS", kind=MapPolygon.KIND_REGION, region_type="room", floor=0, vertices=rect(0, 0, 10, 2)),
        MapPolygon(name="RoomN", kind=MapPolygon.KIND_REGION, region_type="room", floor=0, vertices=rect(0, 2, 10, 4))])
    probe.create_publisher(PolygonMap, "world_map", GRAPH_QOS).publish(wm)
    assert spin_until([node, probe], lambda: node.building is not None, 5.0)
    lmap = CoreLineMap(MatchConfig())
    for _ in range(3):   # seen three times each
        lmap.add(LineSegment(0.0, 2.0, 4.0, 2.0, 50, 0.005))
        lmap.add(LineSegment(4.9, 2.0, 10.0, 2.0, 60, 0.005))
    node.builder.maps[0] = lmap
    node._publish_topology()
    assert spin_until([node, probe], lambda: bool(graphs), 5.0)
    g = graphs[-1]
    assert {n.name for n in g.nodes} == {"RoomS", "RoomN"}
    doors = [e for e in g.edges if e.type == TopoEdge.TYPE_DOOR]
    assert len(doors) == 1 and {doors[0].from_node, doors[0].to_node} == {"RoomS", "RoomN"}
    assert doors[0].via.x == pytest.approx(4.45, abs=0.05) and doors[0].width == pytest.approx(0.9, abs=0.05)


def test_scan_waits_for_the_pose_after_its_stamp(rclpy_context, spin_until):
    """A scan that arrives before the pose after its stamp is placed by interpolation once that pose is there."""
    node, probe, pose_pub, scan_pub, got = connected(
        rclpy_context, spin_until, [("scan_lines", LineSegmentArray, qos_profile_sensor_data)])
    per_scan = got["scan_lines"]
    # the robot is at y = 1 - 0.1 at t = 1.0 and at y = 1 + 0.1 at t = 1.04: at the scan's t = 1.02 it is at y = 1
    early = pose_msg(2.0, 1.0)
    early.pose.pose.position.y -= 0.1
    pose_pub.publish(early)
    assert spin_until([node, probe], lambda: len(node.history) == 1, 2.0)
    scan_pub.publish(corridor_scan(2.0, 1.02, 0.0, np.random.default_rng(1)))
    assert spin_until([node, probe], lambda: len(node.pending) == 1, 2.0)
    late = pose_msg(2.0, 1.04)
    late.pose.pose.position.y += 0.1
    pose_pub.publish(late)
    assert spin_until([node, probe], lambda: not node.pending and bool(per_scan), 2.0)
    walls = sorted(0.5 * (s.start.y + s.end.y) for s in per_scan[-1].segments if abs(s.end.y - s.start.y) < 0.05)
    assert walls == pytest.approx([0.0, 2.0], abs=0.01), walls   # held at the old pose they would be at -0.1, 1.9


@pytest.mark.parametrize("misses, expect", [(0, 2), (-1, 0)])
def test_lines_seen_once_are_published_until_a_scan_sees_through_them(rclpy_context, spin_until, misses, expect):
    """One scan of the corridor: both walls published though seen once (nothing contradicts them); with
    max_misses -1 (count only) they are withheld."""
    node, probe, pose_pub, scan_pub, got = connected(rclpy_context, spin_until, [("line_map", LineMap, GRAPH_QOS)],
                                                     max_misses=misses)
    maps = got["line_map"]
    pose_pub.publish(pose_msg(2.0, 0.99))
    pose_pub.publish(pose_msg(2.0, 1.01))
    assert spin_until([node, probe], lambda: len(node.history) == 2, 2.0)
    scan_pub.publish(corridor_scan(2.0, 1.0, 0.002, np.random.default_rng(3)))
    assert spin_until([node, probe], lambda: node.builder.counts["integrated"] == 1, 2.0)
    node._publish_map()
    assert spin_until([node, probe], lambda: bool(maps), 2.0)
    walls = [ln for ln in maps[-1].lines if abs(ln.end.y - ln.start.y) < 0.05]
    assert len(walls) == expect and all(ln.observations == 1 for ln in walls), maps[-1].lines
