"""Core tests of LineMapBuilder, the per-scan pipeline of line_map_node (lecture 2.3, no ROS)."""
from __future__ import annotations

import math

import numpy as np
import pytest

from rki_mobile.core.errors import InvalidInput
from rki_mobile.core.geometry2d import Pose2D
from rki_mobile.core.lines import BuilderConfig, LineMapBuilder

ANGLES = np.linspace(-math.pi / 2, math.pi / 2, 181)


def wall_scan(x_wall: float, robot: Pose2D, mount_x: float = 0.0) -> np.ndarray:
    """Ranges of a laser at the robot (plus mount_x ahead) to the wall x = x_wall (map frame), inf beyond 8 m."""
    lx = robot.x + mount_x * math.cos(robot.theta)
    d = (x_wall - lx) / np.cos(robot.theta + ANGLES)
    return np.where((d > 0) & (d < 8.0), d, np.inf)


def integrate(b: LineMapBuilder, robot, ranges, sigma=0.01):
    return b.integrate(robot, sigma, ranges, float(ANGLES[0]), float(ANGLES[1] - ANGLES[0]), 0.05, 10.0)


def test_a_wall_seen_twice_is_one_line_of_w_at_its_place():
    b = LineMapBuilder()
    robot = Pose2D(0.0, 0.0, 0.0)
    first = integrate(b, robot, wall_scan(2.0, robot))
    assert first.status == "integrated" and len(first.lines) == 1
    assert [m.count for m in b.kept()] == [1]              # seen once, never seen through: kept (max_misses 0)
    strict = LineMapBuilder(BuilderConfig(max_misses=None))
    integrate(strict, robot, wall_scan(2.0, robot))
    assert strict.kept() == [] and len(strict.map()) == 1  # withheld until seen min_observations times
    robot2 = Pose2D(0.5, 0.1, 0.1)
    integrate(b, robot2, wall_scan(2.0, robot2))
    kept = b.kept()
    assert len(kept) == 1 and kept[0].count == 2
    seg = kept[0].segment
    assert abs(seg.x1 - 2.0) < 0.01 and abs(seg.x2 - 2.0) < 0.01
    assert b.scans == {0: 2} and b.counts["integrated"] == 2


def test_the_laser_mount_places_the_points():
    b = LineMapBuilder(BuilderConfig(laser_mount=(0.3, 0.0, 0.0)))
    robot = Pose2D(0.0, 0.0, 0.0)
    out = integrate(b, robot, wall_scan(2.0, robot, mount_x=0.3))
    assert abs(out.lines[0].x1 - 2.0) < 0.01


def test_no_pose_uncertain_stride_and_refused_leave_w_unchanged():
    b = LineMapBuilder(BuilderConfig(scan_stride=2))
    robot = Pose2D(0.0, 0.0, 0.0)
    ranges = wall_scan(2.0, robot)
    assert integrate(b, None, ranges).status == "no_pose"                  # scan 1
    out = integrate(b, robot, ranges, sigma=0.5)                           # scan 2
    assert out.status == "uncertain" and len(out.lines) == 1 and b.map() is None
    assert integrate(b, robot, ranges, sigma=math.nan).status == "uncertain"   # scan 3
    assert integrate(b, robot, ranges).status == "integrated"              # scan 4
    assert integrate(b, robot, ranges).status == "stride"                  # scan 5
    bad = b.integrate(robot, 0.01, ranges, 0.0, math.nan, 0.05, 10.0)      # scan 6
    assert bad.status == "refused" and "angle_increment" in bad.error and bad.lines == []
    assert len(b.map()) == 1 and b.scans == {0: 1}
    assert b.counts == {"scans": 6, "integrated": 1, "no_pose": 1, "uncertain": 2, "stride": 1, "refused": 1,
                        "lines": 1}


def test_each_floor_has_its_own_w():
    b = LineMapBuilder()
    robot = Pose2D(0.0, 0.0, 0.0)
    integrate(b, robot, wall_scan(2.0, robot))
    assert b.set_floor(3) and not b.set_floor(3)
    integrate(b, robot, wall_scan(3.0, robot))
    assert abs(b.map(0).lines[0].segment.x1 - 2.0) < 0.01 and abs(b.map(3).lines[0].segment.x1 - 3.0) < 0.01


@pytest.mark.parametrize("kwargs, match", [
    ({"extractor": "hough"}, "extractor"),
    ({"laser_mount": (0.0, math.nan, 0.0)}, "laser_mount"),
    ({"laser_mount": (0.0, 0.0)}, "laser_mount"),
    ({"scan_stride": 0}, "scan_stride"),
    ({"max_pose_sigma": 0.0}, "max_pose_sigma"),
    ({"min_observations": 0}, "min_observations"),
    ({"max_misses": -1}, "max_misses"),
    ({"split_dist": -1.0}, "split_dist"),
])
def test_bad_configuration_is_refused_naming_the_field(kwargs, match):
    with pytest.raises(InvalidInput, match=match):
        BuilderConfig(**kwargs)
