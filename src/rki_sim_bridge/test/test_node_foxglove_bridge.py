"""Node tests of foxglove_bridge_node: rclpy in this process, a Foxglove WebSocket client over a real socket.

The client below is a minimal RFC 6455 client (handshake, masked client
frames, server frames with fragmentation, ping/pong, close) written for these
tests with the standard library, so that no WebSocket package is needed. A
reader thread collects the server's JSON ops and binary frames while the test
spins the ROS nodes.
"""
from __future__ import annotations

import base64
import hashlib
import json
import os
import socket
import struct
import subprocess
import sys
import threading
import time

import pytest
from builtin_interfaces.msg import Time
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rclpy.serialization import serialize_message
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import LaserScan
from std_msgs.msg import String

from rki_sim_bridge.nodes.foxglove_bridge_node import FoxgloveBridgeNode

pytestmark = pytest.mark.ros
RELIABLE = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
SENSOR = QoSProfile(depth=10, reliability=ReliabilityPolicy.BEST_EFFORT)
LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)
SUBPROTOCOLS = "foxglove.sdk.v1, foxglove.websocket.v1"  # what current Foxglove versions offer
WS_GUID = "258EAFA5-E914-47DA-95CA-C5AB0DC85B11"


class FoxgloveClient:
    """A Foxglove WebSocket client: JSON ops in ``ops``, message data as (subscription, time, payload)."""

    def __init__(self, port: int, host: str = "127.0.0.1", timeout: float = 5.0) -> None:
        self.sock = socket.create_connection((host, port), timeout=timeout)
        key = base64.b64encode(os.urandom(16)).decode()
        self.sock.sendall((f"GET / HTTP/1.1\r\nHost: {host}:{port}\r\nUpgrade: websocket\r\n"
                           f"Connection: Upgrade\r\nSec-WebSocket-Key: {key}\r\nSec-WebSocket-Version: 13\r\n"
                           f"Sec-WebSocket-Protocol: {SUBPROTOCOLS}\r\n\r\n").encode())
        self._buf = b""
        while b"\r\n\r\n" not in self._buf:
            self._fill()
        head, _, self._buf = self._buf.partition(b"\r\n\r\n")
        status, *lines = head.decode("latin-1").split("\r\n")
        self.status = status
        self.headers = {k.strip().lower(): v.strip() for k, _, v in (line.partition(":") for line in lines)}
        if status.split()[1] != "101":
            raise ConnectionError(f"handshake refused: {status} {self._buf!r}")
        accept = base64.b64encode(hashlib.sha1((key + WS_GUID).encode()).digest()).decode()
        assert self.headers["sec-websocket-accept"] == accept
        self.ops: list[dict] = []
        self.data: list[tuple[int, int, bytes]] = []
        self.closed = False
        self.sock.settimeout(None)
        self._send_lock = threading.Lock()
        self._reader = threading.Thread(target=self._read_loop, daemon=True)
        self._reader.start()

    # ---------------------------------------------------------------- frames
    def _fill(self) -> None:
        chunk = self.sock.recv(65536)
        if not chunk:
            raise ConnectionError("connection closed")
        self._buf += chunk

    def _take(self, n: int) -> bytes:
        while len(self._buf) < n:
            self._fill()
        out, self._buf = self._buf[:n], self._buf[n:]
        return out

    def _send_frame(self, opcode: int, payload: bytes) -> None:
        n = len(payload)
        head = bytes([0x80 | opcode])
        if n < 126:
            head += bytes([0x80 | n])
        elif n < 1 << 16:
            head += bytes([0x80 | 126]) + struct.pack(">H", n)
        else:
            head += bytes([0x80 | 127]) + struct.pack(">Q", n)
        mask = os.urandom(4)
        masked = bytes(b ^ mask[i % 4] for i, b in enumerate(payload))
        with self._send_lock:
            self.sock.sendall(head + mask + masked)

    def _read_message(self) -> tuple[int, bytes]:
        """One complete data message (opcode 1 text or 2 binary), answering pings on the way."""
        parts: list[bytes] = []
        opcode = 0
        while True:
            b0, b1 = self._take(2)
            op, n = b0 & 0x0F, b1 & 0x7F
            if n == 126:
                (n,) = struct.unpack(">H", self._take(2))
            elif n == 127:
                (n,) = struct.unpack(">Q", self._take(8))
            mask = self._take(4) if b1 & 0x80 else b""
            payload = self._take(n)
            if mask:
                payload = bytes(b ^ mask[i % 4] for i, b in enumerate(payload))
            if op == 0x8:
                raise ConnectionError("close frame")
            if op == 0x9:
                self._send_frame(0xA, payload)
                continue
            if op == 0xA:
                continue
            if op != 0:
                opcode = op
            parts.append(payload)
            if b0 & 0x80:
                return opcode, b"".join(parts)

    def _read_loop(self) -> None:
        try:
            while True:
                opcode, payload = self._read_message()
                if opcode == 1:
                    self.ops.append(json.loads(payload))
                elif payload[0] == 0x01:  # message data: subscription id, log time [ns], payload
                    sub, t = struct.unpack_from("<IQ", payload, 1)
                    self.data.append((sub, t, payload[13:]))
        except (ConnectionError, OSError):
            self.closed = True

    # ---------------------------------------------------------------- protocol
    def send_json(self, op: dict) -> None:
        self._send_frame(0x1, json.dumps(op).encode())

    def channels(self) -> dict[str, dict]:
        """Advertised channels by topic (minus unadvertised ones)."""
        out: dict[str, dict] = {}
        for op in list(self.ops):
            if op["op"] == "advertise":
                out.update({c["topic"]: c for c in op["channels"]})
            elif op["op"] == "unadvertise":
                out = {t: c for t, c in out.items() if c["id"] not in op["channelIds"]}
        return out

    def subscribe(self, sub_id: int, channel_id: int) -> None:
        self.send_json({"op": "subscribe", "subscriptions": [{"id": sub_id, "channelId": channel_id}]})

    def received(self, sub_id: int) -> list[tuple[int, bytes]]:
        return [(t, p) for s, t, p in list(self.data) if s == sub_id]

    def close(self) -> None:
        try:
            self._send_frame(0x8, struct.pack(">H", 1000))
        except OSError:
            pass
        self.sock.close()


