"""Benchmark of the bag tools: recording throughput without drops, and reading throughput.

Record: bag_recorder_node runs in its own process (pinned to core 0 with
taskset), recording one topic of std_msgs/Int64 (subscription history ``queue_depth``
10000, env RKI_BENCH_QUEUE_DEPTH; 0 = keep all); a publisher process (core 1)
waits until the recorder has subscribed, then publishes ``--messages``
messages as fast as it can: raw CDR bytes, reliable, history deep enough
for the whole run, so a slow recorder shows as drops, not as a blocked
publisher. The publisher alone reaches about 20k msg/s, so it can bound the
figure; its own rate is stored in meta.publisher. The recorder is stopped
with SIGINT afterwards; its bag is read back. record_msgs_per_s is the number
recorded divided by the receive-time span of the bag; record_drops is
published minus recorded. Read: the bag is read back and every message
deserialised with rosbags (Bag.messages + Bag.decode). Reference in the same
run: the raw write rate of BagWriter alone (no ROS), which bounds what the
recorder can reach.

Run from the repository root: ``python bench/bags.py [--messages 100000] [--runs 3]``.
Writes bench/results/bags.json.
"""
from __future__ import annotations

import argparse
import ast
import json
import os
import platform
import signal
import statistics
import subprocess
import sys
import tempfile
import time
from datetime import datetime, timezone
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
QUEUE_DEPTH = int(os.environ.get("RKI_BENCH_QUEUE_DEPTH", "10000"))
TARGETS = {"record_msgs_per_s": 20000.0, "record_drops": 0, "read_msgs_per_s": 50000.0}

PUBLISHER = r"""
import sys, time, rclpy
from rclpy.node import Node
from rclpy.qos import QoSProfile, HistoryPolicy, ReliabilityPolicy
from rclpy.experimental import EventsExecutor
from std_msgs.msg import Int64
n = int(sys.argv[1])
rclpy.init()
node = Node("bench_publisher")
# reliable, history deep enough for the whole run: publish never blocks and never overwrites an unacked sample
pub = node.create_publisher(Int64, "bench", QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=n,
                                                      reliability=ReliabilityPolicy.RELIABLE))
ex = EventsExecutor(); ex.add_node(node)
t_end = time.monotonic() + 30
while pub.get_subscription_count() == 0 and time.monotonic() < t_end:
    ex.spin_once(timeout_sec=0.05)
time.sleep(1.0)  # the recorder finishes subscribing
data = [bytes([0, 1, 0, 0]) + i.to_bytes(8, "little") for i in range(n)]
t0 = time.perf_counter()
from rclpy._rclpy_pybind11 import RCLError
retries = 0
for d in data:
    while True:
        try:
            pub.publish(d)
            break
        except RCLError:  # a send failed (resources): retry
            retries += 1
dt = time.perf_counter() - t0
print(f"published {n} in {dt:.3f} s ({retries} blocked publish calls retried)", flush=True)
time.sleep(2.0)
node.destroy_node(); rclpy.try_shutdown()
"""


def writer_reference(n: int) -> float:
    """BagWriter.write rate alone [msg/s] for n Int64 messages (no ROS)."""
    from rki_sim_bridge.bags import BagWriter
    with tempfile.TemporaryDirectory() as tmp:
        w = BagWriter(Path(tmp) / "ref")
        tid = w.add_topic("/bench", "std_msgs/msg/Int64")
        data = [bytes([0, 1, 0, 0]) + i.to_bytes(8, "little") for i in range(n)]
        t0 = time.perf_counter()
        for i, d in enumerate(data):
            w.write(tid, i, d)
        w.close()
        return n / (time.perf_counter() - t0)


