"""Core tests of line matching, the world model W and pruning (lecture 2.3, no ROS)."""
from __future__ import annotations

import math

import numpy as np
import pytest

from rki_mobile.core.errors import InvalidInput
from rki_mobile.core.lines.matching import LineMap, MatchConfig, fuse_lecture
from rki_mobile.core.lines.scan import LineSegment


def test_fusion_of_overlapping_parallel_lines_is_the_lectures_cc():
    """Longer A A' on y=0, shorter at y=0.04: C = (A + B)/2, C' = (A' + B')/2 with B, B' the feet on the perpendiculars."""
    longer = LineSegment(0.0, 0.0, 4.0, 0.0)
    shorter = LineSegment(3.0, 0.04, 1.0, 0.04)       # reversed order on purpose
    f = fuse_lecture(longer, shorter)
    # B = (0, 0.04), B' = (4, 0.04) -> C = (0, 0.02), C' = (4, 0.02)
    assert (f.x1, f.y1, f.x2, f.y2) == pytest.approx((0.0, 0.02, 4.0, 0.02))


def test_fusion_of_a_tilted_shorter_line_uses_each_endpoint_offset():
    """Shorter line from (1, 0.02) to (2, 0.06): B = (0, 0.02), B' = (4, 0.06) -> C C' from (0, 0.01) to (4, 0.03)."""
    f = fuse_lecture(LineSegment(0.0, 0.0, 4.0, 0.0), LineSegment(1.0, 0.02, 2.0, 0.06))
    assert (f.x1, f.y1, f.x2, f.y2) == pytest.approx((0.0, 0.01, 4.0, 0.03))


def test_extended_fusion_covers_both_lines():
    """With extend=True the fused line spans the union of the two lines along C C'."""
    f = fuse_lecture(LineSegment(0.0, 0.0, 3.0, 0.0), LineSegment(2.0, 0.02, 5.0, 0.02), extend=True)
    assert (min(f.x1, f.x2), max(f.x1, f.x2)) == pytest.approx((0.0, 5.0))
    assert f.y1 == pytest.approx(0.01) and f.y2 == pytest.approx(0.01)


def test_overlapping_collinear_observations_are_fused_and_counted():
    """A second, overlapping observation of a wall is fused into one line with count 2."""
    w = LineMap(MatchConfig(extend=False))
    assert w.add(LineSegment(0.0, 0.0, 4.0, 0.0)) == "added"
    assert w.add(LineSegment(1.0, 0.04, 3.0, 0.04)) == "fused"
    assert len(w) == 1 and w.lines[0].count == 2
    s = w.lines[0].segment
    assert (s.x1, s.y1, s.x2, s.y2) == pytest.approx((0.0, 0.02, 4.0, 0.02))


def test_non_overlapping_lines_are_not_fused():
    """Collinear lines 1 m apart (boxes disjoint), a crossing line, and a parallel one 0.5 m off stay separate."""
    w = LineMap()
    w.add(LineSegment(0.0, 0.0, 2.0, 0.0))
    assert w.add(LineSegment(3.0, 0.0, 5.0, 0.0)) == "added"
    assert w.add(LineSegment(1.0, -1.0, 1.0, 1.0)) == "added"       # boxes overlap, angle 90 deg
    assert w.add(LineSegment(0.0, 0.5, 2.0, 0.5)) == "added"        # parallel, too far
    assert len(w) == 4


def test_bridging_observation_joins_two_pieces():
    """An observation overlapping two pieces of a wall joins them into one line."""
    w = LineMap()
    w.add(LineSegment(0.0, 0.0, 2.0, 0.0))
    w.add(LineSegment(2.5, 0.0, 4.5, 0.0))
    w.add(LineSegment(1.5, 0.0, 3.0, 0.0))
    assert len(w) == 1 and w.lines[0].count == 3
    s = w.lines[0].segment
    assert (min(s.x1, s.x2), max(s.x1, s.x2)) == pytest.approx((0.0, 4.5))


def test_pruning_removes_lines_seen_once():
    """prune(2) removes the lines observed once and keeps the fused one."""
    w = LineMap()
    w.add(LineSegment(0.0, 0.0, 4.0, 0.0))
    w.add(LineSegment(0.5, 0.01, 3.5, 0.01))
    w.add(LineSegment(10.0, 10.0, 11.0, 10.0))
    assert w.prune(2) == 1
    assert len(w) == 1 and w.lines[0].count == 2


