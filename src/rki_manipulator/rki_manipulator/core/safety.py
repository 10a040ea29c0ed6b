"""Safety of industrial robots: intrusion levels, graded reactions, speed override (Lecture 3.1).

Lecture 3.1 (Sicherheit von Industrierobotern) separates the *Bewegungsbereich*
(everything the arm can reach) from the *Arbeitsbereich* (where it moves in
normal operation). Besides passive devices (fence, steel posts, NOT-AUS
switch) active devices - light curtains (Lichtvorhaenge) and pressure
sensitive mats (druckempfindliche Matten) - detect an intrusion into the
areas of the cell. The lecture distinguishes three levels::

    level 1   Eindringen in die aeussere Umgebung der Roboterzelle
    level 2   Eindringen in das Innere der Roboterzelle
    level 3   Eindringen in den Arbeitsbereich oder die unmittelbare Naehe des Roboters

and graded reactions (1) Warnsignal, (2) Reduktion der Robotergeschwindigkeit
auf eine sichere Stufe, (3) aktive Verhinderung einer Kollision durch den
Roboter, (4) Durchfuehrung von Arbeiten in entfernten Bereichen,
(5) Abschaltung des Roboters.

This module maps them as follows (:class:`SafetyMonitor`)::

    level 0  nobody detected                 Reaction.NONE             override 1
    level 1  outer surroundings (mat)        Reaction.WARNING          override 1 (warning signal)
    level 2  inside the cell (curtain, mat)  Reaction.REDUCED_SPEED    override = reduced_override
    level 3  working area (mat)              Reaction.PROTECTIVE_STOP  override 0: controlled stop
                                                                       on the path, then hold
    NOT-AUS  (any level, latched)            Reaction.SHUTDOWN         override 0, latched until
                                                                       acknowledged

The monitor itself knows only sensors, so at level 3 it asks for the
protective stop. Reactions (3) and (4) need to know *where* the person is
and *where* the robot works: sensors may carry a ``sector`` (a pressure mat
that covers one angular sector of the working-area floor around the robot
base, finer localisation than "somewhere in the working area"); the state
reports the occupied sectors (held for ``resume_delay`` like the level) and
whether every level-3 detection is explained by sectors (``located``).
:mod:`rki_manipulator.core.safety_zones` turns that into
``Reaction.AVOID`` (3: the robot turns away from the person's sectors and
holds) and ``Reaction.WORK_DISTANT`` (4: the robot stops at the station
near the person, moves to a station far from them and works there at
reduced speed, and returns when they have left).

Fail-safe rules (the more dangerous interpretation wins and is reported):

* A sensor whose last reading is older than ``timeout`` (or never arrived,
  or carries a stamp from the future) is *silent* and counts as active
  (curtain interrupted, mat pressed, NOT-AUS pressed).
* Contradiction A: a mat inside the cell is pressed while the cell was
  empty and no light curtain was interrupted within ``entry_window`` (entry
  over the fence, or a mat fault): the mat is trusted (the person is there).
* Contradiction B: a light curtain was crossed but, ``locate_grace`` after it
  cleared, no mat on either side reports the person (a dead mat, or a person
  standing on unmatted floor): the person could be anywhere in the cell,
  so level 3 applies until a mat locates the person again or the operator
  acknowledges (:meth:`SafetyMonitor.acknowledge`).

Decreasing levels are held for ``resume_delay`` before the override rises
again (no chattering at zone borders); increases act at once.

The second half of the module is the trajectory time scaling that realises
the override without leaving the path (:class:`TimeScaledTrajectory`): with
a path parameter tau and the override s(t) = tau'::

    q_ref   = q(tau)
    q'_ref  = q'(tau) s
    q''_ref = q''(tau) s^2 + q'(tau) s'

where q(tau), q'(tau), q''(tau) are the sampled trajectory and its time
derivatives at nominal speed (quintic Hermite interpolation between
samples). s(t) follows its target through a rate- and jerk-limited ramp
(:class:`RampLimits`), so the reference accelerations stay bounded and
continuous enough for the feedforward controller. A controlled stop is the
ramp to s = 0; at s = 0, s' = 0 the reference holds q(tau) with zero velocity
and acceleration.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass, field
from typing import Iterable, Mapping, Optional, Union

import numpy as np

from rki_manipulator.core.errors import InvalidInput
from rki_manipulator.core.trajectory import JointReference, JointTrajectory

__all__ = [
    'Zone',
    'SensorKind',
    'Reaction',
    'SensorSpec',
    'SensorReading',
    'SafetyConfig',
    'SafetyState',
    'AckResult',
    'SafetyMonitor',
    'RampLimits',
    'OverrideLimits',
    'OverrideRamp',
    'TimeScaledTrajectory',
]


# --------------------------------------------------------------------------
# Sensors, levels, reactions
# --------------------------------------------------------------------------


class Zone(enum.IntEnum):
    """Area of the cell a sensor watches; the value is the lecture's intrusion level."""

    OUTER = 1
    """Outer surroundings of the cell (aeussere Umgebung), outside the fence."""
    CELL = 2
    """Inside of the cell (Inneres der Roboterzelle): within the fence, in the full motion area."""
    WORKING = 3
    """Working area (Arbeitsbereich) or the robot's immediate vicinity."""


