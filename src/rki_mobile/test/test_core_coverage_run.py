"""CoverageRun (lecture 2.4): progress of a driven plan, obstacles judged in scans, replans; no ROS."""
import math

import numpy as np
import pytest

from rki_mobile.core.coverage import henrich_graf as hg
from rki_mobile.core.coverage.grid import BLOCKED, build_grid
from rki_mobile.core.coverage.run import DONE, FAILED, RUNNING, CoverageRun, RunConfig
from rki_mobile.core.errors import InvalidInput
from rki_mobile.core.planning.polygon_map import PolygonMap

R, S = 0.25, 0.5
ROOM = [(0, 0), (3, 0), (3, 2), (0, 2)]
ANGLES = np.linspace(-np.pi, np.pi, 721)[:-1]


def room_run(config=RunConfig()):
    pmap = PolygonMap.create((0, 0, 3, 2))
    grid = build_grid(pmap, ROOM, S, R)
    start = (0.25, 0.25)
    return CoverageRun("room", grid, pmap, hg.plan(grid, start), start, config)


def ray_scan(world: PolygonMap, x: float, y: float) -> np.ndarray:
    """Ranges from (x, y) along ANGLES to the first point inside an obstacle or wall of ``world``."""
    t = np.arange(0.0, 4.0, 0.005)
    out = []
    for a in ANGLES:
        pts = np.array([x, y]) + t[:, None] * np.array([math.cos(a), math.sin(a)])
        hit = world.signed_clearance(pts) <= 0.0
        out.append(t[np.argmax(hit)] if hit.any() else math.inf)
    return np.array(out)


def test_driving_the_waypoints_covers_every_cell_and_ends_the_run():
    run = room_run()
    assert run.state == RUNNING and run.counts()["reachable"] == 24 and run.counts()["covered"] == 0
    poses = [a + w * (b - a) for a, b in zip(run.waypoints[:-1], run.waypoints[1:]) for w in np.linspace(0, 1, 20)]
    ended = [k for k, p in enumerate(poses) if run.on_pose(*p)]
    assert len(ended) == 1 and run.state == DONE   # ends once, when the last cell is covered
    n = run.counts()
    assert n["covered"] == n["reachable"] == 24
    driven = np.sum(np.hypot(*np.diff(np.array(poses[:ended[0] + 1]), axis=0).T))
    assert n["driven"] == pytest.approx(float(driven), rel=1e-9)
    assert not run.on_pose(1.0, 1.0)   # a finished run ignores further poses


def test_a_box_not_on_the_map_is_found_in_two_scans_and_replanned_around():
    run = room_run()
    world = PolygonMap.create((0, 0, 3, 2), [[(1.05, 0.05), (1.45, 0.05), (1.45, 0.45), (1.05, 0.45)]])
    ranges = ray_scan(world, 0.75, 0.25)
    first = run.on_scan((0.75, 0.25), (0.75, 0.25, 0.0), ANGLES, ranges)
    assert first.blocked == [] and first.front_gap == pytest.approx(1.05 - 0.75 - R, abs=0.01)
    second = run.on_scan((0.75, 0.25), (0.75, 0.25, 0.0), ANGLES, ranges)
    assert second.blocked == [(0, 2)]        # seen blocked twice, never free: taken as blocked
    assert run.replan(second.blocked, (0, 1))
    assert run.grid.state[0, 2] == BLOCKED and run.replans == 1 and run.discovered == 1
    assert (0, 2) not in {tuple(int(v) for v in c) for c in run.plan.cells}
    assert run.counts()["reachable"] == 23
    # the waypoints keep r + waypoint_margin off the box's points that the scans saw, and the footprint off the box
    seen = np.array(sorted(run.found_points), dtype=float) * run.config.found_resolution
    d = np.hypot(run.waypoints[:, None, 0] - seen[None, :, 0], run.waypoints[:, None, 1] - seen[None, :, 1])
    assert float(np.min(d)) >= R + run.config.waypoint_margin - 1e-9
    assert float(np.min(world.clearance(run.waypoints))) >= R


def test_the_map_explains_its_own_walls_so_an_empty_room_blocks_nothing():
    run = room_run()
    world = PolygonMap.create((0, 0, 3, 2))
    for _ in range(3):
        res = run.on_scan((1.25, 0.75), (1.25, 0.75, 0.0), ANGLES, ray_scan(world, 1.25, 0.75))
        assert res.blocked == [] and res.front_gap == math.inf


def test_replans_beyond_max_replans_fail_the_run():
    run = room_run(RunConfig(max_replans=1))
    assert run.replan([(1, 3)], (0, 0))
    assert not run.replan([(1, 4)], (0, 0)) and run.state == FAILED
    assert run.on_scan((0.25, 0.25), (0.25, 0.25, 0.0), ANGLES, np.full(len(ANGLES), np.inf)).front_gap is None


@pytest.mark.parametrize("kwargs", [{"reach_tolerance": 0.0}, {"explained": math.nan}, {"waypoint_margin": -1.0},
                                    {"max_replans": -1}])
def test_bad_configuration_is_refused(kwargs):
    with pytest.raises(InvalidInput):
        RunConfig(**kwargs)
