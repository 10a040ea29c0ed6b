"""Top-level mobile-robot simulator: drive, collision, sensors, elevator.

:class:`MobileSim` advances a fixed internal step (default 200 Hz) on an integer
step counter, so sim time is exactly ``n / internal_rate_hz`` [s]; it never reads
the wall clock. Every sensor has its own random stream spawned from one
``numpy.random.SeedSequence(seed)``, so the same seed and the same sequence of
calls give bitwise identical outputs, and sampling one sensor more often does
not change the noise of another.

Typical use by a node::

    sim = MobileSim(load_world("lecture_building"), SimConfig(seed=1))
    sim.set_cmd(0.5, 0.0)                 # e.g. from cmd_vel
    for sample in sim.step(0.02):         # advance 20 ms; samples that fell due
        publish(sample)                   # LaserScanSample, SonarSample, ...
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Union

import numpy as np

from .collision import (CollisionCache, bearing_to_sector, contact_bearings_list,
                        time_of_impact_list)
from .drive import CommandResult, DiffDriveConfig, arc_step, body_twist, limit_twist, \
    sanitize_command, wheel_rates
from .errors import InvalidConfig, InvalidInput
from .geometry import Pose2D, polygon_centroid, wrap_angle
from .sensors import (BumperConfig, EncoderConfig, EncoderModel, GyroConfig, GyroModel,
                      LandmarkConfig, LandmarkModel, LaserConfig, LaserModel, SonarConfig,
                      SonarModel)
from .world import World

__all__ = [
    "SimConfig", "MobileSim", "GroundTruth", "EncoderSample", "GyroSample", "LaserScanSample",
    "SonarSample", "BumperSample", "LandmarkSample", "ElevatorResult", "Sample",
    "SENSOR_NAMES",
]

SENSOR_NAMES: tuple[str, ...] = ("encoders", "gyro", "laser", "sonar", "bumper", "landmarks",
                                 "ground_truth")
"""Names of the scheduled outputs, in the order they are sampled within one step."""


@dataclass(frozen=True)
class SimConfig:
    """Configuration of :class:`MobileSim`.

    Attributes:
        seed: Seed of all random streams.
        internal_rate_hz: Rate of the fixed internal integration step [Hz].
        robot_radius: Radius of the circular footprint [m].
        collision_margin: Validity radius of one collision broad-phase rebuild [m].
        ground_truth_rate_hz: Rate of scheduled ground-truth samples [Hz] (0 = on demand).
        drive: Differential-drive geometry and limits.
        encoders: Wheel encoders.
        gyro: Gyro.
        laser: Laser scanner.
        sonar: Sonar ring.
        bumper: Bumper belt.
        landmarks: Landmark detector.
    """

    seed: int = 0
    internal_rate_hz: float = 200.0
    robot_radius: float = 0.25
    collision_margin: float = 0.5
    ground_truth_rate_hz: float = 50.0
    drive: DiffDriveConfig = field(default_factory=DiffDriveConfig)
    encoders: EncoderConfig = field(default_factory=EncoderConfig)
    gyro: GyroConfig = field(default_factory=GyroConfig)
    laser: LaserConfig = field(default_factory=LaserConfig)
    sonar: SonarConfig = field(default_factory=SonarConfig)
    bumper: BumperConfig = field(default_factory=BumperConfig)
    landmarks: LandmarkConfig = field(default_factory=LandmarkConfig)

    def __post_init__(self) -> None:
        if isinstance(self.seed, bool) or not isinstance(self.seed, int) or self.seed < 0:
            raise InvalidConfig(f"SimConfig.seed={self.seed!r} is invalid; valid: integer >= 0")
        for name, lo in (("internal_rate_hz", 1.0), ("robot_radius", 1e-3),
                         ("collision_margin", 1e-3)):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v >= lo):
                raise InvalidConfig(f"SimConfig.{name}={v!r} is invalid; valid: finite and "
                                    f">= {lo}")
        if not (math.isfinite(self.ground_truth_rate_hz) and self.ground_truth_rate_hz >= 0):
            raise InvalidConfig(f"SimConfig.ground_truth_rate_hz={self.ground_truth_rate_hz!r} "
                                "is invalid; valid: finite and >= 0")
        for name in ("encoders", "gyro", "laser", "sonar", "bumper", "landmarks"):
            rate = getattr(self, name).rate_hz
            if rate > self.internal_rate_hz:
                raise InvalidConfig(f"SimConfig.{name}.rate_hz={rate} exceeds internal_rate_hz="
                                    f"{self.internal_rate_hz}; valid: <= internal rate")
        if self.collision_margin > 0 and self.drive.max_linear_speed / self.internal_rate_hz > \
                self.collision_margin:
            raise InvalidConfig("SimConfig.collision_margin must exceed one step of travel "
                                f"({self.drive.max_linear_speed / self.internal_rate_hz} m)")


@dataclass(frozen=True)
class GroundTruth:
    """True state of the robot.

    Attributes:
        stamp: Sim time [s].
        pose: Pose in the floor's map frame [m, rad] (theta wrapped to [-pi, pi)).
        v: Linear velocity [m/s].
        omega: Angular velocity [rad/s].
        floor: Current floor number.
        region: Name of the region containing the centre ("" if none).
        in_elevator_ride: True while an elevator is carrying the robot.
    """

    stamp: float
    pose: Pose2D
    v: float
    omega: float
    floor: int
    region: str
    in_elevator_ride: bool


@dataclass(frozen=True)
class EncoderSample:
    """Wheel encoder reading (Lecture 2.2, Odometrie).

    Attributes:
        stamp: Sim time [s].
        ticks_left: Left counter [ticks].
        ticks_right: Right counter [ticks].
        angle_left: Left wheel angle quantised to ticks [rad].
        angle_right: Right wheel angle quantised to ticks [rad].
        rate_left: Left wheel rate from the tick difference to the previous sample [rad/s].
        rate_right: Right wheel rate [rad/s].
    """

    stamp: float
    ticks_left: int
    ticks_right: int
    angle_left: float
    angle_right: float
    rate_left: float
    rate_right: float


@dataclass(frozen=True)
class GyroSample:
    """Gyro reading.

    Attributes:
        stamp: Sim time [s].
        yaw_rate: Measured yaw rate [rad/s].
    """

    stamp: float
    yaw_rate: float


@dataclass(frozen=True)
class LaserScanSample:
    """Laser scan (REP 117 encoding).

    Attributes:
        stamp: Sim time [s].
        angle_min: First beam angle relative to the scanner [rad].
        angle_increment: Angle between beams [rad].
        range_min: Minimum range [m].
        range_max: Maximum range [m].
        ranges: Ranges, shape (num_beams,) [m]; +inf none, -inf too close, NaN invalid.
    """

    stamp: float
    angle_min: float
    angle_increment: float
    range_min: float
    range_max: float
    ranges: np.ndarray


@dataclass(frozen=True)
class SonarSample:
    """Sonar ring reading (REP 117 encoding).

    Attributes:
        stamp: Sim time [s].
        bearings: Sensor bearings relative to the heading, shape (K,) [rad].
        ring_radius: Distance of the transducers from the centre [m].
        cone_angle: Full opening angle of each cone [rad].
        range_min: Minimum range [m].
        range_max: Maximum range [m].
        ranges: Ranges from each transducer, shape (K,) [m].
    """

    stamp: float
    bearings: np.ndarray
    ring_radius: float
    cone_angle: float
    range_min: float
    range_max: float
    ranges: np.ndarray


@dataclass(frozen=True)
class BumperSample:
    """Bumper belt reading.

    Attributes:
        stamp: Sim time [s].
        contacts: Per sector, True if it touched anything since the previous bumper
            sample, shape (num_sectors,); sector 0 is the front, counter-clockwise.
        touching: Per sector, True if it touches something now, shape (num_sectors,).
    """

    stamp: float
    contacts: np.ndarray
    touching: np.ndarray


@dataclass(frozen=True)
class LandmarkSample:
    """Landmark fixes.

    Attributes:
        stamp: Sim time [s].
        floor: Floor the fixes belong to.
        ids: Landmark ids, shape (K,).
        ranges: Measured ranges, shape (K,) [m].
        bearings: Measured bearings relative to the heading, shape (K,) [rad].
    """

    stamp: float
    floor: int
    ids: np.ndarray
    ranges: np.ndarray
    bearings: np.ndarray


@dataclass(frozen=True)
class ElevatorResult:
    """Answer to an elevator request.

    Attributes:
        accepted: Whether the ride starts.
        reason: Why it was refused (empty if accepted).
        arrival_time: Sim time of arrival [s] (nan if refused).
        target_region: Region the robot will arrive in ("" if refused).
        code: Why it was refused, machine-readable: "busy", "unknown_floor",
            "not_in_elevator", "moving" ("" if accepted).
    """

    accepted: bool
    reason: str
    arrival_time: float = math.nan
    target_region: str = ""
    code: str = ""


Sample = Union[EncoderSample, GyroSample, LaserScanSample, SonarSample, BumperSample,
               LandmarkSample, GroundTruth]


class _Schedule:
    """Due times k / rate (k = 1, 2, ...) of one periodic output."""

    def __init__(self, rate: float) -> None:
        self.rate = rate
        self.k = 1

    def due(self, t: float, h: float) -> bool:
        if self.rate <= 0.0:
            return False
        if t + 0.5 * h >= self.k / self.rate:
            # Skip periods missed (only possible if rate > internal rate, rejected by config).
            self.k = int(math.floor((t + 0.5 * h) * self.rate)) + 1
            return True
        return False


class MobileSim:
    """Differential-drive robot in a multi-floor polygonal world (Lecture 2.1, 2.2).

    Attributes:
        world: The world.
        config: The configuration.
    """

    def __init__(self, world: World, config: SimConfig | None = None,
                 start_pose: Pose2D | None = None, start_floor: int | None = None) -> None:
        """Create the simulator at the world's start pose (or the one given).

        Args:
            world: Loaded world.
            config: Configuration (defaults if None).
            start_pose: Start pose [m, rad] (default: the world's start pose).
            start_floor: Start floor (default: the world's start floor).

        Raises:
            InvalidInput: If the start floor does not exist or the pose is not finite.
        """
        self.world = world
        self.config = config or SimConfig()
        c = self.config
        pose = start_pose or world.start_pose
        floor = world.start_floor if start_floor is None else start_floor
        if floor not in world.floor_numbers:
            raise InvalidInput(f"start floor {floor} does not exist; valid: "
                               f"{list(world.floor_numbers)}")
        if not all(math.isfinite(v) for v in (pose.x, pose.y, pose.theta)):
            raise InvalidInput(f"start pose {pose} is not finite")
        self._h = 1.0 / c.internal_rate_hz
        self._n = 0
        self._t_goal = 0.0
        self.x, self.y, self.theta = pose.x, pose.y, pose.theta
        self.v = 0.0          # controller state: tracked linear velocity [m/s]
        self.omega = 0.0      # controller state: tracked angular velocity [rad/s]
        self.v_body = 0.0     # true body velocity of the last step [m/s]
        self.omega_body = 0.0
        self.wheel_left = 0.0   # true wheel angles [rad]
        self.wheel_right = 0.0
        self._cmd = (0.0, 0.0)
        self._cmd_time = -math.inf
        self.floor = floor
        seeds = np.random.SeedSequence(c.seed).spawn(6)
        self._rng_drive = np.random.Generator(np.random.PCG64(seeds[0]))
        self.encoders = EncoderModel(c.encoders)
        self.gyro = GyroModel(c.gyro, np.random.Generator(np.random.PCG64(seeds[1])))
        self.laser = LaserModel(c.laser, np.random.Generator(np.random.PCG64(seeds[2])))
        self.sonar = SonarModel(c.sonar, np.random.Generator(np.random.PCG64(seeds[3])))
        self.landmark_model = LandmarkModel(c.landmarks,
                                            np.random.Generator(np.random.PCG64(seeds[4])))
        self._schedules = {
            "encoders": _Schedule(c.encoders.rate_hz), "gyro": _Schedule(c.gyro.rate_hz),
            "laser": _Schedule(c.laser.rate_hz), "sonar": _Schedule(c.sonar.rate_hz),
            "bumper": _Schedule(c.bumper.rate_hz), "landmarks": _Schedule(c.landmarks.rate_hz),
            "ground_truth": _Schedule(c.ground_truth_rate_hz)}
        self._bumper_latch = np.zeros(c.bumper.num_sectors, dtype=bool)
        self._ride: tuple[float, int, float, float] | None = None  # (arrival, floor, dx, dy)
        self._ride_region = ""
        self._landmarks: dict[int, tuple[np.ndarray, np.ndarray]] = {}
        for f in world.floor_numbers:
            lms = [lm for lm in world.landmarks if lm.floor == f]
            self._landmarks[f] = (np.array([lm.id for lm in lms], dtype=np.int64),
                                  np.array([[lm.x, lm.y] for lm in lms], dtype=float)
                                  .reshape(-1, 2))
        self._set_floor(floor)

    # ------------------------------------------------------------------ state access
    @property
    def time(self) -> float:
        """Current sim time [s] (exactly steps / internal_rate_hz)."""
        return self._n * self._h

    @property
    def pose(self) -> Pose2D:
        """Current true pose [m, rad], theta wrapped to [-pi, pi)."""
        return Pose2D(self.x, self.y, wrap_angle(self.theta))

    @property
    def in_elevator_ride(self) -> bool:
        """True while an elevator ride is in progress."""
        return self._ride is not None

    def _set_floor(self, floor: int) -> None:
        self.floor = floor
        geo = self.world.geometry(floor)
        self._geo = geo
        self._collider = CollisionCache(geo.segments, self.config.robot_radius,
                                        self.config.collision_margin)

    # ------------------------------------------------------------------ commands
    def set_cmd(self, v: float, omega: float, t: float | None = None) -> CommandResult:
        """Set the commanded body twist (e.g. from cmd_vel).

        Non-finite or absurd commands are rejected and the previous command stays in
        force (and times out as usual); out-of-limit commands are clamped. During an
        elevator ride commands are refused, except a standstill command (0, 0),
        which is what the drive does anyway.

        Args:
            v: Linear velocity [m/s].
            omega: Angular velocity [rad/s].
            t: Time of the command [s] for the timeout (default: current sim time).

        Returns:
            What will be tracked and, if changed or rejected, why.
        """
        if self._ride is not None:
            if v == 0.0 and omega == 0.0:
                return CommandResult(True, 0.0, 0.0, "")
            return CommandResult(False, 0.0, 0.0, "elevator ride in progress; the drive is "
                                 "locked until arrival")
        stamp = self.time if t is None else t
        if not isinstance(stamp, (int, float)) or not math.isfinite(stamp):
            return CommandResult(False, 0.0, 0.0, f"non-finite command time {t!r}")
        res = sanitize_command(v, omega, self.config.drive)
        if res.accepted:
            self._cmd = (res.v, res.omega)
            self._cmd_time = float(stamp)
        return res

    def request_elevator(self, target_floor: int) -> ElevatorResult:
        """Ask the elevator the robot stands in to carry it to another floor.

        The robot must be at rest (both commanded and tracked twist zero) with its centre
        inside an elevator region that serves ``target_floor``. After the elevator's delay
        it appears in that floor's cabin at the same pose relative to the cabin centroid.

        Args:
            target_floor: Floor number to go to.

        Returns:
            Whether the ride starts, the arrival time, or why it was refused.
        """
        if self._ride is not None:
            return ElevatorResult(False, "an elevator ride is already in progress", code="busy")
        if target_floor not in self.world.floor_numbers:
            return ElevatorResult(False, f"floor {target_floor} does not exist; valid: "
                                  f"{list(self.world.floor_numbers)}", code="unknown_floor")
        region = self.world.region_at(self.floor, self.x, self.y)
        if region is None or region.kind != "elevator":
            where = region.name if region else "no region"
            return ElevatorResult(False, f"robot is not inside an elevator (it is in {where})",
                                  code="not_in_elevator")
        elevator = self.world.elevator_with_region(region.name)
        if elevator is None:
            return ElevatorResult(False, f"region {region.name!r} belongs to no elevator",
                                  code="not_in_elevator")
        if target_floor == self.floor:
            return ElevatorResult(False, f"robot is already on floor {target_floor}",
                                  code="unknown_floor")
        target = elevator.region_on(target_floor)
        if target is None:
            return ElevatorResult(False, f"elevator {elevator.name!r} does not serve floor "
                                  f"{target_floor}; it serves {list(elevator.floors)}", code="unknown_floor")
        cmd_live = self.time - self._cmd_time < self.config.drive.cmd_timeout
        moving = abs(self.v) > 1e-9 or abs(self.omega) > 1e-9 or \
            (self._cmd != (0.0, 0.0) and cmd_live)
        if moving:
            return ElevatorResult(False, "robot must stand still (zero command and zero "
                                  "velocity) to use the elevator", code="moving")
        cx, cy = region.centroid
        tx, ty = polygon_centroid(np.asarray(self.world.region(target).polygon))
        arrival = self.time + elevator.delay
        self._ride = (arrival, target_floor, tx - cx, ty - cy)
        self._ride_region = target
        return ElevatorResult(True, "", arrival, target)

    # ------------------------------------------------------------------ simulation
    def step(self, dt: float) -> list[Sample]:
        """Advance the simulation by ``dt`` in fixed internal steps.

        Sensors fall due at multiples of their period; each due sample is taken at the
        internal step where it falls due and carries that step's time as stamp.

        Args:
            dt: Time to advance [s], finite and >= 0. Fractions of an internal step
                are carried over to the next call.

        Returns:
            The samples that fell due, in time order (within one step in the order of
            :data:`SENSOR_NAMES`).

        Raises:
            InvalidInput: If dt is negative or not finite.
        """
        if not isinstance(dt, (int, float)) or not math.isfinite(dt) or dt < 0.0:
            raise InvalidInput(f"dt={dt!r} is invalid; valid: finite and >= 0 seconds")
        self._t_goal += dt
        h = self._h
        out: list[Sample] = []
        schedules = list(self._schedules.items())
        while (self._n + 1) * h <= self._t_goal + 1e-9 * h:
            self._integrate(h)
            self._n += 1
            t = self._n * h
            for name, sch in schedules:
                if sch.due(t, h):
                    out.append(self.sample(name))
        return out

    def _integrate(self, h: float) -> None:
        """One internal step: timeout, limits, wheels, slip, arc, collision, contacts."""
        c = self.config
        d = c.drive
        if self._ride is not None:
            self.v = self.omega = self.v_body = self.omega_body = 0.0
            arrival, floor, dx, dy = self._ride
            if self.time + h >= arrival - 1e-9:
                self._ride = None
                self.x += dx
                self.y += dy
                self._set_floor(floor)
                self._cmd, self._cmd_time = (0.0, 0.0), -math.inf
            return
        now = self.time
        if now - self._cmd_time < d.cmd_timeout:
            vt, wt = self._cmd
        else:
            vt, wt = 0.0, 0.0
        if self.v != vt or self.omega != wt:
            self.v, self.omega = limit_twist(self.v, self.omega, vt, wt, h, d)
        if self.v == 0.0 and self.omega == 0.0:
            self.v_body = self.omega_body = 0.0
            return
        rate_r, rate_l = wheel_rates(self.v, self.omega, d)
        if d.slip_std > 0.0:
            s = np.clip(d.slip_std * self._rng_drive.standard_normal(2), -0.5, 0.5)
            slip_r, slip_l = float(s[0]), float(s[1])
        else:
            slip_r = slip_l = 0.0
        vb, wb = body_twist(rate_r, rate_l, d, slip_r, slip_l)
        x0, y0, th0 = self.x, self.y, self.theta
        x1, y1, th1 = arc_step(x0, y0, th0, vb, wb, h)
        cand = self._collider.candidates(x0, y0, x1, y1)
        blocked = False
        if cand:
            tau, k = time_of_impact_list(x0, y0, x1 - x0, y1 - y0, c.robot_radius, cand)
            if k >= 0:
                blocked = True
                x1, y1 = x0 + tau * (x1 - x0), y0 + tau * (y1 - y0)
                # Rotation never collides for a disc; the translation stops at the contact.
        self.x, self.y, self.theta = x1, y1, th1
        if blocked:
            # The wheels stall with the body: encoder increments follow the executed motion.
            ds = math.hypot(x1 - x0, y1 - y0) * (1.0 if vb >= 0 else -1.0)
            dth = th1 - th0
            half = 0.5 * dth * d.true_track_width
            self.wheel_right += (ds + half) / d.right_radius
            self.wheel_left += (ds - half) / d.left_radius
            self.v = 0.0
            self.v_body, self.omega_body = ds / h, wb
        else:
            self.wheel_right += rate_r * h
            self.wheel_left += rate_l * h
            self.v_body, self.omega_body = vb, wb
        if blocked or cand is not None:
            self._bumper_latch |= self._touching()

    def _touching(self) -> np.ndarray:
        """Bumper sectors touching a segment now, shape (num_sectors,) bool."""
        bc = self.config.bumper
        touching = np.zeros(bc.num_sectors, dtype=bool)
        col = self._collider
        if not col.may_touch(self.x, self.y, bc.contact_tolerance):
            return touching
        if not math.hypot(self.x - col.cx, self.y - col.cy) <= col.margin:
            col.rebuild(self.x, self.y)
        for b in contact_bearings_list(self.x, self.y, self.theta, self.config.robot_radius,
                                       col.near_list, bc.contact_tolerance):
            touching[bearing_to_sector(float(b), bc.num_sectors)] = True
        return touching

    # ------------------------------------------------------------------ sensors
    def sample(self, name: str) -> Sample:
        """Sample one output by name (see :data:`SENSOR_NAMES`).

        Raises:
            InvalidInput: For an unknown name (the message lists the valid ones).
        """
        fn = {"encoders": self.sample_encoders, "gyro": self.sample_gyro,
              "laser": self.sample_laser, "sonar": self.sample_sonar,
              "bumper": self.sample_bumper, "landmarks": self.sample_landmarks,
              "ground_truth": self.sample_ground_truth}.get(name)
        if fn is None:
            raise InvalidInput(f"unknown sensor {name!r}; valid: {list(SENSOR_NAMES)}")
        return fn()

    def sample_ground_truth(self) -> GroundTruth:
        """True pose, twist, floor and region at the current time."""
        region = self.world.region_at(self.floor, self.x, self.y)
        return GroundTruth(self.time, self.pose, self.v_body, self.omega_body, self.floor,
                           region.name if region else "", self._ride is not None)

    def sample_encoders(self) -> EncoderSample:
        """Quantised wheel angles and rates (Lecture 2.2, Odometrie)."""
        tl, tr, al, ar, rl, rr = self.encoders.measure(self.time, self.wheel_left,
                                                       self.wheel_right)
        return EncoderSample(self.time, tl, tr, al, ar, rl, rr)

    def sample_gyro(self) -> GyroSample:
        """Measured yaw rate (Lecture 2.2, Gyroskope)."""
        return GyroSample(self.time, self.gyro.measure(self.time, self.omega_body))

    def sample_laser(self) -> LaserScanSample:
        """A laser scan of the current floor; glass is invisible (Lecture 2.2, Laser-Scanner)."""
        c = self.config.laser
        r = self.laser.measure(self.x, self.y, self.theta, self._geo.opaque)
        return LaserScanSample(self.time, c.angle_min, c.angle_increment, c.range_min,
                               c.range_max, r)

    def sample_sonar(self) -> SonarSample:
        """A reading of the whole sonar ring; glass echoes (Lecture 2.2, Ultraschall)."""
        c = self.config.sonar
        r = self.sonar.measure(self.x, self.y, self.theta, self._geo.segments)
        return SonarSample(self.time, self.sonar.bearings.copy(), c.ring_radius, c.cone_angle,
                           c.range_min, c.range_max, r)

    def sample_bumper(self) -> BumperSample:
        """Bumper sectors hit since the previous sample and touching now (Lecture 2.2)."""
        bc = self.config.bumper
        touching = self._touching()
        contacts = self._bumper_latch | touching
        self._bumper_latch = np.zeros(bc.num_sectors, dtype=bool)
        return BumperSample(self.time, contacts, touching)

    def sample_landmarks(self) -> LandmarkSample:
        """Range/bearing fixes to visible landmarks of the current floor (Lecture 2.1)."""
        ids, pos = self._landmarks[self.floor]
        i, r, b = self.landmark_model.measure(self.x, self.y, self.theta, ids, pos,
                                              self._geo.opaque)
        return LandmarkSample(self.time, self.floor, i, r, b)
