"""Robot work cell with fence, safety sensors and a walking person (Lecture 3.1, Sicherheit).

The lecture's sketch of a robot cell: a fence (Absperrgitter) with an
opening around the robot's full motion area (Bewegungsbereich: everything
the arm can reach), the smaller working area (Arbeitsbereich: where the arm
moves in normal operation), a NOT-AUS switch, and active sensors that detect
intrusion - light curtains (Lichtvorhaenge) across the openings and pressure
sensitive mats (druckempfindliche Matten) on the floor.

Geometry lives in the floor plane (x, y) [m] of the robot base frame. The
person is a disc: a light curtain is interrupted while the body disc
(``body_radius``) touches its segment; a mat is pressed while the foot disc
(``foot_radius``) overlaps its polygon (minus holes). For the reactions (3)
and (4) the working-area mat can be split into angular sectors about the
robot base, each its own sensor (``build_cell(..., sectors=n)``), so that the
safety controller knows *where* in the working area the person is; the
robot's foot (within ``sector_radius`` of the base axis) is one more mat
that does not localise. Sensors are sampled
every ``sensor_period`` (sample and hold, stamps are the sample instants);
:class:`SensorFault` injects silent or stuck sensors. Time is float seconds
of simulated time; nothing reads the wall clock.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Iterable, Optional, Sequence

import numpy as np

from rki_manipulator.core.errors import InvalidInput
from rki_manipulator.core.kinematics import forward_kinematics_batch, frame_transforms
from rki_manipulator.core.model import RobotModel
from rki_manipulator.core.safety import SensorKind, SensorReading, SensorSpec, Zone
from rki_manipulator.core.safety_zones import Sector

__all__ = [
    'Polygon',
    'convex_hull',
    'clip_convex',
    'LightCurtain',
    'PressureMat',
    'SensorFault',
    'Waypoint',
    'PersonModel',
    'RobotCell',
    'reach_radius',
    'working_area',
    'build_cell',
]

Point = tuple[float, float]


def _point(p: Sequence[float], what: str) -> Point:
    a = np.asarray(p, dtype=float).reshape(-1)
    if a.shape != (2,) or not np.all(np.isfinite(a)):
        raise InvalidInput(f'{what}: expected a finite floor point (x, y) [m], got {p!r}')
    return float(a[0]), float(a[1])


def _segment_distance(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> float:
    """Distance of point p to segment ab [m]."""
    d = b - a
    den = float(d @ d)
    u = 0.0 if den == 0.0 else min(max(float((p - a) @ d) / den, 0.0), 1.0)
    return float(np.linalg.norm(p - (a + u * d)))


@dataclass(frozen=True)
class Polygon:
    """Simple polygon in the floor plane.

    Attributes:
        vertices: Corner points (x, y) [m], at least 3, either orientation.
    """

    vertices: tuple[Point, ...]

    def __post_init__(self) -> None:
        pts = tuple(_point(v, 'Polygon vertex') for v in self.vertices)
        if len(pts) < 3:
            raise InvalidInput(f'Polygon: needs at least 3 vertices, got {len(pts)}')
        object.__setattr__(self, 'vertices', pts)
        if abs(self.area) < 1e-12:
            raise InvalidInput('Polygon: vertices are collinear (zero area)')

    @property
    def array(self) -> np.ndarray:
        """Vertices, shape (k, 2) [m]."""
        return np.array(self.vertices)

    @property
    def area(self) -> float:
        """Enclosed area (shoelace formula) [m^2]."""
        v = np.array(self.vertices)
        x, y = v[:, 0], v[:, 1]
        return 0.5 * abs(float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1))))

    def contains(self, p: Sequence[float]) -> bool:
        """Point inside (even-odd ray casting; boundary points may go either way)."""
        x, y = float(p[0]), float(p[1])
        inside = False
        v = self.vertices
        for (x0, y0), (x1, y1) in zip(v, v[1:] + v[:1]):
            if (y0 > y) != (y1 > y) and x < x0 + (y - y0) * (x1 - x0) / (y1 - y0):
                inside = not inside
        return inside

    def boundary_distance(self, p: Sequence[float]) -> float:
        """Distance from p to the polygon's boundary [m]."""
        q = np.asarray(p, dtype=float)
        a = self.array
        d = np.roll(a, -1, axis=0) - a
        u = np.clip(np.einsum('ij,ij->i', q - a, d) / np.einsum('ij,ij->i', d, d), 0.0, 1.0)
        return float(np.min(np.hypot(*(q - a - u[:, None] * d).T)))

    def signed_distance(self, p: Sequence[float]) -> float:
        """Distance to the boundary, negative inside [m]."""
        d = self.boundary_distance(p)
        return -d if self.contains(p) else d

    def overlaps_disc(self, p: Sequence[float], radius: float) -> bool:
        """A disc of the given radius [m] around p touches the polygon's area."""
        return self.contains(p) or self.boundary_distance(p) < radius