def bridge(ctx, **params) -> FoxgloveBridgeNode:
    overrides = [Parameter("port", value=0), Parameter("discovery_period", value=0.1)]
    overrides += [Parameter(k, value=v) for k, v in params.items()]
    return FoxgloveBridgeNode(context=ctx, parameter_overrides=overrides)


def a_scan() -> LaserScan:
    scan = LaserScan(angle_min=-1.5708, angle_max=1.5708, angle_increment=0.5236, range_min=0.05, range_max=20.0)
    scan.header.frame_id = "laser"
    scan.header.stamp.sec = 12
    scan.ranges = [1.0, 2.5, float("inf"), 0.75, 3.0, 4.25, 5.5]
    return scan


def test_topics_are_advertised_with_ros2_schemas_and_deliver_the_published_cdr(rclpy_context, spin_until):
    """String and LaserScan: advertised as cdr/ros2msg with full definitions; a subscriber gets the exact CDR."""
    src = Node("probe", context=rclpy_context)
    chatter = src.create_publisher(String, "chatter", RELIABLE)
    scan_pub = src.create_publisher(LaserScan, "scan", SENSOR)
    fox = bridge(rclpy_context)
    assert fox.port > 0 and fox.url == f"ws://127.0.0.1:{fox.port}"
    assert spin_until([src, fox], lambda: {"/chatter", "/scan"} <= set(fox.message_counts()), 5.0)
    client = FoxgloveClient(fox.port)
    try:
        assert client.headers["sec-websocket-protocol"] == "foxglove.sdk.v1"
        assert spin_until([src, fox], lambda: {"/chatter", "/scan"} <= set(client.channels()), 5.0)
        assert client.ops[0]["op"] == "serverInfo"
        chans = client.channels()
        assert "/rosout" not in chans and "/parameter_events" not in chans  # the default exclude
        text, laser = chans["/chatter"], chans["/scan"]
        for ch, name in ((text, "std_msgs/msg/String"), (laser, "sensor_msgs/msg/LaserScan")):
            assert (ch["encoding"], ch["schemaEncoding"], ch["schemaName"]) == ("cdr", "ros2msg", name)
        assert text["schema"].strip() == "string data"
        assert "float32[] ranges" in laser["schema"] and "float32 angle_increment" in laser["schema"]
        assert "MSG: std_msgs/Header" in laser["schema"] and "MSG: builtin_interfaces/Time" in laser["schema"]

        client.subscribe(1, text["id"])
        client.subscribe(2, laser["id"])
        hello, scan = String(data="hello foxglove"), a_scan()
        t0 = time.time_ns()

        def both_arrived() -> bool:  # publish until both arrive (the subscription takes effect asynchronously)
            chatter.publish(hello)
            scan_pub.publish(scan)
            return bool(client.received(1)) and bool(client.received(2))
        assert spin_until([src, fox], both_arrived, 5.0)
        t_text, payload_text = client.received(1)[0]
        assert payload_text == serialize_message(hello)
        assert client.received(2)[0][1] == serialize_message(scan)
        assert t0 - 10**9 <= t_text <= time.time_ns()  # wall-clock receive time without use_sim_time
        assert fox.message_counts()["/chatter"] >= 1
    finally:
        client.close()
        fox.destroy_node()
        src.destroy_node()


