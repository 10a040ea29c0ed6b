"""Golden-bag replay: the mobile tour's scans and fused poses through the line map, via DDS and via the cores.

bags/mobile_tour also holds line_map_node's outputs as they were accepted:
the lines of every scan (/scan_lines) and the line map W (/line_map, the last
message is the map at the end of the tour). The recorded /scan and /pose are
fed in bag order (a) straight into the node's core (LineMapBuilder with the
node's default parameters: scan_to_points, extract_lines_tracking,
LineMap.add_scan; each scan placed with the pose interpolated at its stamp)
and (b) into line_map_node
over DDS in this process. Both replays must agree with each other exactly and
with the recording within the tolerances below.
"""
from __future__ import annotations

import math

import pytest
from geometry_msgs.msg import PoseWithCovarianceStamped
from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy, qos_profile_sensor_data
from rki_msgs.msg import LineMap as LineMapMsg, LineSegmentArray
from sensor_msgs.msg import LaserScan
from std_msgs.msg import Int32

from replay import bag_dir, read, stamp_ns

from rki_mobile.conversions import yaw_of
from rki_mobile.core.geometry2d import Pose2D
from rki_mobile.core.lines import LineMapBuilder
from rki_mobile.nodes.line_map_node import PARAMS, LineMapNode, builder_config
from rki_mobile.nodes.topology_node import GRAPH_QOS
from rki_mobile.pose_history import PoseHistory

pytestmark = pytest.mark.ros
DEFAULTS = {p.name: p.default for p in PARAMS}
# Against the recording [m]: the recorded node placed every scan with the pose interpolated at its stamp, as the
# replays do, so they agree to rounding. (Had a pose come more than max_pose_gap of wall time after its scan, the
# recorded node would have held the last pose instead: a few mm at 0.4 m/s, and this test would show that scan.)
SCAN_TOL, MAP_TOL = 1e-6, 1e-6
POSE_MARGIN_NS = 200_000_000
Segs = list[tuple[float, float, float, float]]


def segs_of(msg) -> Segs:
    return [(s.start.x, s.start.y, s.end.x, s.end.y) for s in (msg.segments if hasattr(msg, "segments") else msg.lines)]


def pose_tuple(m) -> tuple[float, float, float, float]:
    p = m.pose.pose
    return (p.position.x, p.position.y, yaw_of(p), math.sqrt(max(m.pose.covariance[0], m.pose.covariance[7], 0.0)))


@pytest.fixture(scope="module")
def tour():
    if not (bag_dir("mobile_tour") / "metadata.yaml").exists():
        pytest.fail(f"{bag_dir('mobile_tour')} is missing; record it with: python -m rki_sim_bridge.golden mobile_tour")
    msgs = read("mobile_tour", ("/scan", "/pose", "/scan_lines", "/line_map"))
    recorded_maps = [m for t, _, m in msgs if t == "/line_map"]
    assert recorded_maps, "the bag holds no /line_map: re-record it with python -m rki_sim_bridge.golden mobile_tour"
    # the last recorded W holds the scans up to its stamp; the poses a little past it still place the last ones
    end = stamp_ns(recorded_maps[-1])
    inputs = [(t, m) for t, _, m in msgs if (t == "/scan" and stamp_ns(m) <= end)
              or (t == "/pose" and stamp_ns(m) <= end + POSE_MARGIN_NS)]
    return {"inputs": inputs,
            "scan_lines": {stamp_ns(m): segs_of(m) for t, _, m in msgs if t == "/scan_lines"},
            "map": recorded_maps[-1]}


def replay_cores(inputs) -> tuple[dict[int, Segs], LineMapBuilder]:
    """Every scan placed with the pose interpolated at its stamp, through the node's core (LineMapBuilder)."""
    history = PoseHistory(100_000, DEFAULTS["max_pose_gap"])
    for topic, m in inputs:
        if topic == "/pose":
            history.add(stamp_ns(m) * 1e-9, *pose_tuple(m))
    builder = LineMapBuilder(builder_config(DEFAULTS))
    per_scan = {}
    for topic, m in inputs:
        if topic != "/scan":
            continue
        at = history.at(stamp_ns(m) * 1e-9)
        out = builder.integrate(None if at is None else Pose2D(at[0], at[1], at[2]),
                                math.inf if at is None else at[3], m.ranges, m.angle_min, m.angle_increment,
                                m.range_min, m.range_max)
        if out.status not in ("no_pose", "refused"):
            per_scan[stamp_ns(m)] = [(s.x1, s.y1, s.x2, s.y2) for s in out.lines]
    return per_scan, builder


def final_lines(builder: LineMapBuilder) -> list[tuple[Segs, int]]:
    return [((m.segment.x1, m.segment.y1, m.segment.x2, m.segment.y2), m.count) for m in builder.kept()]


