"""Node tests of bag_recorder_node and bag_player_node: rclpy in this process, real topics."""
from __future__ import annotations

import time
from pathlib import Path

import pytest
import yaml
from builtin_interfaces.msg import Time
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rki_msgs.msg import BumperState
from rosbags.highlevel import AnyReader
from rosgraph_msgs.msg import Clock
from std_msgs.msg import Int64

from rki_sim_bridge.bags import Bag, BagWriter, OfferedQos, TypeRegistry
from rki_sim_bridge.nodes.bag_player_node import BagPlayerNode
from rki_sim_bridge.nodes.bag_recorder_node import BagRecorderNode

pytestmark = pytest.mark.ros
SENSOR = QoSProfile(depth=1000, reliability=ReliabilityPolicy.BEST_EFFORT)
RELIABLE = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)
LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)


def recorder(ctx, out: Path, **params) -> BagRecorderNode:
    overrides = [Parameter("output", value=str(out)), Parameter("discovery_period", value=0.1)]
    overrides += [Parameter(k, value=v) for k, v in params.items()]
    return BagRecorderNode(context=ctx, parameter_overrides=overrides)


def player(ctx, bag: Path, **params) -> BagPlayerNode:
    overrides = [Parameter("bag", value=str(bag)), Parameter("delay", value=0.5)]
    overrides += [Parameter(k, value=v) for k, v in params.items()]
    return BagPlayerNode(context=ctx, parameter_overrides=overrides)


def record_two_topics(ctx, spin_until, out: Path):
    """Record 50 Int64 (best effort) and one latched BumperState from an in-process publisher node."""
    src = Node("source", context=ctx)
    nums = src.create_publisher(Int64, "numbers", SENSOR)
    bump = src.create_publisher(BumperState, "bumper", LATCHED)
    bump.publish(BumperState(contact=True, sectors=[False, True, False]))
    rec = recorder(ctx, out, topics=["numbers", "/bumper"])
    assert spin_until([src, rec], lambda: len(rec._subs) == 2 and nums.get_subscription_count() > 0, 5.0)
    for i in range(50):
        nums.publish(Int64(data=i))
        spin_until([src, rec], lambda: False, 0.002)
    spin_until([src, rec], lambda: rec.writer.topics[rec.writer.topic_id("/numbers")].stats.count >= 50, 2.0)
    return src, rec


def test_recorded_publisher_reads_back_with_rosbags_and_mcap(rclpy_context, spin_until, tmp_path):
    """Every Int64 and the latched BumperState come back from both AnyReader and the mcap_ros2 decoder."""
    src, rec = record_two_topics(rclpy_context, spin_until, tmp_path / "bag")
    rec.destroy_node()
    assert rec.summary is not None and rec.summary.message_count == 51
    with AnyReader([tmp_path / "bag"]) as r:
        got = {}
        for c, _, raw in r.messages():
            got.setdefault(c.topic, []).append(r.deserialize(raw, c.msgtype))
    assert [m.data for m in got["/numbers"]] == list(range(50))
    assert got["/bumper"][0].contact and list(got["/bumper"][0].sectors) == [False, True, False]
    with open(tmp_path / "bag" / "bag_0.mcap", "rb") as f:
        decoded = [(ch.topic, d) for _, ch, _, d in make_reader(f, decoder_factories=[DecoderFactory()])
                   .iter_decoded_messages()]
    assert [d.data for t, d in decoded if t == "/numbers"] == list(range(50))
    src.destroy_node()


