"""Boundary pass, driving waypoints and the sweepable area of a coverage plan (lecture 2.4, no ROS)."""
import math

import numpy as np
import pytest

from rki_mobile.core.coverage import boundary, henrich_graf as hg
from rki_mobile.core.coverage.grid import EmptyRegion, build_grid
from rki_mobile.core.coverage.metrics import sweepable_raster, swept_raster
from rki_mobile.core.coverage.waypoints import corner_fills, plan_waypoints
from rki_mobile.core.errors import InvalidInput, NoPathFound, StartBlocked
from rki_mobile.core.planning.polygon_map import PolygonMap, points_in_polygon

R, S, C = 0.25, 0.5, 0.02
BOX = [(2.5, 1.5), (3.5, 1.5), (3.5, 2.5), (2.5, 2.5)]


def rect(w, h):
    return [(0, 0), (w, 0), (w, h), (0, h)]


def closed(p):
    return np.vstack((p, p[:1]))


def signed_area(p):
    q = np.roll(p, -1, axis=0)
    return 0.5 * float(np.sum(p[:, 0] * q[:, 1] - q[:, 0] * p[:, 1]))


def test_boundary_pass_keeps_clearance_and_goes_around_the_obstacle():
    """One loop along the walls (CCW) and one around the box (CW), both at r + c from the boundary."""
    m = PolygonMap.create((0, 0, 6, 4), [BOX])
    bp = boundary.boundary_pass(m, (0.5, 0.5), R, C)
    assert sorted(lp.kind for lp in bp.loops) == ["obstacle", "outer"] and not bp.skipped
    around = next(lp for lp in bp.loops if lp.kind == "obstacle")
    outer = next(lp for lp in bp.loops if lp.kind == "outer")
    assert points_in_polygon(np.array([[3.0, 2.0]]), around.points)[0]   # it encloses the box
    assert signed_area(around.points) < 0 < signed_area(outer.points)     # boundary on the robot's right
    for lp in bp.loops:
        assert m.path_clearance(closed(lp.points)) >= R + C - 1e-6       # keeps the clearance ...
        assert np.all(m.clearance(lp.points) <= R + C + 0.01)            # ... and follows the boundary
        assert lp.min_clearance >= R + C - 1e-6
    assert m.path_clearance(bp.waypoints) >= R + C - 1e-6
    assert np.allclose(bp.waypoints[0], (0.5, 0.5)) and len(bp.kinds) == len(bp.waypoints) - 1
    assert bp.length == pytest.approx(float(np.hypot(*np.diff(bp.waypoints, axis=0).T).sum()))
    # the loops come close to the outer loop length of the offset rectangle (5.46 x 3.46) and the box (arcs)
    assert outer.length == pytest.approx(2 * (6 - 2 * (R + C)) + 2 * (4 - 2 * (R + C)), abs=0.05)
    assert around.length == pytest.approx(4.0 + 2 * math.pi * (R + C), abs=0.05)


def test_boundary_pass_follows_an_obstacle_known_only_from_points():
    """A discovered obstacle given as laser-like points (not in the map) is followed like a mapped one."""
    truth = PolygonMap.create((0, 0, 6, 4), [BOX])
    t = np.linspace(0.0, 1.0, 101)[:-1, None]
    b = np.array(BOX)
    pts = np.vstack([b[i] + t * (b[(i + 1) % 4] - b[i]) for i in range(4)])
    bp = boundary.boundary_pass(PolygonMap.create((0, 0, 6, 4)), (0.5, 0.5), R, C, points=pts)
    around = [lp for lp in bp.loops if lp.kind == "obstacle"]
    assert len(around) == 1
    assert truth.path_clearance(closed(around[0].points)) >= R + C - 0.005
    assert truth.path_clearance(bp.waypoints) >= R + C - 0.005


