"""foxglove_bridge_node: a live view of the running ROS graph in Foxglove (WebSocket server, foxglove-sdk).

Offers every topic the graph shows (or the listed ones), found again every
``discovery_period`` seconds, as a channel of a Foxglove WebSocket server:
message encoding ``cdr``, schema encoding ``ros2msg``, schema name
``pkg/msg/Name`` and the full definition with its dependencies (the MCAP
schema text of :class:`rki_sim_bridge.bags.TypeRegistry`). Foxglove (desktop
app or web) connects to ``ws://HOST:PORT`` and decodes the messages itself.

Each topic is subscribed raw, with the QoS the recorder uses (best-effort if
any publisher is, transient-local if all are), and the serialized CDR is
forwarded as it arrives, never decoded, stamped with the receive time of the
node's clock (simulated time with ``use_sim_time``). Latched topics
(transient-local, e.g. the world map or the planned path) keep their last
messages, which are sent again when a client subscribes, so a viewer that
connects late still gets them. A topic whose publishers are all gone is
withdrawn from the clients (and offered again when a publisher returns).

The server binds to 127.0.0.1 by default (this machine only); ``host:=0.0.0.0``
makes it reachable from the network. The server speaks the WebSocket
subprotocol ``foxglove.sdk.v1`` (foxglove-sdk 0.30; the same messages as the
older ``foxglove.websocket.v1``), which current Foxglove versions offer.
"""
from __future__ import annotations

import math
import threading
import time
from collections import deque

import foxglove
from foxglove.websocket import ServerListener
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy

from rki_sim_bridge.bags import TypeRegistry
from rki_sim_bridge.bags.errors import BagError, UnknownMessageTypeError
from rki_sim_bridge.nodes.bag_recorder_node import (TopicSelection, message_class, offered_qos_from_rclpy,
                                                    subscription_qos)
from rki_mobile.ros_params import Param, declare_all
from rki_mobile.spin import run_node

PARAMS = [
    Param("host", "127.0.0.1", "Address the WebSocket server binds to: 127.0.0.1 (the default) accepts "
          "connections from this machine only, 0.0.0.0 from every network interface.", read_only=True),
    Param("port", 8765, "TCP port of the WebSocket server (8765 is Foxglove's default); 0 picks a free port "
          "(logged). A port in use stops start-up.", 0, 65535, read_only=True),
    Param("topics", [""], "Topics to offer (absolute or relative to the node's namespace); [''] (the default) "
          "offers every topic that appears, except those matching 'exclude'.", read_only=True),
    Param("exclude", "^/(rosout|parameter_events)$", "Regular expression of topic names not to offer when "
          "offering all topics; '' excludes nothing. An invalid expression stops start-up.", read_only=True),
    Param("tf_pose", "pose", "Pose topic (geometry_msgs/PoseWithCovarianceStamped) whose poses are offered as "
          "Foxglove frame transforms map_frame -> base_frame on /foxglove/frame_transforms, with base_frame -> "
          "laser_frame (laser_mount); this workspace has no /tf (no tf2_msgs wheel), and without transforms "
          "Foxglove's 3D panel cannot place the scans. '' offers none.", read_only=True),
    Param("map_frame", "map", "Parent frame of the robot pose transform.", read_only=True),
    Param("base_frame", "base_link", "Robot body frame.", read_only=True),
    Param("laser_frame", "laser", "Laser frame (the scans' frame_id).", read_only=True),
    Param("laser_mount", [0.0, 0.0, 0.0], "Laser position and yaw in base_frame [m, m, rad].", read_only=True),
    Param("discovery_period", 0.5, "Period of looking for new and vanished topics [s, wall time].", 0.05, 60.0,
          read_only=True),
]

QUEUE_DEPTH = 10  # subscription depth of volatile topics [messages]: a live view may drop, never lag
MAX_LATCHED = 100  # most messages kept per latched topic for late subscribers


class _Topic:
    """One offered topic: its Foxglove channel, ROS subscription and (latched topics) the kept messages."""

    __slots__ = ("name", "msgtype", "channel", "sub", "latched", "count")

    def __init__(self, name: str, msgtype: str, channel: foxglove.Channel, latched: int) -> None:
        self.name, self.msgtype, self.channel = name, msgtype, channel
        self.sub = None
        self.latched: deque[tuple[bytes, int]] | None = deque(maxlen=latched) if latched else None
        self.count = 0


