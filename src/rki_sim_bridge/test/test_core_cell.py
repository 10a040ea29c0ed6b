"""Robot cell (Lecture 3.1): geometry, person model, light curtain and mats, sensor sampling and faults."""

from __future__ import annotations

import math

import numpy as np
import pytest

from rki_manipulator.core.errors import InvalidInput
from rki_manipulator.core.kinematics import forward_kinematics_batch
from rki_manipulator.core.model import load_robot
from rki_manipulator.core.safety import SafetyConfig, SafetyMonitor, SensorKind, Zone
from rki_sim_bridge.arm_core.cell import (
    PersonModel,
    Polygon,
    SensorFault,
    Waypoint,
    build_cell,
    convex_hull,
    reach_radius,
)


@pytest.fixture(scope='module')
def kr160():
    return load_robot('kr160')


@pytest.fixture(scope='module')
def work_qs() -> np.ndarray:
    qs = np.zeros((50, 6))
    qs[:, 0] = np.linspace(-0.3, 0.3, 50)
    qs[:, 1] = 0.3
    qs[:, 4] = 0.8
    return qs


@pytest.fixture(scope='module')
def cell(kr160, work_qs):
    return build_cell(kr160, work_qs)


def entering_person(cell) -> PersonModel:
    """Walks from 2.5 m outside the opening's middle to 0.5 m inside, waits 1 s, walks back."""
    (x0, y), (x1, _) = cell.opening
    xm = 0.5 * (x0 + x1)
    return PersonModel((xm, y - 2.5), [Waypoint(xm, y + 0.5, 1.0, 1.0), Waypoint(xm, y - 2.5, 1.0)])


def test_person_walks_legs_at_their_speeds_and_pauses() -> None:
    """Positions follow straight legs at the waypoint speeds, standing still during the pause."""
    p = PersonModel((0.0, 0.0), [Waypoint(3.0, 0.0, 1.5, 2.0), Waypoint(3.0, 4.0, 0.5)], t_start=1.0)
    np.testing.assert_allclose(p.position(0.5), (0.0, 0.0))
    np.testing.assert_allclose(p.position(2.0), (1.5, 0.0))
    np.testing.assert_allclose(p.position(3.0), (3.0, 0.0))
    np.testing.assert_allclose(p.position(4.5), (3.0, 0.0))
    np.testing.assert_allclose(p.position(7.0), (3.0, 1.0))
    assert math.isclose(p.t_end, 1.0 + 2.0 + 2.0 + 8.0)
    np.testing.assert_allclose(p.velocity(6.0), (0.0, 0.5))


def test_light_curtain_is_interrupted_while_the_person_crosses(cell) -> None:
    """The curtain reports interrupted exactly while the body disc is within body_radius of the opening."""
    p = entering_person(cell)
    y = cell.opening[0][1]
    for t in np.arange(0.0, p.t_end, 0.05):
        dist = abs(p.position(t)[1] - y)
        got = cell.raw_states([p], t)['curtain_opening']
        if abs(dist - p.body_radius) > 0.02:
            assert got == (dist < p.body_radius), t


def test_mats_are_pressed_where_the_person_stands(cell) -> None:
    """Outer mat outside the opening, cell mat just inside, working mat in the working area, none far away."""
    (x0, y), (x1, _) = cell.opening
    xm = 0.5 * (x0 + x1)
    inside_work = np.mean(cell.working_area.array, axis=0)

    def standing(x: float, yy: float) -> dict:
        return cell.raw_states([PersonModel((x, yy), [])], 0.0)

    assert standing(xm, y - 0.6) == {'curtain_opening': False, 'mat_outer': True, 'mat_cell': False,
                                     'mat_work': False, 'estop': False}
    s = standing(xm, y + 0.6)
    assert s['mat_cell'] and not s['mat_outer'] and not s['mat_work'] and not s['curtain_opening']
    s = standing(*inside_work)
    assert s['mat_work'] and not s['mat_cell']
    assert not any(standing(xm, y - 5.0).values())


def test_working_area_covers_the_flange_and_lies_inside_the_motion_area(kr160, cell, work_qs) -> None:
    """Every flange position of the job lies in the working area, and the working area within the reach."""
    p = forward_kinematics_batch(kr160, work_qs)[:, :2, 3]
    assert all(cell.working_area.contains(x) for x in p)
    assert np.max(np.hypot(*cell.working_area.array.T)) <= cell.motion_radius + 0.5 + 1e-9
    assert cell.zone_of((0.0, cell.motion_radius - 0.05 + 0.0)) in ('motion', 'working')


def test_reach_radius_matches_the_stretched_arm(kr160) -> None:
    """The reach equals the horizontally stretched KR 160: a1 + a2 + sqrt((d4 + d6)^2 + a3^2)."""
    ch = kr160.chain
    stretched = ch.a[0] + ch.a[1] + math.hypot(ch.const[3] + ch.const[5], ch.a[2])
    assert abs(reach_radius(kr160) - stretched) < 0.005


def test_sensor_readings_are_sampled_and_held(cell) -> None:
    """Readings carry the last sample instant as stamp and the state at that instant."""
    p = entering_person(cell)
    per = cell.sensor_period
    t = 1.2345
    rd = cell.read_sensors(t, [p])
    stamp = math.floor(t / per) * per
    assert all(math.isclose(r.stamp, stamp) for r in rd.values())
    assert rd['mat_outer'].active == cell.raw_states([p], stamp)['mat_outer']


