"""Golden-bag replay: the storeroom coverage run through coverage_node and its core, via DDS and without.

bags/coverage holds a coverage run of the coverage world's storeroom with a box
that is not on the map (src/rki_sim_bridge/rki_sim_bridge/golden.py): the
inputs of coverage_node (/world_map, /floor, the fused /pose, /scan) and its
accepted outputs, the coverage paths (the plan, then one replan after the box
was found in the scans) and /coverage_progress. The plan request is the
coverage demo's (the region named in /coverage_progress, Henrich & Graf, known
map, from the robot's pose); it is made where the recorded node answered it, after the last pose
recorded before the first path.

(a) Straight through the cores: the room map and grid of the request, the
Henrich & Graf plan from that pose, then a CoverageRun fed every later pose
and scan in bag order (each scan placed with the pose history received so
far, as the node does), replanning when a scan blocks a cell. (b) The same
inputs over DDS into coverage_node in this process, with the same request by
its service. Both must give the recorded paths (the waypoints to 1e-9 m), the
recorded discovered cells and the final counts; the covered cells of every
recorded progress message are matched within a cell or two (the node counted
the poses it had received by the time its progress timer fired).
"""
from __future__ import annotations

import numpy as np
import pytest
from geometry_msgs.msg import PoseWithCovarianceStamped
from nav_msgs.msg import Path
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rki_msgs.msg import CoverageProgress, PolygonMap
from rki_msgs.srv import PlanCoverage
from sensor_msgs.msg import LaserScan
from std_msgs.msg import Int32

from replay import bag_dir, read, stamp_ns

from rki_mobile.conversions import floor_geometry, regions_from_polygon_msg, yaw_of
from rki_mobile.core.coverage import henrich_graf
from rki_mobile.core.coverage.grid import build_grid
from rki_mobile.core.coverage.run import DONE, RUNNING, CoverageRun, RunConfig
from rki_mobile.nodes.coverage_node import PARAMS, CoverageNode, room_map
from rki_mobile.nodes.topology_node import GRAPH_QOS
from rki_mobile.pose_history import PoseHistory

pytestmark = pytest.mark.ros
DEFAULTS = {p.name: p.default for p in PARAMS}
RECORDED = {"waypoint_margin": 0.05}   # coverage_demo.yaml's override of the node's default
CELL_SLACK = 2                         # progress messages: covered cells counted by a timer, not per pose


def path_points(msg: Path) -> np.ndarray:
    return np.array([(p.pose.position.x, p.pose.position.y) for p in msg.poses])


@pytest.fixture(scope="module")
def run_bag():
    if not (bag_dir("coverage") / "metadata.yaml").exists():
        pytest.fail(f"{bag_dir('coverage')} is missing; record it with: python -m rki_sim_bridge.golden coverage")
    msgs = read("coverage", ("/world_map", "/floor", "/pose", "/scan", "/coverage_path", "/coverage_progress"))
    first_path = next(i for i, (t, _, _) in enumerate(msgs) if t == "/coverage_path")
    progress = [m for t, _, m in msgs if t == "/coverage_progress"]
    return {"region": progress[0].region, "world_map": next(m for t, _, m in msgs if t == "/world_map"),
            "floor": next(m for t, _, m in msgs if t == "/floor"),
            "before": [(t, m) for t, _, m in msgs[:first_path] if t in ("/pose", "/scan")],
            "after": [(t, m) for t, _, m in msgs[first_path:] if t in ("/pose", "/scan")],
            "paths": [path_points(m) for t, _, m in msgs if t == "/coverage_path"],
            "progress": progress}


def replay_cores(bag) -> tuple[list[np.ndarray], CoverageRun, list[tuple[int, int]]]:
    """The plan and the run as coverage_node computes them, without ROS; also (stamp, covered) after each pose."""
    floor, poly = next((f, p) for n, f, p in regions_from_polygon_msg(bag["world_map"]) if n == bag["region"])
    walls, obstacles = floor_geometry(bag["world_map"])[floor]
    pmap = room_map(walls, obstacles, poly)
    grid = build_grid(pmap, poly, DEFAULTS["cell_size"], DEFAULTS["robot_radius"], margin=DEFAULTS["margin"])
    history = PoseHistory(200, 0.1)
    pose = None
    for topic, m in bag["before"]:
        if topic == "/pose":
            pose = m.pose.pose
            history.add(stamp_ns(m) * 1e-9, pose.position.x, pose.position.y, yaw_of(pose))
    start = (pose.position.x, pose.position.y)
    grid.start_cell(start)   # the recorded start lies in a FREE cell (else the node would move it)
    run = CoverageRun(bag["region"], grid, pmap, henrich_graf.plan(grid, start), start,
                      RunConfig(reach_tolerance=DEFAULTS["reach_tolerance"],
                                waypoint_margin=RECORDED["waypoint_margin"], max_replans=DEFAULTS["max_replans"]))
    paths, covered = [run.waypoints.copy()], []
    for topic, m in bag["after"]:
        if topic == "/pose":
            p = m.pose.pose
            history.add(stamp_ns(m) * 1e-9, p.position.x, p.position.y, yaw_of(p))
            run.on_pose(p.position.x, p.position.y)
            covered.append((stamp_ns(m), run.counts()["covered"]))
            continue
        at = history.at(stamp_ns(m) * 1e-9)
        if at is None or run.state != RUNNING:
            continue
        x, y, yaw, _ = at
        result = run.on_laser((x, y, yaw), tuple(DEFAULTS["laser_mount"]), m.ranges, m.angle_min,
                              m.angle_increment, m.range_min, m.range_max)
        if result.blocked and run.replan(result.blocked, run.grid.cell_of((x, y))):
            paths.append(run.waypoints.copy())
    return paths, run, covered


