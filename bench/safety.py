"""Benchmark of the cell safety of Lecture 3.1 (intrusion levels, graded reactions) on the KR 160, core only.

Run from the repository root: ``.venv/bin/python bench/safety.py``.

The KR-160-class arm repeats the lecture-style path of ``bench/control.py``
(rounded rectangle, 1.5 m/s, 8 m/s^2, forward lap then the same lap
backwards, so the cycle closes) under the ``axis_feedforward`` controller on
the mismatched ``ArmSim`` at 1 kHz. Every control step the cell's sensors
(light curtain, three pressure mats, NOT-AUS; sampled every 5 ms) are read,
``SafetyMonitor.update`` classifies them, and ``TimeScaledTrajectory`` turns
the speed override into the joint reference. Scripted scenarios with a
walking person (and injected sensor faults) give the figures; see ``meta``
in ``bench/results/safety.json`` for every definition. Writes
``bench/results/safety.json`` and ``bench/results/safety.png``.
"""

from __future__ import annotations

import json
import math
import platform
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Optional

import numpy as np

REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(Path(__file__).resolve().parent))

from _png import Canvas, hstack, save_png  # noqa: E402
from rki_manipulator.core.control import make_controller  # noqa: E402
from rki_manipulator.core.kinematics import forward_kinematics_batch  # noqa: E402
from rki_manipulator.core.model import load_robot  # noqa: E402
from rki_manipulator.core.safety import (  # noqa: E402
    OverrideLimits,
    Reaction,
    SafetyConfig,
    SafetyMonitor,
    TimeScaledTrajectory,
)
from rki_manipulator.core.safety_zones import JobMode, SafeJob, Station, ZoneLayout, arm_half_width  # noqa: E402
from rki_manipulator.core.trajectory import (JointTrajectory, cartesian_to_joint, closed_cycle,  # noqa: E402
                                             lecture_test_path, smooth_timing)
from rki_sim_bridge.arm_core.arm_sim import ArmSim, ArmSimConfig  # noqa: E402
from rki_sim_bridge.arm_core.cell import PersonModel, RobotCell, SensorFault, Waypoint, build_cell  # noqa: E402

RESULTS = REPO / 'bench' / 'results'
DT = 1e-3
SPEED = 1.5            # [m/s], as bench/control.py
ACCELERATION = 8.0     # [m/s^2]
SEED_Q_DEG = (0.0, 20.0, 10.0, 0.0, 60.0, 0.0)
SIM_CONFIG = ArmSimConfig(payload_mass=20.0, payload_com=(0.0, 0.0, 0.1), mass_error=0.05, com_error=0.01,
                          motor_inertia_error=0.05, torque_constant_error=0.03, seed=1)
LIMITS = OverrideLimits()
SAFETY = dict(timeout=0.02, reduced_override=0.2, resume_delay=1.0, locate_grace=0.5, entry_window=5.0)
K_APPROACH = 1.6       # [m/s] approach speed of a walking person (ISO 13855)
SETTLE = 0.05          # [s] allowance for the arm lagging its braking reference
MOVING = 0.01          # [m/s] tool speed above which the arm counts as moving
STANDSTILL = 0.01      # [m/s] tool speed below which the arm counts as standing still
# Reactions (3) and (4): a second station on the far side of the robot, a sectorised working-area mat.
STATION_B_DEG = 150.0  # [deg] joint-1 offset of station B (the same job turned about joint 1)
OFFSET_RANGE_DEG = (0.0, 171.5)   # [deg] offsets of normal operation: A, the transfer, B, B's retreat to the limit
SECTORS = 8            # angular sectors of 45 deg, centred at 0, 45, ... deg
SECTOR_RADIUS = 1.6    # [m] inner radius of the sector mats; nearer the base: mat_work_core
JOB = dict(reduced_override=0.2, transfer_speed=0.3, transfer_acceleration=0.5, avoid_angle=math.radians(25.0))
WORK_MARGIN = 0.3      # [m] build_cell default: link thickness around the frames


@dataclass
class Scenario:
    """One scripted situation."""

    name: str
    description: str
    duration: float
    persons: list[PersonModel] = field(default_factory=list)
    estop: tuple[tuple[float, float], ...] = ()          # (press, release) [s]
    acks: tuple[float, ...] = ()                           # acknowledgement attempts [s]
    faults: tuple[SensorFault, ...] = ()
    expect: str = ''
    zones: bool = False                                    # two stations, sector mats, SafeJob (reactions 3, 4)

    @property
    def healthy(self) -> bool:
        return not self.faults

    def estop_pressed(self, t: float) -> bool:
        return any(a <= t < b for a, b in self.estop)


def inside_work_point(cell: RobotCell, start: tuple[float, float], goal: tuple[float, float], depth: float) -> tuple:
    """Point on the segment start -> goal that lies ``depth`` [m] inside the working area."""
    a, b = np.array(start), np.array(goal)
    for u in np.linspace(0.0, 1.0, 2001):
        p = a + u * (b - a)
        if cell.working_area.signed_distance(p) <= -depth:
            return float(p[0]), float(p[1])
    raise RuntimeError('the walk never gets that deep into the working area')