def test_boundary_pass_sweeps_the_strip_the_cells_leave():
    """Cell centres alone leave the wall strip and corners; with the boundary pass nearly all that is sweepable."""
    m = PolygonMap.create((0, 0, 4, 3), [[(1.7, 1.2), (2.4, 1.2), (2.4, 1.9), (1.7, 1.9)]])
    g = build_grid(m, rect(4, 3), S, R, margin=0.03)
    p = hg.plan(g, (0.25, 0.25))
    wp = plan_waypoints(p, m, margin=0.03)
    bp = boundary.boundary_pass(m, wp[-1], R, C, seeds=p.points)
    step = 0.02
    origin, shape = (step / 2, step / 2), (150, 200)
    gx, gy = np.meshgrid(origin[0] + step * np.arange(200), origin[1] + step * np.arange(150))
    free = ~m.inside_obstacle(np.column_stack((gx.ravel(), gy.ravel()))).reshape(shape)
    cells_only = swept_raster(origin, step, shape, wp, R) & free
    both = swept_raster(origin, step, shape, np.vstack((wp, bp.waypoints[1:])), R) & free
    sw = sweepable_raster(m, origin, step, shape, R, C, (0.25, 0.25), config_step=step) & free
    assert cells_only.sum() / free.sum() < 0.93
    assert (both & sw).sum() / sw.sum() > 0.995
    assert not np.any(both & ~free)


def test_sweepable_raster_of_an_empty_room_misses_the_corners_and_the_margin_strip():
    """Margin 0: the room minus four corner pieces (1 - pi / 4) r^2; margin m: minus the strip of width m."""
    m = PolygonMap.create((0, 0, 2, 1))
    step = 0.01
    sw = sweepable_raster(m, (step / 2, step / 2), step, (100, 200), R, [0.0, 0.05], (1.0, 0.5))
    area = sw.sum(axis=(1, 2)) * step ** 2
    assert area[0] == pytest.approx(2.0 - 4 * (1 - math.pi / 4) * R ** 2, abs=0.01)
    assert area[1] == pytest.approx((2 - 0.1) * (1 - 0.1) - 4 * (1 - math.pi / 4) * R ** 2, abs=0.02)


def test_corner_fill_reaches_the_outer_corner_of_a_turn():
    """At a 90-deg turn with free outer cells the spike end lies within r of the cell's outer corner."""
    m = PolygonMap.create((0, 0, 2.5, 2.5))
    g = build_grid(m, rect(2.5, 2.5), S, R)
    p = hg.plan(g, (0.25, 0.25))
    fills = corner_fills(p)
    assert fills
    for i, end in fills:
        c = g.centre(tuple(p.cells[i]))
        assert np.hypot(*(end - c)) == pytest.approx(S / math.sqrt(2) - R)
        corner = c + np.sign(end - c) * S / 2
        assert np.hypot(*(end - corner)) == pytest.approx(R)
        assert m.clearance(end[None, :])[0] >= R - 1e-9
    wp = plan_waypoints(p, m, margin=0.0)
    plain = plan_waypoints(p, m, margin=0.0, corner_fill=False)
    step = 0.02
    shape = (125, 125)
    a = swept_raster((step / 2, step / 2), step, shape, wp, R).sum()
    b = swept_raster((step / 2, step / 2), step, shape, plain, R).sum()
    assert a > b
    assert np.allclose(wp[0], p.points[0])


def test_boundary_pass_bad_input_gives_clear_errors():
    """Start in an obstacle, a region without area, a room narrower than the robot, bad sizes."""
    m = PolygonMap.create((0, 0, 6, 4), [BOX])
    with pytest.raises(StartBlocked, match="inside an obstacle"):
        boundary.boundary_pass(m, (3.0, 2.0), R, C)
    with pytest.raises(StartBlocked, match="does not fit"):
        boundary.boundary_pass(m, (0.1, 0.1), R, C)
    with pytest.raises(EmptyRegion, match="zero area"):
        boundary.boundary_pass(m, (0.5, 0.5), R, C, region=[(0, 0), (1, 1), (2, 2)])
    with pytest.raises(NoPathFound, match="narrower"):
        boundary.boundary_loops(PolygonMap.create((0, 0, 0.5, 3)), (0.25, 1.0), R, C)
    with pytest.raises(InvalidInput, match="resolution"):
        boundary.boundary_pass(m, (0.5, 0.5), R, C, resolution=0.0)
    with pytest.raises(InvalidInput, match="clearance"):
        boundary.boundary_pass(m, (0.5, 0.5), R, -0.1)
    with pytest.raises(InvalidInput, match="margin"):
        plan_waypoints(hg.plan(build_grid(m, rect(6, 4), S, R), (0.25, 0.25)), m, margin=-1.0)
