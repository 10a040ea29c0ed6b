"""safety_node: the robot cell's intrusion levels and graded reactions (lecture 3.1).

Classifies the cell's safety sensors (light curtains at the fence openings,
pressure mats, NOT-AUS buttons; rki_msgs/SafetySensors) into the lecture's
three levels (the outer surroundings of the cell, the inside of the cell, the
working area or the robot's immediate vicinity) and publishes the reaction
as rki_msgs/SafetyState: warning, reduced speed, protective stop, or the
NOT-AUS shutdown, which latches until acknowledged (std_srvs/Trigger
``acknowledge``, refused while anyone is in the cell or a button is pressed).
A sensor whose newest sample is older than ``timeout`` and contradictory
sensors count as the more dangerous case and are named. The core is
``rki_manipulator.core.safety.SafetyMonitor``.

With ``distant_work`` the node also realises reaction (4) of lecture 3.1,
"Durchfuehrung von Arbeiten in entfernten Bereichen", for the arm where it
stands: the working-area mat is split into sector mats (``sector_sensors``
with their azimuth spans about the base), the job's stations are joint-1
offsets, and the arm's joint 1 is read from ``joint_states``. At level 3
with the person located only by sector mats far (angular gap >= asin(clearance /
sector_radius)) from the whole job span of the station the arm works at,
the state is ``REACTION_WORK_DISTANT`` with ``reduced_override`` instead of
the protective stop (``rki_manipulator.core.safety_zones.supervise``). An
unknown or stale arm pose, an arm between stations, a silent sensor or a
detection without a sector keep the protective stop. The transfer to a
distant station and the avoidance retreat (reactions (4) and (3) with
motion, ``SafeJob`` in the core) are not commanded by this node; ``axis_control_node``
with ``safe_job`` executes them.
"""
from __future__ import annotations

import math

from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rki_msgs.msg import SafetySensors, SafetyState
from sensor_msgs.msg import JointState
from std_msgs.msg import Bool
from std_srvs.srv import Trigger

from rki_manipulator.core.errors import RkiError
from rki_manipulator.core.safety import (Reaction, SafetyConfig, SafetyMonitor, SensorKind, SensorReading,
                                          SensorSpec, Zone)
from rki_manipulator.core.safety_zones import ZoneLayout, supervise
from rki_manipulator.ros_params import Param, declare_all
from rki_manipulator.spin import run_node
from rki_manipulator.zone_params import ZONE_PARAMS, zone_layout

PARAMS = [
    Param("sensor_names", ["curtain_opening", "mat_outer", "mat_cell", "mat_work", "estop"],
          "Names of the cell's safety sensors, as in rki_msgs/SafetySensors.", read_only=True),
    Param("sensor_kinds", ["light_curtain", "pressure_mat", "pressure_mat", "pressure_mat", "estop"],
          "Kind of each sensor: light_curtain, pressure_mat or estop.", read_only=True),
    Param("sensor_zones", ["cell", "outer", "cell", "working", "cell"],
          "Zone each sensor watches: outer, cell or working (curtains: the zone behind the opening).",
          read_only=True),
    Param("timeout", 0.1, "A sensor silent for longer is treated as active [s]. Across processes the delivery "
          "jitter must stay below it, or it stops the robot falsely.", 1e-3, 10.0, read_only=True),
    Param("reduced_override", 0.2, "Speed override while someone is inside the cell (level 2) [-].", 0.01, 1.0,
          read_only=True),
    Param("resume_delay", 1.0, "A lower level must persist this long before speed rises again [s].", 1e-3, 60.0,
          read_only=True),
    Param("locate_grace", 0.5, "After a curtain clears, a mat must find the person within this time [s].",
          1e-3, 60.0, read_only=True),
    Param("entry_window", 5.0, "A cell mat pressed this soon after the curtain counts as a normal entry [s].",
          1e-3, 600.0, read_only=True),
    Param("check_period", 0.01, "Period of the silence check between sensor messages [s].", 1e-3, 1.0,
          read_only=True),
    Param("clock_check", True, "Also judge silence against the node's clock between messages. Keep it on a real "
          "cell; in a simulation whose clock comes from another process, delivery jitter would look like silence, "
          "so turn it off there: silence is then judged within the sensor stream, and a stream that stops "
          "altogether is caught by the controller's safety_timeout.", read_only=True),
    Param("distant_work", False, "Reaction (4) for the arm where it stands: at level 3 with the person located by "
          "sector mats far from the arm's station, publish WORK_DISTANT at reduced_override instead of the "
          "protective stop. Needs sector_sensors, stations and joint_states.", read_only=True),
    Param("job_span_deg", [-13.47, 13.47], "Joint-1 range of the job at offset 0 [lo, hi] [deg] (default: the "
          "lecture test path of the KR 160).", read_only=True),
    *ZONE_PARAMS,   # with distant_work (sector_sensors: of sensor_names, zone working); as in axis_control_node
    Param("joint_state_timeout", 0.1, "With distant_work: an arm pose older than this (sensor time) is unknown "
          "and keeps the protective stop [s].", 1e-3, 10.0, read_only=True),
]
KINDS = {"light_curtain": SensorKind.LIGHT_CURTAIN, "pressure_mat": SensorKind.PRESSURE_MAT,
         "estop": SensorKind.EMERGENCY_STOP}
