"""Helpers of the golden-bag replay tests: read a bag's messages as rclpy messages, compare streams.

A replay feeds a bag's recorded inputs into nodes (through DDS, in this
process) or straight into the cores, and compares what comes out with the
outputs recorded in the same bag, matched by header stamp, within stated
tolerances; a mismatch fails with a readable diff of the worst samples.
"""
from __future__ import annotations

import math
import os
from pathlib import Path
from typing import Callable, Iterable

from rclpy.serialization import deserialize_message

from rki_sim_bridge.bags import Bag

BAGS = Path(__file__).resolve().parents[1] / "bags"


def bag_dir(bag_name: str) -> Path:
    """The bag to replay as ``bag_name``: bags/NAME, or the directory in $RKI_REPLAY_<NAME> (./run.sh replay PATH)."""
    override = os.environ.get(f"RKI_REPLAY_{bag_name.upper()}")
    return Path(override) if override else BAGS / bag_name


def get_message(msgtype: str):
    """The rclpy message class of a type name such as ``sensor_msgs/msg/JointState``."""
    import importlib
    pkg, kind, name = msgtype.split("/")
    return getattr(importlib.import_module(f"{pkg}.{kind}"), name)


def read(bag_name: str, topics: Iterable[str]) -> list[tuple[str, int, object]]:
    """(topic, receive time [ns], rclpy message) of the given topics, in bag order."""
    bag = Bag(bag_dir(bag_name))
    wanted = set(topics)
    types = {name: get_message(info.msgtype) for name, info in bag.topics.items() if name in wanted}
    return [(m.topic, m.t_ns, deserialize_message(m.data, types[m.topic])) for m in bag.messages(wanted)]


def stamp_ns(msg) -> int:
    return msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec


def compare(name: str, got: dict[int, tuple[float, ...]], want: dict[int, tuple[float, ...]],
            tolerance: float, labels: tuple[str, ...], min_matches: int) -> None:
    """Assert that every stamp present in both streams agrees within ``tolerance`` (abs, per component)."""
    common = sorted(set(got) & set(want))
    assert len(common) >= min_matches, (f"{name}: only {len(common)} stamps in common "
                                        f"(replay {len(got)}, recorded {len(want)})")
    worst = []
    for k in common:
        err = max(_diff(a, b, label) for a, b, label in zip(got[k], want[k], labels))
        if not math.isfinite(err) or err > tolerance:
            worst.append((err, k))
    if worst:
        worst.sort(reverse=True)
        rows = "\n".join(f"  t = {k * 1e-9:10.3f} s  error {e:.3g}  replay {fmt(got[k], labels)}  recorded "
                         f"{fmt(want[k], labels)}" for e, k in worst[:5])
        raise AssertionError(f"{name}: {len(worst)} of {len(common)} samples differ by more than {tolerance:g}; "
                             f"worst:\n{rows}")


def _diff(a: float, b: float, label: str) -> float:
    """|a - b|, for angles (labels containing 'yaw') wrapped into [-pi, pi)."""
    d = a - b
    if "yaw" in label:
        d = (d + math.pi) % (2.0 * math.pi) - math.pi
    return abs(d)


def fmt(values: tuple[float, ...], labels: tuple[str, ...]) -> str:
    return "(" + ", ".join(f"{label}={v:.6f}" for label, v in zip(labels, values)) + ")"


def feed(spin_until, nodes, publisher, msg, processed: Callable[[], int], timeout: float = 1.0) -> None:
    """Publish one message and spin until ``processed()`` grows (or the timeout passes)."""
    before = processed()
    publisher.publish(msg)
    spin_until(nodes, lambda: processed() > before, timeout)
