"""Node tests of mobile_sim_node: rclpy in this process, real topics and services."""
from __future__ import annotations

import math

import numpy as np
import pytest
from geometry_msgs.msg import Twist
from nav_msgs.msg import Odometry
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rki_msgs.msg import BumperState, LandmarkArray, PolygonMap, RangeRing
from rki_msgs.srv import CallElevator
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import Imu, JointState, LaserScan
from std_msgs.msg import Int32, String

from rki_sim_bridge.nodes.mobile_sim_node import COMMAND, LATCHED, MobileSimNode

pytestmark = pytest.mark.ros
DEEP = QoSProfile(depth=1000, reliability=ReliabilityPolicy.BEST_EFFORT)  # keep every sample
SENSOR_TOPICS = {"joint_states": JointState, "imu": Imu, "scan": LaserScan, "sonar": RangeRing,
                 "bumper": BumperState, "landmarks": LandmarkArray, "ground_truth": Odometry}


def make_sim(ctx, **params) -> MobileSimNode:
    """A simulator that only advances when the test calls advance() (speed factor huge, timer unused)."""
    overrides = [Parameter(k, value=v) for k, v in params.items()]
    node = MobileSimNode(context=ctx, parameter_overrides=overrides)
    node.destroy_timer(node._timer)
    return node


class Recorder:
    def __init__(self, ctx):
        self.node = Node("recorder", context=ctx)
        self.got: dict[str, list] = {k: [] for k in (*SENSOR_TOPICS, "clock", "world_map", "floor", "region")}
        for topic, kind in SENSOR_TOPICS.items():
            self.node.create_subscription(kind, topic, self.got[topic].append, DEEP)
        self.node.create_subscription(Clock, "/clock", self.got["clock"].append, 1000)
        self.node.create_subscription(PolygonMap, "world_map", self.got["world_map"].append, LATCHED)
        self.node.create_subscription(Int32, "floor", self.got["floor"].append, LATCHED)
        self.node.create_subscription(String, "region", self.got["region"].append, LATCHED)


def drive(spin_until, sim, rec, seconds: float, chunk: float = 0.02):
    """Advance the simulation in chunks, spinning so that messages are delivered."""
    steps = int(round(seconds / chunk))
    for _ in range(steps):
        sim.advance(chunk)
        spin_until([sim, rec.node], lambda: False, 0.002)
    spin_until([sim, rec.node], lambda: False, 0.2)


def test_every_topic_is_published_with_sim_stamps(rclpy_context, spin_until):
    """One simulated second gives every sensor topic at about its rate, stamped in simulated time."""
    sim = make_sim(rclpy_context)
    rec = Recorder(rclpy_context)
    assert spin_until([sim, rec.node], lambda: all(rec.got[k] for k in ("world_map", "floor", "region")), 5.0)
    assert rec.got["floor"][-1].data == 2 and rec.got["region"][-1].data == "Room23"
    drive(spin_until, sim, rec, 1.0)
    counts = {k: len(rec.got[k]) for k in SENSOR_TOPICS}
    assert counts["scan"] >= 8 and counts["joint_states"] >= 40 and counts["sonar"] >= 8, counts
    scan = rec.got["scan"][-1]
    assert len(scan.ranges) == 181 and scan.header.frame_id == "laser"
    assert 0.5 < scan.header.stamp.sec + scan.header.stamp.nanosec * 1e-9 <= 1.0
    assert len(rec.got["sonar"][-1].ranges) == 16 and rec.got["sonar"][-1].ranges[3].header.frame_id == "sonar_3"
    clock = rec.got["clock"][-1].clock
    assert abs(clock.sec + clock.nanosec * 1e-9 - 1.0) < 1e-6
    walls = [p for p in rec.got["world_map"][0].polygons if p.kind == p.KIND_WALL]
    assert walls and rec.got["world_map"][0].doors


def test_laser_sees_the_wall_ahead_at_its_distance(rclpy_context, spin_until):
    """In Room23 facing north from y = 3, the beam straight ahead returns about 3 m (wall at y = 6)."""
    sim = make_sim(rclpy_context, **{"start_pose": [9.0, 3.0, math.pi / 2], "laser.noise_std": 0.0})
    rec = Recorder(rclpy_context)
    drive(spin_until, sim, rec, 0.2)
    ranges = np.asarray(rec.got["scan"][-1].ranges)
    assert ranges[90] == pytest.approx(3.0, abs=1e-4)


def test_cmd_vel_moves_the_robot_and_nan_is_rejected(rclpy_context, spin_until):
    """A forward command moves ground truth ahead; a NaN command is refused and the node keeps running."""
    sim = make_sim(rclpy_context)
    rec = Recorder(rclpy_context)
    pub = rec.node.create_publisher(Twist, "cmd_vel", COMMAND)
    assert spin_until([sim, rec.node], lambda: pub.get_subscription_count() > 0, 5.0)
    bad = Twist()
    bad.linear.x = math.nan
    pub.publish(bad)
    drive(spin_until, sim, rec, 0.5)
    y0 = rec.got["ground_truth"][-1].pose.pose.position.y
    assert y0 == pytest.approx(3.0, abs=1e-9)
    cmd = Twist()
    cmd.linear.x = 0.5
    for _ in range(10):
        pub.publish(cmd)
        drive(spin_until, sim, rec, 0.1)
    y1 = rec.got["ground_truth"][-1].pose.pose.position.y
    assert 0.2 < y1 - y0 < 0.5


