"""Safety core (Lecture 3.1): intrusion levels, graded reactions, NOT-AUS latch, fail-safe rules, time scaling."""

from __future__ import annotations

import math

import numpy as np
import pytest

from rki_manipulator.core.errors import InvalidInput
from rki_manipulator.core.model import load_robot
from rki_manipulator.core.safety import (
    OverrideLimits,
    OverrideRamp,
    RampLimits,
    Reaction,
    SafetyConfig,
    SafetyMonitor,
    SensorKind,
    SensorReading,
    SensorSpec,
    TimeScaledTrajectory,
    Zone,
)
from rki_manipulator.core.trajectory import quintic_joint_move

SENSORS = (
    SensorSpec('curtain', SensorKind.LIGHT_CURTAIN, Zone.CELL),
    SensorSpec('mat_outer', SensorKind.PRESSURE_MAT, Zone.OUTER),
    SensorSpec('mat_cell', SensorKind.PRESSURE_MAT, Zone.CELL),
    SensorSpec('mat_work', SensorKind.PRESSURE_MAT, Zone.WORKING),
    SensorSpec('estop', SensorKind.EMERGENCY_STOP, Zone.OUTER),
)
NAMES = tuple(s.name for s in SENSORS)
DT = 1e-3


def readings(t: float, *active: str, skip: tuple[str, ...] = ()) -> list[SensorReading]:
    """Fresh readings at t: the named sensors active, the others clear, ``skip`` not sent."""
    return [SensorReading(n, n in active, t) for n in NAMES if n not in skip]


def run(monitor: SafetyMonitor, t0: float, t1: float, *active: str, skip: tuple[str, ...] = ()):
    """Feed the same sensor picture every ms from t0 to t1; return the last state."""
    state = None
    for k in range(int(round((t1 - t0) / DT)) + 1):
        t = t0 + k * DT
        state = monitor.update(t, readings(t, *active, skip=skip))
    return state


@pytest.fixture()
def monitor() -> SafetyMonitor:
    return SafetyMonitor(SafetyConfig(SENSORS, timeout=0.02, reduced_override=0.2, resume_delay=0.5,
                                      locate_grace=0.3, entry_window=5.0))


@pytest.fixture(scope='module')
def kr160():
    return load_robot('kr160')


@pytest.fixture(scope='module')
def move(kr160):
    q0 = np.array([0.0, 0.3, 0.2, 0.0, 0.8, 0.0])
    return quintic_joint_move(kr160, q0, q0 + np.array([0.8, -0.3, 0.4, 0.5, -0.4, 0.6]), 2.0)


# ---------------------------------------------------------------- levels and reactions


@pytest.mark.parametrize('active, level', [
    ((), 0),
    (('mat_outer',), 1),
    (('mat_outer', 'curtain'), 2),
    (('mat_cell',), 2),
    (('mat_cell', 'mat_work'), 3),
    (('mat_work',), 3),
    (('mat_outer', 'curtain', 'mat_cell', 'mat_work'), 3),
])
def test_level_per_sensor_combination(monitor: SafetyMonitor, active: tuple[str, ...], level: int) -> None:
    """The level is the highest zone among the active sensors (outer 1, cell 2, working 3)."""
    if {'mat_cell', 'mat_work'} & set(active):          # enter through the curtain: no contradiction involved
        monitor.update(0.0, readings(0.0, 'curtain', *active))
    state = run(monitor, 0.001, 0.1, *active)
    assert state.level == level and state.raw_level == level
    assert not state.contradictions


def test_reactions_are_graded_with_the_level(monitor: SafetyMonitor) -> None:
    """Levels 0-3 map to none / warning / reduced speed / protective stop with non-increasing override."""
    got = []
    t = 0.0
    for active in ((), ('mat_outer',), ('curtain', 'mat_cell'), ('mat_cell', 'mat_work')):
        got.append(run(monitor, t, t + 0.05, *active))
        t += 0.051
    assert [s.reaction for s in got] == [Reaction.NONE, Reaction.WARNING, Reaction.REDUCED_SPEED,
                                         Reaction.PROTECTIVE_STOP]
    assert [s.speed_override for s in got] == [1.0, 1.0, 0.2, 0.0]
    assert got[3].stop_requested and not got[2].stop_requested
    assert got[3].triggering == ('mat_work',)


