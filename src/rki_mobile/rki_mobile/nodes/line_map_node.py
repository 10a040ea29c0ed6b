"""line_map_node: line extraction from laser scans and the line map W (lecture 2.3).

Every scan is placed in the map frame with the robot's pose at the scan's
stamp (interpolated in the ``pose`` history of fusion_node, plus the laser's
mount; a scan waits for the first pose after its stamp, about ``max_pose_gap``
of wall time at most, so that live runs and replays place it alike), its lines
are extracted with the lecture's line tracking (fit
a x + b y = c through the new point and the n - 1 before it with the
lecture's sums, close the line when the error ε exceeds the threshold) or with
split-and-merge, published per scan on ``scan_lines``, and inserted into the
world model W = {m_1 .. m_n} of the robot's floor by line matching: a new line
is fused with a line of W when their bounding boxes ("Linienumrahmung")
overlap and angle and distance are within tolerance, by the lecture's
construction with the feet B, B' and the midpoints C, C'; otherwise it is
added. Lines carry their observation count; ``line_map`` (transient local)
and the RViz/Foxglove markers on ``line_map_markers`` hold the lines seen at
least ``min_observations`` times, and those seen fewer times that at most
``max_misses`` later scans saw through. The core is ``rki_mobile.core.lines``; the
per-scan pipeline and W per floor are its ``LineMapBuilder``.

The topological world model from the line map (lecture 2.3): with the
building description of ``world_map`` (its named regions; elevator regions on
different floors that overlap in plan are one elevator), the doors are the
gaps of door width between collinear wall lines of W; every
``topology_period`` seconds the regions and the doors, passages and
elevators between them found so far are published on ``line_topology``
(rki_msgs/TopoGraph, transient local).
"""
from __future__ import annotations

import math
import time
from collections import deque

from geometry_msgs.msg import Point, PoseWithCovarianceStamped
from rclpy.node import Node
from rclpy.qos import qos_profile_sensor_data
from rki_msgs.msg import (LineMap as LineMapMsg, LineSegment as LineSegmentMsg, LineSegmentArray, MapPolygon,
                          PolygonMap, TopoGraph)
from sensor_msgs.msg import LaserScan
from std_msgs.msg import Int32
from visualization_msgs.msg import Marker, MarkerArray

from rki_mobile.conversions import map_to_msg, yaw_of
from rki_mobile.core.errors import RkiError
from rki_mobile.core.geometry2d import Pose2D
from rki_mobile.core.lines import (EXTRACTORS, BuilderConfig, BuildingDesc, ElevatorDesc, LineMapBuilder,
                                   LineSegment, MatchConfig, RegionDesc, TrackingConfig, topology_from_lines)
from rki_mobile.nodes.fusion_node import LATCHED
from rki_mobile.pose_history import PoseHistory
from rki_mobile.nodes.topology_node import GRAPH_QOS
from rki_mobile.ros_params import Param, declare_all
from rki_mobile.spin import run_node

