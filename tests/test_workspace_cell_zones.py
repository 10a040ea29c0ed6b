"""Workspace test: reactions (3)/(4) of lecture 3.1 with motion in the node graph (cell_zones_demo.yaml).

A person stands beside station A: the arm stops, turns about joint 1 to station B (never closer than the
protective distance to the person while it moves) and works there while the person is in A's working area;
after they left it returns to A and resumes; the NOT-AUS then stops everything and latches.
"""
from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from geometry_msgs.msg import PointStamped
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rki_msgs.msg import AxisControlState, PolygonMap, SafetyState
from std_msgs.msg import String

pytestmark = pytest.mark.ros
LAUNCH = Path(__file__).resolve().parents[1] / "src" / "rki_sim_bridge" / "launch" / "cell_zones_demo.yaml"
PROTECTIVE_DISTANCE = 0.793  # [m] d_p = r_body + K (t_detect + t_brake + t_settle), bench/safety.py
SPEED_WINDOW = 0.2          # [s] window of the frame speeds
MOVING = 0.01                # [m/s] largest-frame speed above which the arm counts as moving


def stamp(msg) -> float:
    return msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9


def inside(p, poly) -> bool:
    x, y, k = p[0], p[1], len(poly)
    c = False
    for i in range(k):
        (x0, y0), (x1, y1) = poly[i], poly[(i + 1) % k]
        if (y0 > y) != (y1 > y) and x < x0 + (y - y0) * (x1 - x0) / (y1 - y0):
            c = not c
    return c