def test_latched_topic_reaches_late_subscribers_and_vanished_topics_are_withdrawn(rclpy_context, spin_until):
    """A transient-local message published before any client is replayed to each new subscriber;
    a topic whose publisher is destroyed is unadvertised."""
    src = Node("probe", context=rclpy_context)
    latched = src.create_publisher(String, "region", LATCHED)
    region = String(data="Corridor22")
    latched.publish(region)
    short = src.create_publisher(String, "short_lived", RELIABLE)
    fox = bridge(rclpy_context, topics=["region", "/short_lived"])
    assert spin_until([src, fox], lambda: fox.message_counts().get("/region", 0) >= 1, 5.0)
    first = FoxgloveClient(fox.port)
    second = None
    try:
        assert spin_until([src, fox], lambda: {"/region", "/short_lived"} == set(first.channels()), 5.0)
        ch = first.channels()["/region"]["id"]
        first.subscribe(5, ch)
        assert spin_until([src, fox], lambda: bool(first.received(5)), 5.0)
        assert first.received(5)[0][1] == serialize_message(region)
        second = FoxgloveClient(fox.port)
        assert spin_until([src, fox], lambda: "/region" in second.channels(), 5.0)
        second.subscribe(9, ch)
        assert spin_until([src, fox], lambda: bool(second.received(9)), 5.0)
        assert second.received(9)[0][1] == serialize_message(region)

        src.destroy_publisher(short)
        assert spin_until([src, fox], lambda: "/short_lived" not in first.channels(), 5.0)
        assert "/region" in first.channels()
    finally:
        first.close()
        if second is not None:
            second.close()
        fox.destroy_node()
        src.destroy_node()


def test_with_sim_time_messages_carry_the_simulated_receive_time(rclpy_context, spin_until):
    """With use_sim_time, a message received after /clock = 100 s is sent with log time 100 s."""
    src = Node("sim", context=rclpy_context)
    clock = src.create_publisher(Clock, "/clock", 10)
    chatter = src.create_publisher(String, "chatter", RELIABLE)
    fox = bridge(rclpy_context, topics=["chatter"], use_sim_time=True)
    client = FoxgloveClient(fox.port)
    try:
        assert spin_until([src, fox], lambda: "/chatter" in client.channels(), 5.0)
        client.subscribe(3, client.channels()["/chatter"]["id"])

        def arrived() -> bool:
            clock.publish(Clock(clock=Time(sec=100, nanosec=0)))
            if fox.get_clock().now().nanoseconds == 100 * 10**9:
                chatter.publish(String(data="at 100 s"))
            return bool(client.received(3))
        assert spin_until([src, fox], arrived, 5.0)
        assert client.received(3)[0][0] == 100 * 10**9
    finally:
        client.close()
        fox.destroy_node()
        src.destroy_node()