def scenarios(cell: RobotCell) -> list[Scenario]:
    (x0, y_open), (x1, _) = cell.opening
    xm = 0.5 * (x0 + x1)
    half = cell.fence.array[:, 0].max()
    out = (xm, y_open - 3.0)
    ex, ey = cell.estop_position
    work_pt = inside_work_point(cell, (xm, y_open + 0.4), (1.75, 0.0), 0.3)
    t0 = 0.5027          # start of the walks [s], off the 5 ms sensor grid so that latencies are not lucky
    s = [
        Scenario('nobody', 'nobody near the cell', 8.0, expect='level 0 throughout, full speed'),
        Scenario('walk_outside', 'a person walks along the outside of the fence, over the mat in front of the opening',
                 10.0, [PersonModel((-half - 1.0, y_open - 0.8), [Waypoint(half + 1.0, y_open - 0.8, 1.4)], t0)],
                 expect='level 1 (warning) while on the outer mat; never slower'),
        Scenario('enter_cell', 'a person enters through the opening and works in a corner outside the working area',
                 19.0, [PersonModel(out, [Waypoint(xm, y_open + 0.5, 1.4), Waypoint(-half + 0.8, y_open + 0.5, 1.2, 3.0),
                                          Waypoint(xm, y_open + 0.5, 1.2), Waypoint(*out, 1.4)], t0)],
                 expect='level 2: reduced speed while inside; no stop'),
        Scenario('enter_working_area', 'a person walks through the cell into the working area, stays 2 s, leaves',
                 17.0, [PersonModel(out, [Waypoint(xm, y_open + 0.4, 1.4), Waypoint(*work_pt, 1.4, 2.0),
                                          Waypoint(xm, y_open + 0.4, 1.4), Waypoint(*out, 1.4)], t0)],
                 expect='level 2 then 3: controlled stop before the person reaches the working area; resume'),
        Scenario('estop', 'a person outside presses the NOT-AUS for 1 s; acknowledgement tried while pressed, then after',
                 12.0, [PersonModel(out, [Waypoint(ex, ey - 0.4, 1.4, 6.0), Waypoint(*out, 1.4)], t0)],
                 estop=((4.0027, 5.0027),), acks=(4.5, 6.0),
                 expect='shutdown (fastest controlled stop), latched; first ack refused, second accepted; resume'),
        Scenario('silent_sensor', 'the working-area mat falls silent for 3 s, nobody near the cell', 10.0,
                 faults=(SensorFault('mat_work', 'silent', 3.0, 6.0),),
                 expect='stale reported after the timeout, treated as pressed: stop; resume when it reports again'),
        Scenario('contradiction_fence_climb', 'a person climbs over the fence (curtain clear) onto the cell mat, '
                 'walks inside along the fence and leaves through the opening', 18.0,
                 [PersonModel((half + 1.0, 1.2), [Waypoint(half + 0.4, 1.2, 1.2), Waypoint(half - 0.12, 1.2, 0.3, 1.0),
                                                  Waypoint(half - 0.12, y_open + 0.5, 1.2),
                                                  Waypoint(xm, y_open + 0.5, 1.2), Waypoint(*out, 1.4)], t0)],
                 expect='mat pressed without curtain crossing: contradiction reported, person assumed: level 2'),
        Scenario('contradiction_dead_mat', 'the cell mat is dead (stuck clear); a person enters through the opening',
                 16.0, [PersonModel(out, [Waypoint(xm, y_open + 0.5, 1.4), Waypoint(-1.5, y_open + 0.5, 1.2, 2.0),
                                          Waypoint(xm, y_open + 0.5, 1.2), Waypoint(*out, 1.4)], t0)],
                 faults=(SensorFault('mat_cell', 'stuck_clear'),),
                 expect='curtain crossed but no mat locates the person: contradiction, level 3 stop until the '
                        'outer mat locates them'),
    ]
    return s


def zone_scenarios(cell: RobotCell) -> list[Scenario]:
    """Scenarios of the reactions (3) and (4) on the two-station cell with sector mats."""
    (x0, y_open), (x1, _) = cell.opening
    xm = 0.5 * (x0 + x1)
    out = (xm, y_open - 3.0)
    door = (xm, y_open + 0.4)
    fixture = (1.9, -1.2)          # beside station A, on mat_work_315, outside the working area
    t0 = 0.5027
    around = [Waypoint(2.6, 0.3, 1.0), Waypoint(1.6, 2.1, 1.0), Waypoint(0.2, 2.6, 1.0, 5.0),
              Waypoint(1.6, 2.1, 1.0), Waypoint(2.6, 0.3, 1.0), Waypoint(*fixture, 1.0)]
    return [
        Scenario('distant_work', 'a person walks to a fixture beside station A and waits there; once the arm works '
                 'at station B they walk into A\'s working area, stay 4 s and leave the cell', 56.0,
                 [PersonModel(out, [Waypoint(*door, 1.4), Waypoint(*fixture, 1.4, 21.0),
                                    Waypoint(1.75, -0.3, 1.0, 4.0), Waypoint(*fixture, 1.0),
                                    Waypoint(*door, 1.4), Waypoint(*out, 1.4)], t0)],
                 expect='reaction (4): controlled stop at A, turn away to station B, work there at reduced speed '
                        'while the person is in A\'s area; back to A after they left', zones=True),
        Scenario('avoid', 'as distant_work, but while the arm works at B the person walks around the robot to a point '
                 'between A and B, stays 5 s, and walks back and out', 64.0,
                 [PersonModel(out, [Waypoint(*door, 1.4), Waypoint(*fixture, 1.4, 20.0)] + around
                              + [Waypoint(*door, 1.4), Waypoint(*out, 1.4)], t0)],
                 expect='reaction (4) to B, then at B the person comes near: controlled stop; A is blocked, so '
                        'reaction (3): turn away from the person to the joint limit, hold; back to B, then to A',
                 zones=True),
        Scenario('distant_unlocated', 'a sector mat behind the robot falls silent for 8 s while a person walks to the '
                 'fixture beside station A', 22.0,
                 [PersonModel(out, [Waypoint(*door, 1.4), Waypoint(*fixture, 1.4, 30.0)], t0)],
                 faults=(SensorFault('mat_work_180', 'silent', 2.0, 10.0),),
                 expect='position unknown: protective stop at A, no transfer and no avoidance while the sensor is '
                        'silent; transfer to B once it reports again', zones=True),
    ]