def test_zero_length_or_nan_line_is_rejected():
    """Adding a zero-length or NaN line raises InvalidInput and leaves W unchanged."""
    w = LineMap()
    for bad in (LineSegment(1.0, 1.0, 1.0, 1.0), LineSegment(math.nan, 0.0, 1.0, 0.0)):
        with pytest.raises(InvalidInput):
            w.add(bad)
    assert len(w) == 0


def test_weighted_fusion_divides_ab_in_the_ratio_of_the_weights():
    """weights=(3, 1): C = A + 1/4 (B - A); equal weights give the lecture's midpoints."""
    longer, shorter = LineSegment(0.0, 0.0, 4.0, 0.0), LineSegment(1.0, 0.04, 3.0, 0.04)
    f = fuse_lecture(longer, shorter, weights=(3.0, 1.0))
    assert (f.x1, f.y1, f.x2, f.y2) == pytest.approx((0.0, 0.01, 4.0, 0.01))
    g = fuse_lecture(longer, shorter, weights=(2.0, 2.0))
    assert (g.x1, g.y1, g.x2, g.y2) == pytest.approx((0.0, 0.02, 4.0, 0.02))
    for bad in ((0.0, 0.0), (-1.0, 1.0), (math.nan, 1.0)):
        with pytest.raises(InvalidInput):
            fuse_lecture(longer, shorter, weights=bad)
    with pytest.raises(InvalidInput):
        MatchConfig(weighting="length")


def test_count_weighting_keeps_a_well_observed_line_in_place():
    """Nine observations at y = 0 and a tenth at y = 0.05: the line moves 0.05 / 10, not half-way."""
    counted = LineMap(MatchConfig(extend=False))
    lecture = LineMap(MatchConfig(extend=False, weighting="lecture"))
    for w in (counted, lecture):
        for _ in range(9):
            w.add(LineSegment(0.0, 0.0, 4.0, 0.0))
        w.add(LineSegment(0.0, 0.05, 4.0, 0.05))
        assert len(w) == 1 and w.lines[0].count == 10
    assert counted.lines[0].segment.y1 == pytest.approx(0.005)
    assert lecture.lines[0].segment.y1 == pytest.approx(0.025)


def test_short_tilted_observations_do_not_tilt_a_long_wall():
    """Two short observations rising 4 cm at one end of a wall seen 20 times tilt it by < 0.1 deg
    with count weighting; halving (the lecture) tilts it by > 0.5 deg."""
    tilt = {}
    for weighting in ("count", "lecture"):
        w = LineMap(MatchConfig(weighting=weighting))
        for _ in range(20):
            w.add(LineSegment(0.0, 0.0, 3.0, 0.0))
        w.add(LineSegment(2.5, 0.0, 3.0, 0.04))
        w.add(LineSegment(2.5, 0.0, 3.0, 0.04))
        assert len(w) == 1
        tilt[weighting] = abs(math.degrees(w.lines[0].segment.angle))
    assert tilt["count"] < 0.1 < 0.5 < tilt["lecture"]


def test_prune_keeps_well_supported_single_observations_on_request():
    """prune(2, min_points=20) keeps a line seen once with 30 points and drops one with 8."""
    w = LineMap()
    w.add(LineSegment(0.0, 0.0, 4.0, 0.0, n_points=40))
    w.add(LineSegment(0.5, 0.01, 3.5, 0.01, n_points=30))
    w.add(LineSegment(10.0, 10.0, 12.0, 10.0, n_points=30))
    w.add(LineSegment(20.0, 10.0, 21.0, 10.0, n_points=8))
    assert w.prune(2, min_points=20) == 1
    assert len(w) == 2 and sorted(m.count for m in w.lines) == [1, 2]


def test_box_prefilter_does_not_change_line_matching():
    """line_match (bounding-box prefilter, then oriented rectangles) equals the plain separating-axis test."""
    from rki_mobile.core.lines.matching import boxes_overlap, line_match
    rng = np.random.default_rng(7)
    p = rng.uniform(0.0, 6.0, (400, 2))
    ang = rng.uniform(-math.pi, math.pi, 400)
    L = rng.uniform(0.05, 2.0, 400)
    others = np.column_stack((p, p + L[:, None] * np.column_stack((np.cos(ang), np.sin(ang)))))
    cfg = MatchConfig(max_angle=math.pi, max_dist=1e9, box_margin=0.15)
    n_overlap = 0
    for k in range(40):
        seg = LineSegment(*others[k])
        ok, _ = line_match(seg, others, cfg)
        ref = boxes_overlap(seg.as_array(), others, cfg.box_margin)
        assert np.array_equal(ok, ref)
        n_overlap += int(ref.sum())
    assert n_overlap > 40          # the test does see overlapping boxes