class SensorKind(str, enum.Enum):
    """Kind of safety sensor (Lecture 3.1: Lichtvorhaenge, druckempfindliche Matten, NOT-AUS)."""

    LIGHT_CURTAIN = 'light_curtain'
    """Active when interrupted; watches an opening into its zone."""
    PRESSURE_MAT = 'pressure_mat'
    """Active when pressed; lies in its zone."""
    EMERGENCY_STOP = 'emergency_stop'
    """NOT-AUS switch; active when pressed. Its zone is ignored."""


class Reaction(enum.IntEnum):
    """Graded reactions of Lecture 3.1; the value is the lecture's number (0: none)."""

    NONE = 0
    WARNING = 1
    """(1) Warnsignal; speed unchanged."""
    REDUCED_SPEED = 2
    """(2) Reduktion der Robotergeschwindigkeit auf eine sichere Stufe."""
    AVOID = 3
    """(3) Aktive Verhinderung einer Kollision durch den Roboter: after the controlled stop the arm
    turns away from the person's sectors (bounded speed, never towards them), then holds."""
    WORK_DISTANT = 4
    """(4) Durchfuehrung von Arbeiten in entfernten Bereichen: the arm works at (or moves to) a station
    far from the person's sectors, at reduced speed."""
    SHUTDOWN = 5
    """(5) Abschaltung des Roboters (NOT-AUS): controlled stop, hold, latched."""
    PROTECTIVE_STOP = 6
    """Controlled stop along the path and hold (resumes by itself): the fallback whenever (3) and (4)
    are not possible - the person is near and cannot be avoided, or their position is unknown."""


@dataclass(frozen=True)
class SensorSpec:
    """One safety sensor of the cell.

    Attributes:
        name: Unique name (used in the readings and in the reports).
        kind: Light curtain, pressure mat or NOT-AUS.
        zone: Zone the sensor watches (curtains: the zone behind the opening).
        sector: Label of the floor sector the sensor localises a person in ('' for none).
            Only sensors of the WORKING zone are used for localisation (Lecture 3.1
            reactions (3), (4)); several sensors may share a sector.
    """

    name: str
    kind: SensorKind
    zone: Zone = Zone.CELL
    sector: str = ''

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name:
            raise InvalidInput(f'SensorSpec.name must be a non-empty string, got {self.name!r}')
        if not isinstance(self.kind, SensorKind):
            raise InvalidInput(f'SensorSpec {self.name!r}: kind must be a SensorKind '
                               f'({", ".join(k.value for k in SensorKind)}), got {self.kind!r}')
        if not isinstance(self.zone, Zone):
            raise InvalidInput(f'SensorSpec {self.name!r}: zone must be a Zone (OUTER, CELL, WORKING), '
                               f'got {self.zone!r}')
        if not isinstance(self.sector, str):
            raise InvalidInput(f'SensorSpec {self.name!r}: sector must be a string, got {self.sector!r}')
        if self.sector and (self.kind is SensorKind.EMERGENCY_STOP or self.zone is not Zone.WORKING):
            raise InvalidInput(f'SensorSpec {self.name!r}: only light curtains and mats of the WORKING zone '
                               f'localise a person in a sector, got sector {self.sector!r} for a '
                               f'{self.kind.value} in zone {self.zone.name}')
        if self.kind is SensorKind.LIGHT_CURTAIN and self.zone is Zone.OUTER:
            raise InvalidInput(f'SensorSpec {self.name!r}: a light curtain guards an opening into the cell '
                               'or the working area; zone must be CELL or WORKING')