def points_in_polygon(pts: np.ndarray, poly: np.ndarray) -> np.ndarray:
    """Vectorised even-odd test, pts (m, 2), poly (k, 2) -> bool (m,)."""
    x, y = pts[:, 0][:, None], pts[:, 1][:, None]
    x0, y0 = poly[:, 0][None, :], poly[:, 1][None, :]
    x1, y1 = np.roll(poly[:, 0], -1)[None, :], np.roll(poly[:, 1], -1)[None, :]
    with np.errstate(divide='ignore', invalid='ignore'):
        cond = ((y0 > y) != (y1 > y)) & (x < x0 + (y - y0) * (x1 - x0) / (y1 - y0))
    return (np.count_nonzero(cond, axis=1) % 2) == 1


def path_distance(tool: np.ndarray, tau: np.ndarray, path: np.ndarray, window: int = 40) -> np.ndarray:
    """Distance of tool points (m, 3) to the polyline ``path`` near the sample index tau / dt [m]."""
    m = path.shape[0]
    k = np.rint(tau / DT).astype(int)
    offs = np.arange(-window, window)
    i0 = np.clip(k[:, None] + offs[None, :], 0, m - 2)
    a, b = path[i0], path[i0 + 1]
    d = b - a
    den = np.maximum(np.einsum('ijk,ijk->ij', d, d), 1e-30)
    u = np.clip(np.einsum('ijk,ijk->ij', tool[:, None, :] - a, d) / den, 0.0, 1.0)
    foot = a + u[..., None] * d
    return np.min(np.linalg.norm(tool[:, None, :] - foot, axis=2), axis=1)


