"""bag_recorder_node: record topics into a rosbag2 bag (metadata.yaml v9 + MCAP), as ``ros2 bag record`` would.

Records the listed topics, or every topic the graph shows (found again every
``discovery_period`` seconds, so late publishers are picked up). Each topic is
subscribed raw: the serialized CDR is stored as it arrives, never decoded.
The subscription QoS follows the topic's publishers (best-effort if any
publisher is best-effort, transient-local if all are, as rosbag2 does), and
their offered profiles are stored with the topic. Receive times come from the
node's clock, so with ``use_sim_time`` a bag of a simulation carries
simulated time. The bag is split by size or duration; on Ctrl-C or SIGTERM the
open file is finished and metadata.yaml written, so the bag is always
readable, and a summary table (count, rate, losses per topic) is logged.
The file work is done by :mod:`rki_sim_bridge.bags`.
"""
from __future__ import annotations

import importlib
import re
import time
from datetime import datetime
from pathlib import Path

from rclpy.clock import Clock, ClockType
from rclpy.event_handler import SubscriptionEventCallbacks
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from rki_sim_bridge.bags import BagSummary, BagWriter, OfferedQos, SplitPolicy, TypeRegistry
from rki_sim_bridge.bags.errors import BagError, UnknownMessageTypeError
from rki_mobile.ros_params import Param, declare_all
from rki_mobile.spin import run_node

PARAMS = [
    Param("output", "", "Bag directory to create; strftime codes are expanded (e.g. run_%Y%m%d-%H%M%S); '' (the "
          "default) makes rosbag2_YYYY_MM_DD-HH_MM_SS in the working directory. An existing directory stops start-up "
          "(a bag is never overwritten).", read_only=True),
    Param("topics", [""], "Topics to record (absolute or relative to the node's namespace); [''] (the default) "
          "records every topic that appears, except those matching 'exclude'.", read_only=True),
    Param("exclude", "^/(rosout|parameter_events)$", "Regular expression of topic names not to record when "
          "recording all topics; '' excludes nothing. An invalid expression stops start-up.", read_only=True),
    Param("discovery_period", 0.5, "Period of looking for new topics and publishers [s, wall clock].", 0.05, 60.0,
          read_only=True),
    Param("queue_depth", 10000, "History depth of each subscription [messages]: how far storing may lag behind "
          "a burst before messages are lost; 0 keeps all (reliable publishers are then slowed down instead of "
          "losing messages, at the cost of memory). A burst beyond the depth makes reliable delivery stall and "
          "lose messages (see the README's bench figures).", 0, 1000000, read_only=True),
    Param("max_bag_size", 0, "Start a new file when the current one holds this many bytes of messages [B]; "
          "0 = never split by size.", 0, 2 ** 62, read_only=True),
    Param("max_bag_duration", 0.0, "Start a new file when the current one spans this much receive time [s] "
          "(simulated seconds with use_sim_time); 0 = never split by time.", 0.0, 1e9, read_only=True),
    Param("chunk_size", 1048576, "MCAP chunk size [B]; a killed recorder (SIGKILL) loses at most the open chunk.",
          1024, 2 ** 31, read_only=True),
    Param("compression", "none", "MCAP chunk compression: none, zstd or lz4.", read_only=True),
    Param("msg_dirs", [""], "Extra directories holding <package>/msg/<Name>.msg, searched before the share "
          "directories of AMENT_PREFIX_PATH for the definitions of custom types.", read_only=True),
]

_RELIABILITY = {"reliable": ReliabilityPolicy.RELIABLE, "best_effort": ReliabilityPolicy.BEST_EFFORT}


def offered_qos_from_rclpy(q: QoSProfile) -> OfferedQos:
    """Convert a discovered publisher's rclpy QoS profile into the bag's plain form."""
    def ns(d) -> int:
        return int(getattr(d, "nanoseconds", 0))
    return OfferedQos(history=q.history.name.lower(), depth=int(q.depth), reliability=q.reliability.name.lower(),
                      durability=q.durability.name.lower(), deadline_ns=ns(q.deadline), lifespan_ns=ns(q.lifespan),
                      liveliness=q.liveliness.name.lower(),
                      liveliness_lease_duration_ns=ns(q.liveliness_lease_duration),
                      avoid_ros_namespace_conventions=bool(q.avoid_ros_namespace_conventions))


