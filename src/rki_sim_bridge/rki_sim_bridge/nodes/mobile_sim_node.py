"""mobile_sim_node: the simulated differential-drive robot and its sensors (lecture 2.1, 2.2).

Stands in for a robot driver: takes geometry_msgs/Twist on ``cmd_vel`` and
publishes wheel joint states, gyro, laser scan, sonar ring, bumper, landmark
fixes and ground truth on the topics and types a real robot would, plus the
world map, the current floor and region, and /clock (simulated time). The
simulation itself is ``rki_sim_bridge.core.MobileSim``; this node paces it
against the wall clock (``speed_factor`` times real time, or as fast as
possible with 0) and converts its samples.
"""
from __future__ import annotations

import dataclasses
import math
import time

from geometry_msgs.msg import Twist
from nav_msgs.msg import Odometry
from rclpy._rclpy_pybind11 import RCLError
from rclpy.clock import Clock as RosClock, ClockType
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy, qos_profile_sensor_data
from rki_msgs.msg import BumperState, LandmarkArray, PolygonMap, RangeRing
from visualization_msgs.msg import MarkerArray
from rki_msgs.srv import CallElevator
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import Imu, JointState, LaserScan
from std_msgs.msg import Int32, String

from rki_sim_bridge import conversions as conv
from rki_sim_bridge.core.geometry import Pose2D
from rki_sim_bridge.core.sim import (BumperSample, EncoderSample, GroundTruth, GyroSample, LandmarkSample,
                                     LaserScanSample, MobileSim, SonarSample)
from rki_sim_bridge.core.world import Obstacle, load_world
from rki_mobile.ros_params import Param, declare_all
from rki_sim_bridge.sim_params import declare_sim_config
from rki_mobile.spin import run_node

PARAMS = [
    Param("world", "lecture_building", "World: a shipped world (lecture_building, coverage_world) or a YAML path. "
          "A missing or malformed file stops start-up naming the file and entry.", read_only=True),
    Param("start_pose", [0.0], "Start pose [x, y, yaw] in the map frame [m, m, rad]; one value "
          "(the default) takes the world's start pose.", read_only=True),
    Param("start_floor", -1, "Start floor; -1 takes the world's start floor.", -1, 1000, read_only=True),
    Param("extra_obstacles", [0.0], "Unmapped boxes added to the world (not in world_map), five values each: "
          "floor, xmin, ymin, xmax, ymax [1, m, m, m, m]; one value (the default) adds none.", read_only=True),
    Param("speed_factor", 1.0, "Simulated seconds per wall-clock second; 0 runs as fast as possible.",
          0.0, 1000.0),
    Param("start_delay", 0.0, "Wall-clock time after start-up before the simulation starts to advance [s]: the "
          "latched topics are out at once, the sensors and /clock only after it (lets a recorder and the nodes "
          "subscribe first).", 0.0, 600.0, read_only=True),
    Param("max_lag", 0.5, "Largest lag behind the wall clock [s] before the simulator stops catching up and "
          "warns (it then runs slower than asked).", 0.01, 10.0),
    Param("fast_chunk", 0.02, "Simulated time advanced per callback when running as fast as possible [s].",
          0.001, 1.0, read_only=True),
    Param("publish_clock", True, "Publish /clock with the simulated time.", read_only=True),
    Param("map_frame", "map", "Frame of ground truth and the world map.", read_only=True),
    Param("base_frame", "base_link", "Frame of the robot body (bumper, sonar ring).", read_only=True),
    Param("laser_frame", "laser", "Frame of the laser scanner.", read_only=True),
    Param("imu_frame", "imu_link", "Frame of the gyro.", read_only=True),
    Param("sonar_frame_prefix", "sonar_", "Frame of sonar transducer i is this prefix followed by i.",
          read_only=True),
    Param("wheel_joints", ["wheel_left_joint", "wheel_right_joint"], "Joint names of the left and right wheel.",
          read_only=True),
]

LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)
COMMAND = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE)


