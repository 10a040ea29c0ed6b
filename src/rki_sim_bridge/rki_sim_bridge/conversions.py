"""Conversions between the simulator core's samples and ROS messages.

The only module of rki_sim_bridge's mobile simulator that knows both the core
and the message packages. Stamps are simulated time (float seconds).
"""
from __future__ import annotations

import math

import numpy as np
from builtin_interfaces.msg import Time
from geometry_msgs.msg import Point, Quaternion
from nav_msgs.msg import Odometry
from rki_msgs.msg import (BumperState, Door as DoorMsg, Landmark, LandmarkArray, MapPolygon, PolygonMap,
                          RangeRing)
from sensor_msgs.msg import Imu, JointState, LaserScan, Range

from rki_sim_bridge.core.sim import (BumperSample, EncoderSample, GroundTruth, GyroSample, LandmarkSample,
                                     LaserScanSample, SonarSample)
from rki_sim_bridge.core.world import World


def stamp(t: float) -> Time:
    """Return builtin_interfaces/Time of a time in seconds (t >= 0)."""
    ns = int(round(t * 1e9))
    return Time(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)


def seconds(t: Time) -> float:
    """Return a builtin_interfaces/Time in seconds."""
    return t.sec + t.nanosec * 1e-9


def yaw_quaternion(yaw: float) -> Quaternion:
    """Return the quaternion of a rotation by ``yaw`` [rad] about z."""
    return Quaternion(z=math.sin(yaw / 2.0), w=math.cos(yaw / 2.0))


def encoders_to_joint_state(s: EncoderSample, names: tuple[str, str]) -> JointState:
    """Wheel angles [rad] and rates [rad/s] as sensor_msgs/JointState (left, right)."""
    msg = JointState(name=list(names), position=[s.angle_left, s.angle_right],
                     velocity=[s.rate_left, s.rate_right])
    msg.header.stamp = stamp(s.stamp)
    return msg


def gyro_to_imu(s: GyroSample, frame_id: str, yaw_rate_variance: float) -> Imu:
    """Yaw rate [rad/s] as sensor_msgs/Imu; orientation and acceleration marked unknown (REP 145)."""
    msg = Imu()
    msg.header.stamp = stamp(s.stamp)
    msg.header.frame_id = frame_id
    msg.orientation_covariance[0] = -1.0
    msg.linear_acceleration_covariance[0] = -1.0
    msg.angular_velocity.z = float(s.yaw_rate)
    msg.angular_velocity_covariance[8] = float(yaw_rate_variance)
    return msg


def laser_to_scan(s: LaserScanSample, frame_id: str, scan_time: float) -> LaserScan:
    """A scan as sensor_msgs/LaserScan, ranges per REP 117 (+inf none, -inf too close, NaN invalid)."""
    msg = LaserScan()
    msg.header.stamp = stamp(s.stamp)
    msg.header.frame_id = frame_id
    msg.angle_min = float(s.angle_min)
    msg.angle_increment = float(s.angle_increment)
    msg.angle_max = float(s.angle_min + s.angle_increment * (len(s.ranges) - 1))
    msg.time_increment = 0.0
    msg.scan_time = float(scan_time)
    msg.range_min, msg.range_max = float(s.range_min), float(s.range_max)
    msg.ranges = s.ranges.astype(np.float32)
    return msg


def sonar_to_ring(s: SonarSample, frame_prefix: str) -> RangeRing:
    """A sonar ring as rki_msgs/RangeRing of sensor_msgs/Range, one frame per transducer."""
    msg = RangeRing()
    msg.header.stamp = stamp(s.stamp)
    msg.header.frame_id = "base_link"
    msg.mount_angles = [float(b) for b in s.bearings]
    ranges = []
    for i, r in enumerate(s.ranges.tolist()):
        item = Range(radiation_type=Range.ULTRASOUND, field_of_view=float(s.cone_angle),
                     min_range=float(s.range_min), max_range=float(s.range_max), range=float(r))
        item.header.stamp = msg.header.stamp
        item.header.frame_id = f"{frame_prefix}{i}"
        ranges.append(item)
    msg.ranges = ranges
    return msg


def bumper_to_msg(s: BumperSample, frame_id: str) -> BumperState:
    """Bumper contacts since the last sample, per sector (sector 0 front, counter-clockwise)."""
    n = len(s.contacts)
    msg = BumperState(contact=bool(np.any(s.contacts)), sectors=[bool(c) for c in s.contacts],
                      sector_angles=[2.0 * math.pi * i / n for i in range(n)])
    msg.header.stamp = stamp(s.stamp)
    msg.header.frame_id = frame_id
    return msg