def subscription_qos(offered: list[OfferedQos], depth: int) -> QoSProfile:
    """The QoS to subscribe with, given the publishers' profiles (rosbag2's rule).

    Reliable only when every publisher is reliable (a reliable reader would not
    match a best-effort writer); transient-local only when every publisher is
    (so late-joining latched data is received without blocking on volatile ones).
    """
    reliable = bool(offered) and all(q.reliability == "reliable" for q in offered)
    latched = bool(offered) and all(q.durability == "transient_local" for q in offered)
    return QoSProfile(history=HistoryPolicy.KEEP_LAST if depth > 0 else HistoryPolicy.KEEP_ALL, depth=max(depth, 1),
                      reliability=ReliabilityPolicy.RELIABLE if reliable else ReliabilityPolicy.BEST_EFFORT,
                      durability=DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE)


def message_class(msgtype: str):
    """Import the Python class of ``pkg/msg/Name``.

    Raises:
        UnknownMessageTypeError: The interface package is not installed.
    """
    pkg, _, name = msgtype.partition("/msg/")
    try:
        return getattr(importlib.import_module(f"{pkg}.msg"), name)
    except (ImportError, AttributeError, ValueError) as exc:
        raise UnknownMessageTypeError("", msgtype, f"message type '{msgtype}' is not installed "
                                      f"(cannot import {pkg}.msg.{name}: {exc})") from exc


class TopicSelection:
    """Which topics a node takes (recorder, live view): the listed ones, or all but those ``exclude`` matches.

    Args:
        node: The node (resolves the listed names in its namespace; its graph is searched).
        topics: Topic names; empty entries are ignored, none listed means all.
        exclude: Regular expression of topics left out when taking all ("" excludes nothing).

    Raises:
        ValueError: ``exclude`` is not a regular expression.
    """

    def __init__(self, node: Node, topics: list[str], exclude: str) -> None:
        try:
            self.exclude = re.compile(exclude) if exclude else None
        except re.error as exc:
            raise ValueError(f"parameter 'exclude' = '{exclude}' is not a regular expression: {exc}") from exc
        self._node = node
        listed = [t for t in topics if t.strip()]
        self.wanted = {node.resolve_topic_name(t) for t in listed} if listed else None

    def __call__(self, topic: str) -> bool:
        if self.wanted is not None:
            return topic in self.wanted
        return not (self.exclude is not None and self.exclude.search(topic))

    def describe(self) -> str:
        return "all topics" if self.wanted is None else str(sorted(self.wanted))

    def new_topics(self, known) -> list[tuple[str, str, list]]:
        """(topic, type, publisher infos) of every wanted topic not in ``known`` that has a publisher.

        A topic with only subscribers so far is left for later (its publishers' QoS is not known
        yet); of several types the first is taken, with a warning.
        """
        node, out = self._node, []
        for topic, types in node.get_topic_names_and_types():
            if topic in known or not self(topic):
                continue
            infos = node.get_publishers_info_by_topic(topic)
            if not infos:
                continue
            if len(types) > 1:
                node.get_logger().warning(f"topic '{topic}' has several types {types}; taking {types[0]}")
            out.append((topic, types[0], infos))
        return out


