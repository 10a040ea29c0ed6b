"""Behaviour of every lecture-2.4 planner behind the common plan() interface (no ROS)."""
import math

import numpy as np
import pytest

from rki_mobile.core.errors import GoalBlocked, InvalidInput, LocalMinimum, NoPathFound, StartBlocked
from rki_mobile.core.planning import PLANNERS, cells_exact, cells_grid, potential, voronoi
from rki_mobile.core.planning.polygon_map import PolygonMap, random_polygon_field

ROOMS = PolygonMap.create((0, 0, 12, 8), [[(7, 5), (9, 5), (9, 6.5), (7, 6.5)]],
                          [(6, 0, 6, 3.5), (6, 4.5, 6, 8), (0, 4, 3, 4)])
A, B = (1.5, 1.5), (10.5, 2.0)
RADIUS = 0.25


@pytest.mark.parametrize("name", [n for n in PLANNERS if n != "potential"])
def test_every_planner_connects_start_and_goal_without_collision(name):
    """Each roadmap/cell planner returns a path from A to B keeping the robot radius."""
    res = PLANNERS[name](ROOMS, A, B, RADIUS)
    assert np.allclose(res.path[0], A) and np.allclose(res.path[-1], B)
    assert res.min_clearance >= RADIUS - 1e-7
    assert res.min_clearance == pytest.approx(ROOMS.path_clearance(res.path))
    assert res.length >= math.hypot(B[0] - A[0], B[1] - A[1]) - 1e-9


@pytest.mark.parametrize("name", list(PLANNERS))
def test_every_planner_is_collision_free_on_a_random_field(name):
    """On a random polygon field every planner's path keeps the robot radius."""
    m = random_polygon_field(12, 5, (0, 0, 16, 16), corners=5, radius_range=(0.5, 1.0), gap=1.2)
    res = PLANNERS[name](m, (0.6, 0.6), (15.0, 15.0), 0.3)
    assert res.min_clearance >= 0.3 - 1e-7
    assert np.allclose(res.path[[0, -1]], [(0.6, 0.6), (15.0, 15.0)])


@pytest.mark.parametrize("name", list(PLANNERS))
def test_blocked_start_and_goal_raise(name):
    """A start inside an obstacle raises StartBlocked, a goal too near one GoalBlocked."""
    with pytest.raises(StartBlocked, match="start"):
        PLANNERS[name](ROOMS, (8, 5.5), B, RADIUS)
    with pytest.raises(GoalBlocked, match="goal"):
        PLANNERS[name](ROOMS, A, (6.1, 2.0), RADIUS)


@pytest.mark.parametrize("bad,match", [((float("nan"), 1.0), "finite"), ((20.0, 1.0), "outside"),
                                       ((1.0,), "two finite")])
def test_malformed_start_raises_invalid_input(bad, match):
    """NaN, out-of-bounds or wrongly shaped starts raise InvalidInput saying what is wrong."""
    with pytest.raises(InvalidInput, match=match):
        PLANNERS["visibility"](ROOMS, bad, B, RADIUS)


def test_negative_radius_raises_invalid_input():
    """A negative robot radius is rejected."""
    with pytest.raises(InvalidInput, match="robot_radius"):
        PLANNERS["grid"](ROOMS, A, B, -0.1)


@pytest.mark.parametrize("name", [n for n in PLANNERS if n != "potential"])
def test_enclosed_goal_raises_no_path_found(name):
    """A goal inside a walled box is reported as NoPathFound by every graph planner."""
    m = PolygonMap.create((0, 0, 10, 10), [], [(6, 6, 9, 6), (9, 6, 9, 9), (9, 9, 6, 9), (6, 9, 6, 6)])
    with pytest.raises(NoPathFound):
        PLANNERS[name](m, (1, 1), (7.5, 7.5), 0.2)


def test_voronoi_clearance_in_corridor_is_half_the_width():
    """In a 1.2 m corridor the Voronoi path keeps 0.6 m (half the width) to the walls."""
    m = PolygonMap.create((0, 0, 10, 2), [], [(0, 0.5, 10, 0.5), (0, 1.7, 10, 1.7)])
    res = voronoi.plan(m, (1.0, 1.1), (9.0, 1.1), 0.2, resolution=0.05)
    assert res.min_clearance == pytest.approx(0.6, abs=0.01)
    assert res.stats["bottleneck_m"] == pytest.approx(0.6, abs=0.03)