def convex_hull(points: np.ndarray) -> Polygon:
    """Convex hull (Andrew's monotone chain) of floor points, shape (k, 2) [m], counter-clockwise.

    Raises:
        InvalidInput: Fewer than three non-collinear points.
    """
    pts = sorted(set(map(tuple, np.round(np.asarray(points, dtype=float).reshape(-1, 2), 9).tolist())))
    if len(pts) < 3:
        raise InvalidInput(f'convex_hull: needs at least 3 distinct points, got {len(pts)}')

    def cross(o: Sequence[float], a: Sequence[float], b: Sequence[float]) -> float:
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    lower: list = []
    for p in pts:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], p) <= 0.0:
            lower.pop()
        lower.append(p)
    upper: list = []
    for p in reversed(pts):
        while len(upper) >= 2 and cross(upper[-2], upper[-1], p) <= 0.0:
            upper.pop()
        upper.append(p)
    return Polygon(tuple(lower[:-1] + upper[:-1]))


def clip_convex(subject: Polygon, clip: Polygon) -> Optional[Polygon]:
    """Intersection of two convex polygons (Sutherland-Hodgman); None if it has no area.

    Args:
        subject: Convex polygon [m].
        clip: Convex polygon [m].

    Returns:
        The intersection (counter-clockwise), or None.
    """
    c = clip.array
    if _signed_area(c) < 0.0:
        c = c[::-1]
    out = [tuple(v) for v in subject.array]
    for a, b in zip(c, np.roll(c, -1, axis=0)):
        if not out:
            break
        inp, out = out, []
        edge = b - a

        def side(p) -> float:
            return float(edge[0] * (p[1] - a[1]) - edge[1] * (p[0] - a[0]))
        for i, cur in enumerate(inp):
            prev = inp[i - 1]
            sc, sp = side(cur), side(prev)
            if sc >= 0.0:
                if sp < 0.0:
                    out.append(_cross_point(prev, cur, sp, sc))
                out.append(cur)
            elif sp >= 0.0:
                out.append(_cross_point(prev, cur, sp, sc))
    pts = []
    for v in out:
        if not pts or math.hypot(v[0] - pts[-1][0], v[1] - pts[-1][1]) > 1e-9:
            pts.append((float(v[0]), float(v[1])))
    if len(pts) > 1 and math.hypot(pts[0][0] - pts[-1][0], pts[0][1] - pts[-1][1]) <= 1e-9:
        pts.pop()
    if len(pts) < 3 or abs(_signed_area(np.array(pts))) < 1e-9:
        return None
    return Polygon(tuple(pts))


def _signed_area(v: np.ndarray) -> float:
    return 0.5 * float(np.dot(v[:, 0], np.roll(v[:, 1], -1)) - np.dot(v[:, 1], np.roll(v[:, 0], -1)))


def _cross_point(p, q, sp: float, sq: float) -> tuple[float, float]:
    u = sp / (sp - sq)
    return (p[0] + u * (q[0] - p[0]), p[1] + u * (q[1] - p[1]))