def test_silent_fault_freezes_the_stamp_and_the_monitor_reports_it(cell) -> None:
    """A silent mat keeps its last stamp; the monitor lists it as stale after the timeout."""
    fault = SensorFault('mat_work', 'silent', t_start=0.5)
    mon = SafetyMonitor(SafetyConfig(cell.sensor_specs(), timeout=0.02))
    state = None
    for k in range(800):
        t = k * 1e-3
        state = mon.update(t, cell.read_sensors(t, [], faults=(fault,)))
        if t < 0.5:
            assert not state.stale, t
    assert cell.read_sensors(0.7, [], faults=(fault,))['mat_work'].stamp < 0.5
    assert state.stale == ('mat_work',) and state.level == 3


def test_stuck_clear_mat_hides_the_person(cell) -> None:
    """A stuck_clear fault reports the mat free although the person stands on it."""
    (x0, y), (x1, _) = cell.opening
    person = PersonModel((0.5 * (x0 + x1), y + 0.6), [])
    fault = SensorFault('mat_cell', 'stuck_clear')
    assert cell.raw_states([person], 0.0)['mat_cell']
    assert not cell.read_sensors(0.0, [person], faults=(fault,))['mat_cell'].active


def test_sensor_specs_cover_all_sensors_with_zones(cell) -> None:
    """The cell's specs list the curtain (CELL), three mats (OUTER, CELL, WORKING) and the NOT-AUS."""
    specs = {s.name: s for s in cell.sensor_specs()}
    assert specs['curtain_opening'].kind is SensorKind.LIGHT_CURTAIN and specs['curtain_opening'].zone is Zone.CELL
    assert [specs[n].zone for n in ('mat_outer', 'mat_cell', 'mat_work')] == [Zone.OUTER, Zone.CELL, Zone.WORKING]
    assert specs['estop'].kind is SensorKind.EMERGENCY_STOP


def test_convex_hull_of_square_with_inner_points() -> None:
    """The hull of a square's corners plus inner points is the square (area 4)."""
    pts = np.array([[-1, -1], [1, -1], [1, 1], [-1, 1], [0, 0], [0.5, -0.2]], dtype=float)
    hull = convex_hull(pts)
    assert len(hull.vertices) == 4 and math.isclose(hull.area, 4.0)


def test_degenerate_polygon_and_bad_waypoint_are_refused() -> None:
    """Collinear polygons and non-positive walking speeds raise InvalidInput."""
    with pytest.raises(InvalidInput, match='collinear'):
        Polygon(((0.0, 0.0), (1.0, 0.0), (2.0, 0.0)))
    with pytest.raises(InvalidInput, match='speed'):
        Waypoint(1.0, 1.0, 0.0)


@pytest.fixture(scope='module')
def sector_cell(kr160, work_qs):
    return build_cell(kr160, work_qs, sectors=8, sector_radius=1.6)


def test_sector_mats_tell_where_in_the_working_area_the_person_stands(sector_cell) -> None:
    """Lecture 3.1 (3), (4): one sector mat per 45 deg beyond 1.6 m, the core mat nearer the base; a person at
    azimuth a and radius r presses exactly the sector containing a (or the core)."""
    cell = sector_cell
    names = [m.name for m in cell.mats]
    assert 'mat_work' not in names and 'mat_work_core' in names
    sectors = {s.name: s for s in cell.sectors()}
    assert sectors and all(n.startswith('mat_work_') for n in sectors)
    work = next(m for m in cell.mats if m.name == 'mat_work_000').polygon
    for az in np.radians([-15.0, 0.0, 15.0]):
        p = (2.0 * math.cos(az), 2.0 * math.sin(az))
        if not work.contains(p):
            continue
        s = cell.raw_states([PersonModel(p, [])], 0.0)
        assert s['mat_work_000'] and not s['mat_work_core'], az
        assert sum(s[n] for n in sectors) == 1
    s = cell.raw_states([PersonModel((0.8, 0.3), [])], 0.0)
    assert s['mat_work_core'] and not any(s[n] for n in sectors)
    specs = {sp.name: sp for sp in cell.sensor_specs()}
    assert specs['mat_work_000'].sector == 'mat_work_000' and specs['mat_work_core'].sector == ''
    assert all(specs[n].zone is Zone.WORKING for n in sectors)


def test_sector_mats_partition_the_working_area_mat(kr160, work_qs, sector_cell) -> None:
    """Core plus sectors cover the same floor as the single working-area mat (no gap a person could stand in)."""
    plain = build_cell(kr160, work_qs)
    guard = next(m for m in plain.mats if m.name == 'mat_work')
    rng = np.random.default_rng(3)
    lo, hi = guard.polygon.array.min(0), guard.polygon.array.max(0)
    pts = rng.uniform(lo, hi, size=(400, 2))
    work_mats = [m for m in sector_cell.mats if m.zone is Zone.WORKING]
    for p in pts:
        if guard.polygon.contains(p) and guard.polygon.boundary_distance(p) > 0.12:
            assert any(m.pressed(p, 0.1) for m in work_mats), p


def test_bad_sector_count_is_refused(kr160, work_qs) -> None:
    """sectors must be 0 or >= 3."""
    with pytest.raises(InvalidInput, match='sectors'):
        build_cell(kr160, work_qs, sectors=2)