@dataclass(frozen=True)
class SensorReading:
    """One message of a safety sensor.

    Attributes:
        name: Sensor name (as in :class:`SensorSpec`).
        active: Curtain interrupted / mat pressed / NOT-AUS pressed.
        stamp: Time the state was sampled [s].
    """

    name: str
    active: bool
    stamp: float


@dataclass(frozen=True)
class SafetyConfig:
    """Settings of :class:`SafetyMonitor`.

    Attributes:
        sensors: The cell's sensors (unique names; at most one NOT-AUS is
            not required, several are allowed).
        timeout: A reading older than this is silent and counts as active [s].
            Too small: false stops on jitter; too large: a dead sensor stays
            trusted that long.
        reduced_override: Speed override of level 2, in (0, 1] [-]. The tool
            speed scales with it (0.2 of 1.5 m/s = 0.3 m/s).
        resume_delay: A lower level must persist this long before the
            override rises again [s].
        locate_grace: Time after a light curtain clears within which a mat
            must report the person (contradiction B) [s].
        entry_window: A cell mat pressed while the cell was empty counts as
            entered through the curtain if the curtain was interrupted at most
            this long before (contradiction A) [s].
    """

    sensors: tuple[SensorSpec, ...]
    timeout: float = 0.02
    reduced_override: float = 0.2
    resume_delay: float = 1.0
    locate_grace: float = 0.5
    entry_window: float = 5.0

    def __post_init__(self) -> None:
        sensors = tuple(self.sensors)
        object.__setattr__(self, 'sensors', sensors)
        if not sensors:
            raise InvalidInput('SafetyConfig.sensors: needs at least one sensor')
        names = [s.name for s in sensors]
        dup = sorted({n for n in names if names.count(n) > 1})
        if dup:
            raise InvalidInput(f'SafetyConfig.sensors: names must be unique, repeated: {dup}')
        for s in sensors:
            if not isinstance(s, SensorSpec):
                raise InvalidInput(f'SafetyConfig.sensors: expected SensorSpec entries, got {s!r}')
        for key in ('timeout', 'resume_delay', 'locate_grace', 'entry_window'):
            v = getattr(self, key)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0.0):
                raise InvalidInput(f'SafetyConfig.{key} must be finite and > 0 [s], got {v!r}')
        r = self.reduced_override
        if not (isinstance(r, (int, float)) and math.isfinite(r) and 0.0 < r <= 1.0):
            raise InvalidInput(f'SafetyConfig.reduced_override must be in (0, 1], got {r!r}')


@dataclass(frozen=True)
class SafetyState:
    """Output of :meth:`SafetyMonitor.update`.

    Attributes:
        t: Time of the evaluation [s].
        level: Intrusion level 0-3 in effect (held for ``resume_delay`` when
            falling); 3 also while the NOT-AUS is latched.
        raw_level: Level from the current sensor states alone (no hold, no NOT-AUS).
        reaction: Reaction in effect.
        speed_override: Commanded speed override s in [0, 1] [-].
        estop_latched: NOT-AUS pressed at some point and not yet acknowledged.
        triggering: Names of the sensors that cause the current raw level
            (silent ones included).
        stale: Names of the silent sensors (treated as active).
        contradictions: Human-readable contradictions between sensors.
        reason: Human-readable explanation of the reaction.
        occupied: Sectors a person is in (sensor active now) or was in less than
            ``resume_delay`` ago, sorted.
        located: Every level-3 detection in effect is explained by a sector sensor:
            no active (or recently active) WORKING sensor without a sector, no silent
            sensor, no unlocated person (contradiction B). False means the position
            is unknown: no work in distant areas, no avoidance - stop.
    """

    t: float
    level: int
    raw_level: int
    reaction: Reaction
    speed_override: float
    estop_latched: bool
    triggering: tuple[str, ...] = ()
    stale: tuple[str, ...] = ()
    contradictions: tuple[str, ...] = ()
    reason: str = ''
    occupied: tuple[str, ...] = ()
    located: bool = True

    @property
    def stop_requested(self) -> bool:
        """The robot must brake to standstill (protective stop or NOT-AUS)."""
        return self.speed_override <= 0.0


@dataclass(frozen=True)
class AckResult:
    """Answer of :meth:`SafetyMonitor.acknowledge`.

    Attributes:
        accepted: Whether the latches were cleared.
        reason: Why not (or what was cleared).
    """

    accepted: bool
    reason: str


_OVERRIDE_NAMES = {0: 'nobody detected', 1: 'outer surroundings of the cell', 2: 'inside the cell',
                   3: 'working area / immediate vicinity of the robot'}