PARAMS = [
    Param("extractor", "line_tracking", f"Line extractor: {' or '.join(EXTRACTORS)} (the first is the lecture's).",
          read_only=True),
    Param("eps_max", 4e-4, "Line tracking: threshold of the lecture's error ε (mean squared distance) [m^2].",
          1e-8, 1.0, read_only=True),
    Param("split_dist", 0.05, "Split-and-merge: largest point distance from a line before it is split [m].",
          1e-4, 1.0, read_only=True),
    Param("min_points", 6, "Fewest scan points of a line [1].", 2, 1000, read_only=True),
    Param("min_length", 0.2, "Shortest line kept [m].", 0.01, 100.0, read_only=True),
    Param("max_angle", math.radians(5.0), "Line matching: largest angle difference for fusion [rad].", 0.0, 1.5,
          read_only=True),
    Param("max_dist", 0.08, "Line matching: largest distance of the shorter line from the longer [m].", 0.0, 5.0,
          read_only=True),
    Param("box_margin", 0.1, "Line matching: half-width of the bounding box (Linienumrahmung) [m].", 0.0, 5.0,
          read_only=True),
    Param("fusion", "lecture", "Line matching: how two matching lines are fused: lecture (the construction with "
          "B, B', C, C') or moments (the least-squares line through both lines' points; on a real scanner's log "
          "closer to the scan points, see rki_mobile.core.lines.matching).", read_only=True),
    Param("min_observations", 2, "Lines seen fewer times are not published when a later scan saw through them "
          "more than max_misses times (seen once and contradicted: likely clutter such as a person) [1].", 1,
          1000, read_only=True),
    Param("max_misses", 0, "A line seen fewer than min_observations times is published only while no more than "
          "this many scans saw through it (-1: publish only lines seen min_observations times) [1].", -1, 1000,
          read_only=True),
    Param("evidence_points", 5, "A scan's points within max_dist of a line of W that no line of the scan fused "
          "into count as one more observation of it when there are at least this many; as many beams crossing "
          "it count as having seen through it [1].", 1, 1000, read_only=True),
    Param("laser_mount", [0.0, 0.0, 0.0], "Laser position and yaw in base_link [m, m, rad].", read_only=True),
    Param("max_pose_sigma", 0.1, "Scans are only integrated while the pose's position std is below this [m].",
          1e-4, 100.0, read_only=True),
    Param("max_pose_gap", 0.1, "Largest time between a scan and the nearest pose to interpolate from, and about "
          "the longest (wall-clock) wait of a scan for the first pose after its stamp (checked every half gap) "
          "[s].", 1e-3,
          10.0, read_only=True),
    Param("scan_stride", 1, "Integrate every n-th scan [1].", 1, 1000, read_only=True),
    Param("publish_rate", 1.0, "Rate of line_map and line_map_markers [Hz].", 0.01, 100.0, read_only=True),
    Param("map_frame", "map", "Frame of the line map.", read_only=True),
    Param("topology_period", 5.0, "Period of the topological map from the line map on line_topology [s]; 0: "
          "none.", 0.0, 3600.0, read_only=True),
    Param("elevator_delay", 8.0, "Travel time of an elevator for the edge costs of line_topology [s].", 0.0,
          3600.0, read_only=True),
]
HISTORY = 400  # poses kept for the interpolation (about 8 s at 50 Hz)
PENDING = 50   # scans kept while they wait for the pose after their stamp


def stamp_s(msg) -> float:
    return msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9


def builder_config(p: dict) -> BuilderConfig:
    """The core LineMapBuilder's configuration from this node's parameters (name -> value).

    Raises:
        InvalidInput: A parameter combination the core refuses.
    """
    tracking = TrackingConfig(eps_max=p["eps_max"], min_points=p["min_points"], min_length=p["min_length"])
    match = MatchConfig(box_margin=p["box_margin"], max_angle=p["max_angle"], max_dist=p["max_dist"],
                        fusion=p["fusion"], evidence_points=p["evidence_points"])
    return BuilderConfig(p["extractor"], tracking, p["split_dist"], match, tuple(p["laser_mount"]),
                         p["max_pose_sigma"], p["scan_stride"], p["min_observations"],
                         None if p["max_misses"] < 0 else p["max_misses"])


def segment_msg(seg: LineSegment, ident: int, observations: int) -> LineSegmentMsg:
    """rki_msgs/LineSegment with the normal form a x + b y = c (a^2 + b^2 = 1)."""
    dx, dy = seg.x2 - seg.x1, seg.y2 - seg.y1
    n = math.hypot(dx, dy)
    a, b = -dy / n, dx / n
    return LineSegmentMsg(id=ident, start=Point(x=seg.x1, y=seg.y1), end=Point(x=seg.x2, y=seg.y2), a=a, b=b,
                          c=a * seg.x1 + b * seg.y1, fit_error=float(seg.rms), num_points=int(seg.n_points),
                          observations=int(observations))