def run_scenario(robot, cycle: JointTrajectory, cell: RobotCell, sc: Scenario, d_prot: float,
                 layout: Optional[ZoneLayout] = None) -> dict:
    n_steps = int(round(sc.duration / DT))
    sim = ArmSim(robot, SIM_CONFIG, q0=cycle.q[0], qd0=cycle.qd[0])
    ctrl = make_controller('axis_feedforward', robot, design_q=cycle.q[0])
    ctrl.check_trajectory(cycle)
    ctrl.reset()
    monitor = SafetyMonitor(SafetyConfig(cell.sensor_specs(), **SAFETY))
    job = SafeJob(robot, cycle, layout, LIMITS, **JOB) if layout is not None else None
    scaled = job.work if job is not None else TimeScaledTrajectory(cycle, LIMITS, cyclic=True)
    modes = list(JobMode)
    mode_rec = np.zeros(n_steps, dtype=int)                 # index into JobMode (WORK for the plain replay)
    offset_rec = np.zeros(n_steps)
    away_rec = np.zeros(n_steps, dtype=bool)                # working at a station other than home
    q_true = np.empty((n_steps, 6))
    q_ref = np.empty((n_steps, 6))
    s_rec, sd_rec, tau_rec = np.empty(n_steps), np.empty(n_steps), np.empty(n_steps)
    level, target = np.empty(n_steps, dtype=int), np.empty(n_steps)
    hold_rec, estop_rec = np.zeros(n_steps, dtype=bool), np.zeros(n_steps, dtype=bool)
    person = np.full((n_steps, 2), np.nan)
    states = []
    acks = []
    sat = 0
    per_k = int(round(cell.sensor_period / DT))
    readings: dict = {}
    acks_left = list(sc.acks)
    wall = time.perf_counter()
    safety_us = []
    for k in range(n_steps):
        t = k * DT
        if k % per_k == 0:
            readings = cell.read_sensors(t, sc.persons, sc.estop_pressed(t), sc.faults)
        t0 = time.perf_counter()
        state = monitor.update(t, readings)
        if acks_left and t >= acks_left[0] - 1e-12:
            acks_left.pop(0)
            res = monitor.acknowledge(t)
            acks.append({'t_s': round(t, 3), 'accepted': res.accepted, 'reason': res.reason})
            state = monitor.update(t, readings)
        if job is None:
            ref = scaled.reference() if k == 0 else scaled.step(state.speed_override, DT, emergency=state.estop_latched)
            act, st_reaction, st_reason, st_target = scaled, state.reaction, state.reason, state.speed_override
        else:
            ref = job.reference() if k == 0 else job.step(state, DT)
            act, st_reaction, st_reason, st_target = job.active, job.status.reaction, job.status.reason, \
                job.status.override
            if k == 0:                                      # not stepped yet: the monitor's view
                act, st_reaction, st_reason, st_target = job.work, state.reaction, state.reason, state.speed_override
            mode_rec[k] = modes.index(job.status.mode if k else JobMode.WORK)
            offset_rec[k] = job.offset
            away_rec[k] = job.station is not None and job.station is not job.home
        safety_us.append((time.perf_counter() - t0) * 1e6)
        reading = sim.read_sensors()
        q_true[k] = sim.q
        out = ctrl.step(t, reading.q, reading.qd, ref)
        sim.step(out.command, out.mode)
        sat += int(out.saturated)
        q_ref[k] = ref.q
        s_rec[k], sd_rec[k], tau_rec[k] = act.override, act.override_rate, scaled.tau
        level[k], target[k] = state.level, st_target
        hold_rec[k], estop_rec[k] = act.holding, state.estop_latched
        if sc.persons:
            person[k] = sc.persons[0].position(t)
        key = (st_reaction, state.level, state.stale, state.contradictions, mode_rec[k], st_target)
        if not states or key != states[-1][1:5] + states[-1][6:8]:
            states.append((k, st_reaction, state.level, state.stale, state.contradictions, st_reason, mode_rec[k],
                           st_target))
    wall = time.perf_counter() - wall

    tool = forward_kinematics_batch(robot, q_true)[:, :3, 3]
    tool_ref = forward_kinematics_batch(robot, q_ref)[:, :3, 3]
    speed = np.zeros(n_steps)
    speed[1:] = np.linalg.norm(np.diff(tool, axis=0), axis=1) / DT
    track = np.linalg.norm(tool - tool_ref, axis=1)
    working = mode_rec == modes.index(JobMode.WORK)
    rotating = (mode_rec == modes.index(JobMode.TRANSFER)) | (mode_rec == modes.index(JobMode.AVOID))
    # the job at a station is the lecture path turned by the station offset: compare in the station's frame
    c, sn = np.cos(-offset_rec), np.sin(-offset_rec)
    tool_job = np.stack([c * tool[:, 0] - sn * tool[:, 1], sn * tool[:, 0] + c * tool[:, 1], tool[:, 2]], axis=1)
    on_path = path_distance(tool_job, tau_rec, cycle.position)
    holding_job = mode_rec == modes.index(JobMode.HOLD)
    slowed = (s_rec < 1.0 - 1e-12) & (working | holding_job)
    # person ground truth
    has_p = bool(sc.persons)
    in_work = points_in_polygon(person, cell.working_area.array) if has_p else np.zeros(n_steps, dtype=bool)
    in_cell = points_in_polygon(person, cell.fence.array) if has_p else np.zeros(n_steps, dtype=bool)
    dist_xy = np.linalg.norm(tool[:, :2] - person, axis=1) if has_p else np.full(n_steps, np.inf)
    violations = int(np.count_nonzero(in_work & (dist_xy < d_prot) & (speed > MOVING)))
    moving = speed > MOVING
    min_dist_moving = float(np.min(dist_xy[moving & in_cell])) if has_p and np.any(moving & in_cell) else None

    # stop / slow-down events: the override target drops
    events = []
    for k in range(1, n_steps):      # (a change of the active motion - job, transfer, retreat - is no drop)
        if target[k] < target[k - 1] and mode_rec[k] == mode_rec[k - 1]:
            events.append(k)
    ev_rows = []
    false_stops = false_reductions = return_stops = 0
    for k in events:
        kind = 'stop' if target[k] == 0.0 else 'reduce'
        st = monitor_state_at(states, k)
        cause, k_phys = classify_cause(cell, sc, st, k, estop_rec[k])
        k_brake = next((j for j in range(k, n_steps) if sd_rec[j] < 0.0), None)
        row = {'t_command_s': round(k * DT, 3), 'kind': kind, 'cause': cause, 'reason': st[5]}
        if k_phys is not None:
            row['t_event_s'] = round(k_phys * DT, 3)
        if k_brake is not None and k_phys is not None:
            row['latency_ms'] = (k_brake - k_phys) * DT * 1e3
        if kind == 'stop':
            k_zero = next((j for j in range(k, n_steps) if hold_rec[j]), None)
            k_still = next((j for j in range(k, n_steps) if speed[j] < STANDSTILL), None)
            base = k_phys if k_phys is not None else k
            if k_zero is not None:
                row['reference_zero_ms'] = (k_zero - base) * DT * 1e3
            if k_still is not None:
                row['standstill_ms'] = (k_still - base) * DT * 1e3
                row['tool_speed_at_command_m_s'] = float(speed[k])
                row['braking_distance_mm'] = float(np.sum(speed[k:k_still]) * DT * 1e3)
        entering = has_p and any(c.interrupted(person[k], sc.persons[0].body_radius) for c in cell.curtains)
        at_fence = has_p and cell.fence.signed_distance(person[k]) < sc.persons[0].body_radius
        nobody_in_cell = not (has_p and (in_cell[k] or entering or at_fence))
        if cause == 'return_home':
            return_stops += 1
        elif sc.healthy and nobody_in_cell and cause != 'estop':
            if kind == 'stop':
                false_stops += 1
            else:
                false_reductions += 1
        row['person_in_cell'] = not nobody_in_cell
        ev_rows.append(row)
    nominal = ~slowed & ~rotating
    zone_rows = {}
    if job is not None:
        vel = np.zeros((n_steps, 2))
        vel[1:] = np.diff(tool[:, :2], axis=0) / DT
        rel = tool[:, :2] - person
        u = rel / np.maximum(np.linalg.norm(rel, axis=1), 1e-9)[:, None]
        approach = -np.einsum('ij,ij->i', vel, u)                 # > 0: the arm moves towards the person
        avoiding = mode_rec == modes.index(JobMode.AVOID)
        rot_m = rotating & moving & in_cell
        near = rot_m & (dist_xy < 2.0 * layout.clearance)
        zone_rows = {
            'transfers': job.transfers, 'retreats': job.retreats,
            'time_distant_work_s': float(np.count_nonzero(working & away_rec & (s_rec > 0.0)) * DT),
            'time_transfer_s': float(np.count_nonzero(mode_rec == modes.index(JobMode.TRANSFER)) * DT),
            'time_avoid_s': float(np.count_nonzero(avoiding) * DT),
            'min_distance_tool_person_rotation_m': float(dist_xy[rot_m].min()) if rot_m.any() else None,
            'min_distance_tool_person_avoid_m': (float(dist_xy[avoiding & moving].min())
                                                 if np.any(avoiding & moving) else None),
            'robot_approach_speed_near_max_m_s': float(approach[near].max()) if near.any() else None,
            'tracking_deviation_rotation_mm': float(track[rotating].max() * 1e3) if rotating.any() else None,
            'return_stops': return_stops,
            'avoid_distance_start_end_m': [[float(dist_xy[a]), float(dist_xy[b - 1])] for a, b in _runs(avoiding)],
        }
    return {
        'name': sc.name, 'description': sc.description, 'expect': sc.expect, 'duration_s': sc.duration,
        'healthy_sensors': sc.healthy,
        'faults': [f'{f.sensor}: {f.kind} from {f.t_start} s to {f.t_end} s' for f in sc.faults],
        'max_level': int(level.max()),
        'reactions': sorted({Reaction(st[1]).name for st in states}),
        'stale_reported': sorted({n for st in states for n in st[3]}),
        'contradictions_reported': sorted({c for st in states for c in st[4]}),
        'events': ev_rows, 'acknowledgements': acks,
        'violations': violations, 'false_stops': false_stops, 'false_reductions': false_reductions,
        'min_distance_tool_person_moving_m': min_dist_moving,
        'time_slowed_s': float(np.count_nonzero(slowed) * DT),
        'time_holding_s': float(np.count_nonzero(hold_rec) * DT),
        'laps': scaled.laps,
        'path_deviation_slowed_mm': float(on_path[slowed].max() * 1e3) if slowed.any() else None,
        'tracking_deviation_slowed_mm': float(track[slowed].max() * 1e3) if slowed.any() else None,
        'tracking_deviation_nominal_mm': float(track[nominal].max() * 1e3) if nominal.any() else None,
        'saturated_steps': sat, 'controller_fault': ctrl.fault,
        'safety_step_us_median': float(np.median(safety_us)),
        'safety_step_us_p99': float(np.percentile(safety_us, 99)),
        'wall_s': wall,
        'state_changes': [dict({'t_s': round(st[0] * DT, 3), 'level': st[2], 'reaction': Reaction(st[1]).name,
                                'reason': st[5]}, **({'mode': modes[st[6]].value} if job is not None else {}))
                          for st in states],
        **zone_rows,
        '_trace': {'person': person, 'tool': tool, 'zones': job is not None},
    }