class MobileSimNode(Node):
    """The simulated mobile robot."""

    def __init__(self, **kwargs) -> None:
        super().__init__("mobile_sim", **kwargs)
        self.params = declare_all(self, PARAMS)
        self.config = declare_sim_config(self)
        p = self.params
        if len(p["wheel_joints"]) != 2:
            raise ValueError(f"wheel_joints must name two joints (left, right), got {p['wheel_joints']}")
        try:
            self.world = load_world(p["world"])
        except FileNotFoundError as exc:  # an unknown shipped name
            raise ValueError(f"world '{p['world']}': {exc}") from exc
        extra = p["extra_obstacles"]
        if len(extra) != 1:
            self.world = self._with_boxes(self.world, extra)
        start = None
        if len(p["start_pose"]) == 3:
            start = Pose2D(*(float(v) for v in p["start_pose"]))
        elif len(p["start_pose"]) != 1:
            raise ValueError(f"start_pose must be [x, y, yaw] or one value for the world's start, got {p['start_pose']}")
        floor = None if p["start_floor"] < 0 else int(p["start_floor"])
        self.sim = MobileSim(self.world, self.config, start_pose=start, start_floor=floor)
        self.add_on_set_parameters_callback(self._on_set_parameters)

        sensor = qos_profile_sensor_data
        self.pub = {
            "encoders": self.create_publisher(JointState, "joint_states", sensor),
            "gyro": self.create_publisher(Imu, "imu", sensor),
            "laser": self.create_publisher(LaserScan, "scan", sensor),
            "sonar": self.create_publisher(RangeRing, "sonar", sensor),
            "bumper": self.create_publisher(BumperState, "bumper", sensor),
            "landmarks": self.create_publisher(LandmarkArray, "landmarks", sensor),
            "ground_truth": self.create_publisher(Odometry, "ground_truth", sensor),
        }
        self.map_pub = self.create_publisher(PolygonMap, "world_map", LATCHED)
        self.floor_pub = self.create_publisher(Int32, "floor", LATCHED)
        self.markers_pub = self.create_publisher(MarkerArray, "world_map_markers", LATCHED)
        self.region_pub = self.create_publisher(String, "region", LATCHED)
        self.clock_pub = self.create_publisher(Clock, "/clock", 10) if p["publish_clock"] else None
        self.create_subscription(Twist, "cmd_vel", self._on_cmd_vel, COMMAND)
        self.create_service(CallElevator, "call_elevator", self._on_call_elevator)

        self.map_pub.publish(conv.world_to_polygon_map(self.world, p["map_frame"]))
        self._floor = None
        self._region = None
        self._publish_place()
        self._wall0, self._sim0 = time.monotonic(), self.sim.time
        self._timer = None
        self._delay_timer = None
        if p["start_delay"] > 0.0:   # a one-shot wall-clock timer starts the pacing
            self._delay_timer = self.create_timer(p["start_delay"], self._start,
                                                  clock=RosClock(clock_type=ClockType.STEADY_TIME))
        else:
            self._arm_timer()
        pose = self.sim.pose
        self.get_logger().info(
            f"world '{self.world.name}' ({len(self.world.regions)} regions, {len(self.world.doors)} doors), "
            f"robot at ({pose.x:.2f}, {pose.y:.2f}, {math.degrees(pose.theta):.0f} deg) on floor {self.sim.floor}, "
            f"seed {self.config.seed}, speed factor {p['speed_factor'] or 'max'}")

    # ------------------------------------------------------------------ pacing
    def _start(self) -> None:
        """End of start_delay: the simulation starts to advance from now."""
        self.destroy_timer(self._delay_timer)
        self._delay_timer = None
        self._wall0, self._sim0 = time.monotonic(), self.sim.time
        self._arm_timer()

    def _arm_timer(self) -> None:
        if self._timer is not None:
            self.destroy_timer(self._timer)
        period = 1e-4 if self.params["speed_factor"] == 0.0 else 1.0 / self.config.internal_rate_hz
        self._timer = self.create_timer(period, self._on_timer)

    def _on_set_parameters(self, params):
        from rcl_interfaces.msg import SetParametersResult
        for q in params:
            self.params[q.name] = q.value
            if q.name == "speed_factor" and self._delay_timer is None:   # during start_delay: _start arms it
                self._wall0, self._sim0 = time.monotonic(), self.sim.time
                self._arm_timer()
        return SetParametersResult(successful=True)

    def _on_timer(self) -> None:
        speed = self.params["speed_factor"]
        if speed == 0.0:
            dt = self.params["fast_chunk"]
        else:
            target = self._sim0 + speed * (time.monotonic() - self._wall0)
            dt = target - self.sim.time
            if dt > self.params["max_lag"] * speed:
                self.get_logger().warning(
                    f"simulation lags {dt:.2f} s behind {speed:g}x real time; dropping the backlog",
                    throttle_duration_sec=5.0)
                self._wall0, self._sim0 = time.monotonic(), self.sim.time
                dt = 1.0 / self.config.internal_rate_hz
            if dt <= 0.0:
                return
        try:
            self.advance(dt)
        except RCLError:
            if self.context.ok():
                raise  # a real failure; during shutdown the publishers are gone, which is fine

    def advance(self, dt: float) -> None:
        """Advance the simulation by ``dt`` [s] and publish every sample that fell due."""
        for s in self.sim.step(dt):
            self._publish(s)
        self._publish_place()
        if self.clock_pub is not None:
            self.clock_pub.publish(Clock(clock=conv.stamp(self.sim.time)))

    # ------------------------------------------------------------------ outputs
    def _publish(self, s) -> None:
        p, c = self.params, self.config
        if isinstance(s, EncoderSample):
            self.pub["encoders"].publish(conv.encoders_to_joint_state(s, tuple(p["wheel_joints"])))
        elif isinstance(s, GyroSample):
            self.pub["gyro"].publish(conv.gyro_to_imu(s, p["imu_frame"], c.gyro.noise_std ** 2))
        elif isinstance(s, LaserScanSample):
            self.pub["laser"].publish(conv.laser_to_scan(s, p["laser_frame"], 1.0 / c.laser.rate_hz))
        elif isinstance(s, SonarSample):
            self.pub["sonar"].publish(conv.sonar_to_ring(s, p["sonar_frame_prefix"]))
        elif isinstance(s, BumperSample):
            self.pub["bumper"].publish(conv.bumper_to_msg(s, p["base_frame"]))
        elif isinstance(s, LandmarkSample):
            self.pub["landmarks"].publish(conv.landmarks_to_msg(s, p["base_frame"], c.landmarks.range_std,
                                                                c.landmarks.bearing_std))
        elif isinstance(s, GroundTruth):
            self.pub["ground_truth"].publish(conv.ground_truth_to_odometry(s, p["map_frame"], p["base_frame"]))

    def _publish_place(self) -> None:
        floor = self.sim.floor
        if floor != self._floor:
            self._floor = floor
            self.floor_pub.publish(Int32(data=int(floor)))
            self.markers_pub.publish(conv.world_markers(self.world, int(floor), self.params["map_frame"]))
            self.get_logger().info(f"robot on floor {floor}")
        region = self.world.region_at(floor, self.sim.pose.x, self.sim.pose.y)
        name = region.name if region is not None else ""
        if name != self._region:
            self._region = name
            self.region_pub.publish(String(data=name))

    # ------------------------------------------------------------------ inputs
    def _on_cmd_vel(self, msg: Twist) -> None:
        result = self.sim.set_cmd(msg.linear.x, msg.angular.z, self.sim.time)
        if result.reason and result.accepted:
            self.get_logger().warning(f"cmd_vel ({msg.linear.x}, {msg.angular.z}) clamped: {result.reason}",
                                      throttle_duration_sec=2.0)
        elif result.reason:
            self.get_logger().error(f"cmd_vel ({msg.linear.x}, {msg.angular.z}) rejected: {result.reason}",
                                    throttle_duration_sec=2.0)

    @staticmethod
    def _with_boxes(world, values):
        """The world with unmapped boxes (floor, xmin, ymin, xmax, ymax) added."""
        if len(values) % 5 or not all(math.isfinite(v) for v in values):
            raise ValueError(f"extra_obstacles needs finite groups of five values (floor, xmin, ymin, xmax, ymax), "
                             f"got {list(values)}")
        floors = {f.number for f in world.floors}
        boxes = []
        for k in range(0, len(values), 5):
            floor, x0, y0, x1, y1 = values[k:k + 5]
            if int(floor) != floor or int(floor) not in floors:
                raise ValueError(f"extra_obstacles[{k // 5}]: floor {floor} is not a floor of '{world.name}' "
                                 f"({sorted(floors)})")
            if not (x1 > x0 and y1 > y0):
                raise ValueError(f"extra_obstacles[{k // 5}]: need xmin < xmax and ymin < ymax, got "
                                 f"{[x0, y0, x1, y1]}")
            boxes.append(Obstacle(f"extra_box_{k // 5}", int(floor), ((x0, y0), (x1, y0), (x1, y1), (x0, y1)),
                                  mapped=False, entry=f"extra_obstacles[{k // 5}]"))
        return dataclasses.replace(world, unmapped_obstacles=world.unmapped_obstacles + tuple(boxes))

    def _on_call_elevator(self, req: CallElevator.Request, res: CallElevator.Response) -> CallElevator.Response:
        result = self.sim.request_elevator(int(req.floor))
        codes = {"": res.ERROR_NONE, "busy": res.ERROR_BUSY, "unknown_floor": res.ERROR_UNKNOWN_FLOOR,
                 "not_in_elevator": res.ERROR_NOT_IN_ELEVATOR, "moving": res.ERROR_ROBOT_MOVING}
        res.error_code = codes.get(result.code, res.ERROR_INVALID_INPUT) if not result.accepted else res.ERROR_NONE
        res.error_message = result.reason
        res.eta = float(result.arrival_time - self.sim.time) if result.accepted else 0.0
        if result.accepted:
            self.get_logger().info(f"elevator to floor {req.floor}: arriving in {result.target_region} "
                                   f"after {res.eta:.1f} s")
        else:
            self.get_logger().warning(f"elevator request refused: {result.reason}")
        return res


NODE_CLASS = MobileSimNode


def main(args: list[str] | None = None) -> int:
    """Entry point of ``mobile_sim_node``."""
    return run_node(MobileSimNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