@dataclass
class _LevelHold:
    level: int = 0
    until: float = -math.inf


class SafetyMonitor:
    """Classifier and state machine of Lecture 3.1's intrusion levels and graded reactions.

    Call :meth:`update` every control step with the readings that arrived
    since the last call (partial updates are fine: the latest reading per
    sensor is kept and its freshness is checked against ``t``).

    Args:
        config: Sensors and thresholds.
    """

    def __init__(self, config: SafetyConfig) -> None:
        self.config = config
        self._specs = {s.name: s for s in config.sensors}
        self.reset()

    def reset(self) -> None:
        """Forget all readings, latches and holds (start-up state: all sensors silent)."""
        self._last: dict[str, SensorReading] = {}
        self._t: float = -math.inf
        self._estop_latched = False
        self._estop_since: Optional[float] = None
        self._hold = _LevelHold()
        self._curtain_last_active = -math.inf
        self._curtain_was_active = False
        self._cleared_at: Optional[float] = None
        self._located_prev_inside = False
        self._unlocated = False
        self._inside_prev: frozenset[str] = frozenset()
        self._without_entry: set[str] = set()
        self._active: dict[str, bool] = {}
        self._stale: tuple[str, ...] = tuple(self._specs)
        self._sector_until: dict[str, float] = {}
        self._unlocated_until = -math.inf
        self.state = SafetyState(0.0, 3, 3, Reaction.PROTECTIVE_STOP, 0.0, False, tuple(self._specs),
                                 tuple(self._specs), (), 'no sensor readings yet', (), False)

    # ------------------------------------------------------------------ inputs

    def _merge(self, readings: Union[Mapping[str, SensorReading], Iterable[SensorReading]]) -> None:
        items = readings.values() if isinstance(readings, Mapping) else readings
        for r in items:
            if not isinstance(r, SensorReading) or r.name not in self._specs:
                continue                                   # unknown sensors cannot lower the level
            if not (isinstance(r.stamp, (int, float)) and math.isfinite(r.stamp)):
                continue                                   # a reading without a valid stamp is no reading
            old = self._last.get(r.name)
            if old is None or r.stamp >= old.stamp:
                self._last[r.name] = r

    def _sensor_states(self, t: float) -> tuple[dict[str, bool], tuple[str, ...]]:
        """Effective state per sensor (silent -> active) and the silent ones."""
        active: dict[str, bool] = {}
        stale = []
        for name in self._specs:
            r = self._last.get(name)
            silent = r is None or t - r.stamp > self.config.timeout or r.stamp > t + 1e-9
            if silent:
                stale.append(name)
            active[name] = True if silent else bool(r.active)   # type: ignore[union-attr]
        return active, tuple(stale)

    # ------------------------------------------------------------------ update

    def update(self, t: float, readings: Union[Mapping[str, SensorReading], Iterable[SensorReading]] = ()
               ) -> SafetyState:
        """Evaluate the sensors at time t (Lecture 3.1 levels and reactions).

        Args:
            t: Current time [s]; must not decrease between calls.
            readings: New readings, as a mapping name -> reading or an iterable.

        Returns:
            The new :class:`SafetyState` (also kept in :attr:`state`).

        Raises:
            InvalidInput: t not finite or earlier than the previous call (the
                state is left unchanged).
        """
        if not (isinstance(t, (int, float)) and math.isfinite(t)):
            raise InvalidInput(f'SafetyMonitor.update: t must be finite [s], got {t!r}')
        if t < self._t:
            raise InvalidInput(f'SafetyMonitor.update: time went backwards ({t!r} s < {self._t!r} s)')
        self._merge(readings)
        self._t = float(t)
        cfg = self.config
        active, stale = self._sensor_states(t)
        self._active, self._stale = active, stale
        specs = self._specs
        on = [n for n, a in active.items() if a]
        estops = [n for n in on if specs[n].kind is SensorKind.EMERGENCY_STOP]
        curtains = [n for n in on if specs[n].kind is SensorKind.LIGHT_CURTAIN]
        mats = [n for n in on if specs[n].kind is SensorKind.PRESSURE_MAT]
        inside = frozenset(n for n in mats if specs[n].zone >= Zone.CELL)
        fresh_mats = [n for n in mats if n not in stale]
        fresh_curtains = [n for n in curtains if n not in stale]
        contradictions: list[str] = []

        # Contradiction A: a mat inside the cell is pressed although nobody entered through a curtain.
        if curtains:
            self._curtain_last_active = t
        cell_was_empty = not self._inside_prev and not self._curtain_was_active
        for n in sorted(inside - self._inside_prev):
            if cell_was_empty and t - self._curtain_last_active > cfg.entry_window and n not in stale:
                self._without_entry.add(n)
        self._without_entry &= set(inside)
        for n in sorted(self._without_entry):
            contradictions.append(f'mat {n!r} pressed but no light curtain was crossed (entry over the fence '
                                  'or a mat fault): treated as a person on the mat')

        # Contradiction B: the person was crossing a curtain or standing on a mat inside the cell and now
        # no sensor reports them (and they did not leave across a curtain onto an outer mat).
        seen = bool(fresh_curtains or fresh_mats)
        if seen:
            self._cleared_at = None
            if fresh_mats:
                self._unlocated = False                     # a mat locates the person again
        elif self._located_prev_inside and self._cleared_at is None:
            self._cleared_at = t
        if self._cleared_at is not None and t - self._cleared_at >= cfg.locate_grace:
            self._unlocated = True
            self._cleared_at = None
        if self._unlocated:
            contradictions.append('the person crossed a light curtain or stood on a mat inside the cell but '
                                  'no sensor reports them now: they may be anywhere in the cell, treated as '
                                  'in the working area')
        self._located_prev_inside = bool(fresh_curtains) or any(specs[n].zone >= Zone.CELL for n in fresh_mats)
        self._curtain_was_active = bool(curtains)
        self._inside_prev = inside

        # Raw level from the sensors.
        triggering: list[str] = []
        raw = 0
        for n in curtains + mats:
            raw = max(raw, int(specs[n].zone))
        triggering = [n for n in curtains + mats if int(specs[n].zone) == raw] if raw else []
        if self._unlocated:
            raw = 3

        # Localisation (Lecture 3.1 reactions (3), (4)): sectors of the active WORKING sensors, held like
        # the level; a WORKING detection without a sector, a silent sensor or an unlocated person makes the
        # position unknown (held as well).
        for n in curtains + mats:
            sp = specs[n]
            if sp.zone is Zone.WORKING:
                if sp.sector and n not in stale:
                    self._sector_until[sp.sector] = t + cfg.resume_delay
                else:
                    self._unlocated_until = t + cfg.resume_delay
        if stale or self._unlocated:
            self._unlocated_until = t + cfg.resume_delay
        occupied = tuple(sorted(k for k, until in self._sector_until.items() if until > t))
        located = t >= self._unlocated_until

        # NOT-AUS latch.
        if estops and not self._estop_latched:
            self._estop_latched = True
            self._estop_since = t
        # Hold of falling levels.
        hold = self._hold
        if raw >= hold.level:
            hold.level, hold.until = raw, t + cfg.resume_delay
        elif t >= hold.until:
            hold.level, hold.until = raw, t + cfg.resume_delay
        level = hold.level

        stale_note = f'; silent sensors treated as active: {", ".join(stale)}' if stale else ''
        if self._estop_latched:
            pressed = ', '.join(estops) if estops else 'released'
            reason = (f'NOT-AUS latched since t = {self._estop_since:.3f} s (now {pressed}): controlled stop and '
                      f'hold until acknowledged{stale_note}')
            self.state = SafetyState(float(t), 3, raw, Reaction.SHUTDOWN, 0.0, True,
                                     tuple(estops + triggering), stale, tuple(contradictions), reason, occupied,
                                     located)
            return self.state
        reaction = {0: Reaction.NONE, 1: Reaction.WARNING, 2: Reaction.REDUCED_SPEED,
                    3: Reaction.PROTECTIVE_STOP}[level]
        override = {0: 1.0, 1: 1.0, 2: cfg.reduced_override, 3: 0.0}[level]
        what = {Reaction.NONE: 'full speed', Reaction.WARNING: 'warning signal, full speed',
                Reaction.REDUCED_SPEED: f'warning, speed reduced to {cfg.reduced_override:g} of nominal',
                Reaction.PROTECTIVE_STOP: 'controlled stop on the path and hold'}[reaction]
        src = f' ({", ".join(triggering)})' if triggering else ''
        held = f'; level {raw} now, level {level} held until t = {hold.until:.3f} s' if raw < level else ''
        reason = f'level {level}: {_OVERRIDE_NAMES[level]}{src} -> {what}{held}{stale_note}'
        if contradictions:
            reason += '; ' + '; '.join(contradictions)
        if occupied:
            reason += f'; occupied sectors: {", ".join(occupied)}' + ('' if located else ' (position not fully known)')
        self.state = SafetyState(float(t), level, raw, reaction, override, False, tuple(triggering), stale,
                                 tuple(contradictions), reason, occupied, located)
        return self.state

    # ------------------------------------------------------------------ acknowledgement

    def acknowledge(self, t: float) -> AckResult:
        """Operator acknowledgement: clear the NOT-AUS latch and contradiction B, only when safe.

        Safe means: every sensor is fresh (none silent), no NOT-AUS is pressed
        and no curtain or mat inside the cell is active (nobody in the cell).
        The sensor states of the last :meth:`update` are used.

        Args:
            t: Current time [s] (for the report).

        Returns:
            Whether the latches were cleared, and why not.
        """
        specs = self._specs
        if self._stale:
            return AckResult(False, f'refused at t = {t:.3f} s: silent sensors {", ".join(self._stale)}')
        pressed = [n for n, a in self._active.items() if a and specs[n].kind is SensorKind.EMERGENCY_STOP]
        if pressed:
            return AckResult(False, f'refused at t = {t:.3f} s: NOT-AUS still pressed ({", ".join(pressed)})')
        inside = [n for n, a in self._active.items()
                  if a and specs[n].kind is not SensorKind.EMERGENCY_STOP and specs[n].zone >= Zone.CELL]
        if inside:
            return AckResult(False, f'refused at t = {t:.3f} s: somebody is inside the cell ({", ".join(inside)})')
        cleared = [x for x, flag in (('NOT-AUS latch', self._estop_latched),
                                     ('unlocated person', self._unlocated)) if flag]
        self._estop_latched = False
        self._estop_since = None
        self._unlocated = False
        self._cleared_at = None
        return AckResult(True, f'accepted at t = {t:.3f} s: cleared {", ".join(cleared) or "nothing"}')


