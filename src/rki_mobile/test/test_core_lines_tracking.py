"""Core tests of scan points, line tracking and split-and-merge (lecture 2.3, no ROS)."""
from __future__ import annotations

import ast
import math
from pathlib import Path

import numpy as np
import pytest

from rki_mobile.core.errors import InvalidInput
from rki_mobile.core.geometry2d import Pose2D
from rki_mobile.core.lines.scan import ScanPoints, scan_to_points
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


REAL_LIKE = dict(eps_max=2.5e-3, point_max=0.06, min_points=5, min_length=0.15, gap_abs=0.3, gap_rel=0.15)
BEAMS_1DEG = np.radians(np.arange(-90.0, 90.0, 1.0))


def niche_scan(seed: int) -> np.ndarray:
    """180 ranges (1 degree) of a wall y = 2 with 15 cm deep niches every 0.4 m, noise 2 cm, ranges
    quantised to 5 cm like the real ACES scanner: pieces of ~10 points each."""
    rng = np.random.default_rng(seed)
    r = np.full(BEAMS_1DEG.size, np.nan)
    for k, a in enumerate(BEAMS_1DEG):
        s, c = math.sin(a), math.cos(a)
        if s < 0.3:
            continue
        for depth in (2.0, 2.15):
            if (math.floor(depth * c / s / 0.4) % 2 == 0) == (depth == 2.0):
                r[k] = depth / s
                break
    ok = np.isfinite(r)
    r[ok] = np.round((r[ok] + rng.normal(0.0, 0.02, ok.sum())) / 0.05) * 0.05 + 0.01
    return r


def kept_fraction(cfg: TrackingConfig, seeds=range(30)) -> float:
    fr = []
    for seed in seeds:
        ex = extract_lines_tracking(scan_to_points(niche_scan(seed), BEAMS_1DEG[0], math.radians(1.0)), cfg)
        fr.append(sum(e - s for s, e in ex.spans) / (np.isfinite(niche_scan(seed)).sum()))
    return float(np.mean(fr))


def test_point_test_waits_for_a_determined_line():
    """On short noisy wall pieces, testing new points against the line through only 2 points fragments
    the pieces below min_points (old behaviour, point_max_from=2); waiting for min_points keeps them."""
    old = kept_fraction(TrackingConfig(**REAL_LIKE, point_max_from=2, restart=False))
    new = kept_fraction(TrackingConfig(**REAL_LIKE, restart=False))
    assert old < 0.65 and new > 0.82


def test_restart_drops_an_outlier_that_starts_a_line():
    """A stray return 8 cm in front of a wall, as the first point of the run: the plain tracker starts
    the line there and loses wall points with it; with restart only the stray point is dropped."""
    x = np.linspace(0.2, 1.4, 25)
    pts = np.column_stack((x, np.full_like(x, 1.5)))
    pts[0, 1] = 1.42
    r = np.hypot(pts[:, 0], pts[:, 1])
    sp = ScanPoints(pts, pts, np.arange(len(pts)), r, len(pts), 0, Pose2D())
    cfg = TrackingConfig(eps_max=1e-4, point_max=0.03)
    plain = extract_lines_tracking(sp, TrackingConfig(eps_max=1e-4, point_max=0.03, restart=False))
    new = extract_lines_tracking(sp, cfg)
    assert new.spans == [(1, 25)]
    assert abs(new.local[0].y1 - 1.5) < 1e-9 and abs(new.local[0].y2 - 1.5) < 1e-9
    assert plain.spans == [(2, 25)]             # the wall point after the stray one is lost


def _reference_spans(local, start, end, cfg):
    """Point-by-point line tracking, written plainly (the vectorised tracker must agree)."""
    spans, s = [], start
    while s < end:
        if end - s < 2:
            spans.append((s, end))
            break
        e = end
        for i in range(s + 1, end):
            _, _, _, eps = lecture_fit(local[s:i + 1, 0], local[s:i + 1, 1])
            if not math.isfinite(eps) or eps > cfg.eps_max:
                e = i
                break
            if cfg.point_max is not None and i - s >= max(2, cfg.point_max_start):
                a, b, c, eps_prev = lecture_fit(local[s:i, 0], local[s:i, 1])
                if math.isfinite(eps_prev) and abs(a * local[i, 0] + b * local[i, 1] - c) / math.hypot(a, b) \
                        > cfg.point_max:
                    e = i
                    break
        if cfg.restart and e - s < cfg.min_points and e < end:
            spans.append((s, s + 1))
            s += 1
            continue
        spans.append((s, e))
        s = e
    return spans


@pytest.mark.parametrize("cfg", [TrackingConfig(), TrackingConfig(**REAL_LIKE),
                                 TrackingConfig(**REAL_LIKE, point_max_from=2, restart=False),
                                 TrackingConfig(eps_max=1e-3, point_max=None)])
def test_vectorised_tracker_equals_point_by_point_tracking(cfg):
    """track_lines (prefix sums, growing windows) gives exactly the spans of the plain loop, also
    for runs much longer than its first window."""
    from rki_mobile.core.lines.tracking import track_lines
    for seed in range(4):
        for r in (niche_scan(seed), corner_scan(noise=0.01, seed=seed)):
            a = np.radians(np.arange(r.size) * (180.0 / r.size) - 90.0)
            pts = scan_to_points(r, a[0], a[1] - a[0])
            run = (0, len(pts.local))
            assert track_lines(pts.local, *run, cfg) == _reference_spans(pts.local, *run, cfg)