def test_voronoi_retraction_moves_away_from_the_nearest_wall():
    """The start's retraction point P lies on the corridor's centre line straight above A."""
    m = PolygonMap.create((0, 0, 10, 2), [], [(0, 0.5, 10, 0.5), (0, 1.7, 10, 1.7)])
    res = voronoi.plan(m, (5.0, 0.8), (9.0, 1.1), 0.2, resolution=0.05)
    p = res.stats["retraction_start"]
    assert p[0] == pytest.approx(5.0) and abs(p[1] - 1.1) <= 0.05


def test_voronoi_prefers_the_wider_passage():
    """With a narrow short and a wide long gap, the widest criterion takes the wide gap."""
    m = PolygonMap.create((0, 0, 10, 10), [], [(5, 0, 5, 4.6), (5, 5.4, 5, 8.0)])
    res = voronoi.plan(m, (2, 5), (8, 5), 0.2, criterion="widest")
    assert res.min_clearance > 0.8


def test_quadtree_uses_far_fewer_cells_than_the_grid():
    """At equal finest resolution the quadtree needs under a quarter of the grid's cells."""
    g = cells_grid.build_grid(ROOMS, RADIUS, 0.05)
    q = cells_grid.build_quadtree(ROOMS, RADIUS, 0.05)
    assert q.n_leaves < 0.25 * g.n_cells
    # same free area: the quadtree's free leaves cover the grid's free cells
    free_q = float(np.sum(q.size[q.state == cells_grid.FREE] ** 2))
    free_g = float(np.sum(g.state == cells_grid.FREE)) * 0.05 ** 2
    assert free_q == pytest.approx(free_g, rel=1e-9)


def test_exact_cells_are_convex_and_disjoint():
    """Every trapezoid of the vertical decomposition is convex and free of obstacles."""
    dec = cells_exact.decompose(ROOMS.grow(RADIUS))
    g = ROOMS.grow(RADIUS)
    for c in range(len(dec.cells)):
        poly = dec.cell_polygon(c)
        ctr = poly.mean(axis=0)
        assert not g.inside_any(ctr[None])[0]
        d = np.roll(poly, -1, axis=0) - poly
        cr = d[:, 0] * np.roll(d[:, 1], -1) - d[:, 1] * np.roll(d[:, 0], -1)
        assert np.all(cr >= -1e-9)
    area = sum(0.5 * abs(np.sum(p[:, 0] * np.roll(p[:, 1], -1) - np.roll(p[:, 0], -1) * p[:, 1]))
               for p in (dec.cell_polygon(c) for c in range(len(dec.cells))))
    x0, y0, x1, y1 = g.domain
    assert area < (x1 - x0) * (y1 - y0)


def test_potential_reaches_goal_in_open_field_along_the_straight_line():
    """Without obstacles the gradient descent runs straight to the goal."""
    m = PolygonMap.create((0, 0, 10, 10))
    res = potential.plan(m, (2, 2), (8, 7), 0.3)
    assert np.allclose(res.path[-1], (8, 7))
    assert res.length == pytest.approx(math.hypot(6, 5), rel=1e-9)


def test_potential_reports_local_minimum_in_front_of_u_obstacle():
    """Start inside a U opening away from the goal: LocalMinimum with the stuck position."""
    u = [(4, 2), (6, 2), (6, 8), (4, 8), (4, 7), (5, 7), (5, 3), (4, 3)]
    m = PolygonMap.create((0, 0, 12, 10), [u])
    with pytest.raises(LocalMinimum, match="local minimum at") as err:
        potential.plan(m, (3.0, 5.0), (9.0, 5.0), 0.3)
    x, y = err.value.position
    assert 3.0 < x < 5.0 and 3.0 < y < 7.0 and err.value.distance_to_goal > 4.0


def test_potential_bad_option_raises():
    """A non-positive step factor h is rejected."""
    with pytest.raises(InvalidInput, match="h must be"):
        potential.plan(ROOMS, A, B, RADIUS, h=0.0)
