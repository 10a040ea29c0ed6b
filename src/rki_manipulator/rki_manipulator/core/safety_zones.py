"""Sectors of the working area and the reactions (3) and (4) of Lecture 3.1 for a job with several stations.

Lecture 3.1 (Sicherheit von Industrierobotern) grades the reactions to an
intrusion: (1) Warnsignal, (2) Reduktion der Robotergeschwindigkeit auf eine
sichere Stufe, (3) aktive Verhinderung einer Kollision durch den Roboter,
(4) Durchfuehrung von Arbeiten in entfernten Bereichen, (5) Abschaltung des
Roboters. :class:`~rki_manipulator.core.safety.SafetyMonitor` realises (1),
(2), (5) and the protective stop from the sensors alone. (3) and (4) need
to know *where* the person is and *where* the robot works:

* **Localisation by sectors.** The working-area mat is split into angular
  sectors about the robot base (``SensorSpec.sector``), each its own
  sensor, beyond ``sector_radius`` of the base axis; nearer the base one mat
  without a sector covers the robot's foot (a person there is near every
  pose: position unknown). A person pressing only sector mats stands at a
  radius >= ``sector_radius`` within the angular span of those sectors.
* **Stations.** The job (a cyclic joint trajectory, e.g. the lecture test
  path) can be done at several stations, each the same job turned about
  joint 1 by the station's ``offset`` (a second fixture on the far side of
  the robot). Transfers between stations and the avoidance retreat are
  *pure joint-1 rotations* with the other joints held: every point of the
  arm keeps its distance from the base axis, so the arm stays in its full
  motion area and its floor distance to a point depends only on the
  angular gap.

Clearance rule (floor plane, azimuth about z_0). The arm at joint-1 angle q1
occupies the azimuths [q1 - w, q1 + w] (w = ``arm_half_width``; 0 for an
arm whose wrist stays in the plane of joints 2, 3). For a circular angular
gap g between the arm's span and a sector, the floor distance between any
point of the arm (a segment from the base outwards) and any point of the
sector at radius >= r_s = ``sector_radius`` is at least::

    d(g) = r_s sin(min(g, pi/2))     so   d >= c   <=>   g >= g_min = asin(c / r_s)

with c = ``clearance`` (the protective distance plus link thickness and
the foot radius the mats add). A station is *clear* when the joint-1 span
of its whole job keeps g >= g_min to every occupied sector. A rotation is
*acceptable* when at every step and for every occupied sector either
g >= g_min or the rotation *recedes* from the sector: all pairs (arm point,
sector point) lie within half a turn on the side the arm turns away from,
so every such distance grows - the arm never moves towards a point where
the person may be.

:class:`SafeJob` executes the job under the monitor's state:

* level < 3 at the home station: the monitor's override (reactions 0-2).
* level 3, person located, the current station clear: work on at
  ``reduced_override`` - reaction (4) WORK_DISTANT (the person works in a
  distant area of the cell).
* level 3 near the current station: controlled stop on the path (override
  0, the stop ramp), then from standstill (a) *work in a distant area*:
  rotate to a clear station on an acceptable rotation and resume the job
  there at the path parameter where it stopped - WORK_DISTANT; else (b)
  *active avoidance*: if the arm is within g_min of an occupied sector,
  turn away by at most ``avoid_angle`` (within ``offset_range``) on an
  acceptable rotation, then hold - AVOID; else (c) hold - PROTECTIVE_STOP.
* person position unknown (a WORKING sensor without a sector, a silent
  sensor, an unlocated person; all held for resume_delay) or a sector
  without geometry: no distant work, no avoidance - stop and hold.
* a transfer or retreat whose remaining rotation is no longer acceptable
  stops along the rotation (the stop ramp) and decides again.
* the person has left the working area (level < 3, after the monitor's
  resume delay): stop at the distant station, rotate back to the home
  station and resume there.
* NOT-AUS: the fastest controlled stop of whatever moves, hold until acknowledged.

Transfers and retreats run at the tool speed ``transfer_speed`` (bounded
by the arm's largest floor radius at the pose) with a smooth rest-to-rest
timing law, and obey the override ramp like the job, so every stop is the
same controlled stop along the (rotation) path.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass
from typing import Optional, Sequence

import numpy as np

from rki_manipulator.core.errors import InvalidInput
from rki_manipulator.core.kinematics import frame_transforms
from rki_manipulator.core.model import RobotModel
from rki_manipulator.core.safety import OverrideLimits, Reaction, SafetyState, TimeScaledTrajectory
from rki_manipulator.core.trajectory import JointReference, JointTrajectory, smooth_timing

__all__ = [
    'Sector',
    'Station',
    'ZoneLayout',
    'JobMode',
    'JobStatus',
    'SafeJob',
    'span_gap',
    'recedes',
    'arm_half_width',
    'supervise',
]

TWO_PI = 2.0 * math.pi
_STEP = math.radians(1.0)     # sampling of rotations for the acceptance test [rad]


def _finite(v) -> bool:
    return isinstance(v, (int, float)) and math.isfinite(v)


def span_gap(a: tuple[float, float], b: tuple[float, float]) -> float:
    """Circular gap between two azimuth spans (lo, hi), lo <= hi, widths < 2 pi [rad]; 0 if they overlap."""
    wa, wb = a[1] - a[0], b[1] - b[0]
    d1 = (b[0] - a[1]) % TWO_PI          # counter-clockwise from a's end to b's start
    d2 = (a[0] - b[1]) % TWO_PI          # counter-clockwise from b's end to a's start
    if d1 + d2 + wa + wb > TWO_PI + 1e-9:
        return 0.0
    return min(d1, d2)


def recedes(arm: tuple[float, float], sector: tuple[float, float], direction: int) -> bool:
    """Turning the arm span in ``direction`` (+1 counter-clockwise, -1 clockwise) increases the distance of
    every arm point to every sector point: the sector lies within half a turn behind the arm."""
    wa, wb = arm[1] - arm[0], sector[1] - sector[0]
    d1 = (sector[0] - arm[1]) % TWO_PI
    d2 = (arm[0] - sector[1]) % TWO_PI
    if d1 + d2 + wa + wb > TWO_PI + 1e-9:
        return False                     # overlapping: some sector point lies ahead
    behind = d2 if direction > 0 else d1
    return behind + wa + wb < math.pi


def arm_half_width(robot: RobotModel, qs: np.ndarray, min_radius: float = 0.05) -> float:
    """Largest azimuth of the arm's frame origins relative to joint 1 over the configurations qs [rad].

    Frames closer than ``min_radius`` [m] to the base axis are skipped (their azimuth is meaningless).
    """
    qs = np.asarray(qs, dtype=float).reshape(-1, robot.dof)
    w = 0.0
    for q in qs:
        p = frame_transforms(robot, q)[:, :2, 3]
        r = np.hypot(p[:, 0], p[:, 1])
        keep = r > min_radius
        if np.any(keep):
            d = np.arctan2(p[keep, 1], p[keep, 0]) - q[0]
            w = max(w, float(np.max(np.abs((d + math.pi) % TWO_PI - math.pi))))
    return w


@dataclass(frozen=True)
class Sector:
    """Angular sector of the working-area floor about the robot base (one sensor's area).

    Attributes:
        name: Sector label (as ``SensorSpec.sector``).
        lo: Azimuth of the clockwise edge [rad].
        hi: Azimuth of the counter-clockwise edge [rad], lo < hi <= lo + pi.
    """

    name: str
    lo: float
    hi: float

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name:
            raise InvalidInput(f'Sector.name must be a non-empty string, got {self.name!r}')
        if not (_finite(self.lo) and _finite(self.hi) and self.lo < self.hi <= self.lo + math.pi + 1e-12):
            raise InvalidInput(f'Sector {self.name!r}: need finite lo < hi <= lo + pi [rad], got {self.lo!r}, '
                               f'{self.hi!r}')

    @property
    def span(self) -> tuple[float, float]:
        return (float(self.lo), float(self.hi))


@dataclass(frozen=True)
class Station:
    """A work station: the job turned about joint 1.

    Attributes:
        name: Station name.
        offset: Joint-1 offset of the job at this station [rad].
    """

    name: str
    offset: float

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name:
            raise InvalidInput(f'Station.name must be a non-empty string, got {self.name!r}')
        if not _finite(self.offset):
            raise InvalidInput(f'Station {self.name!r}: offset must be finite [rad], got {self.offset!r}')


@dataclass(frozen=True)
class ZoneLayout:
    """Sectors, stations and clearance of a cell (Lecture 3.1 reactions (3), (4)).

    Attributes:
        sectors: The localising sectors (unique names).
        stations: The stations; the first is the home station (unique names).
        sector_radius: Inner radius r_s of the sector mats [m]: a person located by a
            sector stands at least this far from the base axis.
        clearance: Floor distance c the arm keeps from every point a located person may
            occupy while it moves near them [m]: protective distance + link thickness +
            foot radius. Must be < sector_radius.
        offset_range: Joint-1 offsets of the job the arm may take in normal operation
            (stations, transfers, retreats) [rad]; the cell's working area covers them.
        arm_half_width: Azimuth half-width w of the arm about joint 1 [rad].
    """

    sectors: tuple[Sector, ...]
    stations: tuple[Station, ...]
    sector_radius: float
    clearance: float
    offset_range: tuple[float, float]
    arm_half_width: float = 0.0

    def __post_init__(self) -> None:
        object.__setattr__(self, 'sectors', tuple(self.sectors))
        object.__setattr__(self, 'stations', tuple(self.stations))
        for what, items, cls in (('sectors', self.sectors, Sector), ('stations', self.stations, Station)):
            if not items:
                raise InvalidInput(f'ZoneLayout.{what}: needs at least one entry')
            if not all(isinstance(x, cls) for x in items):
                raise InvalidInput(f'ZoneLayout.{what}: expected {cls.__name__} entries')
            names = [x.name for x in items]
            dup = sorted({n for n in names if names.count(n) > 1})
            if dup:
                raise InvalidInput(f'ZoneLayout.{what}: names must be unique, repeated: {dup}')
        if not (_finite(self.sector_radius) and self.sector_radius > 0.0):
            raise InvalidInput(f'ZoneLayout.sector_radius must be finite and > 0 [m], got {self.sector_radius!r}')
        if not (_finite(self.clearance) and 0.0 < self.clearance < self.sector_radius):
            raise InvalidInput(f'ZoneLayout.clearance must be in (0, sector_radius = {self.sector_radius:g}) [m] '
                               f'(nearer the base a sector cannot be cleared by turning), got {self.clearance!r}')
        lo, hi = (float(x) for x in self.offset_range)
        object.__setattr__(self, 'offset_range', (lo, hi))
        if not (math.isfinite(lo) and math.isfinite(hi) and lo <= hi):
            raise InvalidInput(f'ZoneLayout.offset_range must be finite with lo <= hi [rad], got {self.offset_range!r}')
        for st in self.stations:
            if not (lo - 1e-12 <= st.offset <= hi + 1e-12):
                raise InvalidInput(f'ZoneLayout: station {st.name!r} at offset {math.degrees(st.offset):.1f} deg lies '
                                   f'outside offset_range [{math.degrees(lo):.1f}, {math.degrees(hi):.1f}] deg')
        if not (_finite(self.arm_half_width) and 0.0 <= self.arm_half_width < 0.5 * math.pi):
            raise InvalidInput(f'ZoneLayout.arm_half_width must be in [0, pi/2) [rad], got {self.arm_half_width!r}')

    @property
    def min_gap(self) -> float:
        """g_min = asin(clearance / sector_radius) [rad]."""
        return math.asin(self.clearance / self.sector_radius)

    def sector(self, name: str) -> Optional[Sector]:
        return next((s for s in self.sectors if s.name == name), None)

    def station(self, name: str) -> Station:
        """The station of that name.

        Raises:
            InvalidInput: Unknown name (the message lists the stations).
        """
        st = next((s for s in self.stations if s.name == name), None)
        if st is None:
            raise InvalidInput(f'unknown station {name!r}; stations: {[s.name for s in self.stations]}')
        return st

    def distance_bound(self, gap: float) -> float:
        """Smallest floor distance arm - sector point for an angular gap [m] (d(g) of the module text)."""
        return self.sector_radius * math.sin(min(max(gap, 0.0), 0.5 * math.pi))


class JobMode(str, enum.Enum):
    """What :class:`SafeJob` does."""

    WORK = 'work'
    """Replaying the job at a station (possibly braking it)."""
    HOLD = 'hold'
    """Standing still, deciding every step."""
    TRANSFER = 'transfer'
    """Turning to another station."""
    AVOID = 'avoid'
    """Turning away from the person (reaction 3)."""


@dataclass(frozen=True)
class JobStatus:
    """Decision of :meth:`SafeJob.step`.

    Attributes:
        reaction: Reaction in effect (Lecture 3.1 numbering, :class:`Reaction`).
        mode: Work, hold, transfer or avoid.
        station: Station the arm stands at or works at ('' between stations).
        target: Station of a transfer ('' otherwise).
        override: Override target of the active motion [-] (job: fraction of the
            nominal path speed; transfer/retreat: fraction of ``transfer_speed``).
        reason: Human-readable explanation.
    """

    reaction: Reaction
    mode: JobMode
    station: str
    target: str
    override: float
    reason: str


class SafeJob:
    """A cyclic job at several stations under Lecture 3.1's graded reactions, (3) and (4) included.

    Call :meth:`step` every control period with the monitor's newest state;
    it returns the joint reference. See the module text for the rules.

    Args:
        robot: Robot model (limits, frames).
        job: The job at offset 0 (first and last samples equal: replayed cyclically).
        layout: Sectors, stations, clearance.
        limits: Override ramp limits (job and rotations alike).
        reduced_override: Job override while a person is in the working area far from the
            station (level 3, reaction 4) [-], in (0, 1].
        transfer_speed: Tool speed bound of transfers and retreats [m/s] (default: the
            level-2 tool speed of the lecture job, 0.2 of 1.5 m/s).
        transfer_acceleration: Peak tangential tool acceleration of transfers [m/s^2].
        avoid_angle: Largest retreat rotation [rad] (reaction 3), >= 0.
        distant_work: Allow reaction (4); off: the arm never changes station by itself.
        avoid: Allow reaction (3).
        start_station: Name of the station the job starts at (default: home).
        tau0: Initial path parameter of the job [s].

    Raises:
        InvalidInput: Bad arguments, a station whose job leaves the joint-1 limits, or a
            start station that does not exist.
    """

    def __init__(self, robot: RobotModel, job: JointTrajectory, layout: ZoneLayout,
                 limits: OverrideLimits = OverrideLimits(), reduced_override: float = 0.2,
                 transfer_speed: float = 0.3, transfer_acceleration: float = 0.5,
                 avoid_angle: float = math.radians(25.0), distant_work: bool = True, avoid: bool = True,
                 start_station: Optional[str] = None, tau0: float = 0.0) -> None:
        if not isinstance(layout, ZoneLayout):
            raise InvalidInput(f'SafeJob: layout must be a ZoneLayout, got {type(layout).__name__}')
        for key, v, lo in (('transfer_speed', transfer_speed, 0.0), ('transfer_acceleration', transfer_acceleration, 0.0)):
            if not (_finite(v) and v > lo):
                raise InvalidInput(f'SafeJob: {key} must be finite and > 0, got {v!r}')
        if not (_finite(reduced_override) and 0.0 < reduced_override <= 1.0):
            raise InvalidInput(f'SafeJob: reduced_override must be in (0, 1], got {reduced_override!r}')
        if not (_finite(avoid_angle) and 0.0 <= avoid_angle <= math.pi):
            raise InvalidInput(f'SafeJob: avoid_angle must be in [0, pi] [rad], got {avoid_angle!r}')
        self.robot = robot
        self.layout = layout
        self.limits = limits
        self.reduced_override = float(reduced_override)
        self.transfer_speed = float(transfer_speed)
        self.transfer_acceleration = float(transfer_acceleration)
        self.avoid_angle = float(avoid_angle)
        self.distant_work = bool(distant_work)
        self.avoid = bool(avoid)
        self.work = TimeScaledTrajectory(job, limits, cyclic=True, tau0=tau0)
        self.dt = float(job.dt)
        q1 = np.asarray(job.q, dtype=float)[:, 0]
        self.job_span = (float(q1.min()), float(q1.max()))
        lo, hi = float(robot.lower[0]), float(robot.upper[0])
        olo, ohi = layout.offset_range
        if self.job_span[0] + olo < lo - 1e-9 or self.job_span[1] + ohi > hi + 1e-9:
            raise InvalidInput(f'SafeJob: offset_range [{math.degrees(olo):.1f}, {math.degrees(ohi):.1f}] deg moves the '
                               f'job (joint 1 in [{math.degrees(self.job_span[0]):.1f}, '
                               f'{math.degrees(self.job_span[1]):.1f}] deg) outside the joint-1 limits '
                               f'[{math.degrees(lo):.1f}, {math.degrees(hi):.1f}] deg')
        home = layout.stations[0]
        start = home if start_station is None else layout.station(start_station)
        self.home = home
        self.offset = float(start.offset)
        self.mode = JobMode.WORK
        self.move: Optional[TimeScaledTrajectory] = None
        self._move_to = 0.0
        self._move_station: Optional[Station] = None
        self._move_ok_key: Optional[tuple] = None
        self._move_ok = True
        self._move_why = ''
        self._retreated = False
        self._clear_cache: dict = {}
        self.transfers = 0
        self.retreats = 0
        self.status = JobStatus(Reaction.PROTECTIVE_STOP, JobMode.WORK, start.name, '', 0.0, 'not started')

    # ------------------------------------------------------------------ geometry

    def _job_q1(self) -> float:
        return float(self.work.path_reference(self.work.tau).q[0])

    @property
    def q1(self) -> float:
        """Joint-1 angle of the current reference [rad]."""
        if self.mode in (JobMode.TRANSFER, JobMode.AVOID) and self.move is not None:
            return float(self.move.path_reference(self.move.tau).q[0])
        return self._job_q1() + self.offset

    @property
    def station(self) -> Optional[Station]:
        """The station the arm works at or stands at (None between stations)."""
        if self.mode in (JobMode.TRANSFER, JobMode.AVOID):
            return None
        return next((s for s in self.layout.stations if abs(s.offset - self.offset) < 1e-9), None)

    @property
    def tau(self) -> float:
        """Path parameter of the job [s] (frozen during transfers and retreats)."""
        return self.work.tau

    @property
    def active(self) -> TimeScaledTrajectory:
        """The time-scaled trajectory that currently produces the reference."""
        return self.move if self.mode in (JobMode.TRANSFER, JobMode.AVOID) and self.move is not None else self.work

    def _arm(self, q1: float) -> tuple[float, float]:
        w = self.layout.arm_half_width
        return (q1 - w, q1 + w)

    def _station_clear(self, st: Station, occ: frozenset) -> tuple[bool, float]:
        """The station's whole job keeps g >= g_min to every occupied sector; and the smallest gap."""
        key = (st.name, occ)
        hit = self._clear_cache.get(key)
        if hit is None:
            w = self.layout.arm_half_width
            span = (self.job_span[0] + st.offset - w, self.job_span[1] + st.offset + w)
            gaps = [span_gap(span, self.layout.sector(n).span) for n in occ]
            g = min(gaps) if gaps else math.pi
            hit = self._clear_cache[key] = (g >= self.layout.min_gap - 1e-12, g)
        return hit

    def _rotation_ok(self, q1_from: float, q1_to: float, occ: frozenset) -> tuple[bool, str]:
        """Acceptance of a pure joint-1 rotation (module text): clear or receding at every step."""
        delta = q1_to - q1_from
        if abs(delta) < 1e-12:
            return True, ''
        direction = 1 if delta > 0.0 else -1
        n = max(int(math.ceil(abs(delta) / _STEP)), 1)
        g_min = self.layout.min_gap
        spans = [(name, self.layout.sector(name).span) for name in sorted(occ)]
        for k in range(n + 1):
            arm = self._arm(q1_from + delta * k / n)
            for name, sp in spans:
                if span_gap(arm, sp) < g_min - 1e-12 and not recedes(arm, sp, direction):
                    return False, (f'turning {"counter-clockwise" if direction > 0 else "clockwise"} would bring the arm '
                                   f'closer than {self.layout.clearance:.2f} m to sector {name}')
        return True, ''

    def _min_gap_at(self, q1: float, occ: frozenset) -> float:
        gaps = [span_gap(self._arm(q1), self.layout.sector(n).span) for n in occ]
        return min(gaps) if gaps else math.pi

    # ------------------------------------------------------------------ motions

    def _pose(self) -> np.ndarray:
        q = self.work.path_reference(self.work.tau).q.copy()
        q[0] += self.offset
        return q

    def _plan_rotation(self, offset_to: float) -> TimeScaledTrajectory:
        """Rest-to-rest joint-1 rotation from the current pose to the job at ``offset_to`` (tool speed bounded)."""
        q0 = self._pose()
        delta = offset_to - self.offset
        p = frame_transforms(self.robot, q0)[:, :2, 3]
        radius = max(float(np.max(np.hypot(p[:, 0], p[:, 1]))), 0.1)
        timing = smooth_timing(abs(delta) * radius, self.transfer_speed, self.transfer_acceleration, self.dt)
        scale = delta / float(timing.s[-1])
        m = timing.s.shape[0]
        q = np.tile(q0, (m, 1))
        qd = np.zeros_like(q)
        qdd = np.zeros_like(q)
        q[:, 0] += scale * timing.s
        qd[:, 0] = scale * timing.sd
        qdd[:, 0] = scale * timing.sdd
        q[-1, 0] = q0[0] + delta
        traj = JointTrajectory(self.dt, np.arange(m) * self.dt, q, qd, qdd)
        traj.validate(self.robot)
        return TimeScaledTrajectory(traj, self.limits, s0=0.0)

    def _start_move(self, mode: JobMode, offset_to: float, station: Optional[Station],
                    checked: Optional[frozenset] = None) -> None:
        """Plan and start a rotation; ``checked``: the occupied sectors the caller just found it clear of."""
        self.move = self._plan_rotation(offset_to)
        self.mode = mode
        self._move_to = float(offset_to)
        self._move_station = station
        if checked is None:
            self._move_ok_key = None
        else:   # what _move_target would check again in this very step
            self._move_ok_key, self._move_ok, self._move_why = (checked,), True, ''
        if mode is JobMode.TRANSFER:
            self.transfers += 1
            self._retreated = False
        else:
            self.retreats += 1

    def _shift(self, ref: JointReference) -> JointReference:
        q = ref.q.copy()
        q[0] += self.offset
        return JointReference(q, ref.qd, ref.qdd)

    # ------------------------------------------------------------------ decisions

    def _situation(self, state: SafetyState) -> tuple[bool, bool, frozenset, str]:
        """(threat, located, occupied, note): level 3 in effect, position known, occupied sectors."""
        threat = state.level >= 3 and not state.estop_latched
        occ = frozenset(state.occupied)
        unknown = sorted(n for n in occ if self.layout.sector(n) is None)
        located = bool(state.located) and not unknown
        note = ''
        if threat and not located:
            note = (f'sectors {unknown} have no geometry' if unknown else
                    'person position unknown (detection without a sector, silent sensor or unlocated person)')
        elif threat and not occ:
            located = False
            note = 'level 3 without an occupied sector'
        return threat, located, occ, note

    def _decide_hold(self, state: SafetyState, threat: bool, located: bool, occ: frozenset, note: str) -> JobStatus:
        """From standstill: resume, transfer (4), retreat (3) or hold."""
        st = self.station
        here = st.name if st is not None else ''
        lay = self.layout
        if state.estop_latched:
            return JobStatus(Reaction.SHUTDOWN, JobMode.HOLD, here, '', 0.0, state.reason)
        if not threat:
            if st is not None and st is self.home:
                self.mode = JobMode.WORK
                self._retreated = False
                return JobStatus(state.reaction, JobMode.WORK, here, '', state.speed_override, state.reason)
            self._start_move(JobMode.TRANSFER, self.home.offset, self.home)
            return JobStatus(state.reaction, JobMode.TRANSFER, '', self.home.name, 1.0,
                             f'{state.reason}; the person has left the working area: back to station {self.home.name}')
        if not located:
            return JobStatus(Reaction.PROTECTIVE_STOP, JobMode.HOLD, here, '', 0.0,
                             f'{note}: no work in distant areas, no avoidance - hold; {state.reason}')
        where = ', '.join(sorted(occ))
        if st is not None and self._station_clear(st, occ)[0]:
            self.mode = JobMode.WORK
            self._retreated = False
            return JobStatus(Reaction.WORK_DISTANT, JobMode.WORK, here, '', self.reduced_override,
                             f'person in sectors {where}, far from station {here}: work there at reduced speed')
        q1 = self.q1
        refusals = []
        if self.distant_work:
            others = [s for s in lay.stations if s is not st]
            others.sort(key=lambda s: (s is not self.home, abs(s.offset - self.offset)))
            for cand in others:
                ok, g = self._station_clear(cand, occ)
                if not ok:
                    refusals.append(f'station {cand.name} within {lay.distance_bound(g):.2f} m of sectors {where}')
                    continue
                ok, why = self._rotation_ok(q1, q1 + cand.offset - self.offset, occ)
                if not ok:
                    refusals.append(f'to station {cand.name}: {why}')
                    continue
                self._start_move(JobMode.TRANSFER, cand.offset, cand, checked=occ)
                return JobStatus(Reaction.WORK_DISTANT, JobMode.TRANSFER, '', cand.name, 1.0,
                                 f'person in sectors {where} near {here or "the arm"}: turning away to station '
                                 f'{cand.name} to work there')
        g_now = self._min_gap_at(q1, occ)
        if self.avoid and g_now < lay.min_gap - 1e-12:
            best = None
            olo, ohi = lay.offset_range
            for direction in (1, -1):
                room = (ohi - self.offset) if direction > 0 else (self.offset - olo)
                angle = min(self.avoid_angle, max(room, 0.0))
                if angle < math.radians(1.0):
                    refusals.append(f'no room to turn {"counter-clockwise" if direction > 0 else "clockwise"}')
                    continue
                ok, why = self._rotation_ok(q1, q1 + direction * angle, occ)
                if not ok:
                    refusals.append(why)
                    continue
                g_end = self._min_gap_at(q1 + direction * angle, occ)
                if g_end > g_now + 1e-9 and (best is None or g_end > best[1]):
                    best = (direction * angle, g_end)
            if best is not None:
                self._start_move(JobMode.AVOID, self.offset + best[0], None, checked=occ)
                return JobStatus(Reaction.AVOID, JobMode.AVOID, '', '', 1.0,
                                 f'person in sectors {where} within {lay.distance_bound(g_now):.2f} m of the arm: '
                                 f'turning {math.degrees(best[0]):+.0f} deg away (to >= {lay.distance_bound(best[1]):.2f} m)'
                                 f', then hold')
        if self._retreated:
            return JobStatus(Reaction.AVOID, JobMode.HOLD, here, '', 0.0,
                             f'person in sectors {where}: retreated, holding'
                             + (f' ({"; ".join(refusals)})' if refusals else ''))
        return JobStatus(Reaction.PROTECTIVE_STOP, JobMode.HOLD, here, '', 0.0,
                         f'person in sectors {where} near {here or "the arm"}: hold'
                         + (f' ({"; ".join(refusals)})' if refusals else ''))

    def _work_target(self, state: SafetyState, threat: bool, located: bool, occ: frozenset,
                     note: str) -> JobStatus:
        st = self.station
        here = st.name if st is not None else ''
        if state.estop_latched:
            return JobStatus(Reaction.SHUTDOWN, JobMode.WORK, here, '', 0.0, state.reason)
        if not threat:
            if st is self.home:
                return JobStatus(state.reaction, JobMode.WORK, here, '', state.speed_override, state.reason)
            return JobStatus(state.reaction, JobMode.WORK, here, '', 0.0,
                             f'{state.reason}; stopping at station {here} to return to station {self.home.name}')
        if not located:
            return JobStatus(Reaction.PROTECTIVE_STOP, JobMode.WORK, here, '', 0.0,
                             f'{note}: controlled stop on the path; {state.reason}')
        where = ', '.join(sorted(occ))
        ok, g = self._station_clear(st, occ) if st is not None else (False, 0.0)
        if ok:
            return JobStatus(Reaction.WORK_DISTANT, JobMode.WORK, here, '', self.reduced_override,
                             f'person in sectors {where}, >= {self.layout.distance_bound(g):.2f} m from station '
                             f'{here}: work there at reduced speed')
        return JobStatus(Reaction.PROTECTIVE_STOP, JobMode.WORK, here, '', 0.0,
                         f'person in sectors {where} near station {here}: controlled stop on the path')

    def _move_target(self, state: SafetyState, threat: bool, located: bool, occ: frozenset, note: str) -> JobStatus:
        kind = self.mode
        reaction = Reaction.WORK_DISTANT if kind is JobMode.TRANSFER else Reaction.AVOID
        target = self._move_station.name if self._move_station is not None else ''
        if state.estop_latched:
            return JobStatus(Reaction.SHUTDOWN, kind, '', target, 0.0, state.reason)
        if not threat:
            if kind is JobMode.TRANSFER and self._move_station is self.home:
                reaction = state.reaction
            return JobStatus(reaction, kind, '', target, 1.0, f'{kind.value} to '
                             f'{target or f"{math.degrees(self._move_to):.0f} deg"}; {state.reason}')
        if not located:
            return JobStatus(Reaction.PROTECTIVE_STOP, kind, '', target, 0.0,
                             f'{note}: controlled stop of the {kind.value}; {state.reason}')
        key = (occ,)
        if key != self._move_ok_key:
            q1 = self.q1
            ok, why = self._rotation_ok(q1, q1 + self._move_to - self._offset_now(), occ)
            if ok and self._move_station is not None:
                ok = self._station_clear(self._move_station, occ)[0]
                why = '' if ok else f'station {target} is no longer clear of sectors {", ".join(sorted(occ))}'
            self._move_ok_key, self._move_ok, self._move_why = key, ok, why
        if self._move_ok:
            return JobStatus(reaction, kind, '', target, 1.0,
                             f'person in sectors {", ".join(sorted(occ))}: '
                             + (f'transfer to station {target}' if kind is JobMode.TRANSFER else
                                'turning away from them (active avoidance)'))
        return JobStatus(Reaction.PROTECTIVE_STOP, kind, '', target, 0.0,
                         f'{self._move_why}: controlled stop of the {kind.value}')

    def _offset_now(self) -> float:
        """Joint-1 offset of the current reference relative to the job at tau."""
        return self.q1 - self._job_q1()

    # ------------------------------------------------------------------ step

    def reference(self) -> JointReference:
        """Joint reference of the current state without advancing (e.g. for the first control step)."""
        if self.mode in (JobMode.TRANSFER, JobMode.AVOID) and self.move is not None:
            return self.move.reference()
        return self._shift(self.work.reference())

    def step(self, state: SafetyState, dt: float) -> JointReference:
        """Advance one control period under the safety state and return the joint reference.

        Args:
            state: The monitor's newest state.
            dt: Control period [s].

        Returns:
            The joint reference (:attr:`status` tells the decision).

        Raises:
            InvalidInput: state is not a SafetyState or dt not finite and > 0.
        """
        if not isinstance(state, SafetyState):
            raise InvalidInput(f'SafeJob.step: state must be a SafetyState, got {type(state).__name__}')
        if not (_finite(dt) and dt > 0.0):
            raise InvalidInput(f'SafeJob.step: dt must be finite and > 0 [s], got {dt!r}')
        threat, located, occ, note = self._situation(state)
        emergency = bool(state.estop_latched)
        if self.mode is JobMode.HOLD:
            self.status = self._decide_hold(state, threat, located, occ, note)
        if self.mode is JobMode.WORK:
            self.status = self._work_target(state, threat, located, occ, note)
            ref = self._shift(self.work.step(self.status.override, dt, emergency))
            if self.status.override <= 0.0 and self.work.holding:
                self.mode = JobMode.HOLD
            return ref
        if self.mode in (JobMode.TRANSFER, JobMode.AVOID):
            self.status = self._move_target(state, threat, located, occ, note)
            ref = self.move.step(self.status.override, dt, emergency)
            if self.move.finished:
                self.offset = self._move_to
                if self.mode is JobMode.AVOID:
                    self._retreated = True
                    self.mode = JobMode.HOLD
                else:
                    self.mode = JobMode.WORK
                self.move = None
            elif self.status.override <= 0.0 and self.move.holding:
                self.offset = self._offset_now()
                if self.mode is JobMode.AVOID:
                    self._retreated = True
                self.mode = JobMode.HOLD
                self.move = None
            return ref
        return self._shift(self.work.step(0.0, dt, emergency))


def supervise(layout: ZoneLayout, job_span: tuple[float, float], state: SafetyState, q1: Optional[float],
              reduced_override: float = 0.2) -> tuple[Reaction, float, str, str]:
    """Reaction (4) for an arm whose motion this function does not command (e.g. in the safety node).

    At level 3 with the person located in sectors far (g >= g_min) from the whole
    job span of the station the arm stands at, the arm may go on working there at
    ``reduced_override`` (WORK_DISTANT); otherwise the monitor's reaction applies
    (the protective stop). An unknown arm pose (q1 None or not finite) or an arm
    between stations counts as near the person.

    Args:
        layout: Sectors, stations, clearance.
        job_span: Joint-1 range (lo, hi) of the job at offset 0 [rad].
        state: The monitor's state.
        q1: Measured joint-1 angle [rad], or None if unknown.
        reduced_override: Override while working distant [-].

    Returns:
        (reaction, override, reason, station name or '').
    """
    base = (state.reaction, state.speed_override, state.reason, '')
    if state.estop_latched or state.level < 3:
        return base
    if q1 is None or not _finite(q1):
        return (state.reaction, state.speed_override, f'{state.reason}; arm pose unknown: no distant work', '')
    w = layout.arm_half_width
    st = next((s for s in layout.stations
               if job_span[0] + s.offset - w - 1e-6 <= q1 <= job_span[1] + s.offset + w + 1e-6), None)
    if st is None:
        return (state.reaction, state.speed_override,
                f'{state.reason}; arm between stations (joint 1 at {math.degrees(q1):.1f} deg): no distant work', '')
    occ = frozenset(state.occupied)
    unknown = sorted(n for n in occ if layout.sector(n) is None)
    if not state.located or not occ or unknown:
        why = f'sectors {unknown} have no geometry' if unknown else 'person position unknown'
        return (state.reaction, state.speed_override, f'{state.reason}; {why}: no distant work', st.name)
    span = (job_span[0] + st.offset - w, job_span[1] + st.offset + w)
    gap = min(span_gap(span, layout.sector(n).span) for n in occ)
    where = ', '.join(sorted(occ))
    if gap >= layout.min_gap - 1e-12:
        return (Reaction.WORK_DISTANT, float(reduced_override),
                f'person in sectors {where}, >= {layout.distance_bound(gap):.2f} m from station {st.name}: work there '
                f'at reduced speed', st.name)
    return (state.reaction, state.speed_override,
            f'{state.reason}; person in sectors {where} within {layout.distance_bound(gap):.2f} m of station {st.name}',
            st.name)
