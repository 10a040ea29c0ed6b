"""Workspace test: record the mobile simulator with bag_recorder_node, then replay the bag with bag_player_node.

Simulator, recorder and player each run in their own process (``python -m``);
this test starts and stops them, reads the bag with rosbags and listens to the
replay raw, so that what was played can be compared byte for byte with what
was recorded.
"""
from __future__ import annotations

import queue
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest
from nav_msgs.msg import Odometry
from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rki_msgs.msg import PolygonMap
from rosbags.highlevel import AnyReader
from rosgraph_msgs.msg import Clock

from rki_sim_bridge.bags import Bag
from rki_sim_bridge.nodes.mobile_sim_node import LATCHED

pytestmark = pytest.mark.ros
SENSOR = QoSProfile(depth=1000, reliability=ReliabilityPolicy.BEST_EFFORT)


def start(module: str, *ros_args: str) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-m", f"rki_sim_bridge.nodes.{module}", "--ros-args", *ros_args],
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)


def stop(proc: subprocess.Popen, timeout: float = 10.0) -> tuple[int, str]:
    """SIGINT, wait; return (exit code, output)."""
    if proc.poll() is None:
        proc.send_signal(signal.SIGINT)
    try:
        out, _ = proc.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        proc.kill()
        out, _ = proc.communicate()
    return proc.returncode, out


@pytest.fixture(scope="module")
def sim_bag(tmp_path_factory, ros_domain_module) -> Path:
    """Record 3 s of wall time (about 15 s simulated at speed factor 5) of every simulator topic, once subscribed."""
    out = tmp_path_factory.mktemp("bags") / "sim_run"
    sim = start("mobile_sim_node", "-p", "speed_factor:=5.0")
    rec = start("bag_recorder_node", "-p", f"output:={out}", "-p", "use_sim_time:=true")
    lines: queue.Queue = queue.Queue()   # the recorder's output, read on a thread so that waiting can time out
    reader = threading.Thread(target=lambda: [lines.put(x) for x in iter(rec.stdout.readline, "")], daemon=True)
    reader.start()
    seen = []
    deadline = time.monotonic() + 60.0   # a loaded machine starts the two processes slowly
    while time.monotonic() < deadline and rec.poll() is None:
        try:
            seen.append(lines.get(timeout=0.5))
        except queue.Empty:
            continue
        if "recording '/world_map_markers'" in seen[-1]:   # the last of the simulator's topics, alphabetically
            break
    time.sleep(3.0)
    rec.send_signal(signal.SIGINT)
    code = rec.wait(timeout=30)
    reader.join(timeout=5)
    while not lines.empty():
        seen.append(lines.get())
    log = "".join(seen)
    stop(sim)
    assert code == 0, log
    assert "messages on" in log, log  # the summary table
    return out


@pytest.fixture(scope="module")
def ros_domain_module():
    """A domain id of its own for this module (the simulator, recorder, player and listener share it)."""
    import os

    from conftest import fresh_domain_id
    old = {k: os.environ.get(k) for k in ("ROS_DOMAIN_ID", "ROS_AUTOMATIC_DISCOVERY_RANGE")}
    domain = fresh_domain_id()
    os.environ["ROS_DOMAIN_ID"] = str(domain)
    os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    yield domain
    for k, v in old.items():
        if v is None:
            os.environ.pop(k, None)
        else:
            os.environ[k] = v


def test_recorded_simulation_is_a_readable_bag_in_sim_time(sim_bag):
    """The bag holds every sensor topic at its rate, the latched map, and receive times in simulated seconds."""
    bag = Bag(sim_bag)
    for topic in ("/scan", "/joint_states", "/imu", "/ground_truth", "/world_map", "/clock", "/sonar"):
        assert topic in bag.topics, sorted(bag.topics)
    assert bag.topics["/world_map"].offered_qos[0].durability == "transient_local"
    assert bag.topics["/scan"].offered_qos[0].reliability == "best_effort"
    span = bag.info.duration_ns * 1e-9
    assert 8.0 < span < 25.0, span  # simulated seconds (5x the wall time recorded), not wall seconds
    assert 0.8 * 10 * span < bag.topics["/scan"].message_count < 1.2 * 10 * span
    with AnyReader([sim_bag]) as r:
        conns = [c for c in r.connections if c.topic == "/ground_truth"]
        lags = sorted(abs(t * 1e-9 - (m.header.stamp.sec + m.header.stamp.nanosec * 1e-9))
                      for m, t in ((r.deserialize(raw, c.msgtype), t) for c, t, raw in r.messages(connections=conns)))
    assert bag.info.start_ns > 0  # nothing stored at time 0 before the first /clock
    assert lags and lags[len(lags) // 2] < 0.05  # received at about its own simulated stamp


def test_recorded_simulation_plays_back_byte_for_byte(sim_bag, rclpy_context, spin_until):
    """Played back at rate 5, ground truth arrives byte for byte as recorded, the map is latched, /clock is sim time."""
    bag = Bag(sim_bag)
    stored = [m.data for m in bag.messages(["/ground_truth"])]
    listener = Node("replay_listener", context=rclpy_context)
    got: list[bytes] = []
    maps: list[PolygonMap] = []
    clock: list[float] = []
    listener.create_subscription(Odometry, "ground_truth", got.append, SENSOR, raw=True)
    listener.create_subscription(PolygonMap, "world_map", maps.append, LATCHED)
    listener.create_subscription(Clock, "/clock", lambda m: clock.append(m.clock.sec + m.clock.nanosec * 1e-9), 100)
    play = start("bag_player_node", "-p", f"bag:={sim_bag}", "-p", "rate:=5.0", "-p", "delay:=1.0")
    t0 = time.monotonic()
    assert spin_until([listener], lambda: play.poll() is not None, 30.0), "player did not finish"
    wall = time.monotonic() - t0
    spin_until([listener], lambda: False, 0.2)
    code, log = stop(play)
    assert code == 0, log
    assert len(got) >= 0.98 * len(stored), (len(got), len(stored))
    it = iter(stored)
    assert all(any(g == s for s in it) for g in got), "replayed messages differ from or are out of recorded order"
    assert maps and maps[-1].polygons
    assert clock and abs(clock[-1] - (bag.info.start_ns + bag.info.duration_ns) * 1e-9) < 0.5
    assert wall < 1.0 + bag.info.duration_ns * 1e-9 / 5.0 + 3.0  # start-up + delay + bag time / rate
    listener.destroy_node()