def test_falling_level_is_held_for_the_resume_delay(monitor: SafetyMonitor) -> None:
    """After the working-area mat clears, the stop is held for resume_delay, then level 2 applies."""
    monitor.update(0.0, readings(0.0, 'curtain', 'mat_cell'))
    run(monitor, 0.001, 0.1, 'mat_cell', 'mat_work')
    held = run(monitor, 0.101, 0.101 + 0.4, 'mat_cell')
    assert held.level == 3 and held.raw_level == 2
    resumed = run(monitor, 0.502, 0.502 + 0.2, 'mat_cell')
    assert resumed.level == 2 and resumed.speed_override == 0.2


# ---------------------------------------------------------------- NOT-AUS


def test_estop_latches_and_needs_acknowledgement(monitor: SafetyMonitor) -> None:
    """NOT-AUS shuts down, stays latched after release, and clears only on an accepted acknowledgement."""
    run(monitor, 0.0, 0.05)
    pressed = run(monitor, 0.051, 0.1, 'estop')
    assert pressed.reaction is Reaction.SHUTDOWN and pressed.estop_latched and pressed.speed_override == 0.0
    released = run(monitor, 0.101, 2.0)
    assert released.estop_latched and released.reaction is Reaction.SHUTDOWN
    assert monitor.acknowledge(2.0).accepted
    after = run(monitor, 2.001, 2.05)
    assert not after.estop_latched and after.reaction is Reaction.NONE and after.speed_override == 1.0


def test_estop_acknowledgement_refused_while_unsafe(monitor: SafetyMonitor) -> None:
    """Acknowledging is refused while the button is pressed, somebody is in the cell, or a sensor is silent."""
    monitor.update(0.0, readings(0.0, 'curtain'))
    run(monitor, 0.001, 0.05, 'estop')
    res = monitor.acknowledge(0.05)
    assert not res.accepted and 'pressed' in res.reason
    run(monitor, 0.051, 0.1, 'mat_work')
    res = monitor.acknowledge(0.1)
    assert not res.accepted and 'inside the cell' in res.reason
    run(monitor, 0.101, 0.2, skip=('mat_cell',))
    res = monitor.acknowledge(0.2)
    assert not res.accepted and 'silent' in res.reason
    assert monitor.state.estop_latched


# ---------------------------------------------------------------- fail-safe rules


def test_mat_pressed_without_curtain_crossing_is_contradiction_trusting_the_mat(monitor: SafetyMonitor) -> None:
    """A cell mat pressed with the curtain never interrupted is reported and handled as a person (level 2)."""
    run(monitor, 0.0, 6.0)
    state = run(monitor, 6.001, 6.1, 'mat_cell')
    assert state.level == 2 and state.speed_override == 0.2
    assert any("'mat_cell'" in c and 'no light curtain' in c for c in state.contradictions)
    assert 'no light curtain' in state.reason


def test_curtain_crossed_then_nobody_on_mats_is_treated_as_working_area(monitor: SafetyMonitor) -> None:
    """Curtain interrupted, then no mat reports the person: contradiction, level 3, until a mat locates them."""
    run(monitor, 0.0, 0.1)
    run(monitor, 0.101, 0.3, 'curtain')
    before = run(monitor, 0.301, 0.301 + 0.25)        # within locate_grace = 0.3 s: still level 2 (held)
    assert before.level == 2 and not before.contradictions
    after = run(monitor, 0.552, 0.7)
    assert after.level == 3 and after.stop_requested and after.contradictions
    located = run(monitor, 0.701, 0.8, 'mat_outer')
    assert located.raw_level == 1 and not located.contradictions


