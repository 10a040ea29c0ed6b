"""Benchmark of the bag tools: recording throughput without drops, and reading throughput.

Record: bag_recorder_node runs in its own process with its default
parameters (subscription history ``queue_depth`` 10000; env
RKI_BENCH_QUEUE_DEPTH sets another, 0 = keep all), recording one topic of
std_msgs/Int64. ``--publishers`` processes (default 2) wait until the
recorder has subscribed, then each publishes ``--messages``
messages as fast as it can: raw CDR bytes carrying the publisher's number and
a sequence number, reliable, history deep enough for the whole run, so a slow
recorder shows as drops, not as a blocked publisher. Each publisher waits until
the recorder has acknowledged everything (``wait_for_all_acked``) before it
exits, so that no sample still in its history is lost with it. No process is
pinned: the recorder shares the two cores with its load.

Why several publishers: one Python publisher costs about 45 us per message
(the Fast DDS send path; it publishes 700k msg/s with no reader), so it
offers only about 20k msg/s and bounds what a recorder can show. The same run
with a single publisher (``--single-runs``, recorder and publisher pinned to
one core each) is stored as ``record_single_publisher_msgs_per_s`` for
comparison.

The recorder is stopped with SIGINT afterwards; its bag is read back.
record_msgs_per_s is the number recorded divided by the receive-time span of
the bag (median over ``--runs``); record_drops is published minus distinct
recorded (max over runs); the recorder's CPU share over the recording span is
read from /proc. Read: the bag is read back and every message deserialised
with rosbags (Bag.messages + Bag.decode). Reference in the same run: the raw
write rate of BagWriter alone (no ROS), which bounds what the recorder can
reach.

Run from the repository root: ``python bench/bags.py [--messages 60000] [--publishers 2] [--runs 5]``.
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
QUEUE_DEPTH = os.environ.get("RKI_BENCH_QUEUE_DEPTH")   # None: the recorder's default
TARGETS = {"record_msgs_per_s": 20000.0, "record_drops": 0, "read_msgs_per_s": 50000.0}

PUBLISHER = r"""
import sys, time, rclpy
from rclpy.duration import Duration
from rclpy.node import Node
from rclpy.qos import QoSProfile, HistoryPolicy, ReliabilityPolicy
from rclpy.experimental import EventsExecutor
from std_msgs.msg import Int64
n, k = int(sys.argv[1]), int(sys.argv[2])
rclpy.init()
node = Node(f"bench_publisher_{k}")
# reliable, history deep enough for the whole run: publish never blocks and never overwrites an unacked sample
pub = node.create_publisher(Int64, "bench", QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=n,
                                                      reliability=ReliabilityPolicy.RELIABLE))
ex = EventsExecutor(); ex.add_node(node)
t_end = time.monotonic() + 30
while pub.get_subscription_count() == 0 and time.monotonic() < t_end:
    ex.spin_once(timeout_sec=0.05)
time.sleep(1.0)  # the recorder finishes subscribing
data = [bytes([0, 1, 0, 0]) + (k * 10**9 + i).to_bytes(8, "little") for i in range(n)]
from rclpy._rclpy_pybind11 import RCLError
retries = 0
t0 = time.perf_counter()
for d in data:
    while True:
        try:
            pub.publish(d)
            break
        except RCLError:  # a send failed (resources): retry
            retries += 1
dt = time.perf_counter() - t0
acked = pub.wait_for_all_acked(Duration(seconds=60))
print(f"{n / dt:.1f} published {n} in {dt:.3f} s ({retries} blocked publish calls retried; "
      f"all acknowledged: {acked})", flush=True)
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


def recorder_default(name: str):
    """A parameter default of bag_recorder_node (what the bench runs with unless told otherwise)."""
    from rki_sim_bridge.nodes.bag_recorder_node import PARAMS
    return next(p.default for p in PARAMS if p.name == name)