@dataclass(frozen=True)
class LightCurtain:
    """Light curtain across an opening: interrupted while a body touches the segment p0-p1.

    Attributes:
        name: Sensor name.
        p0: One end (x, y) [m].
        p1: Other end (x, y) [m].
        zone: Zone behind the opening (CELL for the fence opening).
    """

    name: str
    p0: Point
    p1: Point
    zone: Zone = Zone.CELL

    def interrupted(self, p: Sequence[float], body_radius: float) -> bool:
        """Whether a body disc at p [m] with body_radius [m] interrupts a beam."""
        return _segment_distance(np.asarray(p, dtype=float), np.asarray(self.p0), np.asarray(self.p1)) < body_radius

    @property
    def spec(self) -> SensorSpec:
        """Sensor description for :class:`~rki_manipulator.core.safety.SafetyMonitor`."""
        return SensorSpec(self.name, SensorKind.LIGHT_CURTAIN, self.zone)


@dataclass(frozen=True)
class PressureMat:
    """Pressure sensitive mat: pressed while a foot disc overlaps the polygon minus its holes.

    Attributes:
        name: Sensor name.
        zone: Zone the mat lies in.
        polygon: Outline [m].
        holes: Cut-outs (e.g. the working area in the cell mat) [m].
        sector: Sector label for the safety controller ('' for a mat that does not localise).
        span: Azimuth span (lo, hi) of the sector about the robot base [rad], or None.
    """

    name: str
    zone: Zone
    polygon: Polygon
    holes: tuple[Polygon, ...] = ()
    sector: str = ''
    span: Optional[tuple[float, float]] = None

    def pressed(self, p: Sequence[float], foot_radius: float) -> bool:
        """Whether a foot disc at p [m] with foot_radius [m] presses the mat."""
        if not self.polygon.overlaps_disc(p, foot_radius):
            return False
        for h in self.holes:                        # the disc lies completely in a hole
            if h.contains(p) and h.boundary_distance(p) >= foot_radius:
                return False
        return True

    @property
    def spec(self) -> SensorSpec:
        """Sensor description for :class:`~rki_manipulator.core.safety.SafetyMonitor`."""
        return SensorSpec(self.name, SensorKind.PRESSURE_MAT, self.zone, self.sector)


@dataclass(frozen=True)
class SensorFault:
    """Injected sensor fault.

    Attributes:
        sensor: Sensor name.
        kind: ``'silent'`` (no more readings), ``'stuck_active'`` or ``'stuck_clear'``.
        t_start: Start of the fault [s].
        t_end: End of the fault [s] (inf: permanent).
    """

    sensor: str
    kind: str
    t_start: float = 0.0
    t_end: float = math.inf

    def __post_init__(self) -> None:
        if self.kind not in ('silent', 'stuck_active', 'stuck_clear'):
            raise InvalidInput(f"SensorFault.kind must be 'silent', 'stuck_active' or 'stuck_clear', got {self.kind!r}")
        if not (self.t_end > self.t_start):
            raise InvalidInput(f'SensorFault: need t_end > t_start, got {self.t_start!r}, {self.t_end!r}')

    def active(self, t: float) -> bool:
        """Fault in effect at t [s]."""
        return self.t_start <= t < self.t_end


@dataclass(frozen=True)
class Waypoint:
    """Target of one leg of a person's walk.

    Attributes:
        x: Target x [m].
        y: Target y [m].
        speed: Walking speed on the leg towards this point [m/s] (> 0).
        pause: Standing time after arriving [s].
    """

    x: float
    y: float
    speed: float = 1.4
    pause: float = 0.0

    def __post_init__(self) -> None:
        _point((self.x, self.y), 'Waypoint')
        if not (math.isfinite(self.speed) and self.speed > 0.0):
            raise InvalidInput(f'Waypoint speed must be finite and > 0 [m/s], got {self.speed!r}')
        if not (math.isfinite(self.pause) and self.pause >= 0.0):
            raise InvalidInput(f'Waypoint pause must be finite and >= 0 [s], got {self.pause!r}')