def test_silent_sensor_is_reported_and_treated_as_active(monitor: SafetyMonitor) -> None:
    """A working-area mat that stops sending is listed as stale after the timeout and stops the robot."""
    ok = run(monitor, 0.0, 0.1)
    assert ok.level == 0
    t = 0.1
    states = []
    for k in range(1, 40):                              # mat_work silent from t = 0.1 s on
        states.append(monitor.update(t + k * DT, readings(t + k * DT, skip=('mat_work',))))
    first = next(i for i, s in enumerate(states) if s.stale)
    assert 19 <= first <= 21                            # timeout 20 ms
    assert states[first].stale == ('mat_work',) and states[first].level == 3
    assert states[first].reaction is Reaction.PROTECTIVE_STOP and 'silent' in states[first].reason


def test_never_heard_and_future_stamped_sensors_count_as_silent(monitor: SafetyMonitor) -> None:
    """A sensor that never sent and one stamped in the future are both stale."""
    state = monitor.update(1.0, [SensorReading(n, False, 1.0) for n in NAMES if n not in ('curtain', 'estop')]
                           + [SensorReading('estop', False, 1.5)])
    assert set(state.stale) == {'curtain', 'estop'}
    assert state.estop_latched and state.reaction is Reaction.SHUTDOWN


def test_time_going_backwards_is_refused_without_changing_state(monitor: SafetyMonitor) -> None:
    """update() with an earlier time raises InvalidInput and keeps the previous state."""
    state = run(monitor, 0.0, 0.05)
    with pytest.raises(InvalidInput, match='backwards'):
        monitor.update(0.01, readings(0.01, 'mat_work'))
    assert monitor.state is state


# ---------------------------------------------------------------- override ramp and time scaling


def test_override_ramp_respects_rate_and_jerk_limits_and_arrives() -> None:
    """The ramp keeps |s'| <= rate and |s''| <= jerk and lands on the target at rest in the predicted time."""
    lim = RampLimits(5.0, 60.0)
    ramp = OverrideRamp(1.0)
    s, sd = [1.0], [0.0]
    for k in range(600):
        a, b = ramp.step(0.2 if k < 400 else 0.0, DT, lim)
        s.append(a)
        sd.append(b)
    s_arr, sd_arr = np.array(s), np.array(sd)
    assert np.max(np.abs(np.diff(s_arr))) <= lim.rate * DT * (1 + 1e-9)
    assert np.max(np.abs(np.diff(sd_arr))) <= lim.jerk * DT * (1 + 1e-9)
    arrive = int(np.flatnonzero(s_arr == 0.2)[0])
    assert abs(arrive * DT - lim.ramp_time(0.8)) <= 2 * DT
    assert s_arr[-1] == 0.0 and sd_arr[-1] == 0.0


def test_time_scaling_keeps_the_geometric_path(move) -> None:
    """Under a changing override q_ref(t) = q(tau(t)): at sample times it equals the samples, between them it
    agrees with linear interpolation of the samples within dt^2 max|q''| / 8."""
    scaled = TimeScaledTrajectory(move, OverrideLimits(normal=RampLimits(2.0, 20.0)))
    taus, qs = [], []
    for k in range(4000):
        ref = scaled.step(0.3 if 300 < k < 2500 else 1.0, DT)
        taus.append(scaled.tau)
        qs.append(ref.q)
    taus_arr, qs_arr = np.array(taus), np.array(qs)
    assert np.all(np.diff(taus_arr) >= 0.0) and scaled.finished
    bound = DT ** 2 * np.max(np.abs(move.qdd)) / 8.0 + 1e-12
    for j in range(move.q.shape[1]):
        lin = np.interp(taus_arr, move.t, move.q[:, j])
        assert np.max(np.abs(qs_arr[:, j] - lin)) <= bound
    for k in (0, 17, 1000, move.t.shape[0] - 1):
        np.testing.assert_array_equal(scaled.path_reference(move.t[k]).q, move.q[k])


def test_scaled_reference_velocity_is_path_tangent_times_override(move) -> None:
    """q'_ref = q'(tau) s and q''_ref = q''(tau) s^2 + q'(tau) s' at every step."""
    scaled = TimeScaledTrajectory(move)
    for k in range(1500):
        ref = scaled.step(0.5 if k > 200 else 1.0, DT)
        base = scaled.path_reference(scaled.tau)
        s, sd = scaled.override, scaled.override_rate
        np.testing.assert_allclose(ref.qd, base.qd * s, atol=1e-12)
        np.testing.assert_allclose(ref.qdd, base.qdd * s * s + base.qd * sd, atol=1e-9)


