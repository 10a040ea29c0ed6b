"""bag_player_node: play a rosbag2 MCAP bag back onto its topics, as ``ros2 bag play`` would.

Publishes the stored serialized messages unchanged (raw CDR) with their
recorded relative timing, scaled by ``rate`` (bag seconds per wall second; 0
plays as fast as possible), from ``start_offset`` seconds into the bag, once
or in a loop. Each topic is published with the QoS its recorded publishers
offered (reliability and durability; depth from the bag or ``qos_depth``).
/clock carries the bag time being played (the recorder's receive times, so
simulated time for a bag recorded with use_sim_time). Topics can be selected
and remapped by parameters. At the end the node sets ``exit_code`` 0 (1 if a
file was damaged: the intact messages are played and the damage is logged,
naming the file), so ``bag_player_node`` exits by itself.
"""
from __future__ import annotations

import time
from collections.abc import Iterator

from builtin_interfaces.msg import Time
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock

from rki_sim_bridge.bags import Bag, OfferedQos, PlaybackSchedule, RawMessage, adapt_playback_qos
from rki_sim_bridge.bags import parse_remappings, select_topics
from rki_sim_bridge.bags.errors import BagError, UnknownMessageTypeError
from rki_sim_bridge.nodes.bag_recorder_node import message_class
from rki_mobile.ros_params import Param, declare_all
from rki_mobile.spin import run_node

PARAMS = [
    Param("bag", "", "Bag to play: a rosbag2 directory (metadata.yaml + .mcap) or one .mcap file. Missing or "
          "damaged metadata stops start-up naming the file; a damaged .mcap is played up to the damage.",
          read_only=True),
    Param("rate", 1.0, "Bag seconds played per wall-clock second; 0 plays as fast as possible.", 0.0, 1000.0,
          read_only=True),
    Param("topics", [""], "Topics to play (absolute names as in the bag); [''] (the default) plays all. A topic "
          "not in the bag stops start-up listing the valid ones.", read_only=True),
    Param("remappings", [""], "Topic remappings 'from:=to' applied to the bag's names, e.g. '/scan:=/scan_replay'.",
          read_only=True),
    Param("start_offset", 0.0, "Start this far into the bag [s] (bag time after its first message).", 0.0, 1e9,
          read_only=True),
    Param("loop", False, "Start over at the end (the node then runs until stopped).", read_only=True),
    Param("publish_clock", True, "Publish /clock with the bag time being played; the bag's own /clock topic, "
          "if recorded, is then not played.", read_only=True),
    Param("clock_rate", 100.0, "Rate of /clock messages while playing [Hz] (wall time).", 1.0, 10000.0,
          read_only=True),
    Param("delay", 0.0, "Wait this long after start-up before playing [s], so that subscribers can connect.",
          0.0, 3600.0, read_only=True),
    Param("qos_depth", 10, "History depth of the publishers when the bag does not record one [messages].",
          1, 100000, read_only=True),
    Param("tick", 0.001, "Period of the playback timer [s]: the timing resolution of playback.", 0.0001, 0.1,
          read_only=True),
]

END_LINGER_S = 0.3  # after the last message: time for reliable samples to be delivered before exit_code is set
FAST_BATCH = 500    # messages per tick when playing as fast as possible


def rclpy_qos(q: OfferedQos) -> QoSProfile:
    """A publisher QoS profile from the plain profile chosen by :func:`adapt_playback_qos`."""
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=max(1, q.depth),
                      reliability=ReliabilityPolicy.BEST_EFFORT if q.reliability == "best_effort"
                      else ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.TRANSIENT_LOCAL if q.durability == "transient_local"
                      else DurabilityPolicy.VOLATILE)