def cpu_seconds(pid: int) -> float:
    """User + system CPU time of a process so far [s] (/proc/PID/stat)."""
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def record_run(n: int, publishers: int, domain: int, out: Path, pinned: bool = False) -> dict:
    """One recording run: a recorder and ``publishers`` publisher processes; counts, rate and CPU share.

    ``pinned`` (single publisher only): recorder on core 0, publisher on core 1.
    """
    from rki_sim_bridge.bags import Bag
    env = dict(os.environ, ROS_DOMAIN_ID=str(domain), ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")
    rec = subprocess.Popen((["taskset", "-c", "0"] if pinned else []) + [
        sys.executable, "-m", "rki_sim_bridge.nodes.bag_recorder_node", "--ros-args", "-p", f"output:={out}",
        "-p", "topics:=[/bench]", *(["-p", f"queue_depth:={QUEUE_DEPTH}"] if QUEUE_DEPTH else []),
        "--log-level", "warn"],
        env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    time.sleep(1.0)  # let the recorder start before the load
    cpu0 = cpu_seconds(rec.pid)
    pubs = [subprocess.Popen((["taskset", "-c", "1"] if pinned else []) + [sys.executable, "-c", PUBLISHER, str(n), str(k)],
                             env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
            for k in range(publishers)]
    outs = [p.communicate(timeout=300) for p in pubs]
    cpu1 = cpu_seconds(rec.pid)
    rec.send_signal(signal.SIGINT)
    log, _ = rec.communicate(timeout=60)
    bad = [f"publisher {k} exit {p.returncode}: {o[1]}" for k, (p, o) in enumerate(zip(pubs, outs)) if p.returncode]
    if rec.returncode != 0 or bad:
        raise RuntimeError(f"recorder exit {rec.returncode}: {log}\n" + "\n".join(bad))
    bag = Bag(out)
    times = [m.t_ns for m in bag.messages(["/bench"])]
    values = [int.from_bytes(m.data[4:12], "little") for m in bag.messages(["/bench"])]
    span = (times[-1] - times[0]) * 1e-9 if len(times) > 1 else float("nan")
    in_order = all(sorted(v for v in values if v // 10**9 == k) == [v for v in values if v // 10**9 == k]
                   for k in range(publishers))
    # the recorder's CPU from 1 s after its start to the last publisher's exit (which includes the publishers'
    # start-up and acknowledgement waits) over the receive span only: an upper bound of its share while recording
    busy = (cpu1 - cpu0) / max(span, 1e-9)
    return {"published": n * publishers, "recorded": len(times), "drops": n * publishers - len(set(values)),
            "in_order": in_order, "msgs_per_s": (len(times) - 1) / span,
            "offered_msgs_per_s": sum(float(o[0].split()[0]) for o in outs),
            "recorder_cpu_share": busy,
            "publisher": [o[0].strip().split(" ", 1)[1] for o in outs]}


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
    parser.add_argument("--messages", type=int, default=60000, help="messages per publisher and run")
    parser.add_argument("--publishers", type=int, default=2, help="publisher processes per run")
    parser.add_argument("--runs", type=int, default=5)
    parser.add_argument("--single-runs", type=int, default=3, help="runs with one pinned publisher (comparison)")
    args = parser.parse_args()
    ref = writer_reference(args.messages * args.publishers)
    runs, single = [], []
    with tempfile.TemporaryDirectory() as tmp:
        for i in range(args.runs):
            runs.append(record_run(args.messages, args.publishers, 60 + (os.getpid() + i) % 40, Path(tmp) / f"run{i}"))
        for i in range(args.single_runs):
            single.append(record_run(args.messages * args.publishers, 1, 60 + (os.getpid() + args.runs + i) % 40,
                                     Path(tmp) / f"single{i}", pinned=True))
        raw, decoded = read_rate(Path(tmp) / "run0")
    best = statistics.median(r["msgs_per_s"] for r in runs)
    result = {
        "record_msgs_per_s": best,
        "record_msgs_per_s_runs": [r["msgs_per_s"] for r in runs],
        "record_drops": max(r["drops"] for r in runs),
        "record_in_order": all(r["in_order"] for r in runs),
        "record_offered_msgs_per_s_runs": [r["offered_msgs_per_s"] for r in runs],
        "recorder_cpu_share_runs": [r["recorder_cpu_share"] for r in runs],
        "record_single_publisher_msgs_per_s": statistics.median(r["msgs_per_s"] for r in single) if single else None,
        "record_single_publisher_drops": max((r["drops"] for r in single), default=None),
        "read_msgs_per_s": decoded,
        "read_raw_msgs_per_s": raw,
        "writer_reference_msgs_per_s": ref,
        "replay_tests": count_replay_tests(),
        "targets": TARGETS,
        "meta": {"date": datetime.now(timezone.utc).isoformat(timespec="seconds"), "python": platform.python_version(),
                 "messages_per_publisher": args.messages, "publishers": args.publishers, "runs": args.runs,
                 "single_runs": args.single_runs, "message": "std_msgs/msg/Int64 (12 B CDR)",
                 "queue_depth": int(QUEUE_DEPTH) if QUEUE_DEPTH else recorder_default("queue_depth"),
                 "cpus": os.cpu_count(),
                 "compared": f"bag_recorder_node (own process, EventsExecutor, raw subscription) recording "
                             f"{args.publishers} reliable publishers (history = whole run, wait_for_all_acked) "
                             "publishing raw bytes as fast as they can, no process pinned; "
                             "record_single_publisher: one publisher on core 1, the recorder on core 0; "
                             "reference: BagWriter.write alone",
                 "offered": "sum of the publishers' own publish rates (each over its publish loop)",
                 "recorder_cpu_share": "recorder CPU seconds from before the load to the last publisher's exit, "
                                       "divided by the bag's receive span (1.0 = one core busy); an upper "
                                       "bound, the window is longer than the span",
                 "publisher": [r["publisher"] for r in runs], "single_publisher": [r["publisher"] for r in single]},
    }
    out = ROOT / "bench" / "results" / "bags.json"
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(result, indent=2) + "\n")
    rows = [("record_msgs_per_s", f"{best:,.0f}", f">= {TARGETS['record_msgs_per_s']:,.0f}"),
            ("record_drops", str(result["record_drops"]), "0"),
            ("  runs [msg/s]", " ".join(f"{r['msgs_per_s']:,.0f}" for r in runs), "-"),
            ("  offered by the publishers [msg/s]", " ".join(f"{r['offered_msgs_per_s']:,.0f}" for r in runs), "-"),
            ("  recorder CPU share", " ".join(f"{r['recorder_cpu_share']:.2f}" for r in runs), "-"),
            ("record_single_publisher_msgs_per_s",
             f"{result['record_single_publisher_msgs_per_s']:,.0f}" if single else "-", "-"),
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