ZONES = {"outer": Zone.OUTER, "cell": Zone.CELL, "working": Zone.WORKING}
RELIABLE = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)


def safety_config(names, kinds, zones, sectors=None, **kw) -> SafetyConfig:
    """SafetyConfig from the parameter lists (sectors: sensor name -> sector); ValueError naming the entry."""
    if not (len(names) == len(kinds) == len(zones)):
        raise ValueError(f"sensor_names, sensor_kinds and sensor_zones need equal lengths, got "
                         f"{len(names)}, {len(kinds)}, {len(zones)}")
    specs = []
    for i, (n, k, z) in enumerate(zip(names, kinds, zones)):
        if k not in KINDS or z not in ZONES:
            raise ValueError(f"sensor {i} '{n}': kind '{k}' must be one of {list(KINDS)}, zone '{z}' one of "
                             f"{list(ZONES)}")
        try:
            specs.append(SensorSpec(n, KINDS[k], ZONES[z], (sectors or {}).get(n, '')))
        except RkiError as exc:
            raise ValueError(str(exc)) from exc
    return SafetyConfig(tuple(specs), **kw)


def sector_layout(names, specs, p) -> ZoneLayout:
    """The zone layout of the parameters, its sector sensors checked against the cell's sensors."""
    layout = zone_layout(p, "distant_work")
    by_name = {s.name: s for s in specs}
    for sec in layout.sectors:
        if sec.name not in by_name:
            raise ValueError(f"sector sensor '{sec.name}' is not one of sensor_names {list(names)}")
        if by_name[sec.name].zone is not Zone.WORKING or by_name[sec.name].kind is SensorKind.EMERGENCY_STOP:
            raise ValueError(f"sector sensor '{sec.name}' must be a mat or curtain of zone 'working'")
    span = list(p["job_span_deg"])
    if len(span) != 2 or not all(math.isfinite(v) for v in span) or span[0] > span[1]:
        raise ValueError(f"job_span_deg needs [lo, hi] with finite lo <= hi [deg], got {span}")
    return layout


#: Core reactions -> rki_msgs/SafetyState constants.
REACTIONS = {Reaction.NONE: SafetyState.REACTION_NONE, Reaction.WARNING: SafetyState.REACTION_WARNING,
             Reaction.REDUCED_SPEED: SafetyState.REACTION_REDUCED_SPEED, Reaction.AVOID: SafetyState.REACTION_AVOID,
             Reaction.WORK_DISTANT: SafetyState.REACTION_WORK_DISTANT,
             Reaction.PROTECTIVE_STOP: SafetyState.REACTION_PROTECTIVE_STOP, Reaction.SHUTDOWN: SafetyState.REACTION_STOP}


def state_to_msg(state, stamp, reaction=None, override=None, reason=None) -> SafetyState:
    """The core SafetyState as rki_msgs/SafetyState (reaction, override, reason replaced if given)."""
    msg = SafetyState(level=int(state.level), reaction=REACTIONS[state.reaction if reaction is None else reaction],
                      sensors=list(state.triggering),
                      speed_override=float(state.speed_override if override is None else override),
                      emergency_stop=bool(state.estop_latched), reason=state.reason if reason is None else reason,
                      occupied_sectors=list(state.occupied), located=bool(state.located))
    msg.header.stamp = stamp
    return msg


