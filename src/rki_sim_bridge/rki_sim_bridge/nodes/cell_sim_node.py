"""cell_sim_node: the robot cell around the simulated arm, with its safety sensors (lecture 3.1).

Builds the lecture's cell sketch around the arm: a fence beyond the full
motion area with one opening, a light curtain across it, pressure mats in
front of the opening, inside the cell and over the working area (the area of
the job, computed from the job's path), and a NOT-AUS button outside. A
scripted person walks waypoints; on the arm's clock (the stamps of its
``joint_states``) the node samples every sensor each ``sensor_period`` and
publishes them together as rki_msgs/SafetySensors. Faults (a silent, stuck
or dead sensor) and NOT-AUS presses can be scripted for tests.

For the reactions (3) and (4) of lecture 3.1 (``sectors`` > 0) the working
area covers the job at every joint-1 offset in ``offset_range_deg`` (e.g.
station A, the transfer, a station B on the far side) and the working-area
mat is split into ``sectors`` angular sector mats ``mat_work_<deg>`` beyond
``sector_radius`` of the base plus ``mat_work_core`` nearer the base; the
sensor names, zones and sector spans are logged at start-up for the safety
node's parameters.
"""
from __future__ import annotations

import math

import numpy as np
from geometry_msgs.msg import Point, PointStamped
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rki_msgs.msg import MapPolygon, PolygonMap, SafetySensors
from sensor_msgs.msg import JointState

from rki_manipulator.core.model import load_robot
from rki_manipulator.core.trajectory import cartesian_to_joint, lecture_test_path, smooth_timing
from rki_sim_bridge.arm_core.cell import PersonModel, SensorFault, Waypoint, build_cell
from rki_sim_bridge.conversions import stamp
from rki_mobile.ros_params import Param, declare_all
from rki_mobile.spin import run_node

PARAMS = [
    Param("robot", "kr160", "Robot table; the fence lies beyond its reach.", read_only=True),
    Param("person_start", [0.0, -8.0], "Where the person starts [x, y] in the base frame [m].", read_only=True),
    Param("person_waypoints", [0.0], "The person's walk: x, y [m], speed [m/s], pause [s] per waypoint; one value: "
          "the person stays where they start.", read_only=True),
    Param("person_t_start", 0.0, "When the person starts walking [s, arm time].", 0.0, 1e6, read_only=True),
    Param("estop_press", [0.0], "NOT-AUS pressed from t_on to t_off [s] ([t_on, t_off]); one value: never.",
          read_only=True),
    Param("fault_sensor", "", "Sensor with a scripted fault ('' for none).", read_only=True),
    Param("fault_kind", "silent", "Fault: silent, stuck_active or stuck_clear.", read_only=True),
    Param("fault_window", [0.0, 1e9], "Fault from t_start to t_end [s].", read_only=True),
    Param("script_from_first_state", False, "Count the scripted times (person_t_start, estop_press, fault_window) "
          "from the first joint state this node receives instead of from arm time 0, so a scenario starts the same "
          "however long the nodes take to start.", read_only=True),
    Param("frame_id", "base", "Frame of the cell and the person.", read_only=True),
    Param("sectors", 0, "Angular sectors of the working-area mat (0: one mat 'mat_work'; else >= 3).", 0, 72,
          read_only=True),
    Param("sector_radius", 1.6, "Inner radius of the sector mats about the base [m].", 0.1, 20.0, read_only=True),
    Param("offset_range_deg", [0.0, 0.0], "Joint-1 offsets of the job in normal operation [lo, hi] [deg]; the "
          "working area covers the job at all of them.", read_only=True),
]
RELIABLE = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)