def landmarks_to_msg(s: LandmarkSample, frame_id: str, range_std: float, bearing_std: float) -> LandmarkArray:
    """Landmark fixes (range [m], bearing [rad]) as rki_msgs/LandmarkArray."""
    msg = LandmarkArray()
    msg.header.stamp = stamp(s.stamp)
    msg.header.frame_id = frame_id
    msg.landmarks = [Landmark(id=int(i), range=float(r), bearing=float(b), range_variance=range_std ** 2,
                              bearing_variance=bearing_std ** 2)
                     for i, r, b in zip(s.ids.tolist(), s.ranges.tolist(), s.bearings.tolist())]
    return msg


def ground_truth_to_odometry(s: GroundTruth, frame_id: str, child_frame_id: str) -> Odometry:
    """The true pose [m, rad] and twist [m/s, rad/s] as nav_msgs/Odometry (zero covariance)."""
    msg = Odometry()
    msg.header.stamp = stamp(s.stamp)
    msg.header.frame_id = frame_id
    msg.child_frame_id = child_frame_id
    msg.pose.pose.position.x, msg.pose.pose.position.y = float(s.pose.x), float(s.pose.y)
    msg.pose.pose.position.z = 0.0
    msg.pose.pose.orientation = yaw_quaternion(s.pose.theta)
    msg.twist.twist.linear.x = float(s.v)
    msg.twist.twist.angular.z = float(s.omega)
    return msg


def world_to_polygon_map(world: World, frame_id: str) -> PolygonMap:
    """The world's walls, mapped and unmapped obstacles, regions and doors as rki_msgs/PolygonMap."""
    def points(vertices) -> list[Point]:
        return [Point(x=float(x), y=float(y)) for x, y in vertices]

    msg = PolygonMap()
    msg.header.frame_id = frame_id
    polys = []
    for w in world.walls:
        polys.append(MapPolygon(name=w.name, kind=MapPolygon.KIND_WALL, floor=w.floor, glass=w.glass,
                                closed=w.closed, vertices=points(w.points)))
    for o in world.obstacles:
        polys.append(MapPolygon(name=o.name, kind=MapPolygon.KIND_OBSTACLE, floor=o.floor, closed=True,
                                vertices=points(o.polygon)))
    for o in world.unmapped_obstacles:
        polys.append(MapPolygon(name=o.name, kind=MapPolygon.KIND_UNMAPPED_OBSTACLE, floor=o.floor, closed=True,
                                vertices=points(o.polygon)))
    for r in world.regions:
        polys.append(MapPolygon(name=r.name, kind=MapPolygon.KIND_REGION, region_type=r.kind, floor=r.floor,
                                closed=True, vertices=points(r.polygon)))
    msg.polygons = polys
    msg.doors = [DoorMsg(name=d.name, region_a=d.regions[0], region_b=d.regions[1], floor=d.floor,
                         position=Point(x=float(d.position[0]), y=float(d.position[1])), width=float(d.width),
                         open=True)
                 for d in world.doors]
    return msg


def world_markers(world: World, floor: int, frame_id: str) -> "MarkerArray":
    """One floor of the world for RViz/Foxglove: walls dark grey, mapped obstacles grey, unmapped ones red.

    Each kind is one LINE_LIST marker (namespace ``world``); a DELETEALL marker first clears another floor's.
    """
    from visualization_msgs.msg import Marker, MarkerArray

    def outline(vertices, closed: bool) -> list[Point]:
        pts = [Point(x=float(x), y=float(y)) for x, y in vertices]
        ring = pts + pts[:1] if closed and len(pts) > 2 else pts
        return [q for a, b in zip(ring, ring[1:]) for q in (a, b)]

    walls = [q for w in world.walls if w.floor == floor for q in outline(w.points, w.closed)]
    mapped = [q for o in world.obstacles if o.floor == floor for q in outline(o.polygon, True)]
    unmapped = [q for o in world.unmapped_obstacles if o.floor == floor for q in outline(o.polygon, True)]
    out = [Marker(ns="world", id=0, action=Marker.DELETEALL)]
    for k, (pts, rgb, width) in enumerate(((walls, (0.35, 0.35, 0.35), 0.06), (mapped, (0.6, 0.6, 0.6), 0.04),
                                           (unmapped, (0.9, 0.15, 0.15), 0.04)), start=1):
        m = Marker(ns="world", id=k, type=Marker.LINE_LIST, action=Marker.ADD, points=pts)
        m.header.frame_id = frame_id
        m.pose.orientation.w = 1.0
        m.scale.x = width
        m.color.r, m.color.g, m.color.b, m.color.a = rgb[0], rgb[1], rgb[2], 1.0
        out.append(m)
    out[0].header.frame_id = frame_id
    return MarkerArray(markers=out)