def _runs(mask: np.ndarray) -> list[tuple[int, int]]:
    """(start, end) index pairs of the True runs of a boolean array."""
    d = np.diff(np.concatenate([[0], mask.astype(int), [0]]))
    return list(zip(np.flatnonzero(d == 1), np.flatnonzero(d == -1)))


def monitor_state_at(states: list, k: int) -> tuple:
    """The recorded state change in effect at step k."""
    cur = states[0]
    for st in states:
        if st[0] > k:
            break
        cur = st
    return cur


def classify_cause(cell: RobotCell, sc: Scenario, st: tuple, k: int, estop: bool) -> tuple[str, Optional[int]]:
    """Cause of an override drop at step k and the step of the physical event (None if by design delayed)."""
    if estop:
        press = next((a for a, b in sc.estop if a <= k * DT + 1e-9), None)
        return 'estop', None if press is None else int(round(press / DT))
    if st[3]:
        fault = next((f for f in sc.faults if f.kind == 'silent' and f.sensor in st[3]), None)
        return 'silent_sensor', None if fault is None else int(round(fault.t_start / DT))
    if any('no sensor reports' in c for c in st[4]):
        return 'contradiction_unlocated', None
    if 'to return to station' in st[5]:
        return 'return_home', None
    names = [n for n in cell.sensor_names if n in st[5]]
    # physical event: walk back until the triggering sensor is physically inactive; with several named sensors
    # (occupied sectors) the one that became active last triggered (the others were active > 200 ms before)
    onsets = []
    for n in names:
        j = k
        while j > 0 and j > k - 200:
            raw = cell.raw_states(sc.persons, (j - 1) * DT, sc.estop_pressed((j - 1) * DT))
            if not raw.get(n, False):
                onsets.append(j)
                break
            j -= 1
    j = max(onsets) if onsets else max(k - 200, 0)
    return 'intrusion' + (' (contradiction)' if st[4] else ''), j


def draw(cell: RobotCell, cycle: JointTrajectory, traces: dict, path: Path, zcell: Optional[RobotCell] = None,
         layout: Optional[ZoneLayout] = None) -> None:
    left = draw_panel(cell, cycle, {k: v for k, v in traces.items() if not v.get('zones')})
    if zcell is None or not any(v.get('zones') for v in traces.values()):
        save_png(path, left)
        return
    right = draw_panel(zcell, cycle, {k: v for k, v in traces.items() if v.get('zones')}, layout)
    save_png(path, hstack([left, right]))


def draw_panel(cell: RobotCell, cycle: JointTrajectory, traces: dict, layout: Optional[ZoneLayout] = None):
    half = float(cell.fence.array[:, 0].max())
    cv = Canvas((-half - 1.5, -half - 3.5, half + 1.5, half + 1.0), width=720)
    cv.polygon(cell.fence.array, (232, 232, 232))                       # cell mat
    work_mats = [m for m in cell.mats if m.zone.name == 'WORKING']
    for i, m in enumerate(work_mats):                                   # working-area mat(s) (level 3)
        if m.sector:
            cv.polygon(m.polygon.array, (255, 214, 170) if i % 2 else (255, 226, 196))
        else:
            cv.polygon(m.polygon.array, (250, 196, 150) if len(work_mats) > 1 else (255, 214, 170))
    cv.polygon(cell.working_area.array, (255, 170, 120))                # working area
    outer = next(m for m in cell.mats if m.name == 'mat_outer').polygon.array
    cv.polygon(outer, (255, 245, 170))                                  # outer mat (level 1)
    ang = np.linspace(0.0, 2.0 * math.pi, 200)
    cv.polyline(cell.motion_radius * np.stack([np.cos(ang), np.sin(ang)], 1), (120, 120, 120))
    f = cell.fence.array
    for a, b in zip(f, np.roll(f, -1, axis=0)):
        cv.line(a, b, (0, 0, 0), 3)
    (o0, o1) = cell.opening
    cv.line(np.array(o0), np.array(o1), (255, 255, 255), 3)
    cv.line(np.array(o0), np.array(o1), (220, 0, 0), 1)                 # light curtain
    ex, ey = cell.estop_position
    cv.polygon(np.array([[ex - .12, ey - .12], [ex + .12, ey - .12], [ex + .12, ey + .12], [ex - .12, ey + .12]]),
               (220, 0, 0))
    for m in work_mats:                                                 # sector edges
        if m.span is not None:
            for a in m.span:
                d = np.array([math.cos(a), math.sin(a)])
                cv.line(cell.sector_radius * d, 3.3 * d, (150, 110, 80), 1)
    cv.polyline(cycle.position[::5, :2], (0, 70, 200), 2)             # tool path
    if layout is not None:
        for st in layout.stations[1:]:
            c, sn = math.cos(st.offset), math.sin(st.offset)
            p = cycle.position[::5, :2]
            cv.polyline(np.stack([c * p[:, 0] - sn * p[:, 1], sn * p[:, 0] + c * p[:, 1]], 1), (130, 0, 160), 2)
    colors = [(0, 150, 0), (150, 0, 150), (0, 150, 150), (160, 90, 0), (90, 90, 200), (200, 0, 90)]
    i = 0
    for name, tr in traces.items():
        p = tr['person']
        if np.all(np.isnan(p)):
            continue
        cv.polyline(p[::50], colors[i % len(colors)], 2)
        i += 1
    base = np.array([[-.15, -.15], [.15, -.15], [.15, .15], [-.15, .15]])
    cv.polygon(base, (0, 0, 0))
    return cv.img