def record_run(n: int, domain: int, out: Path) -> dict:
    """One recording run: recorder and publisher processes, return counts and rate."""
    from rki_sim_bridge.bags import Bag
    env = dict(os.environ, ROS_DOMAIN_ID=str(domain), ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")
    rec = subprocess.Popen(["taskset", "-c", "0", sys.executable, "-m", "rki_sim_bridge.nodes.bag_recorder_node",
                            "--ros-args", "-p", f"output:={out}", "-p", "topics:=[/bench]", "-p", f"queue_depth:={QUEUE_DEPTH}", "--log-level", "warn"],
                           env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    pub = subprocess.run(["taskset", "-c", "1", sys.executable, "-c", PUBLISHER, str(n)], env=env,
                         capture_output=True, text=True, timeout=300)
    rec.send_signal(signal.SIGINT)
    log, _ = rec.communicate(timeout=60)
    if rec.returncode != 0 or pub.returncode != 0:
        raise RuntimeError(f"recorder exit {rec.returncode}: {log}\npublisher exit {pub.returncode}: {pub.stderr}")
    bag = Bag(out)
    times = [m.t_ns for m in bag.messages(["/bench"])]
    values = [int.from_bytes(m.data[4:12], "little") for m in bag.messages(["/bench"])]
    span = (times[-1] - times[0]) * 1e-9 if len(times) > 1 else float("nan")
    return {"published": n, "recorded": len(times), "drops": n - len(set(values)),
            "in_order": values == sorted(values), "msgs_per_s": (len(times) - 1) / span, "publisher": pub.stdout.strip()}


def read_rate(bag_dir: Path) -> tuple[float, float]:
    """(raw read rate, read + deserialize rate) [msg/s] of a bag."""
    from rki_sim_bridge.bags import Bag
    bag = Bag(bag_dir)
    t0 = time.perf_counter()
    n = sum(1 for _ in bag.messages())
    raw = n / (time.perf_counter() - t0)
    bag.registry()
    t0 = time.perf_counter()
    total = 0
    for m in bag.messages():
        total += bag.decode(m).data
    return raw, n / (time.perf_counter() - t0)


def count_replay_tests() -> int:
    """Test functions named test_replay_* in tests/ (the golden-bag replay tests)."""
    count = 0
    for path in (ROOT / "tests").glob("test_*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.FunctionDef) and node.name.startswith("test_replay_"):
                count += 1
    return count


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--messages", type=int, default=100000)
    parser.add_argument("--runs", type=int, default=3)
    args = parser.parse_args()
    ref = writer_reference(args.messages)
    runs = []
    with tempfile.TemporaryDirectory() as tmp:
        for i in range(args.runs):
            runs.append(record_run(args.messages, 60 + (os.getpid() + i) % 40, Path(tmp) / f"run{i}"))
        raw, decoded = read_rate(Path(tmp) / "run0")
    best = statistics.median(r["msgs_per_s"] for r in runs)
    result = {
        "record_msgs_per_s": best,
        "record_msgs_per_s_runs": [r["msgs_per_s"] for r in runs],
        "record_drops": max(r["drops"] for r in runs),
        "record_in_order": all(r["in_order"] for r in runs),
        "read_msgs_per_s": decoded,
        "read_raw_msgs_per_s": raw,
        "writer_reference_msgs_per_s": ref,
        "replay_tests": count_replay_tests(),
        "targets": TARGETS,
        "meta": {"date": datetime.now(timezone.utc).isoformat(timespec="seconds"), "python": platform.python_version(),
                 "messages_per_run": args.messages, "runs": args.runs, "message": "std_msgs/msg/Int64 (12 B CDR)",
                 "queue_depth": QUEUE_DEPTH,
                 "compared": "bag_recorder_node (own process, core 0, EventsExecutor, raw subscription) recording a "
                             "reliable publisher (history = whole run) (core 1) publishing raw bytes as fast as possible; "
                             "reference: BagWriter.write alone", "publisher": [r["publisher"] for r in runs]},
    }
    out = ROOT / "bench" / "results" / "bags.json"
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(result, indent=2) + "\n")
    rows = [("record_msgs_per_s", f"{best:,.0f}", f">= {TARGETS['record_msgs_per_s']:,.0f}"),
            ("record_drops", str(result["record_drops"]), "0"),
            ("read_msgs_per_s (deserialize)", f"{decoded:,.0f}", f">= {TARGETS['read_msgs_per_s']:,.0f}"),
            ("read_raw_msgs_per_s", f"{raw:,.0f}", "-"),
            ("writer_reference_msgs_per_s", f"{ref:,.0f}", "-"),
            ("replay_tests", str(result["replay_tests"]), "-")]
    w = max(len(r[0]) for r in rows)
    print(f"{'figure'.ljust(w)}  {'value':>12}  target")
    for name, value, target in rows:
        print(f"{name.ljust(w)}  {value:>12}  {target}")
    print(f"written to {out.relative_to(ROOT)}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
