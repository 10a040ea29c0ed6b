"""Core tests of the four zones and λ(d) of lecture 2.1 (no ROS)."""
from __future__ import annotations

import ast
import math
from pathlib import Path

import numpy as np
import pytest

from rki_mobile.core.navigation import (Zone, ZoneConfig, nearest_obstacle, obstacle_share,
                                        readings_to_points, sonar_readings, zone_of)

CFG = ZoneConfig(robot_radius=0.25, d_collision=0.05, d_core=0.30, d_ring=1.00)
NAV = Path(__file__).resolve().parents[1] / "rki_mobile" / "core" / "navigation"


@pytest.mark.parametrize("d,zone,lam", [(0.0, Zone.COLLISION, 1.0), (0.2, Zone.CORE, 1.0),
                                        (0.65, Zone.RING, 0.5), (1.5, Zone.OUTER, 0.0),
                                        (math.inf, Zone.OUTER, 0.0)])
def test_lambda_and_zone_per_zone(d, zone, lam):
    """Each zone has its λ: 1 in collision and core zone, the cosine mid-value 0.5 mid-ring, 0 outside."""
    assert zone_of(d, CFG) == zone
    assert obstacle_share(d, CFG) == pytest.approx(lam)


@pytest.mark.parametrize("border,value", [(0.30, 1.0), (1.00, 0.0)])
def test_lambda_is_continuous_at_the_ring_borders(border, value):
    """λ approaches the same value from both sides of each ring-zone border."""
    eps = 1e-7
    assert obstacle_share(border - eps, CFG) == pytest.approx(value, abs=1e-6)
    assert obstacle_share(border + eps, CFG) == pytest.approx(value, abs=1e-6)


def test_lambda_falls_monotonically_in_the_ring():
    """Inside the ring zone λ strictly decreases with the distance."""
    lam = [obstacle_share(d, CFG) for d in np.linspace(0.31, 0.99, 50)]
    assert np.all(np.diff(lam) < 0)


def test_nan_distance_is_treated_as_collision():
    """A NaN distance fails safe into the collision zone."""
    assert zone_of(math.nan, CFG) == Zone.COLLISION


def test_nearest_obstacle_subtracts_the_footprint():
    """The gap is measured from the footprint: a point 0.4 m ahead gives d = 0.15 m at bearing 0."""
    rep = nearest_obstacle(np.array([[0.4, 0.0], [2.0, 1.0]]), ["laser", "laser"], 0.25)
    assert rep.d == pytest.approx(0.15) and rep.bearing == pytest.approx(0.0)


def test_sonar_arc_spans_the_cone_and_too_close_counts():
    """A sonar beam gives points across its cone; -inf (too close) counts at range_min, +inf is dropped."""
    b = np.array([0.0, math.pi / 2, math.pi])
    r = sonar_readings(0.0, b, np.array([1.0, -np.inf, np.inf]), 0.25, math.radians(20), 0.05, 5.0)
    pts, beam = readings_to_points(r, 5)
    assert set(beam.tolist()) == {0, 1}
    ang = np.arctan2(pts[beam == 0, 1], pts[beam == 0, 0] - 0.25)
    assert ang.max() - ang.min() == pytest.approx(math.radians(20), abs=1e-9)
    assert nearest_obstacle(pts, ["s"] * len(pts), 0.25).d == pytest.approx(0.05, abs=1e-3)


def test_bad_zone_borders_are_refused():
    """Zone borders out of order are refused with the values named."""
    with pytest.raises(ValueError, match="d_collision < d_core < d_ring"):
        ZoneConfig(d_collision=0.3, d_core=0.2)


def test_navigation_core_imports_no_ros_and_no_simulator():
    """The navigation core imports neither rclpy, message packages nor rki_sim_bridge."""
    banned = ("rclpy", "geometry_msgs", "nav_msgs", "sensor_msgs", "rki_msgs", "rki_sim_bridge")
    for f in NAV.glob("*.py"):
        for node in ast.walk(ast.parse(f.read_text())):
            names = [a.name for a in node.names] if isinstance(node, ast.Import) else \
                [node.module or ""] if isinstance(node, ast.ImportFrom) else []
            assert not any(n.split(".")[0] in banned for n in names), f"{f.name} imports {names}"