class PersonModel:
    """A person walking a scripted route: straight legs at constant speed, pauses at waypoints.

    Args:
        start: Initial position (x, y) [m].
        waypoints: The route.
        t_start: Time the walk begins [s] (standing at ``start`` before).
        name: Label for reports.
        body_radius: Radius of the body disc for light curtains [m].
        foot_radius: Radius of the foot disc for mats [m].
    """

    def __init__(self, start: Sequence[float], waypoints: Sequence[Waypoint], t_start: float = 0.0,
                 name: str = 'person', body_radius: float = 0.25, foot_radius: float = 0.1) -> None:
        p = _point(start, 'PersonModel.start')
        for key, v in (('t_start', t_start), ('body_radius', body_radius), ('foot_radius', foot_radius)):
            if not math.isfinite(v) or v < 0.0:
                raise InvalidInput(f'PersonModel.{key} must be finite and >= 0, got {v!r}')
        self.name = name
        self.body_radius = float(body_radius)
        self.foot_radius = float(foot_radius)
        self.waypoints = tuple(waypoints)
        # knots: (time, position); between consecutive knots the motion is linear
        times, pos = [float(t_start)], [np.array(p)]
        t = float(t_start)
        for w in self.waypoints:
            target = np.array([w.x, w.y])
            t += float(np.linalg.norm(target - pos[-1])) / w.speed
            times.append(t)
            pos.append(target)
            if w.pause > 0.0:
                t += w.pause
                times.append(t)
                pos.append(target)
        self._t = np.array(times)
        self._p = np.array(pos)

    @property
    def t_end(self) -> float:
        """Time the route is finished [s]."""
        return float(self._t[-1])

    def position(self, t: float) -> np.ndarray:
        """Floor position at time t, shape (2,) [m]."""
        return np.array([np.interp(t, self._t, self._p[:, 0]), np.interp(t, self._t, self._p[:, 1])])

    def velocity(self, t: float) -> np.ndarray:
        """Floor velocity at time t, shape (2,) [m/s] (zero while standing)."""
        k = int(np.searchsorted(self._t, t, side='right')) - 1
        if k < 0 or k >= len(self._t) - 1:
            return np.zeros(2)
        dt = self._t[k + 1] - self._t[k]
        return (self._p[k + 1] - self._p[k]) / dt if dt > 0.0 else np.zeros(2)