def zone_cell(robot, cycle: JointTrajectory, d_prot: float, foot_radius: float = 0.1) -> tuple[RobotCell, ZoneLayout]:
    """The cell of the two-station job with sector mats, and its ZoneLayout.

    The working area covers the job at every joint-1 offset of normal operation
    (station A at 0, the transfer, station B, B's retreat to the joint limit).
    """
    lo, hi = (math.radians(x) for x in OFFSET_RANGE_DEG)
    offsets = np.append(np.arange(lo, hi, math.radians(3.0)), hi)
    base = cycle.q[::40]
    qs = np.concatenate([base + np.outer(np.ones(len(base)), [o, 0.0, 0.0, 0.0, 0.0, 0.0]) for o in offsets])
    cell = build_cell(robot, qs, work_margin=WORK_MARGIN, sectors=SECTORS, sector_radius=SECTOR_RADIUS)
    layout = ZoneLayout(cell.sectors(), (Station('A', 0.0), Station('B', math.radians(STATION_B_DEG))),
                        SECTOR_RADIUS, d_prot + WORK_MARGIN + foot_radius, (lo, hi), arm_half_width(robot, cycle.q[::20]))
    return cell, layout


def main() -> int:
    robot = load_robot('kr160')
    lap_path = lecture_test_path(width=0.8, depth=0.6, corner_radius=0.25)
    timing = smooth_timing(lap_path.length, SPEED, ACCELERATION, dwell=0.1)
    lap = cartesian_to_joint(robot, lap_path, timing, np.radians(SEED_Q_DEG))
    cycle = closed_cycle(lap)
    cycle.validate(robot)
    cell = build_cell(robot, cycle.q)
    t_detect = cell.sensor_period + DT
    t_brake = LIMITS.stop.ramp_time(1.0)
    body = 0.25
    d_prot = body + K_APPROACH * (t_detect + t_brake + SETTLE)
    guard = next(m for m in cell.mats if m.name == 'mat_work')
    control = json.loads((RESULTS / 'control.json').read_text())
    ref_dev = float(control['structures']['axis_feedforward']['max_mm'])

    zcell, layout = zone_cell(robot, cycle, d_prot)
    only = set(sys.argv[1:])
    rows, traces = [], {}
    for sc in scenarios(cell) + zone_scenarios(zcell):
        if only and sc.name not in only:
            continue
        row = run_scenario(robot, cycle, zcell if sc.zones else cell, sc, d_prot, layout if sc.zones else None)
        traces[sc.name] = row.pop('_trace')
        rows.append(row)

    intrusion_lat = [e['latency_ms'] for r in rows for e in r['events']
                     if 'latency_ms' in e and e['kind'] == 'stop' and e['cause'] in ('estop',)
                     or ('latency_ms' in e and e['kind'] == 'stop' and e['cause'].startswith('intrusion'))]
    design_lat = {f'{r["name"]}:{e["cause"]}': e.get('latency_ms') for r in rows for e in r['events']
                  if e['kind'] == 'stop' and e['cause'] in ('silent_sensor', 'contradiction_unlocated')}
    ref_zero = [e['reference_zero_ms'] for r in rows for e in r['events'] if 'reference_zero_ms' in e]
    still = [e['standstill_ms'] for r in rows for e in r['events'] if 'standstill_ms' in e]
    path_dev = max(r['path_deviation_slowed_mm'] for r in rows if r['path_deviation_slowed_mm'] is not None)
    track_dev = max(r['tracking_deviation_slowed_mm'] for r in rows if r['tracking_deviation_slowed_mm'] is not None)
    violations = sum(r['violations'] for r in rows)
    false_stops = sum(r['false_stops'] for r in rows)
    stop_latency = max(intrusion_lat) if intrusion_lat else None
    zrows = [r for r in rows if 'transfers' in r]

    def _vals(key):
        return [r[key] for r in zrows if r.get(key) is not None]
    approach = _vals('robot_approach_speed_near_max_m_s')
    reactions_34 = {
        'scenarios': [r['name'] for r in zrows],
        'time_distant_work_s': sum(_vals('time_distant_work_s')),
        'time_distant_work_s_per_scenario': {r['name']: r['time_distant_work_s'] for r in zrows},
        'transfers': sum(_vals('transfers')), 'retreats': sum(_vals('retreats')),
        'min_distance_tool_person_rotation_m': min(_vals('min_distance_tool_person_rotation_m'), default=None),
        'min_distance_tool_person_avoid_m': min(_vals('min_distance_tool_person_avoid_m'), default=None),
        'avoid_distance_start_end_m': [x for r in zrows for x in r['avoid_distance_start_end_m']],
        'robot_approach_speed_near_max_m_s': max(approach) if approach else None,
        'tracking_deviation_rotation_mm': max(_vals('tracking_deviation_rotation_mm'), default=None),
        'return_stops': sum(_vals('return_stops')),
        'clearance_m': layout.clearance, 'min_gap_deg': math.degrees(layout.min_gap),
    }
    targets = {'violations': 0, 'stop_latency_ms_max': 10.0, 'path_deviation_under_override_mm_max': ref_dev,
               'false_stops': 0}
    result = {
        'scenarios': rows,
        'violations': violations,
        'stop_latency_ms': stop_latency,
        'stop_latency_ms_per_event': intrusion_lat,
        'reference_zero_ms_max': max(ref_zero) if ref_zero else None,
        'standstill_ms_max': max(still) if still else None,
        'by_design_detection_delays_ms': design_lat,
        'path_deviation_under_override_mm': path_dev,
        'tracking_deviation_under_override_mm': track_dev,
        'false_stops': false_stops,
        'false_reductions': sum(r['false_reductions'] for r in rows),
        'protective_distance_m': d_prot,
        'reactions_3_4': reactions_34,
        'targets': targets,
        'targets_met': {
            'violations': violations == 0,
            'stop_latency_ms': stop_latency is not None and stop_latency <= targets['stop_latency_ms_max'],
            'path_deviation_under_override_mm': path_dev <= ref_dev,
            'tracking_deviation_under_override_mm (stricter, same measure as control.json)': track_dev <= ref_dev,
            'false_stops': false_stops == 0,
            'reaction_4_distant_work_done (time_distant_work_s > 0)': reactions_34['time_distant_work_s'] > 0.0,
            'reaction_3_avoidance_done (retreats > 0)': reactions_34['retreats'] > 0,
            'rotations_never_approach_a_near_person (robot_approach_speed_near_max_m_s <= 0.01)':
                reactions_34['robot_approach_speed_near_max_m_s'] is not None
                and reactions_34['robot_approach_speed_near_max_m_s'] <= 0.01,
        },
        'meta': {
            'command': '.venv/bin/python bench/safety.py',
            'robot': 'kr160', 'controller': 'axis_feedforward', 'dt_s': DT,
            'job': (f'lecture_test_path(width=0.8, depth=0.6, corner_radius=0.25) at {SPEED} m/s, {ACCELERATION} m/s^2, '
                    f'dwell 0.1 s; forward lap then the lap backwards, cycle {cycle.duration:.3f} s, repeated'),
            'sim': {k: getattr(SIM_CONFIG, k) for k in SIM_CONFIG.__dataclass_fields__},
            'cell': {'fence_half_size_m': float(cell.fence.array[:, 0].max()), 'opening': cell.opening,
                     'motion_radius_m': cell.motion_radius, 'working_area_vertices': len(cell.working_area.vertices),
                     'working_area_m2': cell.working_area.area, 'mat_work_m2': guard.polygon.area,
                     'guard_margin': 'mat_work = working area widened by 0.8 m (>= protective distance minus body '
                                     'radius), so level 3 is detected before the person reaches the working area',
                     'sensor_period_s': cell.sensor_period, 'estop_position': cell.estop_position},
            'safety_config': SAFETY,
            'override_limits': {k: {'rate_1_s': getattr(LIMITS, k).rate, 'jerk_1_s2': getattr(LIMITS, k).jerk,
                                    'full_ramp_s': getattr(LIMITS, k).ramp_time(1.0)}
                                for k in ('normal', 'stop', 'emergency')},
            'protective_distance': (f'd_p = r_body + K (t_detect + t_brake + t_settle) = {body} + {K_APPROACH} '
                                    f'({t_detect:.3f} + {t_brake:.3f} + {SETTLE}) = {d_prot:.3f} m (ISO 13855 form; '
                                    't_detect = sensor period + one control step, t_brake = stop ramp from s = 1)'),
            'violations': (f'control steps in which the person (centre) is inside the working area AND the horizontal '
                           f'distance flange-person < d_p AND the flange moves faster than {MOVING} m/s; a standing '
                           'arm next to the person is not counted'),
            'stop_latency_ms': ('max over stop events caused by an intrusion (mat/curtain) or the NOT-AUS of: time from '
                                'the physical event (first 1 ms step in which the person\'s disc touches the triggering '
                                'sensor, or the button press) to the first control step in which the override rate s\' '
                                'is negative, i.e. the stop command is issued and the reference starts braking. It '
                                'includes the sensor sampling (5 ms). It is NOT the time to zero reference velocity: '
                                'see reference_zero_ms_max (same start, until s = 0 and s\' = 0, hold engaged) and '
                                'standstill_ms_max (until the measured flange speed < 0.01 m/s)'),
            'by_design_detection_delays_ms': ('stops whose trigger is delayed on purpose: a silent sensor is detected '
                                              'after the timeout (event = fault start); an unlocated person after '
                                              'locate_grace (no physical event; null)'),
            'path_deviation_under_override_mm': ('max over all steps with s < 1 (slowing, reduced, braking, holding, '
                                                 'resuming) of the distance of the true flange position to the '
                                                 'geometric path (polyline of p_soll samples near tau)'),
            'tracking_deviation_under_override_mm': ('max over the same steps of |p(q_true) - p(q_ref(tau(t)))|, the '
                                                     'measure of control.json (there against p_soll(t))'),
            'reference': f'bench/results/control.json axis_feedforward max_mm = {ref_dev:.4f} (same plant and path)',
            'false_stops': ('stop events (override target drops to 0) not caused by the NOT-AUS, in scenarios with '
                            'healthy sensors, while no person is inside the fence; stops caused by injected faults '
                            'are fail-safe by design and listed per scenario'),
            'estop': ('NOT-AUS = stop category 1 in spirit: fastest controlled stop along the path, then the position '
                      'hold (brakes/drive power-off are not modelled); latched until acknowledged'),
            'png': ('bench/results/safety.png, left panel: the single-station cell of the first scenarios; right '
                    'panel: the two-station cell (zones = true) with the sector mats (alternating light orange '
                    'shades, thin lines = sector edges), the core mat (darker), station B\'s path (purple) and the '
                    'walks of the zone scenarios. Colours: grey = cell mat inside the fence, light orange = working-area mat '
                    '(level 3), orange = working area, yellow = outer mat, grey circle = full motion area, black = '
                    'fence, red line = light curtain in the opening, red square = NOT-AUS, blue = tool path, coloured '
                    'polylines = the persons\' walks (one per scenario with a person), black square = robot base'),
            'safety_step_us': ('wall time of SafetyMonitor.update + TimeScaledTrajectory.step per control step '
                               '(median, p99 per scenario); the machine is shared, so p99 contains scheduling noise'),
            'person_in_cell': ('ground truth at the event: the person centre inside the fence, or the body disc touching the '
                               'curtain or reaching over the fence line'),
            'zones': {
                'cell': ('scenarios with zones = true run on a second cell: the job at station A (offset 0) and '
                         f'station B (joint 1 turned by {STATION_B_DEG} deg, the far side of the robot); working area = '
                         f'the job at every joint-1 offset in {list(OFFSET_RANGE_DEG)} deg (A, the transfer, B and '
                         f'B\'s retreat to the joint limit), widened by {WORK_MARGIN} m; mat_work split into '
                         f'{SECTORS} sector mats of {360 // SECTORS} deg beyond {SECTOR_RADIUS} m of the base axis '
                         '(mat_work_<centre deg>) and mat_work_core nearer the base (no sector: position unknown)'),
                'working_area_m2': zcell.working_area.area,
                'sectors': [m.name for m in zcell.mats if m.sector],
                'layout': {'stations_deg': {st.name: math.degrees(st.offset) for st in layout.stations},
                           'sector_radius_m': layout.sector_radius,
                           'clearance_m': f'd_p + link margin + foot radius = {d_prot:.3f} + {WORK_MARGIN} + 0.1 = '
                                          f'{layout.clearance:.3f}',
                           'min_gap_deg': (f'asin(clearance / sector_radius) = {math.degrees(layout.min_gap):.1f}: the '
                                           'angular gap between the arm and an occupied sector that keeps the floor '
                                           'distance >= clearance'),
                           'arm_half_width_deg': math.degrees(layout.arm_half_width),
                           'offset_range_deg': list(OFFSET_RANGE_DEG)},
                'job': {k: (math.degrees(v) if k == 'avoid_angle' else v) for k, v in JOB.items()},
                'time_distant_work_s': ('steps in which the job runs (override > 0) at a station other than the home '
                                        'station A'),
                'min_distance_tool_person_rotation_m': ('min horizontal flange-person distance while the arm turns '
                                                        '(transfer or retreat) and moves faster than 0.01 m/s'),
                'robot_approach_speed_near_max_m_s': ('max over transfer/retreat steps with the person within 2 x '
                                                      'clearance of the flange of -v_flange . u, u the unit vector '
                                                      'person -> flange: > 0 would mean the arm moves towards the '
                                                      'person (their own walking is not counted)'),
                'avoid_distance_start_end_m': 'flange-person distance at the start and the end of every retreat',
                'events': ('override drops within one motion (a change between job, transfer and retreat is no '
                           'drop); a stop at B to return to A (cause return_home, the person has left) is a planned '
                           'stop of reaction (4), counted as return_stops, not as a false stop'),
                'path_deviation': ('work and hold steps only: the flange, turned back by the station offset, against '
                                   'the lecture path; the rotations are reported as tracking_deviation_rotation_mm'),
            },
            'python': sys.version.split()[0], 'numpy': np.__version__, 'platform': platform.platform(),
        },
    }
    RESULTS.mkdir(parents=True, exist_ok=True)
    (RESULTS / 'safety.json').write_text(json.dumps(result, indent=2, default=_json) + '\n')
    draw(cell, cycle, traces, RESULTS / 'safety.png', zcell, layout)

    print(f'kr160 axis_feedforward, cell {2 * cell.fence.array[:, 0].max():.2f} m square, reach '
          f'{cell.motion_radius:.3f} m, protective distance {d_prot:.3f} m')
    hdr = (f'{"scenario":27s} {"lvl":>3s} {"reactions":34s} {"stops":>5s} {"lat[ms]":>8s} {"v=0[ms]":>8s} '
           f'{"still[ms]":>9s} {"viol":>4s} {"false":>5s} {"path[mm]":>8s} {"track[mm]":>9s}')
    print(hdr)
    for r in rows:
        stops = [e for e in r['events'] if e['kind'] == 'stop']
        lat = max((e['latency_ms'] for e in stops if 'latency_ms' in e), default=float('nan'))
        rz = max((e['reference_zero_ms'] for e in stops if 'reference_zero_ms' in e), default=float('nan'))
        sst = max((e['standstill_ms'] for e in stops if 'standstill_ms' in e), default=float('nan'))
        pdv = r['path_deviation_slowed_mm']
        tdv = r['tracking_deviation_slowed_mm']
        print(f'{r["name"]:27s} {r["max_level"]:3d} {",".join(r["reactions"]):34s} {len(stops):5d} {lat:8.1f} '
              f'{rz:8.1f} {sst:9.1f} {r["violations"]:4d} {r["false_stops"]:5d} '
              f'{(pdv if pdv is not None else float("nan")):8.4f} {(tdv if tdv is not None else float("nan")):9.4f}')
    print(f'violations {violations} (target 0); stop latency {stop_latency} ms (target <= 10, event -> braking begins); '
          f'reference zero <= {result["reference_zero_ms_max"]} ms; standstill <= {result["standstill_ms_max"]} ms')
    print(f'path deviation under override {path_dev:.4f} mm, tracking {track_dev:.4f} mm '
          f'(reference axis_feedforward max {ref_dev:.4f} mm); false stops {false_stops} (target 0)')
    for r in rows:
        if r['acknowledgements']:
            for a in r['acknowledgements']:
                print(f'  {r["name"]} ack t={a["t_s"]} s: {a["reason"]}')
        if r['contradictions_reported'] or r['stale_reported']:
            print(f'  {r["name"]}: stale {r["stale_reported"]}, contradictions {len(r["contradictions_reported"])}')
    print(f'reactions (3), (4): {json.dumps({k: v for k, v in reactions_34.items() if k != "scenarios"})}')
    print(f'targets met: {result["targets_met"]}')
    print(f'wrote {RESULTS / "safety.json"} and safety.png')
    return 0


def _json(o):
    if isinstance(o, (np.integer,)):
        return int(o)
    if isinstance(o, (np.floating,)):
        return float(o)
    if isinstance(o, np.ndarray):
        return o.tolist()
    raise TypeError(type(o))


if __name__ == '__main__':
    sys.exit(main())
