"""Area-covering path planning of lecture 2.4 (Henrich & Graf, boustrophedon), no ROS."""
import ast
from pathlib import Path

import numpy as np
import pytest

from rki_mobile.core.coverage import boustrophedon, henrich_graf as hg
from rki_mobile.core.coverage.grid import (BLOCKED, EmptyRegion, RegionTooSmall, StartCellBlocked, build_grid,
                                           reachable)
from rki_mobile.core.coverage.metrics import count_turns, evaluate, swept_raster
from rki_mobile.core.errors import InvalidInput
from rki_mobile.core.planning import potential
from rki_mobile.core.planning.polygon_map import PolygonMap

R, S = 0.25, 0.5


def rect(w, h):
    return [(0, 0), (w, 0), (w, h), (0, h)]


def grid_of(w, h, obstacles=(), walls=(), margin=0.0):
    return build_grid(PolygonMap.create((0, 0, w, h), obstacles, walls), rect(w, h), S, R, margin=margin)


def test_rule_right_comes_first():
    """With every neighbour free the robot heading north turns right (east)."""
    g = grid_of(1.5, 1.5)
    crit = np.zeros(g.shape, dtype=bool)
    assert hg.choose_move(crit, crit, (1, 1), 2) == ("right", 0)


def test_rule_straight_when_right_is_critical():
    """If the right cell is critical, the robot drives straight on."""
    g = grid_of(1.5, 1.5)
    crit = np.zeros(g.shape, dtype=bool)
    crit[1, 2] = True
    assert hg.choose_move(crit, np.zeros_like(crit), (1, 1), 2) == ("straight", 2)


def test_rule_left_when_right_and_straight_are_critical():
    """If right and straight on are critical, the robot turns left."""
    g = grid_of(1.5, 1.5)
    crit = np.zeros(g.shape, dtype=bool)
    crit[1, 2] = crit[2, 1] = True
    assert hg.choose_move(crit, np.zeros_like(crit), (1, 1), 2) == ("left", 4)


def test_no_move_when_every_neighbour_is_critical():
    """With all eight neighbours critical the rules give no move (the escape case)."""
    crit = np.ones((3, 3), dtype=bool)
    crit[1, 1] = False
    assert hg.choose_move(crit, np.zeros_like(crit), (1, 1), 2) is None


def test_diagonal_needs_drivable_side_cells():
    """A diagonal move past a blocked side cell is not taken, even if the target is free."""
    crit = np.ones((3, 3), dtype=bool)
    blocked = np.zeros((3, 3), dtype=bool)
    crit[1, 1] = crit[2, 2] = False  # only the north-east cell is non-critical
    blocked[1, 2] = True              # but the east side cell is an obstacle
    assert hg.choose_move(crit, blocked, (1, 1), 2) is None


def test_first_moves_on_5x5_follow_the_rule_order():
    """On an empty 5x5 grid from the lower-left corner heading north: right, then straight along the wall."""
    g = grid_of(2.5, 2.5)
    p = hg.plan(g, (0.25, 0.25), heading=2)
    assert p.moves[:5] == ("right", "straight", "straight", "straight", "left")
    assert [tuple(c) for c in p.cells[:3]] == [(0, 0), (0, 1), (0, 2)]


def test_empty_rectangle_is_covered_once_without_repeats():
    """Known mode covers an empty 10 x 8 cell rectangle completely, every cell exactly once (a spiral)."""
    g = grid_of(5.0, 4.0)
    p = hg.plan(g, (0.25, 0.25))
    m = evaluate(p, reachable(g, (0, 0)))
    assert m.coverage == 1.0 and m.repeat_ratio == 0.0 and m.length_ratio == 1.0 and m.escapes == 0


OBST_ROOM = dict(w=6.0, h=4.0, obstacles=[[(2.0, 0.0), (2.5, 0.0), (2.5, 2.5), (2.0, 2.5)],
                                          [(4.0, 1.5), (5.0, 1.5), (5.0, 4.0), (4.0, 4.0)]])


def test_room_with_obstacles_needs_escapes_and_covers_every_reachable_cell():
    """Obstacles that cut off pockets force escapes; every reachable cell is still covered."""
    g = grid_of(**OBST_ROOM)
    p = hg.plan(g, (0.25, 0.25))
    m = evaluate(p, reachable(g, (0, 0)))
    assert m.escapes >= 1
    assert m.coverage == 1.0
    for e in p.escapes:
        assert tuple(p.cells[e.end]) not in {tuple(c) for c in p.cells[:e.end]}  # ends in a new cell
        assert all(m_ == "escape" for m_ in p.moves[e.start:e.end])


