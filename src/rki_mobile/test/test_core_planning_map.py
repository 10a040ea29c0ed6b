"""Unit tests of the planar map type of the path planners (no ROS)."""
import ast
import math
from pathlib import Path

import numpy as np
import pytest

from rki_mobile.core.errors import InvalidInput
from rki_mobile.core.planning.polygon_map import PolygonMap, points_in_polygon

SQUARE = [(4, 4), (6, 4), (6, 6), (4, 6)]


def test_self_intersecting_polygon_is_rejected():
    """A bow-tie obstacle raises InvalidInput naming the crossing."""
    with pytest.raises(InvalidInput, match="intersects itself"):
        PolygonMap.create((0, 0, 10, 10), [[(1, 1), (4, 3), (4, 1), (1, 2)]])


def test_degenerate_polygon_is_rejected():
    """A polygon of collinear vertices raises InvalidInput (zero area)."""
    with pytest.raises(InvalidInput, match="zero area"):
        PolygonMap.create((0, 0, 10, 10), [[(1, 1), (2, 2), (3, 3)]])


def test_nan_vertex_is_rejected():
    """A NaN vertex raises InvalidInput."""
    with pytest.raises(InvalidInput, match="NaN"):
        PolygonMap.create((0, 0, 10, 10), [[(1, 1), (2, float("nan")), (3, 1)]])


def test_obstacle_outside_bounds_is_rejected():
    """An obstacle reaching outside the bounds raises InvalidInput."""
    with pytest.raises(InvalidInput, match="leaves the bounds"):
        PolygonMap.create((0, 0, 10, 10), [[(8, 8), (12, 8), (12, 9)]])


def test_clockwise_obstacle_is_stored_ccw():
    """Obstacles are normalised to counter-clockwise order."""
    m = PolygonMap.create((0, 0, 10, 10), [SQUARE[::-1]])
    v = m.obstacles[0]
    nxt = np.roll(v, -1, axis=0)
    assert np.sum(v[:, 0] * nxt[:, 1] - nxt[:, 0] * v[:, 1]) > 0


def test_signed_clearance_matches_closed_form():
    """Clearance to a square and the bounds equals the hand-computed distances."""
    m = PolygonMap.create((0, 0, 10, 10), [SQUARE])
    d = m.signed_clearance(np.array([[2.0, 5.0], [7.0, 7.0], [5.0, 5.0], [0.5, 5.0]]))
    assert d == pytest.approx([2.0, math.sqrt(2.0), -1.0, 0.5])


def test_grown_polygon_contains_the_true_offset_and_stays_close():
    """Grown corners lie between r and r/cos(pi/n) from the ungrown square."""
    m = PolygonMap.create((0, 0, 10, 10), [SQUARE])
    r, n = 0.5, 12
    g = m.grow(r, n)
    d = m.clearance(g.polygons[0])
    assert np.all(d >= r - 1e-12)
    assert np.all(d <= r / math.cos(math.pi / n) + 1e-12)
    # points at distance r - eps from the square are inside the grown polygon
    ang = np.linspace(0, 2 * np.pi, 50, endpoint=False)
    probe = np.column_stack((5 + (1 + r - 1e-3) * np.cos(ang), 5 + (1 + r - 1e-3) * np.sin(ang)))
    probe = probe[m.clearance(probe) < r - 1e-4]
    assert len(probe) > 0 and np.all(points_in_polygon(probe, g.polygons[0]))


def test_wall_grows_to_a_capsule():
    """A wall segment becomes a polygon whose boundary keeps at least r from it."""
    m = PolygonMap.create((0, 0, 10, 10), [], [(2, 2, 8, 2)])
    g = m.grow(0.3, 16)
    assert len(g.polygons) == 1 and len(g.polygons[0]) == 16
    assert np.all(m.clearance(g.polygons[0]) >= 0.3 - 1e-12)


def test_path_clearance_detects_crossing():
    """A polyline through an obstacle has clearance 0, one beside it the gap."""
    m = PolygonMap.create((0, 0, 10, 10), [SQUARE])
    assert m.path_clearance(np.array([[1.0, 5.0], [9.0, 5.0]])) == 0.0
    assert m.path_clearance(np.array([[1.0, 7.0], [9.0, 7.0]])) == pytest.approx(1.0)


def test_planning_core_imports_no_ros():
    """No module of core/planning imports rclpy, a message package or rki_sim_bridge."""
    pkg = Path(__file__).resolve().parents[1] / "rki_mobile" / "core" / "planning"
    bad = []
    for f in pkg.glob("*.py"):
        for node in ast.walk(ast.parse(f.read_text())):
            names = []
            if isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom):
                names = [node.module or ""]
            bad += [f"{f.name}: {n}" for n in names
                    if n.split(".")[0] in ("rclpy", "rki_sim_bridge", "scipy") or n.endswith("_msgs")]
    assert len(list(pkg.glob("*.py"))) >= 8 and bad == []