class CellSimNode(Node):
    """Publishes the cell's sensor states on the arm's clock."""

    def __init__(self, **kwargs) -> None:
        super().__init__("cell_sim", **kwargs)
        p = self.params = declare_all(self, PARAMS)
        robot = load_robot(p["robot"])
        path = lecture_test_path(width=0.8, depth=0.6, corner_radius=0.25)
        job = cartesian_to_joint(robot, path, smooth_timing(path.length, 1.5, 8.0, 1e-3, dwell=0.1),
                                 np.radians([0.0, 20.0, 10.0, 0.0, 60.0, 0.0]))
        rng = p["offset_range_deg"]
        if len(rng) != 2 or not all(math.isfinite(v) for v in rng) or rng[0] > rng[1]:
            raise ValueError(f"offset_range_deg needs [lo, hi] with finite lo <= hi [deg], got {list(rng)}")
        if p["sectors"] and p["sectors"] < 3:
            raise ValueError(f"sectors must be 0 or >= 3, got {p['sectors']}")
        if rng[0] == rng[1] == 0.0:
            qs = job.q                                      # the job where it is (the original layout)
        else:
            offsets = np.radians(np.append(np.arange(rng[0], rng[1], 3.0), rng[1]))
            qs = np.concatenate([job.q[::40] + np.outer(np.ones(len(job.q[::40])), [o, 0, 0, 0, 0, 0])
                                 for o in offsets])
        n = int(p["sectors"])
        self.cell = build_cell(robot, qs, sectors=n, sector_radius=p["sector_radius"])
        if n:
            self.get_logger().info("sector mats (name: azimuth span [deg]): " + ", ".join(
                f"{s.name}: [{math.degrees(s.lo):.1f}, {math.degrees(s.hi):.1f}]" for s in self.cell.sectors()))
        w = p["person_waypoints"]
        if len(w) != 1 and len(w) % 4:
            raise ValueError(f"person_waypoints needs groups of x, y, speed, pause; got {len(w)} values")
        if len(p["person_start"]) != 2:
            raise ValueError("person_start needs two values x, y [m]")
        points = [Waypoint(w[i], w[i + 1], w[i + 2], w[i + 3]) for i in range(0, len(w) if len(w) > 1 else 0, 4)]
        self.persons = [PersonModel(tuple(p["person_start"]), points, p["person_t_start"])]
        self._walk = (tuple(p["person_start"]), points, p["person_t_start"])
        e = p["estop_press"]
        if len(e) not in (1, 2):
            raise ValueError("estop_press needs [t_on, t_off] or one value for never")
        self.estop = tuple(e) if len(e) == 2 else None
        self.faults = ()
        if p["fault_sensor"]:
            if p["fault_sensor"] not in self.cell.sensor_names:
                raise ValueError(f"fault_sensor '{p['fault_sensor']}' is not one of {list(self.cell.sensor_names)}")
            self.faults = (SensorFault(p["fault_sensor"], p["fault_kind"], *p["fault_window"]),)
        self.next_sample = 0.0
        self.script_t0: float | None = None if p["script_from_first_state"] else 0.0
        self.pub = self.create_publisher(SafetySensors, "safety_sensors", RELIABLE)
        self.person_pub = self.create_publisher(PointStamped, "person", 10)
        self.map_pub = self.create_publisher(PolygonMap, "cell_map", LATCHED)
        self.create_subscription(JointState, "joint_states", self._on_joint_states, RELIABLE)
        self.map_pub.publish(self._cell_map())
        self.get_logger().info(f"cell around '{robot.name}': reach {self.cell.motion_radius:.2f} m, sensors "
                               f"{list(self.cell.sensor_names)}")

    def _on_joint_states(self, msg: JointState) -> None:
        t = msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9
        if self.script_t0 is None:  # shift the script to start at this state
            t0 = self.script_t0 = t
            start, points, t_start = self._walk
            self.persons = [PersonModel(start, points, t_start + t0)]
            self.estop = None if self.estop is None else (self.estop[0] + t0, self.estop[1] + t0)
            self.faults = tuple(SensorFault(f.sensor, f.kind, f.t_start + t0, f.t_end + t0) for f in self.faults)
            self.get_logger().info(f"scripted times count from t = {t0:.3f} s (the first joint state)")
        if t + 1e-9 < self.next_sample:
            return
        self.next_sample = (math.floor(t / self.cell.sensor_period + 1e-9) + 1) * self.cell.sensor_period
        pressed = self.estop is not None and self.estop[0] <= t < self.estop[1]
        readings = self.cell.read_sensors(t, self.persons, pressed, self.faults)
        fresh = [r for r in readings.values() if abs(r.stamp - max(x.stamp for x in readings.values())) < 1e-9]
        if fresh:  # a silent sensor keeps its old sample and is simply not in this message
            out = SafetySensors(names=[r.name for r in fresh], active=[bool(r.active) for r in fresh])
            out.header.stamp = stamp(fresh[0].stamp)
            out.header.frame_id = self.params["frame_id"]
            self.pub.publish(out)
        x, y = self.persons[0].position(t)
        person = PointStamped(point=Point(x=float(x), y=float(y)))
        person.header.stamp, person.header.frame_id = msg.header.stamp, self.params["frame_id"]
        self.person_pub.publish(person)

    def _cell_map(self) -> PolygonMap:
        def pts(arr):
            return [Point(x=float(a), y=float(b)) for a, b in arr]
        c = self.cell
        msg = PolygonMap()
        msg.header.frame_id = self.params["frame_id"]
        msg.polygons.append(MapPolygon(name="fence", kind=MapPolygon.KIND_WALL, closed=False,
                                       vertices=pts(c.fence.array)))
        msg.polygons.append(MapPolygon(name="working_area", kind=MapPolygon.KIND_REGION, region_type="working",
                                       closed=True, vertices=pts(c.working_area.array)))
        for m in c.mats:
            msg.polygons.append(MapPolygon(name=m.name, kind=MapPolygon.KIND_REGION, region_type="mat", closed=True,
                                           vertices=pts(m.polygon.array)))
        for cu in c.curtains:
            msg.polygons.append(MapPolygon(name=cu.name, kind=MapPolygon.KIND_WALL, closed=False,
                                           vertices=pts([cu.p0, cu.p1])))
        return msg


NODE_CLASS = CellSimNode


def main(args: list[str] | None = None) -> int:
    """Entry point of ``cell_sim_node``."""
    return run_node(CellSimNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