# --------------------------------------------------------------------------
# Speed override: rate-limited ramp and time scaling of a trajectory
# --------------------------------------------------------------------------


@dataclass(frozen=True)
class RampLimits:
    """Limits of the override ramp s(t).

    Attributes:
        rate: max |s'| [1/s] (1 / rate is the fastest full ramp time).
        jerk: max |s''| [1/s^2]; bounds the step of q''_ref = q' s' per cycle.
    """

    rate: float
    jerk: float

    def __post_init__(self) -> None:
        for key in ('rate', 'jerk'):
            v = getattr(self, key)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0.0):
                raise InvalidInput(f'RampLimits.{key} must be finite and > 0, got {v!r}')

    def ramp_time(self, delta: float) -> float:
        """Time to change s by |delta| from rest to rest [s] (trapezoidal s', or triangular if short)."""
        d = abs(delta)
        if d * self.jerk >= self.rate ** 2:
            return d / self.rate + self.rate / self.jerk
        return 2.0 * math.sqrt(d / self.jerk)


@dataclass(frozen=True)
class OverrideLimits:
    """Ramp limits per situation.

    Attributes:
        normal: Slowing down to a reduced speed and speeding up again.
        stop: Protective stop (target 0): braking along the path.
        emergency: NOT-AUS stop (stop category 1: controlled, fastest).
    """

    normal: RampLimits = field(default_factory=lambda: RampLimits(2.0, 20.0))
    stop: RampLimits = field(default_factory=lambda: RampLimits(5.0, 60.0))
    emergency: RampLimits = field(default_factory=lambda: RampLimits(8.0, 120.0))