def test_controlled_stop_reaches_zero_reference_velocity_and_holds(move) -> None:
    """Target 0 brakes within the stop ramp time to q'_ref = 0, q''_ref = 0, then q_ref stays put."""
    limits = OverrideLimits()
    scaled = TimeScaledTrajectory(move, limits)
    for _ in range(600):
        scaled.step(1.0, DT)
    v0 = np.max(np.abs(scaled.reference().qd))
    assert v0 > 0.1
    steps = 0
    while not scaled.holding:
        ref = scaled.step(0.0, DT)
        steps += 1
        assert steps < 2000
    assert steps * DT <= limits.stop.ramp_time(1.0) + 2 * DT
    q_stop = ref.q.copy()
    for _ in range(500):
        ref = scaled.step(0.0, DT)
        np.testing.assert_array_equal(ref.q, q_stop)
        assert not ref.qd.any() and not ref.qdd.any()


def test_emergency_stop_ramp_is_faster_than_protective_stop(move) -> None:
    """The NOT-AUS limits bring the reference to rest sooner than the protective-stop limits."""
    times = []
    for emergency in (False, True):
        scaled = TimeScaledTrajectory(move)
        for _ in range(600):
            scaled.step(1.0, DT)
        k = 0
        while not scaled.holding:
            scaled.step(0.0, DT, emergency=emergency)
            k += 1
        times.append(k)
    assert times[1] < times[0]


def test_cyclic_scaling_refuses_open_trajectory(move) -> None:
    """cyclic=True with different first and last samples raises InvalidInput."""
    with pytest.raises(InvalidInput, match='cyclic'):
        TimeScaledTrajectory(move, cyclic=True)


def test_sensor_config_rejects_duplicate_names() -> None:
    """Two sensors with one name are refused with the name in the message."""
    with pytest.raises(InvalidInput, match='mat_cell'):
        SafetyConfig(SENSORS + (SensorSpec('mat_cell', SensorKind.PRESSURE_MAT, Zone.CELL),))


def test_reduced_override_outside_unit_interval_is_refused() -> None:
    """reduced_override must lie in (0, 1]."""
    with pytest.raises(InvalidInput, match='reduced_override'):
        SafetyConfig(SENSORS, reduced_override=0.0)
    assert math.isclose(SafetyConfig(SENSORS, reduced_override=1.0).reduced_override, 1.0)


# ---------------------------------------------------------------- sectors, reactions (3) and (4)

from rki_manipulator.core.safety import SafetyState  # noqa: E402
from rki_manipulator.core.safety_zones import (  # noqa: E402
    JobMode,
    SafeJob,
    Sector,
    Station,
    ZoneLayout,
    recedes,
    span_gap,
    supervise,
)

SECTOR_SENSORS = (
    SensorSpec('curtain', SensorKind.LIGHT_CURTAIN, Zone.CELL),
    SensorSpec('mat_cell', SensorKind.PRESSURE_MAT, Zone.CELL),
    SensorSpec('mat_core', SensorKind.PRESSURE_MAT, Zone.WORKING),
    SensorSpec('mat_e', SensorKind.PRESSURE_MAT, Zone.WORKING, 's_e'),
    SensorSpec('mat_w', SensorKind.PRESSURE_MAT, Zone.WORKING, 's_w'),
    SensorSpec('estop', SensorKind.EMERGENCY_STOP, Zone.OUTER),
)


def sector_run(monitor, t0, t1, *active, skip=()):
    state = None
    for k in range(int(round((t1 - t0) / DT)) + 1):
        t = t0 + k * DT
        state = monitor.update(t, [SensorReading(s.name, s.name in active, t) for s in SECTOR_SENSORS
                                   if s.name not in skip])
    return state


