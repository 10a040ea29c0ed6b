"""tour_driver_node: drive the simulated robot along waypoints using ground truth.

A scripted driver for demos and for recording bags, not a navigator: it
steers on the simulator's ``ground_truth`` (which a real robot does not have)
to each waypoint in turn (turn on the spot when far off the bearing, else
drive and steer) and ends with exit code 0 once the last waypoint is reached,
which also ends a launched set.
"""
from __future__ import annotations

import math

from geometry_msgs.msg import Twist
from nav_msgs.msg import Odometry
from rclpy.node import Node
from rclpy.qos import qos_profile_sensor_data

from rki_sim_bridge.nodes.mobile_sim_node import COMMAND
from rki_mobile.ros_params import Param, declare_all
from rki_mobile.spin import run_node

PARAMS = [
    Param("waypoints", [10.5, 4.5, 10.5, 7.0, 4.0, 7.0], "Waypoints x0, y0, x1, y1, ... in the map frame [m].",
          read_only=True),
    Param("speed", 0.4, "Cruise speed [m/s].", 0.01, 2.0, read_only=True),
    Param("tolerance", 0.1, "Distance at which a waypoint counts as reached [m].", 0.01, 2.0, read_only=True),
    Param("settle", 1.0, "Simulated time to stand still after the last waypoint before exiting [s].", 0.0, 60.0,
          read_only=True),
]


class TourDriverNode(Node):
    """Waypoint follower on ground truth."""

    def __init__(self, **kwargs) -> None:
        super().__init__("tour_driver", **kwargs)
        p = self.params = declare_all(self, PARAMS)
        w = p["waypoints"]
        if len(w) < 2 or len(w) % 2 or not all(math.isfinite(v) for v in w):
            raise ValueError(f"waypoints must be finite pairs x, y; got {list(w)}")
        self.waypoints = [(w[i], w[i + 1]) for i in range(0, len(w), 2)]
        self.index = 0
        self.done_at: float | None = None
        self.exit_code: int | None = None
        self.cmd = self.create_publisher(Twist, "cmd_vel", COMMAND)
        self.create_subscription(Odometry, "ground_truth", self._on_truth, qos_profile_sensor_data)

    def _on_truth(self, msg: Odometry) -> None:
        t = msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9
        p = msg.pose.pose
        x, y = p.position.x, p.position.y
        th = math.atan2(2.0 * (p.orientation.w * p.orientation.z), 1.0 - 2.0 * p.orientation.z ** 2)
        out = Twist()
        if self.index < len(self.waypoints):
            gx, gy = self.waypoints[self.index]
            if math.hypot(gx - x, gy - y) < self.params["tolerance"]:
                self.index += 1
                self.get_logger().info(f"waypoint {self.index}/{len(self.waypoints)} reached at t = {t:.1f} s")
            else:
                err = math.atan2(math.sin(math.atan2(gy - y, gx - x) - th), math.cos(math.atan2(gy - y, gx - x) - th))
                out.angular.z = max(-1.2, min(1.2, 3.0 * err))
                out.linear.x = 0.0 if abs(err) > 0.3 else self.params["speed"] * math.cos(err)
        elif self.done_at is None:
            self.done_at = t
        elif t - self.done_at >= self.params["settle"]:
            self.exit_code = 0
        self.cmd.publish(out)


NODE_CLASS = TourDriverNode


def main(args: list[str] | None = None) -> int:
    """Entry point of ``tour_driver_node``."""
    return run_node(TourDriverNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