def replay_node(rclpy_context, spin_until, inputs) -> tuple[dict[int, Segs], LineMapMsg]:
    """line_map_node in this process, fed /floor, then /pose and /scan over DDS in bag order."""
    node = LineMapNode(context=rclpy_context)
    probe = Node("replay", context=rclpy_context)
    reliable = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)
    pubs = {"/pose": probe.create_publisher(PoseWithCovarianceStamped, "pose", reliable),
            "/scan": probe.create_publisher(LaserScan, "scan", reliable)}
    floor_pub = probe.create_publisher(Int32, "floor", GRAPH_QOS)
    per_scan, maps = {}, []
    probe.create_subscription(LineSegmentArray, "scan_lines", lambda m: per_scan.__setitem__(stamp_ns(m), segs_of(m)),
                              qos_profile_sensor_data)
    probe.create_subscription(LineMapMsg, "line_map", maps.append, GRAPH_QOS)
    nodes = [node, probe]
    assert spin_until(nodes, lambda: all(p.get_subscription_count() > 0 for p in pubs.values())
                      and floor_pub.get_subscription_count() > 0, 5.0)
    floor_pub.publish(Int32(data=2))
    assert spin_until(nodes, lambda: node.builder.floor == 2, 2.0)
    n_scans = 0
    def progress():
        return (node.history.times[-1] if len(node.history) else None), node.arrived
    for topic, m in inputs:
        before = progress()
        pubs[topic].publish(m)
        n_scans += topic == "/scan"
        spin_until(nodes, lambda: progress() != before, 1.0)
    node.pending and node._flush(everything=True)   # the last scans have no later pose: place them as they are
    n_maps = len(maps)
    node._publish_map()
    assert spin_until(nodes, lambda: len(maps) > n_maps, 2.0)
    assert node.arrived == n_scans, node.builder.counts
    return per_scan, maps[-1]


def compare_segments(name: str, got: dict[int, Segs], want: dict[int, Segs], tol: float, min_matches: int) -> None:
    common = sorted(set(got) & set(want))
    assert len(common) >= min_matches, f"{name}: only {len(common)} scans in common ({len(got)} vs {len(want)})"
    bad = []
    for k in common:
        a, b = got[k], want[k]
        err = math.inf if len(a) != len(b) else max((max(abs(u - v) for u, v in zip(p, q)) for p, q in zip(a, b)),
                                                    default=0.0)
        if err > tol:
            bad.append((err, k, len(a), len(b)))
    if bad:
        bad.sort(reverse=True)
        rows = "\n".join(f"  t = {k * 1e-9:8.2f} s  {na} vs {nb} lines  largest endpoint difference {e:.3g} m"
                         for e, k, na, nb in bad[:5])
        raise AssertionError(f"{name}: {len(bad)} of {len(common)} scans differ by more than {tol:g} m:\n{rows}")


def compare_maps(name: str, got: list[tuple[Segs, int]], want: list[tuple[Segs, int]], tol: float,
                 count_slack: int) -> None:
    """Same lines (by position, any order) within ``tol``, observation counts within ``count_slack``."""
    assert len(got) == len(want), f"{name}: {len(got)} lines vs {len(want)} recorded"
    unmatched = list(want)
    rows = []
    for seg, count in got:
        best = min(unmatched, key=lambda w: _endpoint_error(seg, w[0]))
        err = _endpoint_error(seg, best[0])
        if err > tol or abs(count - best[1]) > count_slack:
            rows.append(f"  line {tuple(round(v, 3) for v in seg)} seen {count}x: nearest recorded "
                        f"{tuple(round(v, 3) for v in best[0])} seen {best[1]}x, endpoint difference {err:.3g} m")
        unmatched.remove(best)
    assert not rows, f"{name}: {len(rows)} of {len(got)} lines differ:\n" + "\n".join(rows[:5])


def _endpoint_error(p, q) -> float:
    same = max(math.hypot(p[0] - q[0], p[1] - q[1]), math.hypot(p[2] - q[2], p[3] - q[3]))
    flipped = max(math.hypot(p[0] - q[2], p[1] - q[3]), math.hypot(p[2] - q[0], p[3] - q[1]))
    return min(same, flipped)


def map_lines(msg: LineMapMsg) -> list[tuple[Segs, int]]:
    return [((s.start.x, s.start.y, s.end.x, s.end.y), s.observations) for s in msg.lines]


def test_replay_line_map_cores_match_the_recording(tour):
    """Straight through the cores: every scan's lines and the final W (lines and observation counts) as recorded."""
    per_scan, lmap = replay_cores(tour["inputs"])
    compare_segments("scan lines (cores vs recording)", per_scan, tour["scan_lines"], SCAN_TOL, 600)
    compare_maps("line map (cores vs recording)", final_lines(lmap), map_lines(tour["map"]), MAP_TOL, 0)
    assert len(final_lines(lmap)) >= 20


def test_replay_line_map_node_matches_the_cores_and_the_recording(tour, rclpy_context, spin_until):
    """Through line_map_node over DDS: the cores' lines exactly, and the recording within the tolerances."""
    core_scans, core_map = replay_cores(tour["inputs"])
    per_scan, final = replay_node(rclpy_context, spin_until, tour["inputs"])
    compare_segments("scan lines (node vs cores)", per_scan, core_scans, 1e-9, 600)
    compare_maps("line map (node vs cores)", map_lines(final), final_lines(core_map), 1e-9, 0)
    compare_maps("line map (node vs recording)", map_lines(final), map_lines(tour["map"]), MAP_TOL, 0)
    compare_segments("scan lines (node vs recording)", per_scan, tour["scan_lines"], SCAN_TOL, 600)