def test_recorded_qos_and_type_hash_match_the_live_publishers(rclpy_context, spin_until, tmp_path):
    """metadata.yaml stores each publisher's reliability/durability and its live topic_type_hash."""
    src, rec = record_two_topics(rclpy_context, spin_until, tmp_path / "bag")
    live = {t: str(src.get_publishers_info_by_topic(t)[0].topic_type_hash) for t in ("/numbers", "/bumper")}
    rec.destroy_node()
    info = yaml.safe_load((tmp_path / "bag" / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    meta = {t["topic_metadata"]["name"]: t["topic_metadata"] for t in info["topics_with_message_count"]}
    assert meta["/numbers"]["type_description_hash"] == live["/numbers"]
    assert meta["/bumper"]["type_description_hash"] == live["/bumper"] and live["/bumper"].startswith("RIHS01_")
    assert meta["/numbers"]["offered_qos_profiles"][0]["reliability"] == "best_effort"
    assert meta["/bumper"]["offered_qos_profiles"][0]["durability"] == "transient_local"
    src.destroy_node()


def test_recorder_finds_topics_that_appear_later_and_skips_excluded(rclpy_context, spin_until, tmp_path):
    """Recording all topics picks up a publisher created after start-up and leaves out /rosout."""
    rec = recorder(rclpy_context, tmp_path / "bag")
    spin_until([rec], lambda: False, 0.3)
    src = Node("late", context=rclpy_context)
    pub = src.create_publisher(Int64, "late_topic", RELIABLE)
    assert spin_until([src, rec], lambda: "/late_topic" in rec._subs and pub.get_subscription_count() > 0, 5.0)
    pub.publish(Int64(data=7))
    assert spin_until([src, rec], lambda: rec.writer.summary().message_count >= 1, 2.0)
    rec.destroy_node()
    topics = Bag(tmp_path / "bag").topics
    assert "/late_topic" in topics and "/rosout" not in topics
    src.destroy_node()


def test_recorder_with_sim_time_stores_simulated_receive_times(rclpy_context, spin_until, tmp_path):
    """With use_sim_time, messages received after /clock = 100 s are stored at 100 s, not wall time."""
    src = Node("sim", context=rclpy_context)
    clock = src.create_publisher(Clock, "/clock", 10)
    nums = src.create_publisher(Int64, "numbers", RELIABLE)
    rec = recorder(rclpy_context, tmp_path / "bag", topics=["numbers"], use_sim_time=True)
    for _ in range(20):
        clock.publish(Clock(clock=Time(sec=100, nanosec=0)))
        spin_until([src, rec], lambda: False, 0.05)
    assert spin_until([src, rec], lambda: "/numbers" in rec._subs and nums.get_subscription_count() > 0, 5.0)
    nums.publish(Int64(data=1))
    assert spin_until([src, rec], lambda: rec.writer.summary().message_count >= 1, 2.0)
    rec.destroy_node()
    (msg,) = list(Bag(tmp_path / "bag").messages())
    assert msg.t_ns == 100_000_000_000
    src.destroy_node()


# ---------------------------------------------------------------------- player
def numbers_bag(path: Path, n: int = 10, step_s: float = 0.1, reliability: str = "best_effort") -> Path:
    """A bag of n Int64 0..n-1 on /numbers, one every step_s [s] from t = 50 s."""
    reg = TypeRegistry()
    with BagWriter(path, registry=reg) as w:
        tid = w.add_topic("/numbers", "std_msgs/msg/Int64", [OfferedQos(reliability=reliability)])
        for i in range(n):
            w.write(tid, 50_000_000_000 + int(i * step_s * 1e9),
                    reg.store.serialize_cdr(reg.store.types["std_msgs/msg/Int64"](data=i), "std_msgs/msg/Int64"))
    return path


class Listener:
    """Collects (arrival monotonic time [s], value) on a topic and /clock values [ns]."""

    def __init__(self, ctx, topic: str = "numbers", qos: QoSProfile = SENSOR) -> None:
        self.node = Node("listener", context=ctx)
        self.got: list[tuple[float, int]] = []
        self.clock: list[int] = []
        self.node.create_subscription(Int64, topic, lambda m: self.got.append((time.monotonic(), m.data)), qos)
        self.node.create_subscription(Clock, "/clock",
                                      lambda m: self.clock.append(m.clock.sec * 10 ** 9 + m.clock.nanosec), 1000)


def test_player_repeats_content_and_relative_timing_at_rate_factor(rclpy_context, spin_until, tmp_path):
    """At rate 2 the ten values arrive in order, 0.9 s of bag time taking 0.45 s (+- 60 ms)."""
    bag = numbers_bag(tmp_path / "bag")
    lis = Listener(rclpy_context)
    play = player(rclpy_context, bag, rate=2.0)
    assert spin_until([lis.node, play], lambda: play.exit_code is not None, 10.0)
    assert play.exit_code == 0
    assert [v for _, v in lis.got] == list(range(10))
    span = lis.got[-1][0] - lis.got[0][0]
    assert abs(span - 0.45) < 0.06, span
    gaps = [b[0] - a[0] for a, b in zip(lis.got, lis.got[1:])]
    # The median gap is the bag's 0.1 s at rate 2; single gaps may stretch on a loaded machine.
    assert 0.04 < sorted(gaps)[len(gaps) // 2] < 0.06, gaps


def test_player_publishes_clock_in_bag_time(rclpy_context, spin_until, tmp_path):
    """/clock runs from the bag's first message time to its last, never backwards."""
    bag = numbers_bag(tmp_path / "bag")
    lis = Listener(rclpy_context)
    play = player(rclpy_context, bag, rate=1.0)
    assert spin_until([lis.node, play], lambda: play.exit_code is not None, 10.0)
    spin_until([lis.node, play], lambda: False, 0.1)
    assert len(lis.clock) > 20
    assert lis.clock == sorted(lis.clock)
    assert lis.clock[0] >= 50_000_000_000 and 50_850_000_000 <= lis.clock[-1] <= 51_000_000_000


def test_player_remaps_a_topic(rclpy_context, spin_until, tmp_path):
    """With remappings ['/numbers:=/replayed'] the values arrive on /replayed and none on /numbers."""
    bag = numbers_bag(tmp_path / "bag", n=5, step_s=0.01)
    moved, original = Listener(rclpy_context, "replayed"), Listener(rclpy_context, "numbers")
    play = player(rclpy_context, bag, rate=1.0, remappings=["/numbers:=/replayed"])
    assert spin_until([moved.node, original.node, play], lambda: play.exit_code is not None, 10.0)
    assert [v for _, v in moved.got] == list(range(5)) and original.got == []


def test_player_as_fast_as_possible_plays_everything_and_offsets_start(rclpy_context, spin_until, tmp_path):
    """Rate 0 plays the 200 reliable messages from start_offset 1 s on (values 100..199) quickly, exit 0."""
    bag = numbers_bag(tmp_path / "bag", n=200, step_s=0.01, reliability="reliable")
    lis = Listener(rclpy_context, qos=RELIABLE)
    play = player(rclpy_context, bag, rate=0.0, start_offset=1.0, qos_depth=1000)
    assert spin_until([lis.node, play], lambda: play.exit_code is not None, 10.0)
    assert play.exit_code == 0 and [v for _, v in lis.got] == list(range(100, 200))
    assert lis.got[-1][0] - lis.got[0][0] < 0.5


def test_player_refuses_a_bag_without_metadata_naming_it(rclpy_context, tmp_path):
    """A directory without metadata.yaml stops start-up with a ValueError naming it."""
    (tmp_path / "empty").mkdir()
    with pytest.raises(ValueError, match=r"empty: no metadata.yaml"):
        player(rclpy_context, tmp_path / "empty")