def test_escape_path_moves_between_neighbours_through_free_cells():
    """Every step of a plan goes to an 8-neighbour FREE cell."""
    g = grid_of(**OBST_ROOM)
    p = hg.plan(g, (0.25, 0.25))
    d = np.abs(np.diff(p.cells, axis=0))
    assert np.all(d.max(axis=1) == 1)
    assert np.all(g.free[p.cells[:, 0], p.cells[:, 1]])


def test_potential_local_minimum_falls_back_to_the_wavefront():
    """Behind a U-shaped wall the potential descent sticks and the wavefront escape (counted) finishes."""
    walls = [(1.0, 1.0, 4.0, 1.0), (4.0, 1.0, 4.0, 3.0), (1.0, 3.0, 4.0, 3.0)]
    g = build_grid(PolygonMap.create((0, 0, 6, 4), (), walls), rect(6, 4), S, R)
    p = hg.plan(g, (2.25, 2.25), heading=0)
    assert evaluate(p, reachable(g, g.cell_of((2.25, 2.25)))).coverage == 1.0
    assert p.stats["escapes_wavefront"] + p.stats["escapes_potential"] == len(p.escapes)
    assert p.stats["escapes_wavefront"] >= 1


def test_grid_potential_equals_the_lecture_formula_of_potential_py():
    """grid_potential gives V_an + V_ab exactly as potential.potential for the same d(x)."""
    m = PolygonMap.create((0, 0, 6, 4), [[(2, 1), (3, 1), (3, 2), (2, 2)]])
    x = np.array([[0.7, 0.6], [1.6, 1.5], [4.0, 3.0], [2.5, 2.6]])
    goal = np.array([5.0, 3.0])
    ref = potential.potential(m, x, goal, R, zeta=1.3, eta=0.07, d0=0.9)
    d = m.signed_clearance(x) - R
    assert np.allclose(hg.grid_potential(x, goal, d, zeta=1.3, eta=0.07, d0=0.9), ref)


def test_unknown_mode_discovers_obstacles_and_covers_reachable_cells():
    """Exploring with an ideal neighbour sensor finds the obstacles and covers >= 99 % of reachable cells."""
    truth = grid_of(**OBST_ROOM)
    prior = grid_of(OBST_ROOM["w"], OBST_ROOM["h"])
    p = hg.plan(prior, (0.25, 0.25), sensor=hg.neighbour_sensor(truth))
    m = evaluate(p, reachable(truth, (0, 0)))
    assert p.mode == "unknown" and p.discovered > 0
    assert m.coverage >= 0.99
    assert not np.any(p.covered & (truth.state == BLOCKED))


def test_scan_sensor_marks_a_flush_obstacle_but_not_a_far_wall():
    """A box flush with the shared side is seen blocked; a wall along the far side leaves the cell free."""
    m = PolygonMap.create((0, 0, 3, 1.5), [[(2.0, 0.0), (3.0, 0.0), (3.0, 1.5), (2.0, 1.5)]])
    g = build_grid(PolygonMap.create((0, 0, 3, 1.5)), rect(3, 1.5), S, R)
    angles = np.linspace(-np.pi, np.pi, 1441)[:-1]

    def scan(x, y):
        rr = []
        for a in angles:
            u = np.array([np.cos(a), np.sin(a)])
            t = np.arange(0.0, 4.0, 0.002)
            pts = np.array([x, y]) + t[:, None] * u
            hit = (m.signed_clearance(pts) <= 0.0)
            rr.append(t[np.argmax(hit)] if hit.any() else np.inf)
        return np.array(rr)
    seen = hg.blocked_cells_from_scan(g, (1, 3), (1.75, 0.75), angles, scan(1.75, 0.75))
    assert (1, 4) in seen          # the box fills column 4 from its west face on
    seen0 = hg.blocked_cells_from_scan(g, (1, 1), (0.75, 0.75), angles, scan(0.75, 0.75))
    assert (1, 0) not in seen0     # the outer wall runs along the far side of column 0


def test_boustrophedon_covers_everything_reachable():
    """The boustrophedon baseline covers every reachable cell of the obstacle room."""
    g = grid_of(**OBST_ROOM)
    p = boustrophedon.plan(g, (0.25, 0.25))
    assert evaluate(p, reachable(g, (0, 0))).coverage == 1.0
    assert np.all(np.abs(np.diff(p.cells, axis=0)).max(axis=1) == 1)