class LineMapNode(Node):
    """Extracts lines from every scan and builds the line map of each floor."""

    def __init__(self, **kwargs) -> None:
        super().__init__("line_map", **kwargs)
        p = self.params = declare_all(self, PARAMS)
        try:
            self.builder = LineMapBuilder(builder_config(p))   # the per-scan pipeline and W per floor (core)
        except RkiError as exc:
            raise ValueError(str(exc)) from exc
        self.history = PoseHistory(HISTORY, p["max_pose_gap"])   # (x, y, yaw, sigma_xy) by stamp
        self.arrived = 0
        self.last_stamp = None
        # Scans wait (in arrival order) until a pose at or after their stamp arrived, so that they are placed by
        # interpolation, not with an older pose; after max_pose_gap of waiting they are placed with what there is.
        self.pending: deque[tuple[float, LaserScan]] = deque()
        self.scan_pub = self.create_publisher(LineSegmentArray, "scan_lines", qos_profile_sensor_data)
        self.map_pub = self.create_publisher(LineMapMsg, "line_map", GRAPH_QOS)
        self.marker_pub = self.create_publisher(MarkerArray, "line_map_markers", GRAPH_QOS)
        self.create_subscription(LaserScan, "scan", self._on_scan, qos_profile_sensor_data)
        self.create_subscription(PoseWithCovarianceStamped, "pose", self._on_pose, 50)
        self.create_subscription(Int32, "floor", self._on_floor, LATCHED)
        self.create_timer(1.0 / p["publish_rate"], self._publish_map)
        self.building: BuildingDesc | None = None
        self.doors_found = -1
        if p["topology_period"] > 0:
            self.topo_pub = self.create_publisher(TopoGraph, "line_topology", GRAPH_QOS)
            self.create_subscription(PolygonMap, "world_map", self._on_world_map, GRAPH_QOS)
            self.create_timer(p["topology_period"], self._publish_topology)
        self.create_timer(10.0, self._log_counts)
        self.create_timer(max(0.5 * p["max_pose_gap"], 0.01), self._flush_stale)   # a wait ends within 1.5 gaps

    # ------------------------------------------------------------------ inputs
    def _on_floor(self, msg: Int32) -> None:
        if int(msg.data) != self.builder.floor:
            self.get_logger().info(f"floor {msg.data}: continuing with its line map")
            self._flush(everything=True)   # the waiting scans belong to the floor being left
        self.builder.set_floor(int(msg.data))
        self.history.clear()   # the pose history of the last floor must not place this floor's scans

    def _on_pose(self, msg: PoseWithCovarianceStamped) -> None:
        t = stamp_s(msg)
        p = msg.pose.pose
        x, y, yaw = p.position.x, p.position.y, yaw_of(p)
        cov = msg.pose.covariance
        sigma = math.sqrt(max(cov[0], cov[7], 0.0))
        if not all(math.isfinite(v) for v in (t, x, y, yaw, sigma)):
            self.get_logger().warning(f"pose refused: not finite ({x}, {y}, {yaw}, sigma {sigma})",
                                      throttle_duration_sec=2.0)
            return
        self.history.add(t, x, y, yaw, sigma)
        self._flush()

    def pose_at(self, t: float) -> tuple[Pose2D, float] | None:
        """Robot pose and position std at time t, interpolated; None if no pose is near enough."""
        at = self.history.at(t)
        return None if at is None else (Pose2D(at[0], at[1], at[2]), at[3])

    def _on_scan(self, msg: LaserScan) -> None:
        self.arrived += 1
        self.pending.append((time.monotonic(), msg))
        if len(self.pending) > PENDING:   # the pose source is far behind: place the oldest with what there is
            self._integrate(self.pending.popleft()[1])
        self._flush()

    def _flush(self, everything: bool = False) -> None:
        """Place the waiting scans that a pose at or after their stamp now brackets (all with ``everything``)."""
        newest = self.history.times[-1] if len(self.history) else -math.inf
        while self.pending and (everything or stamp_s(self.pending[0][1]) <= newest):
            self._integrate(self.pending.popleft()[1])

    def _flush_stale(self) -> None:
        """Place scans that waited max_pose_gap (wall time) for a later pose: the pose source lags or stopped."""
        limit = time.monotonic() - self.params["max_pose_gap"]
        while self.pending and self.pending[0][0] < limit:
            self._integrate(self.pending.popleft()[1])

    def _integrate(self, msg: LaserScan) -> None:
        """Place one scan with the pose at its stamp (core LineMapBuilder), publish its lines, log refusals."""
        at = self.pose_at(stamp_s(msg))
        out = self.builder.integrate(None if at is None else at[0], math.inf if at is None else at[1], msg.ranges,
                                     msg.angle_min, msg.angle_increment, msg.range_min, msg.range_max)
        if out.status == "refused":
            self.get_logger().warning(f"scan refused: {out.error}", throttle_duration_sec=2.0)
            return
        if out.status == "no_pose":
            return
        lines = LineSegmentArray(extractor=self.params["extractor"], points_used=int(len(out.points.beam)),
                                 points_skipped=int(out.points.n_invalid))
        lines.header.stamp = msg.header.stamp
        lines.header.frame_id = self.params["map_frame"]
        lines.segments = [segment_msg(seg, 0, 1) for seg in out.lines]
        self.scan_pub.publish(lines)
        if out.status == "integrated":
            if out.evidence.refused:   # a zero-length line from a degenerate fit
                self.get_logger().warning(f"{out.evidence.refused} line(s) refused: {out.evidence.reasons[0]}",
                                          throttle_duration_sec=2.0)
            self.last_stamp = msg.header.stamp

    def _on_world_map(self, msg: PolygonMap) -> None:
        """The building description: named regions and the elevators (overlapping elevator regions)."""
        regions = []
        for q in msg.polygons:
            if q.kind != MapPolygon.KIND_REGION or not q.name or len(q.vertices) < 3:
                continue
            kind = q.region_type if q.region_type in ("room", "corridor", "elevator") else "room"
            regions.append(RegionDesc(q.name, kind, int(q.floor), tuple((v.x, v.y) for v in q.vertices)))
        cabins = [r for r in regions if r.kind == "elevator"]
        groups: list[list[RegionDesc]] = []
        for c in cabins:
            cx, cy = c.centre
            for g in groups:
                if all(o.floor != c.floor for o in g) and g[0].contains(cx, cy):
                    g.append(c)
                    break
            else:
                groups.append([c])
        elevators = tuple(ElevatorDesc("elevator_" + "_".join(r.name for r in g), tuple(r.name for r in g),
                                       self.params["elevator_delay"]) for g in groups if len(g) > 1)
        self.building = BuildingDesc(tuple(regions), elevators)

    def _publish_topology(self) -> None:
        lmap, floor = self.builder.map(), self.builder.floor
        if self.building is None or lmap is None:
            return
        try:
            topo, gaps = topology_from_lines(self.builder.segments(), self.building, floor)
        except RkiError as exc:
            self.get_logger().warning(f"line_topology: {exc}", throttle_duration_sec=30.0)
            return
        msg = map_to_msg(topo, self.params["map_frame"])
        msg.header.stamp = self.get_clock().now().to_msg()
        self.topo_pub.publish(msg)
        doors = sum(1 for e in topo.edges if e.type == "door")
        if doors != self.doors_found:
            self.doors_found = doors
            self.get_logger().info(f"line_topology, floor {floor}: {len(topo.nodes)} nodes, {doors} doors, "
                                   f"{len(topo.edges) - doors} other edges from {len(lmap)} lines")

    # ------------------------------------------------------------------ output
    def _publish_map(self) -> None:
        b = self.builder
        if b.map() is None:
            return
        msg = LineMapMsg(floor=b.floor, scans_integrated=int(b.scans.get(b.floor, 0)))
        msg.header.frame_id = self.params["map_frame"]
        if self.last_stamp is not None:
            msg.header.stamp = self.last_stamp
        msg.lines = [segment_msg(m.segment, i + 1, m.count) for i, m in enumerate(b.kept())]
        self.map_pub.publish(msg)
        marker = Marker(ns="line_map", id=b.floor, type=Marker.LINE_LIST, action=Marker.ADD)
        marker.header = msg.header
        marker.pose.orientation.w = 1.0
        marker.scale.x = 0.05
        marker.color.r, marker.color.g, marker.color.b, marker.color.a = 0.1, 0.3, 0.9, 1.0
        for ln in msg.lines:
            marker.points.extend([ln.start, ln.end])
        self.marker_pub.publish(MarkerArray(markers=[marker]))

    def _log_counts(self) -> None:
        c, b = self.builder.counts, self.builder
        lmap = b.map()
        self.get_logger().info(f"{self.arrived} scans ({c['integrated']} integrated, {c['no_pose']} without pose, "
                               f"{c['uncertain']} with an uncertain pose, {c['refused']} refused), floor "
                               f"{b.floor}: {0 if lmap is None else len(lmap)} lines in W", throttle_duration_sec=9.0)


NODE_CLASS = LineMapNode


def main(args: list[str] | None = None) -> int:
    """Entry point of ``line_map_node``."""
    return run_node(LineMapNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