def replay_node(rclpy_context, spin_until, bag) -> tuple[list[np.ndarray], CoverageNode]:
    """coverage_node (planning and progress; the recorded run drove by direct_drive) fed over DDS in bag order."""
    node = CoverageNode(context=rclpy_context, parameter_overrides=[
        Parameter("drive", value=False), Parameter("waypoint_margin", value=RECORDED["waypoint_margin"])])
    probe = Node("replay", context=rclpy_context)
    reliable = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)
    pubs = {"/pose": probe.create_publisher(PoseWithCovarianceStamped, "pose", reliable),
            "/scan": probe.create_publisher(LaserScan, "scan", reliable)}
    paths = []
    probe.create_subscription(Path, "coverage_path", lambda m: paths.append(path_points(m)), GRAPH_QOS)
    probe.create_publisher(PolygonMap, "world_map", GRAPH_QOS).publish(bag["world_map"])
    probe.create_publisher(Int32, "floor", GRAPH_QOS).publish(bag["floor"])
    client = probe.create_client(PlanCoverage, "plan_coverage")
    nodes = [node, probe]
    assert spin_until(nodes, lambda: bool(node.regions) and node.floor is not None and client.service_is_ready()
                      and all(p.get_subscription_count() > 0 for p in pubs.values()), 5.0)
    def feed(items):
        for topic, m in items:
            before = (node.t_pose, node.scans_received)
            pubs[topic].publish(m)
            spin_until(nodes, lambda: (node.t_pose, node.scans_received) != before, 1.0)
    feed(bag["before"])
    future = client.call_async(PlanCoverage.Request(region=bag["region"], method="henrich_graf", known_map=True))
    assert spin_until(nodes, future.done, 10.0)
    assert future.result().error_code == PlanCoverage.Response.ERROR_NONE, future.result().error_message
    feed(bag["after"])
    spin_until(nodes, lambda: False, 0.2)
    return paths, node


def compare_paths(name: str, got: list[np.ndarray], want: list[np.ndarray]) -> None:
    assert len(got) == len(want), f"{name}: {len(got)} coverage paths (plan + replans), recorded {len(want)}"
    for k, (a, b) in enumerate(zip(got, want)):
        assert a.shape == b.shape, f"{name}: path {k} has {len(a)} waypoints, recorded {len(b)}"
        err = float(np.max(np.abs(a - b))) if len(a) else 0.0
        assert err < 1e-9, f"{name}: path {k} differs by up to {err:.3g} m (waypoint {int(np.argmax(np.abs(a - b).max(axis=1)))})"


def test_replay_coverage_cores_match_the_recording(run_bag):
    """Plan, replan after the box and final counts as recorded; progress within a cell or two at every report."""
    paths, run, covered = replay_cores(run_bag)
    compare_paths("coverage paths (cores vs recording)", paths, run_bag["paths"])
    last = run_bag["progress"][-1]
    assert run.state == DONE and last.state == CoverageProgress.STATE_DONE
    n = run.counts()
    assert (n["covered"], n["reachable"], n["blocked"]) == (
        last.cells_covered, last.cells_reachable, last.cells_blocked), (n, last)
    assert run.replans == len(run_bag["paths"]) - 1 and run.discovered >= run.replans
    assert abs(n["driven"] - last.path_length) < 1e-6
    stamps = np.array([t for t, _ in covered])
    counts = np.array([c for _, c in covered])
    worst = 0
    for msg in run_bag["progress"]:
        k = int(np.searchsorted(stamps, stamp_ns(msg), side="right")) - 1
        if k >= 0 and msg.state == CoverageProgress.STATE_RUNNING:
            worst = max(worst, abs(int(counts[k]) - msg.cells_covered))
    assert worst <= CELL_SLACK, f"progress: covered cells differ by up to {worst} from the recorded reports"


def test_replay_coverage_node_matches_the_cores_and_the_recording(run_bag, rclpy_context, spin_until):
    """coverage_node over DDS: the cores' paths and counts exactly, hence the recording's."""
    core_paths, core_run, _ = replay_cores(run_bag)
    paths, node = replay_node(rclpy_context, spin_until, run_bag)
    compare_paths("coverage paths (node vs cores)", paths, core_paths)
    compare_paths("coverage paths (node vs recording)", paths, run_bag["paths"])
    assert node.run.state == DONE and node.run.counts() == core_run.counts()
    assert node.run.discovered == core_run.discovered and node.run.replans == core_run.replans