class OverrideRamp:
    """Jerk- and rate-limited tracking of an override target (discrete second-order limiter).

    Per step dt, in the direction of the error e = target - s, the new rate
    s'_new is the largest value that

    * differs from s' by at most ``jerk dt`` (|s''| <= jerk),
    * stays within ``+-rate`` (|s'| <= rate),
    * still allows braking to s' = 0 at the target with ``jerk``:
      ``s + (s' + s'_new) dt / 2 + s'_new^2 / (2 jerk) <= target``,

    and ``s_new = s + (s' + s'_new) dt / 2`` (trapezoidal rule). Within
    ``jerk dt^2`` of the target at a rate below ``jerk dt`` the ramp lands exactly on
    it with s' = 0 (a step of at most ``jerk dt^2``). Ramps from rest to rest take
    :meth:`RampLimits.ramp_time` (plus at most a few steps).

    Args:
        s0: Initial override in [0, 1] [-].
    """

    def __init__(self, s0: float = 1.0) -> None:
        if not (math.isfinite(s0) and 0.0 <= s0 <= 1.0):
            raise InvalidInput(f'OverrideRamp: s0 must be in [0, 1], got {s0!r}')
        self.s = float(s0)
        self.sd = 0.0

    def step(self, target: float, dt: float, limits: RampLimits) -> tuple[float, float]:
        """Advance by dt towards target.

        Args:
            target: Target override, clipped to [0, 1]; a non-finite target counts as 0 [-].
            dt: Step [s].
            limits: Rate and jerk limits.

        Returns:
            (s, s') after the step [-, 1/s].
        """
        target = min(max(float(target), 0.0), 1.0) if math.isfinite(target) else 0.0
        rate, jerk = limits.rate, limits.jerk
        dv = jerk * dt
        e = target - self.s
        if abs(e) <= dv * dt and abs(self.sd) <= dv:
            self.s, self.sd = target, 0.0       # one step at a rate <= jerk dt covers the rest: land
            return self.s, self.sd
        sign = 1.0 if e > 0.0 else -1.0
        e_pos = abs(e)                      # error and rate in the direction of the target
        v = sign * self.sd
        c = 0.5 * v * dt - e_pos
        disc = 0.25 * dt * dt - 2.0 * c / jerk
        x_max = jerk * (-0.5 * dt + math.sqrt(disc)) if disc >= 0.0 else -math.inf
        v_new = min(max(min(x_max, rate), v - dv), v + dv)
        v_new = max(v_new, -rate)
        step = 0.5 * (v + v_new) * dt
        if step >= e_pos - 1e-12 and abs(v_new) <= dv:
            self.s, self.sd = target, 0.0       # arrive exactly (one jerk step at most)
            return self.s, self.sd
        self.s = min(max(self.s + sign * step, 0.0), 1.0)
        self.sd = sign * v_new
        return self.s, self.sd