class BagRecorderNode(Node):
    """Records topics raw into a rosbag2 MCAP bag; see the module docstring."""

    #: Closing a large bag (last chunk, summary, metadata.yaml) may take longer than a plain node's stop.
    stop_grace_s = 30.0
    #: Take events in C++ for up to 0.1 s per executor call (run_node): about 20 % less CPU per message
    #: than one spin_once per message (bench bags: 19-20 us against 24-29 us).
    spin_in_batches = True

    def __init__(self, **kwargs) -> None:
        super().__init__("bag_recorder", **kwargs)
        p = self.params = declare_all(self, PARAMS)
        self._select = TopicSelection(self, p["topics"], p["exclude"])
        out = datetime.now().strftime(p["output"] or "rosbag2_%Y_%m_%d-%H_%M_%S")
        self._use_sim_time = bool(self.get_parameter("use_sim_time").value)
        try:
            self.writer = BagWriter(Path(out), SplitPolicy(int(p["max_bag_size"]), int(p["max_bag_duration"] * 1e9)),
                                    TypeRegistry([d for d in p["msg_dirs"] if d.strip()]), chunk_size=p["chunk_size"],
                                    compression=p["compression"])
        except BagError as exc:
            raise ValueError(str(exc)) from exc
        self.summary: BagSummary | None = None
        self._subs: dict[str, object] = {}
        self._skipped: dict[str, str] = {}
        self._before_clock: list[tuple[int, bytes]] = []  # (topic id, data) received while sim time was 0
        self._clock = self.get_clock()
        # Discovery is wall-clock work: a steady timer, so that it also runs before /clock starts (use_sim_time).
        self._timer = self.create_timer(p["discovery_period"], self.discover, clock=Clock(clock_type=ClockType.STEADY_TIME))
        self.get_logger().info(
            f"recording {self._select.describe()} into '{self.writer.path}'"
            f"{' (sim time)' if self._use_sim_time else ''}")
        self.discover()

    # ------------------------------------------------------------------ discovery
    def discover(self) -> None:
        """Subscribe to every wanted topic that has a publisher and is not subscribed yet."""
        for topic, msgtype, infos in self._select.new_topics(self._subs.keys() | self._skipped.keys()):
            self._subscribe(topic, msgtype, infos)

    def _subscribe(self, topic: str, msgtype: str, infos: list) -> None:
        offered = [offered_qos_from_rclpy(i.qos_profile) for i in infos]
        try:
            cls = message_class(msgtype)
            tid = self.writer.add_topic(topic, msgtype, offered)
        except (UnknownMessageTypeError, BagError) as exc:
            self._skipped[topic] = str(exc)
            self.get_logger().error(f"not recording '{topic}': {exc}")
            return
        live = {str(i.topic_type_hash) for i in infos}
        stored = self.writer.topics[tid].type_hash
        if live and stored not in live:
            self.get_logger().warning(f"topic '{topic}': publishers report type hash {sorted(live)}, the bag "
                                      f"stores {stored} (the .msg files found differ from the publisher's)")
        write, clock, use_sim, now_ns = self.writer.write, self._clock, self._use_sim_time, time.time_ns

        if use_sim:
            pending = self._before_clock

            def on_message(data: bytes, tid: int = tid) -> None:
                t = clock.now().nanoseconds
                if t == 0:  # no /clock yet: keep it until the first simulated time is known
                    pending.append((tid, data))
                    return
                if pending:
                    self._flush_before_clock(t)
                write(tid, t, data)
        else:  # ROS time without /clock is the system time; time_ns is 30x cheaper than Clock.now()
            def on_message(data: bytes, tid: int = tid) -> None:
                write(tid, now_ns(), data)

        def on_lost(info, tid: int = tid) -> None:
            self.writer.note_lost(tid, int(info.total_count_change))
        self._subs[topic] = self.create_subscription(
            cls, topic, on_message, subscription_qos(offered, self.params["queue_depth"]), raw=True,
            event_callbacks=SubscriptionEventCallbacks(message_lost=on_lost))
        q = offered[0]
        self.get_logger().info(f"recording '{topic}' ({msgtype}, {len(infos)} publisher(s), "
                               f"{q.reliability}/{q.durability})")

    def _flush_before_clock(self, t_ns: int) -> None:
        """Store the messages that arrived before the first /clock, at the first simulated time ``t_ns``."""
        self.get_logger().info(f"{len(self._before_clock)} message(s) arrived before the first /clock; "
                               f"stored at its time {t_ns * 1e-9:.3f} s")
        for tid, data in self._before_clock:
            self.writer.write(tid, t_ns, data)
        self._before_clock.clear()

    # ------------------------------------------------------------------ shutdown
    def close(self) -> BagSummary:
        """Finish the bag (idempotent) and return its summary."""
        if self.summary is None:
            if self._before_clock:
                self.get_logger().warning(f"{len(self._before_clock)} message(s) not stored: no /clock arrived "
                                          "(use_sim_time is true but nothing publishes /clock)")
            self.summary = self.writer.close()
            missing = sorted((self._select.wanted or set()) - set(self._subs))
            text = self.summary.table() + (f"\nnever published: {missing}" if missing else "")
            try:
                self.get_logger().info(text)
            except Exception:  # logging may be gone after the context shut down
                print(text, flush=True)
        return self.summary

    def destroy_node(self) -> None:
        """Close the bag (so that it stays readable) and destroy the node."""
        try:
            self.close()
        finally:
            super().destroy_node()


NODE_CLASS = BagRecorderNode


def main(args: list[str] | None = None) -> int:
    """Entry point of ``bag_recorder_node``."""
    return run_node(BagRecorderNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