class BagPlayerNode(Node):
    """Plays a bag; see the module docstring. ``exit_code`` is set when playback ended."""

    def __init__(self, **kwargs) -> None:
        super().__init__("bag_player", **kwargs)
        p = self.params = declare_all(self, PARAMS)
        if not p["bag"]:
            raise ValueError("parameter 'bag' is empty: give a rosbag2 directory or .mcap file to play")
        try:
            self.bag = Bag(p["bag"])
            remap = parse_remappings(p["remappings"])
            topics = select_topics(sorted(self.bag.topics), p["topics"])
        except BagError as exc:
            raise ValueError(str(exc)) from exc
        if p["publish_clock"] and "/clock" in topics:
            topics.remove("/clock")
            self.get_logger().info("not playing the bag's /clock: this player publishes /clock itself")
        self.exit_code: int | None = None
        self.published = 0
        self._pubs: dict[str, object] = {}
        for t in topics:
            info = self.bag.topics[t]
            try:
                cls = message_class(info.msgtype)
            except UnknownMessageTypeError as exc:
                self.get_logger().error(f"not playing '{t}': {exc}")
                continue
            qos, warning = adapt_playback_qos(list(info.offered_qos), p["qos_depth"])
            if warning:
                self.get_logger().warning(f"topic '{t}': {warning}")
            self._pubs[t] = self.create_publisher(cls, remap.get(t, t), rclpy_qos(qos))
        if not self._pubs:
            raise ValueError(f"{self.bag.path}: none of the topics {topics} can be played")
        self._clock_pub = self.create_publisher(Clock, "/clock", 10) if p["publish_clock"] else None
        self._t0 = self.bag.info.start_ns + int(p["start_offset"] * 1e9)
        self._clock_period_ns = int(1e9 / p["clock_rate"])
        self._last_clock = -1 << 62
        self._last_clock_wall = -1 << 62
        self._iter: Iterator[RawMessage] | None = None
        self._next: RawMessage | None = None
        self._schedule: PlaybackSchedule | None = None
        self._end_ns: int | None = None
        self._passes = 0
        self._failed = False
        self._start_at = time.monotonic_ns() + int(p["delay"] * 1e9)
        self._timer = self.create_timer(p["tick"], self._on_tick)
        self.get_logger().info(
            f"playing '{self.bag.path}' ({self.bag.info.message_count} messages, "
            f"{self.bag.info.duration_ns * 1e-9:.2f} s) on {len(self._pubs)} topic(s) at rate "
            f"{p['rate'] or 'max'}{', looping' if p['loop'] else ''}")

    # ------------------------------------------------------------------ playback
    def _begin_pass(self, now: int) -> None:
        self._iter = self.bag.messages(list(self._pubs), start_ns=self._t0)
        self._schedule = PlaybackSchedule(self._t0, now, self.params["rate"])
        self._next = self._pull()
        self._passes += 1

    def _pull(self) -> RawMessage | None:
        try:
            return next(self._iter)
        except StopIteration:
            return None
        except BagError as exc:
            self.get_logger().error(f"stopped playing at damaged data: {exc}")
            self._failed = True
            return None

    def _publish_clock(self, t_ns: int) -> None:
        if self._clock_pub is not None:
            self._clock_pub.publish(Clock(clock=Time(sec=t_ns // 1_000_000_000, nanosec=t_ns % 1_000_000_000)))

    def _on_tick(self) -> None:
        """Publish every message that fell due (at most FAST_BATCH per tick) and /clock at ``clock_rate``."""
        now = time.monotonic_ns()
        if self.exit_code is not None or now < self._start_at:
            return
        if self._end_ns is not None:
            if now >= self._end_ns:
                self.exit_code = 1 if self._failed else 0
                self.get_logger().info(f"played {self.published} messages in {self._passes} pass(es); done")
            return
        if self._schedule is None:
            self._begin_pass(now)
        sched = self._schedule
        fast = sched.rate == 0.0
        if not fast and now - self._last_clock_wall >= self._clock_period_ns:
            self._publish_clock(sched.bag_time_ns(now))  # the playhead: >= every message due now
            self._last_clock_wall = now
        budget = FAST_BATCH
        while self._next is not None and budget > 0 and sched.wall_due_ns(self._next.t_ns) <= now:
            m = self._next
            if fast and m.t_ns - self._last_clock >= self._clock_period_ns:
                self._publish_clock(m.t_ns)  # as fast as possible: /clock in bag time, clock_rate bag-Hz
                self._last_clock = m.t_ns
            self._pubs[m.topic].publish(m.data)
            self.published += 1
            budget -= 1
            self._next = self._pull()
        if self._next is None:
            if self.params["loop"] and not self._failed:
                self._schedule = None
                self._last_clock = -1 << 62
            else:
                if not fast:
                    self._publish_clock(max(sched.bag_time_ns(now), self._t0))
                self._end_ns = now + int(END_LINGER_S * 1e9)


NODE_CLASS = BagPlayerNode


def main(args: list[str] | None = None) -> int:
    """Entry point of ``bag_player_node``."""
    return run_node(BagPlayerNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