def test_sector_mats_localise_the_person_and_are_held_for_the_resume_delay() -> None:
    """occupied names the pressed sectors and keeps them for resume_delay; a mat without a sector or a silent
    sensor makes the position unknown (located False)."""
    mon = SafetyMonitor(SafetyConfig(SECTOR_SENSORS, resume_delay=0.5))
    sector_run(mon, 0.0, 0.05, 'curtain')
    st = sector_run(mon, 0.051, 0.2, 'mat_e')
    assert st.level == 3 and st.occupied == ('s_e',) and st.located
    st = sector_run(mon, 0.201, 0.5, 'mat_cell')
    assert st.occupied == ('s_e',), 'held within resume_delay'
    st = sector_run(mon, 0.501, 0.9, 'mat_cell')
    assert st.occupied == () and st.level == 2
    st = sector_run(mon, 0.901, 1.0, 'mat_w', 'mat_core')
    assert st.occupied == ('s_w',) and not st.located
    st = sector_run(mon, 1.001, 1.2, 'mat_w', skip=('mat_cell',))
    assert not st.located and 'mat_cell' in st.stale


def test_sector_only_for_working_zone_sensors() -> None:
    """A sector on a CELL mat or a NOT-AUS is refused with the sensor named."""
    with pytest.raises(InvalidInput, match='mat_x'):
        SensorSpec('mat_x', SensorKind.PRESSURE_MAT, Zone.CELL, 's1')
    with pytest.raises(InvalidInput, match='stop'):
        SensorSpec('stop', SensorKind.EMERGENCY_STOP, Zone.WORKING, 's1')


def test_span_gap_and_receding_on_the_circle() -> None:
    """Gaps wrap around the circle; turning recedes only from a sector behind the arm within half a turn."""
    r = math.radians
    assert math.isclose(span_gap((r(-10), r(10)), (r(20), r(40))), r(10))
    assert math.isclose(span_gap((r(170), r(180)), (r(-170), r(-160))), r(10))
    assert span_gap((r(0), r(30)), (r(20), r(40))) == 0.0
    arm, behind = (r(-5), r(5)), (r(-60), r(-20))
    assert recedes(arm, behind, +1) and not recedes(arm, behind, -1)
    assert not recedes((r(-5), r(5)), (r(-3), r(30)), +1)         # overlapping: some points lie ahead
    assert recedes((r(0), r(0)), (r(-170), r(-100)), +1)
    assert not recedes((r(0), r(0)), (r(-190), r(-120)), +1)      # partly more than half a turn behind


def _state(level=3, occupied=(), located=True, estop=False, t=1.0):
    reaction = {0: Reaction.NONE, 1: Reaction.WARNING, 2: Reaction.REDUCED_SPEED, 3: Reaction.PROTECTIVE_STOP}[level]
    override = {0: 1.0, 1: 1.0, 2: 0.2, 3: 0.0}[level]
    if estop:
        reaction, override = Reaction.SHUTDOWN, 0.0
    return SafetyState(t, level, level, reaction, override, estop, (), (), (), f'level {level}', tuple(occupied),
                       located)


def _sectors():
    w = math.radians(45.0)
    return tuple(Sector(f's{k * 45:03d}', -w / 2 + k * w, w / 2 + k * w) for k in range(8))


@pytest.fixture(scope='module')
def station_job(kr160):
    """A short cyclic job: joint 1 swings +-10 deg and back (rest to rest)."""
    q0 = np.array([0.0, 0.3, 0.2, 0.0, 0.8, 0.0])
    a = quintic_joint_move(kr160, q0 - [0.17, 0, 0, 0, 0, 0], q0 + [0.17, 0, 0, 0, 0, 0], 1.0)
    b = quintic_joint_move(kr160, q0 + [0.17, 0, 0, 0, 0, 0], q0 - [0.17, 0, 0, 0, 0, 0], 1.0)
    from rki_manipulator.core.trajectory import JointTrajectory
    q = np.vstack([a.q, b.q[1:]])
    m = q.shape[0]
    return JointTrajectory(a.dt, np.arange(m) * a.dt, q, np.vstack([a.qd, b.qd[1:]]), np.vstack([a.qdd, b.qdd[1:]]))