@dataclass(frozen=True)
class RobotCell:
    """The cell: fence with an opening, areas, sensors (Lecture 3.1 sketch).

    Attributes:
        fence: Fence outline (closed polygon, the opening is a gap in it) [m].
        opening: The gap in the fence, (p0, p1) [m].
        working_area: Floor area of normal operation [m].
        motion_radius: Radius of the full motion area about the base [m].
        base: Robot base position (x, y) [m].
        curtains: Light curtains.
        mats: Pressure mats.
        estop: Name of the NOT-AUS switch.
        estop_position: Where the NOT-AUS switch is mounted (x, y) [m].
        sensor_period: Sampling period of all safety sensors [s].
        sector_radius: Inner radius of the sector mats [m] (0: no sectors).
    """

    fence: Polygon
    opening: tuple[Point, Point]
    working_area: Polygon
    motion_radius: float
    base: Point = (0.0, 0.0)
    curtains: tuple[LightCurtain, ...] = ()
    mats: tuple[PressureMat, ...] = ()
    estop: str = 'estop'
    estop_position: Point = (0.0, 0.0)
    sensor_period: float = 0.005
    sector_radius: float = 0.0
    _names: tuple[str, ...] = field(default=(), repr=False)

    def __post_init__(self) -> None:
        if not (math.isfinite(self.sensor_period) and self.sensor_period > 0.0):
            raise InvalidInput(f'RobotCell.sensor_period must be finite and > 0 [s], got {self.sensor_period!r}')
        names = [c.name for c in self.curtains] + [m.name for m in self.mats] + [self.estop]
        dup = sorted({n for n in names if names.count(n) > 1})
        if dup:
            raise InvalidInput(f'RobotCell: sensor names must be unique, repeated: {dup}')
        object.__setattr__(self, '_names', tuple(names))

    @property
    def sensor_names(self) -> tuple[str, ...]:
        """All sensor names (curtains, mats, NOT-AUS)."""
        return self._names

    def sensor_specs(self) -> tuple[SensorSpec, ...]:
        """Sensor descriptions for :class:`~rki_manipulator.core.safety.SafetyConfig`."""
        return tuple(c.spec for c in self.curtains) + tuple(m.spec for m in self.mats) + (
            SensorSpec(self.estop, SensorKind.EMERGENCY_STOP, Zone.OUTER),)

    def sectors(self) -> tuple[Sector, ...]:
        """The localising sectors (mats with a span) for :class:`~rki_manipulator.core.safety_zones.ZoneLayout`."""
        return tuple(Sector(m.sector, m.span[0], m.span[1]) for m in self.mats if m.sector and m.span is not None)

    def zone_of(self, p: Sequence[float]) -> str:
        """Ground-truth area of a floor point: 'working', 'motion', 'cell' or 'outside'.

        'motion' is inside the fence and in the full motion area but not in
        the working area; 'cell' is inside the fence beyond the arm's reach.
        """
        if self.working_area.contains(p):
            return 'working'
        if not self.fence.contains(p):
            return 'outside'
        r = math.hypot(float(p[0]) - self.base[0], float(p[1]) - self.base[1])
        return 'motion' if r <= self.motion_radius else 'cell'

    def raw_states(self, persons: Iterable[PersonModel], t: float, estop_pressed: bool = False) -> dict[str, bool]:
        """Physical sensor states at time t (no sampling, no faults)."""
        pos = [(p, p.position(t)) for p in persons]
        out = {c.name: any(c.interrupted(x, p.body_radius) for p, x in pos) for c in self.curtains}
        out.update({m.name: any(m.pressed(x, p.foot_radius) for p, x in pos) for m in self.mats})
        out[self.estop] = bool(estop_pressed)
        return out

    def read_sensors(self, t: float, persons: Sequence[PersonModel], estop_pressed: bool = False,
                     faults: Sequence[SensorFault] = ()) -> dict[str, SensorReading]:
        """Sensor messages available at time t: the last sample at or before t, with faults.

        Args:
            t: Current time [s].
            persons: People in and around the cell.
            estop_pressed: NOT-AUS pressed at the sample instant.
            faults: Injected faults; a silent sensor's reading keeps the stamp
                of its last sample before the fault started.

        Returns:
            name -> reading (a sensor that never sent anything is missing).
        """
        per = self.sensor_period
        stamp = math.floor(t / per + 1e-9) * per
        states = self.raw_states(persons, stamp, estop_pressed)
        out: dict[str, SensorReading] = {}
        for name in self._names:
            fault = next((f for f in faults if f.sensor == name and f.active(stamp)), None)
            if fault is None:
                out[name] = SensorReading(name, states[name], stamp)
            elif fault.kind == 'stuck_active':
                out[name] = SensorReading(name, True, stamp)
            elif fault.kind == 'stuck_clear':
                out[name] = SensorReading(name, False, stamp)
            else:
                last = math.floor(fault.t_start / per - 1e-9) * per     # last sample before the fault
                if last >= 0.0:
                    out[name] = SensorReading(name, self.raw_states(persons, last, estop_pressed)[name], last)
        return out


def reach_radius(robot: RobotModel, samples: int = 61) -> float:
    """Radius of the full motion area (Bewegungsbereich): max horizontal flange distance [m].

    Joint 1 turns the arm about the vertical, so the reach follows from a
    grid over joints 2 and 3 (others at 0, and joint 5 over its range),
    plus the distances of all intermediate frames.

    Args:
        robot: A serial arm whose first joint is a revolute joint about z_0.
        samples: Grid points per joint [-].

    Returns:
        The radius [m].
    """
    lo, hi = robot.lower, robot.upper
    n = robot.dof
    g2 = np.linspace(lo[1], hi[1], samples) if n > 1 else np.zeros(1)
    g3 = np.linspace(lo[2], hi[2], samples) if n > 2 else np.zeros(1)
    g5 = np.linspace(lo[4], hi[4], 9) if n > 4 else np.zeros(1)
    a, b, c = np.meshgrid(g2, g3, g5, indexing='ij')
    qs = np.zeros((a.size, n))
    if n > 1:
        qs[:, 1] = a.ravel()
    if n > 2:
        qs[:, 2] = b.ravel()
    if n > 4:
        qs[:, 4] = c.ravel()
    p = forward_kinematics_batch(robot, qs)[:, :3, 3]
    return float(np.max(np.hypot(p[:, 0], p[:, 1])))