def test_destroy_stops_the_server_and_frees_the_port(rclpy_context, spin_until):
    """After destroy_node a connected client sees the connection end and the port can be bound again."""
    fox = bridge(rclpy_context)
    port = fox.port
    client = FoxgloveClient(port)
    assert spin_until([fox], lambda: bool(client.ops), 5.0)
    fox.destroy_node()
    assert spin_until([], lambda: client.closed, 5.0)

    def can_bind() -> bool:
        with socket.socket() as s:
            s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
            try:
                s.bind(("127.0.0.1", port))
            except OSError:
                return False
            return True
    # the SDK closes its listener on its own runtime thread: within a moment, not necessarily at once
    assert spin_until([], can_bind, 3.0), f"port {port} still in use after destroy_node"


def test_port_in_use_and_bad_exclude_are_configuration_errors(rclpy_context):
    """A busy port and an invalid regex raise ValueError saying what is wrong."""
    with socket.socket() as busy:
        busy.bind(("127.0.0.1", 0))
        busy.listen()
        port = busy.getsockname()[1]
        with pytest.raises(ValueError, match=rf"port {port} on 127.0.0.1 is in use"):
            bridge(rclpy_context, port=port)
    with pytest.raises(ValueError, match="'exclude'.*not a regular expression"):
        bridge(rclpy_context, exclude="(")


def test_entry_point_exits_2_with_a_message_when_the_port_is_in_use(ros_domain):
    """The console entry point turns the busy port into exit code 2 and a [FATAL] line naming the port."""
    with socket.socket() as busy:
        busy.bind(("127.0.0.1", 0))
        busy.listen()
        port = busy.getsockname()[1]
        proc = subprocess.run([sys.executable, "-m", "rki_sim_bridge.nodes.foxglove_bridge_node",
                               "--ros-args", "-p", f"port:={port}"], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2, proc.stderr
    assert f"port {port} on 127.0.0.1 is in use" in proc.stderr


def test_pose_is_offered_as_frame_transforms(rclpy_context, spin_until):
    """A fused pose becomes the Foxglove transforms map -> base_link -> laser (no /tf in this workspace)."""
    from geometry_msgs.msg import PoseWithCovarianceStamped

    src = Node("probe", context=rclpy_context)
    pub = src.create_publisher(PoseWithCovarianceStamped, "pose", 10)
    fox = bridge(rclpy_context, topics=["/nothing"])
    client = FoxgloveClient(fox.port)
    try:
        msg = PoseWithCovarianceStamped()
        msg.header.stamp.sec = 3
        msg.pose.pose.position.x, msg.pose.pose.position.y = 1.5, -2.0
        msg.pose.pose.orientation.w = 1.0
        assert spin_until([src, fox], lambda: pub.get_subscription_count() > 0, 5.0)
        pub.publish(msg)
        assert spin_until([src, fox], lambda: "/foxglove/frame_transforms" in client.channels(), 5.0)
        ch = client.channels()["/foxglove/frame_transforms"]
        assert ch["schemaName"] == "foxglove.FrameTransforms"
        client.subscribe(7, ch["id"])
        for i in range(20):   # new stamps: the node offers at most 20 transforms per second of pose time
            msg.header.stamp.sec = 4 + i
            pub.publish(msg)
            if spin_until([src, fox], lambda: bool(client.received(7)), 0.3):
                break
        assert client.received(7), "no transforms after subscribing"
    finally:
        client.close()
        fox.destroy_node()
        src.destroy_node()