class _Listener(ServerListener):
    """Server callbacks, called on the server's thread: a subscription replays a latched topic.

    The other callbacks are the protocol's no-ops (the server calls every one of them).
    """

    def __init__(self, node: "FoxgloveBridgeNode") -> None:
        self._node = node

    def on_subscribe(self, client, channel) -> None:
        self._node._replay(channel.topic)


class FoxgloveBridgeNode(Node):
    """Forwards topics raw to a Foxglove WebSocket server; see the module docstring."""

    def __init__(self, **kwargs) -> None:
        super().__init__("foxglove_bridge", **kwargs)
        p = self.params = declare_all(self, PARAMS)
        self._select = TopicSelection(self, p["topics"], p["exclude"])
        self._use_sim_time = bool(self.get_parameter("use_sim_time").value)
        self._types = TypeRegistry()
        self._topics: dict[str, _Topic] = {}
        self._skipped: dict[str, str] = {}
        self._withdrawn_counts: dict[str, int] = {}  # messages received on topics withdrawn since
        self._lock = threading.Lock()  # guards the kept messages (the server thread reads them)
        self._fox = foxglove.Context()  # this node's own channels and server, apart from others in the process
        self.server = self._start_server(p["host"], int(p["port"]))
        self.port = self.server.port
        self.url = f"ws://{p['host']}:{self.port}"
        self.get_logger().info(
            f"Foxglove live view at {self.url}: in Foxglove choose 'Open connection' > 'Foxglove WebSocket' and "
            f"enter this URL (web app: {self.server.app_url()}); offering "
            f"{self._select.describe()}"
            f"{' (receive times in sim time)' if self._use_sim_time else ''}")
        if p["host"] not in ("127.0.0.1", "localhost", "::1"):
            self.get_logger().warning(f"the live view is reachable from the network on '{p['host']}' "
                                      "without authentication")
        # Wall-clock timer: discovery must go on while a simulation's /clock stands still or is missing.
        self._timer = self.create_timer(p["discovery_period"], self.discover,
                                        clock=Clock(clock_type=ClockType.STEADY_TIME))
        self._tf_channel = None   # created with the first pose of tf_pose
        if p["tf_pose"]:
            if len(p["laser_mount"]) != 3:
                raise ValueError("laser_mount needs x, y, yaw")
            from geometry_msgs.msg import PoseWithCovarianceStamped
            self._tf_last = -1.0
            self.create_subscription(PoseWithCovarianceStamped, p["tf_pose"], self._on_tf_pose, 10)
        self.discover()

    def _on_tf_pose(self, msg) -> None:
        """Offer the robot pose as frame transforms (at most 20 per second of the pose stamps)."""
        from foxglove.messages import FrameTransform, FrameTransforms, Quaternion, Timestamp, Vector3
        t = msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9
        if 0.0 <= t - self._tf_last < 0.05:
            return
        self._tf_last = t
        p, q = msg.pose.pose.position, msg.pose.pose.orientation
        vals = (p.x, p.y, p.z, q.x, q.y, q.z, q.w)
        if not all(math.isfinite(v) for v in vals):
            return
        stamp = Timestamp(msg.header.stamp.sec, msg.header.stamp.nanosec)
        mx, my, myaw = self.params["laser_mount"]
        robot = FrameTransform(timestamp=stamp, parent_frame_id=self.params["map_frame"],
                               child_frame_id=self.params["base_frame"], translation=Vector3(x=p.x, y=p.y, z=p.z),
                               rotation=Quaternion(x=q.x, y=q.y, z=q.z, w=q.w))
        laser = FrameTransform(timestamp=stamp, parent_frame_id=self.params["base_frame"],
                               child_frame_id=self.params["laser_frame"], translation=Vector3(x=mx, y=my, z=0.0),
                               rotation=Quaternion(x=0.0, y=0.0, z=math.sin(myaw / 2), w=math.cos(myaw / 2)))
        ns = msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec
        if self._tf_channel is None:   # advertised with the first pose, not before
            from foxglove.channels import FrameTransformsChannel
            self._tf_channel = FrameTransformsChannel("/foxglove/frame_transforms", context=self._fox)
        self._tf_channel.log(FrameTransforms(transforms=[robot, laser]), log_time=ns if ns > 0 else None)

    def _start_server(self, host: str, port: int):
        try:
            return foxglove.start_server(name=self.get_fully_qualified_name(), host=host, port=port,
                                         server_listener=_Listener(self), context=self._fox)
        except RuntimeError as exc:  # foxglove-sdk reports bind errors as RuntimeError("FoxgloveError: ...")
            if "in use" in str(exc).lower():
                raise ValueError(f"port {port} on {host} is in use (another live view or foxglove_bridge "
                                 f"running?); choose another with -p port:=N (0 picks a free one)") from exc
            raise ValueError(f"cannot start the Foxglove WebSocket server on {host}:{port} "
                             f"(parameters 'host', 'port'): {exc}") from exc

    # ------------------------------------------------------------------ discovery
    def discover(self) -> None:
        """Offer every wanted topic that has a publisher; withdraw offered topics without publishers."""
        for name in [n for n in self._topics if self.count_publishers(n) == 0]:
            self._withdraw(name)
        for topic, msgtype, infos in self._select.new_topics(self._topics.keys() | self._skipped.keys()):
            self._offer(topic, msgtype, infos)

    def _offer(self, topic: str, msgtype: str, infos: list) -> None:
        offered = [offered_qos_from_rclpy(i.qos_profile) for i in infos]
        try:
            cls = message_class(msgtype)
            schema = self._types.definition(msgtype)
        except (UnknownMessageTypeError, BagError) as exc:
            self._skipped[topic] = str(exc)
            self.get_logger().error(f"not offering '{topic}': {exc}")
            return
        qos = subscription_qos(offered, QUEUE_DEPTH)
        latched = 0
        if qos.durability == DurabilityPolicy.TRANSIENT_LOCAL:
            latched = min(MAX_LATCHED, max(1, sum(i.qos_profile.depth for i in infos)))
            qos.depth = max(qos.depth, latched)
        channel = foxglove.Channel(topic, message_encoding="cdr", context=self._fox,
                                   schema=foxglove.Schema(name=msgtype, encoding="ros2msg",
                                                          data=schema.encode()))
        entry = _Topic(topic, msgtype, channel, latched)
        self._topics[topic] = entry
        log, lock, kept = channel.log, self._lock, entry.latched
        if self._use_sim_time:
            clock = self.get_clock()

            def stamp() -> int:
                return clock.now().nanoseconds
        else:  # ROS time without /clock is the system time; time_ns is 30x cheaper than Clock.now()
            stamp = time.time_ns

        def on_message(data: bytes) -> None:
            t = stamp()
            entry.count += 1
            if kept is not None:
                with lock:
                    kept.append((data, t))
            log(data, log_time=t)
        entry.sub = self.create_subscription(cls, topic, on_message, qos, raw=True)
        q = offered[0]
        self.get_logger().info(f"offering '{topic}' ({msgtype}, {len(infos)} publisher(s), "
                               f"{q.reliability}/{q.durability}{', latched' if latched else ''})")

    def _withdraw(self, topic: str) -> None:
        entry = self._topics.pop(topic)
        self.destroy_subscription(entry.sub)
        entry.channel.close()
        self._withdrawn_counts[topic] = self._withdrawn_counts.get(topic, 0) + entry.count
        self.get_logger().info(f"'{topic}' has no publisher any more: withdrawn after {entry.count} message(s)")

    def _replay(self, topic: str) -> None:
        """Send the kept messages of a latched topic again (a client just subscribed to it).

        The SDK cannot address one client, so clients already subscribed get them once more.
        """
        entry = self._topics.get(topic)
        if entry is None or entry.latched is None:
            return
        with self._lock:
            kept = list(entry.latched)
        for data, t in kept:  # outside the lock: logging may wait for the server
            entry.channel.log(data, log_time=t)

    def message_counts(self) -> dict[str, int]:
        """Messages received so far per topic offered now (each sent on to the clients subscribed to it)."""
        return {name: e.count for name, e in self._topics.items()}

    # ------------------------------------------------------------------ shutdown

    def destroy_node(self) -> None:
        """Stop the WebSocket server (clients see the connection close), close the channels, destroy the node."""
        try:
            server, self.server = getattr(self, "server", None), None
            if server is not None:
                server.stop()
            for entry in self._topics.values():
                entry.channel.close()
            total = dict(self._withdrawn_counts)
            for name, count in self.message_counts().items():
                total[name] = total.get(name, 0) + count
            try:
                self.get_logger().info(f"live view stopped: {sum(total.values())} message(s) received on "
                                       f"{len(total)} topic(s)")
            except Exception:  # logging may be gone after the context shut down
                pass
        finally:
            super().destroy_node()


NODE_CLASS = FoxgloveBridgeNode


def main(args: list[str] | None = None) -> int:
    """Entry point of ``foxglove_bridge_node``."""
    return run_node(FoxgloveBridgeNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
