"""Core tests of scan points, line tracking and split-and-merge (lecture 2.3, no ROS)."""
from __future__ import annotations

import ast
import math
from pathlib import Path

import numpy as np
import pytest

from rki_mobile.core.errors import InvalidInput
from rki_mobile.core.geometry2d import Pose2D
from rki_mobile.core.lines.scan import scan_to_points
from rki_mobile.core.lines.split_merge import SplitMergeConfig, extract_lines_split_merge
from rki_mobile.core.lines.tracking import TrackingConfig, extract_lines_tracking, lecture_fit

LINES = Path(__file__).resolve().parents[1] / "rki_mobile" / "core" / "lines"
ANGLES = np.radians(np.arange(-90.0, 90.5, 1.0))


def corner_scan(noise: float = 0.0, seed: int = 0) -> np.ndarray:
    """181 ranges of a sensor at the origin facing two walls x = 2 and y = 1.5 (and y = -1)."""
    r = []
    for a in ANGLES:
        c, s = math.cos(a), math.sin(a)
        ts = [2.0 / c] if c > 1e-9 else []
        ts += [1.5 / s] if s > 1e-9 else ([-1.0 / s] if s < -1e-9 else [])
        r.append(min(ts))
    return np.array(r) + np.random.default_rng(seed).normal(0.0, noise, len(r))


def test_lecture_sums_equal_least_squares_of_ax_plus_by_equals_one():
    """The lecture's (a/c, b/c) is the least-squares solution of a x + b y = 1 and eps its mean squared distance."""
    rng = np.random.default_rng(3)
    x = np.linspace(1.0, 4.0, 40)
    y = 0.5 * x + 2.0 + rng.normal(0.0, 0.02, x.size)
    a, b, c, eps = lecture_fit(x, y)
    ref, *_ = np.linalg.lstsq(np.column_stack((x, y)), np.ones_like(x), rcond=None)
    assert (a / c, b / c) == pytest.approx(tuple(ref), rel=1e-9)
    dist = (a * x + b * y - c) / math.hypot(a, b)
    assert eps == pytest.approx(float(np.mean(dist ** 2)), rel=1e-9)
    # and close to the orthogonal (total) least-squares line through the same points
    centred = np.column_stack((x - x.mean(), y - y.mean()))
    normal = np.linalg.svd(centred)[2][1]
    assert abs(abs(normal @ np.array([a, b]) / math.hypot(a, b)) - 1.0) < 1e-4


def test_corner_gives_two_lines_with_correct_endpoints():
    """A noise-free corner of walls x = 2 and y = 1.5 gives those lines, ending within 10 cm of the corner."""
    ex = extract_lines_tracking(scan_to_points(corner_scan(), ANGLES[0], math.radians(1.0)))
    segs = [s for s in ex.local if s.y1 > -0.9 or s.y2 > -0.9]
    wall_x = [s for s in segs if abs(s.x1 - 2.0) < 0.01 and abs(s.x2 - 2.0) < 0.01]
    wall_y = [s for s in segs if abs(s.y1 - 1.5) < 0.01 and abs(s.y2 - 1.5) < 0.01]
    assert len(wall_x) == 1 and len(wall_y) == 1
    assert max(wall_x[0].y1, wall_x[0].y2) == pytest.approx(1.5, abs=0.1)
    assert max(wall_y[0].x1, wall_y[0].x2) == pytest.approx(2.0, abs=0.1)
    assert min(wall_y[0].x1, wall_y[0].x2) == pytest.approx(0.0, abs=0.03)