def test_arm_works_at_the_distant_station_and_returns(launched, rclpy_context, spin_until, tmp_path):
    import yaml

    from rki_manipulator.core.kinematics import frame_transforms
    from rki_manipulator.core.model import load_robot
    spec = yaml.safe_load(LAUNCH.read_text())
    cell = next(n for n in spec["nodes"] if n["name"] == "cell_sim")["parameters"]
    assert cell["script_from_first_state"], "the scenario must not depend on how long the nodes take to start"
    bag_dir = tmp_path / "bag"
    next(n for n in spec["nodes"] if n["name"] == "recorder")["parameters"]["output"] = str(bag_dir)
    proc = launched(yaml.safe_dump(spec))
    robot = load_robot("kr160")
    probe = Node("probe", context=rclpy_context)
    control: list[AxisControlState] = []
    jobs: list[dict] = []
    safety: list[SafetyState] = []
    person: list[tuple[float, float, float]] = []
    maps: list[PolygonMap] = []
    probe.create_subscription(AxisControlState, "axis_control_state", control.append, 1000)
    probe.create_subscription(String, "safe_job_state", lambda m: jobs.append(json.loads(m.data)), 1000)
    probe.create_subscription(SafetyState, "safety_state", safety.append, 1000)
    probe.create_subscription(PointStamped, "person", lambda m: person.append((stamp(m), m.point.x, m.point.y)), 1000)
    probe.create_subscription(PolygonMap, "cell_map", maps.append, QoSProfile(
        depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL))

    def job_at(station, after=0.0):
        return next((j for j in jobs if j["t"] > after and j["mode"] == "work" and j["station"] == station
                     and j["override"] > 0.0), None)
    assert spin_until([probe], lambda: job_at("A") is not None, 60.0), "the job never started at station A"
    assert spin_until([probe], lambda: any(j["mode"] == "transfer" and j["target"] == "B" for j in jobs), 60.0), \
        "no transfer to station B"
    start_b = next(j for j in jobs if j["mode"] == "transfer" and j["target"] == "B")
    assert start_b["reaction"] == "WORK_DISTANT" and "mat_work_315" in start_b["reason"]
    assert spin_until([probe], lambda: job_at("B") is not None, 40.0), "the arm never worked at station B"
    at_b = job_at("B")
    assert spin_until([probe], lambda: any(j["mode"] == "transfer" and j["target"] == "A" and j["t"] > at_b["t"]
                                           for j in jobs), 40.0), "no transfer back to station A"
    back = next(j for j in jobs if j["mode"] == "transfer" and j["target"] == "A" and j["t"] > at_b["t"])
    assert spin_until([probe], lambda: job_at("A", back["t"]) is not None, 40.0), "the job did not resume at A"
    home = job_at("A", back["t"])
    assert spin_until([probe], lambda: any(s.emergency_stop for s in safety), 40.0), "no NOT-AUS"
    t_estop = stamp(next(s for s in safety if s.emergency_stop))
    assert spin_until([probe], lambda: bool(control) and stamp(control[-1]) > t_estop + 2.0, 20.0), \
        "the simulation stalled after the NOT-AUS"
    assert maps, "no cell map received"

    # --- what happened, from the recorded states
    work_poly = next(p for p in maps[0].polygons if p.name == "working_area").vertices
    work_poly = [(v.x, v.y) for v in work_poly]
    tc = np.array([stamp(c) for c in control])
    q = np.array([c.position for c in control])
    qd_ref = np.array([c.velocity_desired for c in control])
    pts = np.array([frame_transforms(robot, qi)[1:, :2, 3] for qi in q])          # frames beyond the base
    # frame speeds over SPEED_WINDOW: from one message to the next, a single encoder count (or two states with
    # nearly the same stamp) would look like motion
    prev = np.clip(np.searchsorted(tc, tc - SPEED_WINDOW), 0, len(tc) - 1)
    span = tc - tc[prev]
    speed = np.where(span > 0.5 * SPEED_WINDOW,
                     np.max(np.linalg.norm(pts - pts[prev], axis=2), axis=1) / np.maximum(span, 1e-9), 0.0)
    pt = np.array(person)
    idx = np.clip(np.searchsorted(pt[:, 0], tc), 0, len(pt) - 1)
    pxy = pt[idx, 1:]
    dist = np.min(np.linalg.norm(pts - pxy[:, None, :], axis=2), axis=1)
    t_person = next(t for t, x, y in person if math.hypot(x - person[0][1], y - person[0][2]) > 1e-6)
    in_cell = tc >= t_person
    moving = (speed > MOVING) & in_cell
    d_min = float(dist[moving].min())
    print(f"\ncell_zones: transfer A->B from t = {start_b['t']:.2f} s, working at B from {at_b['t']:.2f} s, "
          f"transfer B->A from {back['t']:.2f} s, working at A again from {home['t']:.2f} s; "
          f"min distance arm frames - person while moving {d_min:.3f} m")

    q1 = np.degrees(q[:, 0])
    at_b_phase = (tc >= at_b["t"]) & (tc <= back["t"])
    assert np.all(np.abs(q1[at_b_phase] - 150.0) < 20.0), "the arm was not at station B while working there"
    person_in_a = np.array([inside(p, work_poly) and abs(math.degrees(math.atan2(p[1], p[0]))) < 45.0 for p in pxy])
    assert np.any(at_b_phase & person_in_a & (np.max(np.abs(qd_ref), axis=1) > 1e-3)), \
        "the arm did not work at B while the person was in A's working area"
    assert d_min >= PROTECTIVE_DISTANCE, f"the moving arm came within {d_min:.3f} m of the person"
    home_phase = (tc >= home["t"]) & (tc < t_estop)
    assert np.any(home_phase) and np.all(np.abs(q1[home_phase]) < 20.0), "the arm did not return to station A"
    assert np.any(home_phase & (np.max(np.abs(qd_ref), axis=1) > 1e-3)), "the job did not resume at A"

    # --- NOT-AUS: shutdown, latched, everything at rest
    assert any(s.emergency_stop and s.reaction == SafetyState.REACTION_STOP for s in safety)
    assert any(j["reaction"] == "SHUTDOWN" for j in jobs if j["t"] >= t_estop)
    rest = tc >= t_estop + 1.0
    assert np.any(rest) and np.all(np.abs(qd_ref[rest]) < 1e-9), "the reference did not stop within 1 s of NOT-AUS"
    late = rest & (tc >= t_estop + 1.5)
    assert np.all(speed[late] < MOVING), (
        f"the arm still moves after the NOT-AUS: {speed[late].max():.4f} m/s at t = "
        f"{tc[late][np.argmax(speed[late])]:.3f} s (NOT-AUS at {t_estop:.3f} s; speeds "
        f"{np.round(speed[late][:20], 4).tolist()})")
    probe.destroy_node()

    # --- the safety state and what the job did are recorded
    import signal

    from rki_sim_bridge.bags import Bag
    proc.send_signal(signal.SIGINT)
    proc.wait(timeout=30)
    counts = {t: i.message_count for t, i in Bag(bag_dir).topics.items()}
    for topic in ("/safety_state", "/safe_job_state", "/safety_sensors", "/person", "/axis_control_state"):
        assert counts.get(topic, 0) > 0, f"{topic} not recorded: {counts}"