def test_unreachable_cells_are_reported():
    """A walled-off part is listed as unreachable, not silently dropped (both planners)."""
    g = build_grid(PolygonMap.create((0, 0, 4, 2), (), [(2.0, 0.0, 2.0, 2.0)]), rect(4, 2), S, R)
    p = hg.plan(g, (0.25, 0.25))
    b = boustrophedon.plan(g, (0.25, 0.25))
    assert not g.free[0, 3] and not g.free[0, 4]  # the wall on the grid line blocks both sides
    assert p.n_unreachable == 12 and b.n_unreachable == 12
    assert evaluate(p, reachable(g, (0, 0))).unreachable_cells == 12


def test_empty_region_raises():
    """A degenerate region polygon raises EmptyRegion."""
    with pytest.raises(EmptyRegion, match="zero area"):
        build_grid(PolygonMap.create((0, 0, 4, 4)), [(0, 0), (1, 1), (2, 2)], S, R)


def test_region_smaller_than_a_cell_raises():
    """A region narrower than one cell raises RegionTooSmall with the sizes."""
    with pytest.raises(RegionTooSmall) as e:
        build_grid(PolygonMap.create((0, 0, 4, 4)), rect(0.4, 3.0), S, R)
    assert e.value.size == pytest.approx((0.4, 3.0)) and e.value.cell_size == S


def test_start_inside_an_obstacle_raises():
    """A start in a BLOCKED cell raises StartCellBlocked naming the cell."""
    g = grid_of(**OBST_ROOM)
    with pytest.raises(StartCellBlocked) as e:
        hg.plan(g, (2.25, 0.75))
    assert e.value.cell == (1, 4)


def test_cell_larger_robot_and_bad_heading_raise():
    """A robot wider than a cell and a heading outside 0..7 raise InvalidInput."""
    with pytest.raises(InvalidInput, match="fit into a cell"):
        build_grid(PolygonMap.create((0, 0, 4, 4)), rect(4, 4), 0.4, 0.25)
    with pytest.raises(InvalidInput, match="heading"):
        hg.plan(grid_of(2, 2), (0.25, 0.25), heading=9)


def test_margin_blocks_a_squeeze_but_not_a_wall_cell():
    """With a margin a 0.5 m gap is blocked while cells along a single wall stay free."""
    g0 = grid_of(3.0, 2.0, obstacles=[[(0.5, 0.0), (3.0, 0.0), (3.0, 1.0), (0.5, 1.0)]])
    g1 = grid_of(3.0, 2.0, obstacles=[[(0.5, 0.0), (3.0, 0.0), (3.0, 1.0), (0.5, 1.0)]], margin=0.03)
    assert g0.free[0, 0] and not g1.free[0, 0]
    assert g1.free[3, 3] and g1.free[2, 1]


def test_turn_count_and_swept_raster():
    """An L-shaped path has one turn of 90 deg; a straight drive sweeps a band of 2 r."""
    n, a = count_turns(np.array([[0, 0], [0, 1], [0, 2], [1, 2]]))
    assert n == 1 and a == pytest.approx(np.pi / 2)
    sw = swept_raster((0.0, 0.0), 0.05, (21, 41), np.array([[0.0, 0.5], [2.0, 0.5]]), 0.25)
    assert sw[:, 20].sum() == 11  # rows y = 0.25 .. 0.75


def test_core_coverage_imports_no_ros_and_no_simulator():
    """The coverage core imports neither rclpy, message packages nor rki_sim_bridge."""
    root = Path(__file__).resolve().parents[1] / "rki_mobile" / "core" / "coverage"
    for f in root.glob("*.py"):
        for node in ast.walk(ast.parse(f.read_text())):
            names = [a.name for a in node.names] if isinstance(node, ast.Import) else \
                [node.module or ""] if isinstance(node, ast.ImportFrom) else []
            for n in names:
                assert not n.startswith(("rclpy", "rki_sim_bridge")) and "msgs" not in n, (f.name, n)


def test_replan_with_driven_cells_in_the_memory_covers_only_the_rest():
    """covered= starts the memory with driven cells: the replan covers the rest and enters few driven cells."""
    g = grid_of(4.0, 3.0)
    done = np.zeros(g.shape, dtype=bool)
    done[:, :4] = True                       # the western half was driven before an obstacle was found
    plan = hg.plan(g, (1.75, 0.25), covered=done)
    assert plan.covered.all() and len(plan.unreachable) == 0
    cells = [tuple(c) for c in plan.cells]
    rest = int(np.count_nonzero(~done))
    assert len(cells) <= rest + 3, f"{len(cells)} path cells for {rest} cells left"
    with pytest.raises(InvalidInput, match="covered"):
        hg.plan(g, (1.75, 0.25), covered=np.zeros((2, 2), dtype=bool))