class SafetyNode(Node):
    """Publishes the safety state of the cell for the axis controller and the operators."""

    def __init__(self, **kwargs) -> None:
        super().__init__("safety", **kwargs)
        p = self.params = declare_all(self, PARAMS)
        try:
            config = safety_config(p["sensor_names"], p["sensor_kinds"], p["sensor_zones"], timeout=p["timeout"],
                                   reduced_override=p["reduced_override"], resume_delay=p["resume_delay"],
                                   locate_grace=p["locate_grace"], entry_window=p["entry_window"])
        except RkiError as exc:
            raise ValueError(str(exc)) from exc
        self.layout = None
        if p["distant_work"]:
            self.layout = sector_layout(p["sensor_names"], config.sensors, p)
            config = safety_config(p["sensor_names"], p["sensor_kinds"], p["sensor_zones"], timeout=p["timeout"],
                                   reduced_override=p["reduced_override"], resume_delay=p["resume_delay"],
                                   locate_grace=p["locate_grace"], entry_window=p["entry_window"],
                                   sectors={s.name: s.name for s in self.layout.sectors})
        self.job_span = tuple(math.radians(v) for v in p["job_span_deg"])
        self.q1: float | None = None
        self.q1_stamp = -math.inf
        self.monitor = SafetyMonitor(config)
        self.names = set(p["sensor_names"])
        self.now = 0.0
        self.software_estop = False
        self.last = None
        self.last_reaction = None
        self.pub = self.create_publisher(SafetyState, "safety_state", RELIABLE)
        self.create_subscription(SafetySensors, "safety_sensors", self._on_sensors, RELIABLE)
        self.create_subscription(Bool, "emergency_stop", self._on_estop, RELIABLE)
        self.create_service(Trigger, "acknowledge", self._on_acknowledge)
        if self.layout is not None:
            self.create_subscription(JointState, "joint_states", self._on_joint_states, RELIABLE)
        if p["clock_check"]:
            self.create_timer(p["check_period"], self._on_timer)
        else:
            self._waiting_timer = self.create_timer(p["check_period"], self._on_waiting)

    def _clock_s(self) -> float:
        return self.get_clock().now().nanoseconds * 1e-9

    def _on_sensors(self, msg: SafetySensors) -> None:
        t = msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9
        if len(msg.names) != len(msg.active):
            self.get_logger().error(f"safety_sensors refused: {len(msg.names)} names but {len(msg.active)} states",
                                    throttle_duration_sec=1.0)
            return
        unknown = sorted(set(msg.names) - self.names)
        if unknown:
            self.get_logger().warning(f"safety_sensors: unknown sensors {unknown} ignored; configured: "
                                      f"{sorted(self.names)}", throttle_duration_sec=10.0)
        readings = [SensorReading(n, bool(a), t) for n, a in zip(msg.names, msg.active) if n in self.names]
        if self.software_estop:
            readings += [SensorReading(s.name, True, t) for s in self.monitor.config.sensors
                         if s.kind is SensorKind.EMERGENCY_STOP]
        self._evaluate(max(self.now, t), readings, msg.header.stamp)

    def _on_joint_states(self, msg: JointState) -> None:
        t = msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9
        if not msg.position or not math.isfinite(msg.position[0]):
            self.q1 = None  # unknown arm pose: no distant work until a valid state arrives
            self.get_logger().error("joint_states without a finite joint-1 position: arm pose unknown, no distant "
                                    "work", throttle_duration_sec=1.0)
            return
        self.q1, self.q1_stamp = float(msg.position[0]), t

    def _on_estop(self, msg: Bool) -> None:
        self.software_estop = bool(msg.data)
        if msg.data:
            self.get_logger().error("NOT-AUS pressed on 'emergency_stop'")

    def _on_waiting(self) -> None:
        """Without the clock check: only announce the start-up hold until the sensors report."""
        if self.last is None:
            self._on_timer()
        else:
            self.destroy_timer(self._waiting_timer)

    def _on_timer(self) -> None:
        """Between messages: judge silence against the clock (simulated time with use_sim_time)."""
        if self.last is None:  # start-up: stopped, not latched, until the sensors have reported once
            waiting = SafetyState(level=3, reaction=SafetyState.REACTION_PROTECTIVE_STOP, speed_override=0.0,
                                  reason="waiting for the first safety_sensors message: robot held")
            waiting.header.stamp = self.get_clock().now().to_msg()
            self.pub.publish(waiting)
            return
        t = max(self.now, self._clock_s())
        if t > self.now:
            self._evaluate(t, [], self.get_clock().now().to_msg())

    def _evaluate(self, t: float, readings, stamp) -> None:
        self.now = t
        state = self.monitor.update(t, readings)
        reaction, override, reason = state.reaction, state.speed_override, state.reason
        if self.layout is not None:
            fresh = self.q1 is not None and abs(t - self.q1_stamp) <= self.params["joint_state_timeout"]
            reaction, override, reason, _ = supervise(self.layout, self.job_span, state, self.q1 if fresh else None,
                                                      self.params["reduced_override"])
        if self.last is None or (state.level, reaction, state.estop_latched) != \
                (self.last.level, self.last_reaction, self.last.estop_latched):
            text = f"level {state.level}, reaction {reaction.name}, override {override:.2f}: {reason}"
            if state.level >= 2:  # separate call sites: rclpy refuses two severities at one
                self.get_logger().warning(text)
            else:
                self.get_logger().info(text)
        self.last, self.last_reaction = state, reaction
        self.pub.publish(state_to_msg(state, stamp, reaction, override, reason))

    def _on_acknowledge(self, _req: Trigger.Request, res: Trigger.Response) -> Trigger.Response:
        result = self.monitor.acknowledge(self.now)
        res.success, res.message = bool(result.accepted), result.reason
        self.get_logger().info(f"acknowledge {'accepted' if result.accepted else 'refused'}: {result.reason}")
        return res


NODE_CLASS = SafetyNode


def main(args: list[str] | None = None) -> int:
    """Entry point of ``safety_node``."""
    return run_node(SafetyNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