def test_eps_threshold_decides_whether_a_bend_splits_the_line():
    """With the lecture's criterion alone a 10-degree bend splits under a tight eps and not under a loose one."""
    t = np.linspace(0.0, 1.0, 50)
    pts = np.vstack((np.column_stack((t, np.full_like(t, 2.0))),
                     np.column_stack((1.0 + t[1:], 2.0 + math.tan(math.radians(10.0)) * t[1:]))))
    r, a = np.hypot(pts[:, 0], pts[:, 1]), np.arctan2(pts[:, 1], pts[:, 0])
    order = np.argsort(a)
    # feed as a scan with one beam per point (uneven bearings: use points directly)
    from rki_mobile.core.lines.scan import ScanPoints
    sp = ScanPoints(pts[order], pts[order], np.arange(len(pts)), r[order], len(pts), 0, Pose2D())
    tight = extract_lines_tracking(sp, TrackingConfig(eps_max=1e-5, point_max=None, gap_abs=0.5))
    loose = extract_lines_tracking(sp, TrackingConfig(eps_max=1e-2, point_max=None, gap_abs=0.5))
    assert len(tight.local) == 2
    assert len(loose.local) == 1


def test_split_merge_agrees_with_tracking_on_clean_data():
    """On a noise-free corner (thresholds for clean data) both extractors give the same lines within 1 cm."""
    pts = scan_to_points(corner_scan(), ANGLES[0], math.radians(1.0))
    base = TrackingConfig(eps_max=1e-6, point_max=0.005)
    a = extract_lines_tracking(pts, base).local
    b = extract_lines_split_merge(pts, SplitMergeConfig(split_dist=0.005, base=base)).local
    assert len(a) == len(b) == 3
    for s, t in zip(a, b):
        assert np.allclose(s.as_array(), t.as_array(), atol=0.01)


def test_bad_beams_and_degenerate_fits_are_counted_not_raised():
    """NaN/inf/out-of-range beams and points collinear with the sensor are skipped and counted."""
    r = corner_scan()
    r[10:20] = np.nan
    r[30] = np.inf
    r[31] = -np.inf
    r[40] = 0.01
    pts = scan_to_points(r, ANGLES[0], math.radians(1.0), range_min=0.05, range_max=20.0)
    assert pts.n_invalid == 13
    ex = extract_lines_tracking(pts)
    assert ex.skipped.invalid_beams == 13 and len(ex.local) >= 2
    # all points on one ray through the sensor: degenerate fit (a^2 + b^2 = 0)
    from rki_mobile.core.lines.scan import ScanPoints
    ray = np.column_stack((np.linspace(1, 2, 10), np.linspace(1, 2, 10)))
    sp = ScanPoints(ray, ray, np.arange(10), np.hypot(ray[:, 0], ray[:, 1]), 10, 0, Pose2D())
    ex2 = extract_lines_tracking(sp, TrackingConfig(gap_abs=1.0))
    assert ex2.local == [] and ex2.skipped.degenerate + ex2.skipped.too_few_points >= 1
    empty = extract_lines_tracking(scan_to_points(np.full(181, np.nan), ANGLES[0], 0.01))
    assert empty.local == [] and empty.skipped.invalid_beams == 181


def test_scan_with_bad_shape_or_pose_is_rejected_with_reason():
    """A 2-D range array or a non-finite pose raises InvalidInput naming the problem."""
    with pytest.raises(InvalidInput, match="shape"):
        scan_to_points(np.ones((2, 3)), 0.0, 0.1)
    with pytest.raises(InvalidInput, match="not finite"):
        scan_to_points(np.ones(3), 0.0, 0.1, Pose2D(math.nan, 0.0, 0.0))


def test_points_are_placed_with_the_sensor_pose():
    """A beam straight ahead from pose (1, 2, 90 deg) lands at (1, 2 + r)."""
    pts = scan_to_points(np.array([3.0]), 0.0, 0.1, Pose2D(1.0, 2.0, math.pi / 2))
    assert pts.world[0] == pytest.approx([1.0, 5.0])


def test_lines_core_imports_no_ros():
    """No module of core/lines imports rclpy, a message package or rki_sim_bridge."""
    for f in LINES.glob("*.py"):
        for node in ast.walk(ast.parse(f.read_text())):
            names = [a.name for a in node.names] if isinstance(node, ast.Import) else \
                [node.module or ""] if isinstance(node, ast.ImportFrom) else []
            for n in names:
                assert not n.startswith(("rclpy", "rki_sim_bridge")) and not n.endswith("_msgs"), (f, n)