def _hermite5(p0: np.ndarray, v0: np.ndarray, a0: np.ndarray, p1: np.ndarray, v1: np.ndarray,
              a1: np.ndarray, u: float, h: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Quintic Hermite on [0, h]: value and first two time derivatives at u = (tau - tau_k) / h."""
    v0h, v1h, a0h, a1h = v0 * h, v1 * h, a0 * h * h, a1 * h * h
    dp = p1 - p0
    c3 = 10.0 * dp - 6.0 * v0h - 4.0 * v1h - 1.5 * a0h + 0.5 * a1h
    c4 = -15.0 * dp + 8.0 * v0h + 7.0 * v1h + 1.5 * a0h - a1h
    c5 = 6.0 * dp - 3.0 * v0h - 3.0 * v1h - 0.5 * a0h + 0.5 * a1h
    c2 = 0.5 * a0h
    q = p0 + u * (v0h + u * (c2 + u * (c3 + u * (c4 + u * c5))))
    dq = (v0h + u * (2.0 * c2 + u * (3.0 * c3 + u * (4.0 * c4 + u * 5.0 * c5)))) / h
    ddq = (2.0 * c2 + u * (6.0 * c3 + u * (12.0 * c4 + u * 20.0 * c5))) / (h * h)
    return q, dq, ddq


class TimeScaledTrajectory:
    """A JointTrajectory replayed with a speed override s(t) = tau' (the tool stays on its path).

    The path parameter tau [s] is the time of the original trajectory;
    ``tau' = s`` is integrated with the trapezoidal rule, and the reference is
    (Lecture 3.4 reference generation, time scaling of the timing law)::

        q_ref = q(tau),  q'_ref = q'(tau) s,  q''_ref = q''(tau) s^2 + q'(tau) s'

    with q, q', q'' of the trajectory interpolated by quintic Hermite
    polynomials (exact at the samples, C2 between them). The override
    follows its target through :class:`OverrideRamp` with the limits of
    :class:`OverrideLimits` (``stop`` whenever the target is 0, ``emergency``
    on request). When s = 0 and s' = 0 the reference holds: q(tau) with
    zero velocity and acceleration (:attr:`holding`).

    Args:
        trajectory: The nominal trajectory (as built by ``cartesian_to_joint``).
        limits: Ramp limits.
        cyclic: Wrap tau at the end; the first and last samples must agree
            (position, velocity, acceleration).
        tau0: Initial path parameter [s].
        s0: Initial override [-].

    Raises:
        InvalidInput: Bad arguments, or ``cyclic`` with differing end samples.
    """

    def __init__(self, trajectory: JointTrajectory, limits: OverrideLimits = OverrideLimits(), cyclic: bool = False,
                 tau0: float = 0.0, s0: float = 1.0) -> None:
        q = np.asarray(trajectory.q, dtype=float)
        if q.ndim != 2 or q.shape[0] < 2:
            raise InvalidInput(f'TimeScaledTrajectory: needs at least two samples of shape (m, n), got {q.shape}')
        if cyclic:
            gap = max(float(np.max(np.abs(q[-1] - q[0]))), float(np.max(np.abs(trajectory.qd[-1] - trajectory.qd[0]))),
                      float(np.max(np.abs(trajectory.qdd[-1] - trajectory.qdd[0]))) * trajectory.dt)
            if gap > 1e-6:
                raise InvalidInput(f'TimeScaledTrajectory: cyclic needs equal first and last samples, differ by {gap:.3g}')
        if not (math.isfinite(tau0) and 0.0 <= tau0 <= trajectory.duration):
            raise InvalidInput(f'TimeScaledTrajectory: tau0 must be in [0, {trajectory.duration:.4g}] s, got {tau0!r}')
        self.trajectory = trajectory
        self.limits = limits
        self.cyclic = bool(cyclic)
        self._q, self._qd, self._qdd = q, np.asarray(trajectory.qd, dtype=float), np.asarray(trajectory.qdd, dtype=float)
        self._h = float(trajectory.dt)
        self._m = q.shape[0]
        self._period = (self._m - 1) * self._h
        self.tau = float(tau0)
        self.laps = 0
        self.ramp = OverrideRamp(s0)

    @property
    def override(self) -> float:
        """Current override s [-]."""
        return self.ramp.s

    @property
    def override_rate(self) -> float:
        """Current s' [1/s]."""
        return self.ramp.sd

    @property
    def holding(self) -> bool:
        """Standstill reference: s = 0 and s' = 0."""
        return self.ramp.s == 0.0 and self.ramp.sd == 0.0

    @property
    def finished(self) -> bool:
        """A non-cyclic trajectory has reached its last sample."""
        return not self.cyclic and self.tau >= self._period

    def path_reference(self, tau: float) -> JointReference:
        """q(tau), q'(tau), q''(tau): the path and its derivatives at nominal timing.

        Args:
            tau: Path parameter [s] (wrapped when cyclic, clamped otherwise).

        Returns:
            The interpolated sample, each shape (n,).
        """
        h, m = self._h, self._m
        if self.cyclic:
            tau = tau % self._period
        tau = min(max(tau, 0.0), self._period)
        k = min(int(tau / h), m - 2)
        u = (tau - k * h) / h
        if u <= 0.0:
            return JointReference(self._q[k].copy(), self._qd[k].copy(), self._qdd[k].copy())
        q, dq, ddq = _hermite5(self._q[k], self._qd[k], self._qdd[k], self._q[k + 1], self._qd[k + 1],
                               self._qdd[k + 1], u, h)
        return JointReference(q, dq, ddq)

    def reference(self) -> JointReference:
        """Joint reference for the current (tau, s, s'): q(tau), q' s, q'' s^2 + q' s'."""
        q, dq, ddq = self.path_reference(self.tau)
        s, sd = self.ramp.s, self.ramp.sd
        if self.finished:
            return JointReference(q, np.zeros_like(q), np.zeros_like(q))
        return JointReference(q, dq * s, ddq * (s * s) + dq * sd)

    def step(self, target: float, dt: float, emergency: bool = False) -> JointReference:
        """Advance by dt with the override target and return the new reference.

        Args:
            target: Override target in [0, 1] (e.g. ``SafetyState.speed_override``) [-].
            dt: Step [s] (the control period).
            emergency: Use the emergency limits (NOT-AUS) instead of stop / normal.

        Returns:
            The reference at the new time.

        Raises:
            InvalidInput: dt not finite and positive.
        """
        if not (math.isfinite(dt) and dt > 0.0):
            raise InvalidInput(f'TimeScaledTrajectory.step: dt must be finite and > 0 [s], got {dt!r}')
        lim = self.limits.emergency if emergency else (self.limits.stop if target <= 0.0 else self.limits.normal)
        s_old = self.ramp.s
        s_new, _ = self.ramp.step(target, dt, lim)
        tau = self.tau + 0.5 * (s_old + s_new) * dt
        if self.cyclic:
            while tau >= self._period:
                tau -= self._period
                self.laps += 1
        else:
            tau = min(tau, self._period)
        self.tau = tau
        return self.reference()
