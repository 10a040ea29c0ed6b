"""Benchmark of mobile_sim_node: real-time factor of the node publishing every topic.

The node runs in its own process pinned to one core (taskset), as fast as
possible (speed_factor 0), with the default rates: internal step 200 Hz, laser
10 Hz, sonar 10 Hz, encoders, gyro, bumper and ground truth 50 Hz, landmarks
5 Hz, and /clock after every 20 ms chunk. This process (pinned to the other
core) subscribes to every topic, counts what arrives and drives the robot on a
circle in Room23 with a constant cmd_vel. The real-time factor is simulated
seconds (from /clock) per wall-clock second, the median of several runs.
Reference in the same run: the simulator core alone (MobileSim.step, no ROS)
on the same core, so that the ROS overhead is visible as a ratio.

Run from the repository root: ``./run.sh bench sim [--runs 3] [--seconds 8]``.
Writes bench/results/sim.json.
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import subprocess
import sys
import time
from datetime import datetime, timezone
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
TARGET_RTF = 20.0
TOPICS = ("joint_states", "imu", "scan", "sonar", "bumper", "landmarks", "ground_truth")
RATES = {"joint_states": 50, "imu": 50, "scan": 10, "sonar": 10, "bumper": 50, "landmarks": 5, "ground_truth": 50}


def core_rtf(sim_seconds: float = 20.0) -> float:
    """Real-time factor of the core alone, same rates and chunking as the node, on this core."""
    from rki_sim_bridge.core import MobileSim, SimConfig, load_world
    sim = MobileSim(load_world("lecture_building"), SimConfig(seed=0))
    t0 = time.perf_counter()
    while sim.time < sim_seconds:
        sim.set_cmd(0.5, 0.3, sim.time)
        sim.step(0.02)
    return sim.time / (time.perf_counter() - t0)


def node_run(seconds: float, domain: int) -> dict:
    """Start the node on core 0, subscribe here on core 1 for ``seconds`` of wall time."""
    import rclpy
    from geometry_msgs.msg import Twist
    from nav_msgs.msg import Odometry
    from rclpy.experimental import EventsExecutor
    from rclpy.node import Node
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from rki_msgs.msg import BumperState, LandmarkArray, RangeRing
    from rosgraph_msgs.msg import Clock
    from sensor_msgs.msg import Imu, JointState, LaserScan

    env = dict(os.environ, ROS_DOMAIN_ID=str(domain), ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")
    exe = Path(sys.prefix) / "lib" / "rki_sim_bridge" / "mobile_sim_node"
    proc = subprocess.Popen(["taskset", "-c", "0", str(exe), "--ros-args", "-p", "speed_factor:=0.0",
                             "--log-level", "warn"], env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    os.sched_setaffinity(0, {1})
    rclpy.init(domain_id=domain)
    node = Node("sim_bench")
    qos = QoSProfile(depth=100, reliability=ReliabilityPolicy.BEST_EFFORT)
    kinds = {"joint_states": JointState, "imu": Imu, "scan": LaserScan, "sonar": RangeRing, "bumper": BumperState,
             "landmarks": LandmarkArray, "ground_truth": Odometry}
    counts = {t: 0 for t in TOPICS}
    clock: list[tuple[float, float]] = []

    def counter(topic):
        def cb(_msg):
            counts[topic] += 1
        return cb
    for t in TOPICS:
        node.create_subscription(kinds[t], t, counter(t), qos)
    node.create_subscription(Clock, "/clock", lambda m: clock.append((time.monotonic(), m.clock.sec + m.clock.nanosec * 1e-9)),
                             QoSProfile(depth=100, reliability=ReliabilityPolicy.BEST_EFFORT))
    cmd_pub = node.create_publisher(Twist, "cmd_vel", 1)
    cmd = Twist()
    cmd.linear.x, cmd.angular.z = 0.5, 0.3
    executor = EventsExecutor()
    executor.add_node(node)
    try:
        t_start = time.monotonic()
        while not clock and time.monotonic() - t_start < 30.0:  # start-up and discovery
            executor.spin_once(timeout_sec=0.05)
        if not clock:
            raise RuntimeError("no /clock from mobile_sim_node within 30 s: " + proc.stderr.read1().decode())
        warm_end = time.monotonic() + 1.0
        while time.monotonic() < warm_end:
            executor.spin_once(timeout_sec=0.01)
        first = clock[-1]
        counts0 = dict(counts)
        t_end = time.monotonic() + seconds
        next_cmd = 0.0
        while time.monotonic() < t_end:
            if time.monotonic() >= next_cmd:
                cmd_pub.publish(cmd)
                next_cmd = time.monotonic() + 0.02
            executor.spin_once(timeout_sec=0.005)
        last = clock[-1]
    finally:
        proc.send_signal(2)
        try:
            proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            proc.kill()
        executor.shutdown()
        node.destroy_node()
        rclpy.try_shutdown()
    sim_s, wall_s = last[1] - first[1], last[0] - first[0]
    received = {t: counts[t] - counts0[t] for t in TOPICS}
    return {"rtf": sim_s / wall_s, "sim_seconds": sim_s, "wall_seconds": wall_s,
            "received_fraction": {t: received[t] / max(1.0, sim_s * RATES[t]) for t in TOPICS}}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--runs", type=int, default=3)
    parser.add_argument("--seconds", type=float, default=8.0, help="wall seconds measured per run")
    args = parser.parse_args()
    os.sched_setaffinity(0, {0})
    core = [core_rtf() for _ in range(args.runs)]
    runs = [node_run(args.seconds, 60 + i) for i in range(args.runs)]
    rtf = statistics.median(r["rtf"] for r in runs)
    result = {
        "real_time_factor": rtf,
        "real_time_factor_runs": [r["rtf"] for r in runs],
        "core_real_time_factor": statistics.median(core),
        "node_over_core_ratio": rtf / statistics.median(core),
        "received_fraction": {t: statistics.median(r["received_fraction"][t] for r in runs) for t in TOPICS},
        "targets": {"real_time_factor": TARGET_RTF},
        "meta": {
            "date": datetime.now(timezone.utc).isoformat(timespec="seconds"),
            "python": platform.python_version(), "runs": args.runs, "seconds_per_run": args.seconds,
            "compared": "mobile_sim_node on one core (taskset -c 0), as fast as possible, every topic subscribed "
                        "from another process on the other core; reference: MobileSim core alone on the same core",
            "rates_hz": {"internal": 200, **RATES},
        },
    }
    print(f"{'figure':32s} {'value':>10s} {'target':>10s}")
    print(f"{'real_time_factor (node)':32s} {rtf:10.1f} {'>= ' + str(TARGET_RTF):>10s}")
    print(f"{'core_real_time_factor':32s} {result['core_real_time_factor']:10.1f} {'':>10s}")
    print(f"{'node / core':32s} {result['node_over_core_ratio']:10.3f} {'':>10s}")
    for t, f in result["received_fraction"].items():
        print(f"{'received ' + t:32s} {f:10.3f} {'':>10s}")
    out = ROOT / "bench" / "results" / "sim.json"
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(result, indent=2) + "\n")
    print(f"wrote {out}")
    return 0 if rtf >= TARGET_RTF else 1


if __name__ == "__main__":
    raise SystemExit(main())