@pytest.fixture()
def layout():
    return ZoneLayout(_sectors(), (Station('A', 0.0), Station('B', math.radians(150.0))), 1.6, 1.19,
                      (0.0, math.radians(170.0)))


def drive(job, state, seconds):
    refs = []
    for _ in range(int(round(seconds / DT))):
        refs.append(job.step(state, DT))
    return refs


def test_person_near_station_a_moves_the_work_to_station_b(kr160, station_job, layout) -> None:
    """Reaction (4): stop on the path at A, a pure joint-1 rotation to B (tool speed bounded, other joints held),
    then the job at B at reduced speed; when the person has left, back to A."""
    job = SafeJob(kr160, station_job, layout, transfer_speed=0.5)
    drive(job, _state(0), 0.3)
    assert job.status.reaction is Reaction.NONE and job.station.name == 'A'
    near_a = _state(3, ('s315',))
    refs = drive(job, near_a, 0.5)
    assert job.mode is JobMode.TRANSFER and job.status.reaction is Reaction.WORK_DISTANT and job.status.target == 'B'
    q_held = refs[-1].q
    refs = []
    while job.mode is JobMode.TRANSFER and len(refs) < 20000:
        refs.append(job.step(near_a, DT))
    q = np.array([r.q for r in refs])
    assert np.max(np.abs(q[:, 1:] - q_held[1:])) < 1e-12, 'the transfer turns joint 1 only'
    assert np.all(np.diff(q[:, 0]) >= -1e-12), 'it turns away from sector s315, never back'
    from rki_manipulator.core.kinematics import frame_transforms
    radius = np.max(np.hypot(*frame_transforms(kr160, q_held)[:, :2, 3].T))
    assert np.max(np.abs([r.qd[0] for r in refs])) * radius <= 0.5 * 1.001
    assert job.station.name == 'B' and job.mode is JobMode.WORK
    drive(job, near_a, 1.0)
    assert job.status.reaction is Reaction.WORK_DISTANT and job.status.override == pytest.approx(0.2)
    drive(job, _state(2), 15.0)
    assert job.station.name == 'A' and job.mode is JobMode.WORK and job.transfers == 2


def test_unknown_position_gives_no_distant_work_and_no_avoidance(kr160, station_job, layout) -> None:
    """Level 3 not located (core mat, silent sensor): controlled stop and hold at A, no transfer."""
    job = SafeJob(kr160, station_job, layout)
    drive(job, _state(0), 0.3)
    drive(job, _state(3, ('s315',), located=False), 2.0)
    assert job.mode is JobMode.HOLD and job.status.reaction is Reaction.PROTECTIVE_STOP and job.transfers == 0
    assert 'unknown' in job.status.reason
    drive(job, _state(3, ('s_nowhere',)), 1.0)
    assert job.mode is JobMode.HOLD and 'no geometry' in job.status.reason


def test_blocked_station_b_makes_the_arm_turn_away_and_hold(kr160, station_job, layout) -> None:
    """Reaction (3): B is near a second person, so the arm at A turns away from the person at s045 (clockwise,
    within offset_range), increases the angular gap, then holds."""
    lay = ZoneLayout(layout.sectors, layout.stations, 1.6, 1.19, (math.radians(-30.0), math.radians(170.0)))
    job = SafeJob(kr160, station_job, lay, avoid_angle=math.radians(20.0))
    drive(job, _state(0), 0.3)
    st = _state(3, ('s045', 's135'))
    drive(job, st, 0.6)
    assert job.mode is JobMode.AVOID and job.status.reaction is Reaction.AVOID
    q1_start = job.q1
    refs = drive(job, st, 10.0)
    assert job.mode is JobMode.HOLD and job.status.reaction is Reaction.AVOID and job.retreats >= 1
    q1 = np.array([r.q[0] for r in refs])
    assert np.all(np.diff(q1) <= 1e-12), 'never turns back towards the person'
    assert q1_start - q1[-1] >= math.radians(20.0) - 1e-9
    assert job.offset == pytest.approx(math.radians(-30.0)), 'the retreats stop at the end of offset_range'
    drive(job, st, 2.0)
    assert job.retreats == 2 and job.mode is JobMode.HOLD