def test_same_seed_gives_identical_output(rclpy_context, spin_until):
    """Two simulators with the same seed publish bit-identical scans and wheel angles."""
    runs = []
    for _ in range(2):
        sim = make_sim(rclpy_context, **{"seed": 7, "laser.dropout_prob": 0.05})
        rec = Recorder(rclpy_context)
        drive(spin_until, sim, rec, 0.5)
        runs.append(([bytes(np.asarray(s.ranges).tobytes()) for s in rec.got["scan"]],
                     [tuple(j.position) for j in rec.got["joint_states"]]))
        sim.destroy_node()
        rec.node.destroy_node()
    assert runs[0][0] and runs[0] == runs[1]


def test_elevator_carries_the_robot_to_the_other_floor(rclpy_context, spin_until):
    """Standing in Elevator2, a call for floor 1 is accepted and the robot arrives in Elevator1 after the delay."""
    sim = make_sim(rclpy_context, start_pose=[7.25, 9.25, 0.0], start_floor=2)
    rec = Recorder(rclpy_context)
    client = rec.node.create_client(CallElevator, "call_elevator")
    assert spin_until([sim, rec.node], client.service_is_ready, 5.0)
    future = client.call_async(CallElevator.Request(floor=1))
    assert spin_until([sim, rec.node], future.done, 5.0)
    res = future.result()
    assert res.error_code == CallElevator.Response.ERROR_NONE, res.error_message
    drive(spin_until, sim, rec, res.eta + 0.2, chunk=0.1)
    assert rec.got["floor"][-1].data == 1 and rec.got["region"][-1].data == "Elevator1"


def test_elevator_refused_outside_the_elevator(rclpy_context, spin_until):
    """A call from Room23 answers ERROR_NOT_IN_ELEVATOR with the reason."""
    sim = make_sim(rclpy_context)
    rec = Recorder(rclpy_context)
    client = rec.node.create_client(CallElevator, "call_elevator")
    assert spin_until([sim, rec.node], client.service_is_ready, 5.0)
    future = client.call_async(CallElevator.Request(floor=1))
    assert spin_until([sim, rec.node], future.done, 5.0)
    res = future.result()
    assert res.error_code == CallElevator.Response.ERROR_NOT_IN_ELEVATOR and "Room23" in res.error_message


@pytest.mark.parametrize("params, message", [
    ({"world": "/nonexistent/world.yaml"}, "world.yaml"),
    ({"laser.noise_std": -1.0}, "noise_std"),
    ({"start_pose": [1.0, 2.0]}, "start_pose"),
    ({"laser.num_beams": 1.5}, "laser.num_beams"),
])
def test_bad_configuration_stops_start_up_with_a_reason(rclpy_context, params, message):
    """A missing world or a bad parameter raises ValueError naming it."""
    with pytest.raises(ValueError, match=message):
        make_sim(rclpy_context, **params)


def test_config_yaml_matches_the_declared_parameters(rclpy_context):
    """config/mobile_sim.yaml has exactly the node's parameters, loads as a params file, and the README lists them."""
    from pathlib import Path

    import yaml
    pkg = Path(__file__).resolve().parents[1]
    config = pkg / "config" / "mobile_sim.yaml"
    keys = set(yaml.safe_load(config.read_text())["mobile_sim"]["ros__parameters"])
    node = MobileSimNode(context=rclpy_context, cli_args=["--ros-args", "--params-file", str(config)],
                         use_global_arguments=False)
    declared = {n for n in node._parameters if n not in ("use_sim_time", "start_type_description_service")}
    node.destroy_node()
    assert keys == declared
    from rki_sim_bridge.sim_params import config_yaml, markdown_table
    assert config.read_text() == config_yaml(), "regenerate: python -m rki_sim_bridge.sim_params yaml"
    assert markdown_table() in (pkg / "README.md").read_text(), \
        "regenerate the README table: python -m rki_sim_bridge.sim_params markdown"


def test_start_delay_holds_the_clock_then_the_simulation_advances(rclpy_context, spin_until):
    """With start_delay the simulator publishes no /clock until the delay is over, then advances."""
    sim = MobileSimNode(context=rclpy_context, parameter_overrides=[
        Parameter("start_delay", value=0.6), Parameter("speed_factor", value=5.0)])
    rec = Recorder(rclpy_context)
    assert sim._timer is None and sim._delay_timer is not None
    spin_until([sim, rec.node], lambda: False, 0.4)
    assert rec.got["clock"] == [] and sim.sim.time == 0.0
    assert spin_until([sim, rec.node], lambda: len(rec.got["clock"]) > 5, 5.0)
    assert sim._delay_timer is None and sim.sim.time > 0.0
    sim.destroy_node()
    rec.node.destroy_node()