def working_area(robot: RobotModel, qs: np.ndarray, margin: float = 0.5, stride: int = 10) -> Polygon:
    """Working area (Arbeitsbereich): hull of the arm's floor projection in normal operation, plus margin.

    The floor projections of all DH frame origins along the configurations
    ``qs`` are collected (links are segments between them, so their hull
    covers the links) and every point is widened by a circle of radius
    ``margin`` (link thickness plus allowance) before taking the convex hull.

    Args:
        robot: Robot model.
        qs: Configurations of normal operation, shape (m, n) [rad].
        margin: Widening [m].
        stride: Use every stride-th configuration [-].

    Returns:
        The working area polygon [m].
    """
    qs = np.asarray(qs, dtype=float)
    pts = []
    for q in qs[::max(int(stride), 1)]:
        pts.append(frame_transforms(robot, q)[:, :2, 3])
    pts.append(frame_transforms(robot, qs[-1])[:, :2, 3])
    p = np.concatenate(pts)
    ang = np.linspace(0.0, 2.0 * math.pi, 24, endpoint=False)
    ring = margin * np.stack([np.cos(ang), np.sin(ang)], axis=1)
    return convex_hull((p[:, None, :] + ring[None, :, :]).reshape(-1, 2))


def build_cell(robot: RobotModel, work_qs: np.ndarray, clearance: float = 0.5, opening: tuple[float, float] = (0.9, 2.1),
               outer_depth: float = 1.2, work_margin: float = 0.3, guard_margin: float = 0.8,
               sensor_period: float = 0.005, sectors: int = 0, sector_radius: float = 1.6,
               sector_start: Optional[float] = None) -> RobotCell:
    """The lecture's cell around a robot: square fence beyond the full motion area, opening in the -y wall.

    Layout (floor plane, base at the origin)::

        fence    square of half size  R + clearance,  R = reach_radius(robot)
        opening  gap x in ``opening`` in the wall y = -(R + clearance), light curtain across it
        working  working_area(robot, work_qs, work_margin)
        mats     'mat_outer' (zone OUTER) in front of the opening, outer_depth deep;
                 'mat_work' (zone WORKING): the working area widened by guard_margin,
                 i.e. the working area and the robot's immediate vicinity (level 3);
                 'mat_cell' (zone CELL): the inside of the fence minus mat_work
        NOT-AUS  'estop' on the outside of the fence, 0.4 m right of the opening

With ``sectors = n >= 3`` the working-area mat is split for the reactions
(3) and (4) of Lecture 3.1: 'mat_work_core' (zone WORKING, no sector) covers
mat_work within ``sector_radius`` of the base axis (the robot's foot: a
person there is near every pose of the arm), and 'mat_work_<deg>' (zone
WORKING, sector = its name) covers the rest of mat_work between the azimuths
``sector_start + k 2 pi / n`` and ``sector_start + (k + 1) 2 pi / n`` (<deg> =
the centre azimuth, 0-359). Sectors whose part of mat_work lies entirely
within the core are left out.

    ``guard_margin`` places the level-3 detection ahead of the working area:
    it should be at least the protective distance K (t_detect + t_stop)
    (ISO 13855 form, K = 1.6 m/s walking speed), so that the arm stands
    still before a person reaches the working area.

    Args:
        robot: Robot model.
        work_qs: Configurations of normal operation (the job), shape (m, n) [rad].
        clearance: Fence distance beyond the reach [m].
        opening: x range of the opening [m].
        outer_depth: Depth of the outer mat [m].
        work_margin: Margin of the working area around the arm's frames [m].
        guard_margin: Extension of the working-area mat beyond the working area [m].
        sensor_period: Sampling period of the sensors [s].
        sectors: Number of angular sectors of the working-area mat (0: one mat 'mat_work').
        sector_radius: Radius of the core mat about the base axis [m].
        sector_start: Azimuth of the first sector's clockwise edge [rad]; default -pi / n, so that
            the first sector is centred on azimuth 0.

    Returns:
        The cell.

    Raises:
        InvalidInput: The opening does not fit into the wall, a margin is negative, or
            sectors is neither 0 nor >= 3, or sector_radius is not positive.
    """
    if not (work_margin >= 0.0 and guard_margin >= 0.0 and clearance >= 0.0 and outer_depth > 0.0):
        raise InvalidInput('build_cell: clearance, work_margin, guard_margin must be >= 0 and outer_depth > 0 [m]')
    if not (isinstance(sectors, (int, np.integer)) and (sectors == 0 or sectors >= 3)):
        raise InvalidInput(f'build_cell: sectors must be 0 (one working-area mat) or >= 3, got {sectors!r}')
    if sector_start is None:
        sector_start = -math.pi / sectors if sectors else 0.0
    if sectors and not (math.isfinite(sector_radius) and sector_radius > 0.0 and math.isfinite(sector_start)):
        raise InvalidInput(f'build_cell: sector_radius must be finite and > 0 [m], got {sector_radius!r}')
    r = reach_radius(robot)
    half = r + clearance
    x0, x1 = float(opening[0]), float(opening[1])
    if not (-half < x0 < x1 < half):
        raise InvalidInput(f'build_cell: opening {opening} must lie within the wall x in ({-half:.3f}, {half:.3f}) m')
    fence = Polygon(((-half, -half), (half, -half), (half, half), (-half, half)))
    work = working_area(robot, work_qs, work_margin)
    guard = working_area(robot, work_qs, work_margin + guard_margin)
    y = -half
    curtain = LightCurtain('curtain_opening', (x0, y), (x1, y), Zone.CELL)
    mats = (
        PressureMat('mat_outer', Zone.OUTER,
                    Polygon(((x0 - 0.2, y - outer_depth), (x1 + 0.2, y - outer_depth), (x1 + 0.2, y), (x0 - 0.2, y)))),
        PressureMat('mat_cell', Zone.CELL, fence, (guard,)),
    )
    if not sectors:
        mats += (PressureMat('mat_work', Zone.WORKING, guard),)
        return RobotCell(fence, ((x0, y), (x1, y)), work, r, (0.0, 0.0), (curtain,), mats, 'estop',
                         (x1 + 0.4, y - 0.1), sensor_period)
    mats += _sector_mats(guard, int(sectors), float(sector_radius), float(sector_start), 4.0 * half)
    return RobotCell(fence, ((x0, y), (x1, y)), work, r, (0.0, 0.0), (curtain,), mats, 'estop',
                     (x1 + 0.4, y - 0.1), sensor_period, float(sector_radius))