def test_avoidance_refused_when_turning_would_approach_another_person(kr160, station_job, layout) -> None:
    """Persons on both sides of the arm and no room: plain protective stop (hold), the refusal is named."""
    job = SafeJob(kr160, station_job, layout)
    drive(job, _state(0), 0.3)
    drive(job, _state(3, ('s045', 's315')), 1.0)
    assert job.mode is JobMode.HOLD and job.status.reaction is Reaction.PROTECTIVE_STOP and job.retreats == 0
    assert 'closer than' in job.status.reason or 'room' in job.status.reason


def test_transfer_stops_when_its_route_is_blocked(kr160, station_job, layout) -> None:
    """A person appearing ahead of the transfer stops it along the rotation (controlled, then hold)."""
    job = SafeJob(kr160, station_job, layout, transfer_speed=0.5)
    drive(job, _state(0), 0.3)
    drive(job, _state(3, ('s315',)), 3.0)
    assert job.mode is JobMode.TRANSFER
    refs = drive(job, _state(3, ('s315', 's090')), 2.0)
    assert job.mode is JobMode.HOLD and not refs[-1].qd.any()
    assert job.station is None


def test_estop_stops_the_transfer_fastest(kr160, station_job, layout) -> None:
    """The NOT-AUS during a transfer brings the rotation to rest and reports SHUTDOWN."""
    job = SafeJob(kr160, station_job, layout)
    drive(job, _state(0), 0.3)
    drive(job, _state(3, ('s315',)), 3.0)
    drive(job, _state(3, ('s315',), estop=True), 1.0)
    assert job.status.reaction is Reaction.SHUTDOWN and job.mode is JobMode.HOLD


def test_zone_layout_and_job_refuse_bad_input(kr160, station_job, layout) -> None:
    """Clearance beyond the sector radius, a station outside offset_range, NaN, an unknown start station."""
    with pytest.raises(InvalidInput, match='clearance'):
        ZoneLayout(_sectors(), layout.stations, 1.0, 1.2, (0.0, 3.0))
    with pytest.raises(InvalidInput, match='outside offset_range'):
        ZoneLayout(_sectors(), (Station('A', 0.0), Station('C', 3.0)), 1.6, 1.19, (0.0, 2.0))
    with pytest.raises(InvalidInput, match='offset'):
        Station('A', float('nan'))
    with pytest.raises(InvalidInput, match="unknown station 'Z'"):
        SafeJob(kr160, station_job, layout, start_station='Z')
    with pytest.raises(InvalidInput, match='joint-1 limits'):
        SafeJob(kr160, station_job, ZoneLayout(_sectors(), (Station('A', 0.0),), 1.6, 1.19, (0.0, math.radians(184))))
    job = SafeJob(kr160, station_job, layout)
    with pytest.raises(InvalidInput, match='dt'):
        job.step(_state(0), float('nan'))


def test_supervise_keeps_a_distant_arm_working_and_stops_a_near_one(layout) -> None:
    """supervise(): person far from the arm's station -> WORK_DISTANT at reduced speed; near, unknown pose or
    unlocated -> the monitor's protective stop."""
    span = (math.radians(-13.5), math.radians(13.5))
    b = math.radians(150.0)
    assert supervise(layout, span, _state(3, ('s315',)), b)[:2] == (Reaction.WORK_DISTANT, 0.2)
    assert supervise(layout, span, _state(3, ('s315',)), 0.0)[:2] == (Reaction.PROTECTIVE_STOP, 0.0)
    assert supervise(layout, span, _state(3, ('s315',)), float('nan'))[1] == 0.0
    assert supervise(layout, span, _state(3, ('s315',), located=False), b)[1] == 0.0
    assert supervise(layout, span, _state(3, ('s315',)), math.radians(80.0))[1] == 0.0     # between stations
    assert supervise(layout, span, _state(2), 0.0)[:2] == (Reaction.REDUCED_SPEED, 0.2)
