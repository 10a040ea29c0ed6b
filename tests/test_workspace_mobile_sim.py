"""Workspace test: drive the simulated robot through a door under closed-loop control.

The simulator runs in its own process; this test is the controller, using only
the robot's sensor topics (wheel joint states for odometry) to steer, and the
ground truth, region and bumper topics only to judge the outcome.
"""
from __future__ import annotations

import math
import os
import subprocess
from pathlib import Path

import pytest
from geometry_msgs.msg import Twist
from nav_msgs.msg import Odometry
from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rki_msgs.msg import BumperState
from sensor_msgs.msg import JointState
from std_msgs.msg import String

from rki_sim_bridge.nodes.mobile_sim_node import COMMAND, LATCHED

pytestmark = pytest.mark.ros
SENSOR = QoSProfile(depth=100, reliability=ReliabilityPolicy.BEST_EFFORT)
WHEEL_RADIUS, TRACK = 0.08, 0.40            # the simulator's nominal geometry
DOOR = (10.5, 6.0)                           # door_Room23_Corridor22 of the lecture building
WAYPOINTS = [(10.5, 4.6), (10.5, 6.0), (10.5, 7.0)]


class DoorDriver(Node):
    """Wheel odometry plus a go-to-waypoint law; publishes cmd_vel on every joint state."""

    def __init__(self, ctx) -> None:
        super().__init__("door_driver", context=ctx)
        self.pose = [9.0, 3.0, math.pi / 2]  # the world's start pose, known to the operator
        self.last = None
        self.index = 0
        self.contacts = 0
        self.region = ""
        self.truth = None
        self.cmd = self.create_publisher(Twist, "cmd_vel", COMMAND)
        self.create_subscription(JointState, "joint_states", self.on_joints, SENSOR)
        self.create_subscription(BumperState, "bumper", self.on_bumper, SENSOR)
        self.create_subscription(Odometry, "ground_truth", self.on_truth, SENSOR)
        self.create_subscription(String, "region", self.on_region, LATCHED)

    def on_bumper(self, msg: BumperState) -> None:
        self.contacts += int(msg.contact)

    def on_truth(self, msg: Odometry) -> None:
        self.truth = msg.pose.pose.position

    def on_region(self, msg: String) -> None:
        self.region = msg.data

    def on_joints(self, msg: JointState) -> None:
        left, right = msg.position
        if self.last is not None:  # lecture 2.2, Odometrie: arc approximation
            dl, dr = (left - self.last[0]) * WHEEL_RADIUS, (right - self.last[1]) * WHEEL_RADIUS
            d, dth = (dl + dr) / 2.0, (dr - dl) / TRACK
            x, y, th = self.pose
            self.pose = [x + d * math.cos(th + dth / 2), y + d * math.sin(th + dth / 2), th + dth]
        self.last = (left, right)
        out = Twist()
        if self.index < len(WAYPOINTS):
            x, y, th = self.pose
            gx, gy = WAYPOINTS[self.index]
            if math.hypot(gx - x, gy - y) < 0.08:
                self.index += 1
            else:
                err = math.atan2(math.sin(math.atan2(gy - y, gx - x) - th), math.cos(math.atan2(gy - y, gx - x) - th))
                out.angular.z = max(-1.5, min(1.5, 3.0 * err))
                out.linear.x = 0.4 * max(0.0, math.cos(err)) if abs(err) < 0.6 else 0.0
        self.cmd.publish(out)


@pytest.fixture
def sim_process(ros_domain):
    exe = Path(os.environ["VIRTUAL_ENV"]) / "lib" / "rki_sim_bridge" / "mobile_sim_node"
    proc = subprocess.Popen([str(exe), "--ros-args", "-p", "speed_factor:=3.0"],
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
    yield proc
    proc.send_signal(2)
    try:
        proc.wait(timeout=10)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.wait()


def test_drive_through_a_door_on_wheel_odometry(sim_process, rclpy_context, spin_until):
    """From Room23's centre the robot reaches Corridor22 through the 0.9 m door without a bumper contact."""
    driver = DoorDriver(rclpy_context)
    assert spin_until([driver], lambda: driver.region == "Room23", 20.0), "simulator did not come up"
    assert spin_until([driver], lambda: driver.index >= len(WAYPOINTS), 40.0), \
        f"stuck before waypoint {driver.index} at odometry pose {driver.pose}"
    assert spin_until([driver], lambda: driver.region == "Corridor22", 5.0), driver.region
    assert driver.contacts == 0
    assert driver.truth is not None and driver.truth.y > 6.6 and abs(driver.truth.x - DOOR[0]) < 0.3
    assert sim_process.poll() is None
    driver.destroy_node()
