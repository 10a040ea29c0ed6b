"""Unit tests of the visibility graph and the depth-first search (lecture 2.4)."""
import math

import numpy as np
import pytest

from rki_mobile.core.errors import InvalidInput, NoPathFound
from rki_mobile.core.planning import roadmap_dfs, visibility
from rki_mobile.core.planning.polygon_map import PolygonMap, random_polygon_field
from rki_mobile.core.planning.roadmap_dfs import depth_first_search
from rki_mobile.core.planning.visibility import build_visibility_graph


def test_shortest_path_around_square_matches_closed_form():
    """A -> B around one square: length 2*sqrt(3^2 + 1^2) + 2 (via two corners)."""
    m = PolygonMap.create((0, 0, 10, 10), [[(4, 4), (6, 4), (6, 6), (4, 6)]])
    r = visibility.plan(m, (1, 5), (9, 5), 0.0)
    assert r.length == pytest.approx(2 * math.hypot(3, 1) + 2, rel=1e-12)
    assert len(r.path) == 4


def test_shortest_path_with_radius_wraps_the_grown_square():
    """With radius r the path length lies between the sharp-corner bound and the polygon bound."""
    m = PolygonMap.create((0, 0, 10, 10), [[(4, 4), (6, 4), (6, 6), (4, 6)]])
    rr = 0.5
    res = visibility.plan(m, (1, 5), (9, 5), rr, arc_vertices=64)
    # exact: tangents to the circle of radius r about (4, 4) and (6, 4), plus the edge and arcs
    c = np.array([4.0, 4.0]); a = np.array([1.0, 5.0])
    dist = float(np.hypot(*(a - c)))
    tangent = math.sqrt(dist ** 2 - rr ** 2)
    ang_a = math.atan2(a[1] - c[1], a[0] - c[0]) + math.acos(rr / dist)   # lower tangent point
    arc = (1.5 * math.pi - ang_a) * rr                                        # on to the bottom
    exact = 2 * (tangent + arc) + 2.0
    assert exact <= res.length <= exact * 1.002
    assert res.min_clearance >= rr - 1e-9


@pytest.mark.parametrize("seed,radius", [(1, 0.0), (2, 0.0), (3, 0.4), (4, 0.7)])
def test_sweep_graph_equals_naive_graph(seed, radius):
    """The pruned sweep gives exactly the naive all-pairs edge set on random polygon fields."""
    m = random_polygon_field(25, seed, (0, 0, 30, 30), corners=5, gap=0.3)
    g = m.grow(radius, 8)
    fast = build_visibility_graph(g, [(0.2 + radius, 0.2 + radius)], "sweep")
    slow = build_visibility_graph(g, [(0.2 + radius, 0.2 + radius)], "naive")
    assert len(fast.edges) > 100 and fast.edge_set() == slow.edge_set()


def test_graph_edges_stay_out_of_obstacles_and_blocked_pairs_enter_them():
    """Independent check by sampling: edges avoid polygon interiors, non-edges enter one."""
    m = random_polygon_field(12, 7, (0, 0, 20, 20), corners=4, gap=0.5)
    g = m.grow(0.0)
    vg = build_visibility_graph(g)
    t = np.linspace(0.0, 1.0, 401)[1:-1]
    es = vg.edge_set()
    n = len(vg.points)
    rng = np.random.default_rng(0)
    for _ in range(300):
        i, j = sorted(rng.choice(n, 2, replace=False).tolist())
        seg = vg.points[i] + t[:, None] * (vg.points[j] - vg.points[i])
        inside = m.signed_clearance(seg) < -1e-9   # strictly inside an obstacle
        if (i, j) in es:
            assert not inside.any()
        else:
            assert inside.any()


def test_path_through_gap_is_found_and_blocked_gap_raises():
    """A gap wider than 2r is passed; a closed wall raises NoPathFound."""
    walls = [(5, 0, 5, 4), (5, 6, 5, 10)]
    m = PolygonMap.create((0, 0, 10, 10), [], walls)
    r = visibility.plan(m, (2, 2), (8, 2), 0.5)
    assert r.min_clearance >= 0.5 - 1e-9 and np.all(r.path[0] == (2, 2)) and np.all(r.path[-1] == (8, 2))
    closed = PolygonMap.create((0, 0, 10, 10), [], [(5, 0, 5, 10)])
    with pytest.raises(NoPathFound, match="not reachable"):
        visibility.plan(closed, (2, 2), (8, 2), 0.2)


def test_unknown_method_raises():
    """An unknown graph construction raises InvalidInput listing the valid ones."""
    m = PolygonMap.create((0, 0, 10, 10))
    with pytest.raises(InvalidInput, match="sweep"):
        visibility.plan(m, (1, 1), (2, 2), 0.1, method="magic")


def test_dfs_marks_and_backtracks_as_the_lecture_describes():
    """DFS marks 0,1,3 (dead end), backtracks to 1, then marks 4 and 2 -> goal 2."""
    # 0-1, 0-2, 1-3, 1-4, 4-2 ; neighbours tried in list order
    nbs = [[1, 2], [0, 3, 4], [0, 4], [1], [1, 2]]
    tr = depth_first_search(nbs, 0, 2)
    assert tr.marked == (0, 1, 3, 4, 2)
    assert tr.backtracks == (3,)
    assert tr.path == (0, 1, 4, 2)


def test_dfs_never_enters_a_marked_node_twice():
    """On a cycle graph DFS visits each node once and fails when the goal is cut off."""
    nbs = [[1, 3], [0, 2], [1, 3], [2, 0], []]
    with pytest.raises(NoPathFound, match="4 nodes"):
        depth_first_search(nbs, 0, 4)


def test_dfs_on_visibility_graph_is_no_shorter_than_optimum():
    """The DFS way connects A and B collision-free and is at least the shortest length."""
    m = random_polygon_field(15, 11, (0, 0, 20, 20), corners=5)
    a, b = (0.5, 0.5), (19.5, 19.5)
    opt = visibility.plan(m, a, b, 0.2)
    res = roadmap_dfs.plan(m, a, b, 0.2, order="index")
    assert res.length >= opt.length - 1e-9 and res.min_clearance >= 0.2 - 1e-9
    assert np.allclose(res.path[[0, -1]], [a, b])