def _sector_mats(guard: Polygon, n: int, radius: float, start: float, far: float) -> tuple[PressureMat, ...]:
    """The core mat and the sector mats that partition the working-area mat ``guard``."""
    k = 64
    ang = np.linspace(0.0, 2.0 * math.pi, k, endpoint=False)
    rc = radius / math.cos(math.pi / k)                 # circumscribed: the core covers the whole disc
    disc = Polygon(tuple((rc * math.cos(a), rc * math.sin(a)) for a in ang))
    core = clip_convex(guard, disc)
    if core is None:
        raise InvalidInput('build_cell: the working-area mat does not contain the robot base')
    out = [PressureMat('mat_work_core', Zone.WORKING, core)]
    width = 2.0 * math.pi / n
    for i in range(n):
        lo = start + i * width
        hi = lo + width
        arc = np.linspace(lo, hi, 5)
        wedge = Polygon(((0.0, 0.0),) + tuple((far * math.cos(a), far * math.sin(a)) for a in arc))
        part = clip_convex(guard, wedge)
        if part is None or float(np.max(np.hypot(*part.array.T))) <= rc + 1e-9:
            continue
        centre = int(round(math.degrees(0.5 * (lo + hi)))) % 360
        name = f'mat_work_{centre:03d}'
        out.append(PressureMat(name, Zone.WORKING, part, (disc,), name, (lo, hi)))
    return tuple(out)
