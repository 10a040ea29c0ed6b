"""Core tests of line matching, the world model W and pruning (lecture 2.3, no ROS)."""
from __future__ import annotations

import math

import numpy as np
import pytest

from rki_mobile.core.errors import InvalidInput
from rki_mobile.core.geometry2d import Pose2D
from rki_mobile.core.lines.matching import LineMap, MatchConfig, fuse_lecture, fuse_moments
from rki_mobile.core.lines.scan import LineSegment, ScanPoints, scan_to_points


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


# ------------------------------------------------------------------ fusion by moments
def test_moments_fusion_of_parallel_lines_with_equal_weights_is_the_lectures_cc():
    """Equal weights, parallel lines, extend=False: fuse_moments gives the lecture's C C' (y = 0.02)."""
    f = fuse_moments(LineSegment(0.0, 0.0, 4.0, 0.0), LineSegment(3.0, 0.04, 1.0, 0.04))
    assert (f.x1, f.y1, f.x2, f.y2) == pytest.approx((0.0, 0.02, 4.0, 0.02), abs=1e-12)
    # extend=True covers both lines; offset along each other they tilt the least-squares line:
    # slope cov(x, y) / var(x) = 0.01 / (0.75 + 1.0) (within and between the two 3 m pieces)
    g = fuse_moments(LineSegment(0.0, 0.0, 3.0, 0.0), LineSegment(2.0, 0.02, 5.0, 0.02), extend=True)
    assert (min(g.x1, g.x2), max(g.x1, g.x2)) == pytest.approx((0.0, 5.0), abs=1e-3)
    assert 0.5 * (g.y1 + g.y2) == pytest.approx(0.01)
    assert (g.y2 - g.y1) / (g.x2 - g.x1) == pytest.approx(0.01 / 1.75, rel=1e-3)


def test_moments_fusion_is_the_least_squares_line_through_both_lines_points():
    """Two noisy point runs of a wall (pose error between them): fusing their fitted lines with
    their point numbers as weights gives the orthogonal least-squares line of all points."""
    rng = np.random.default_rng(3)
    runs = []
    for (x0, x1, y0, slope, n) in ((0.0, 3.0, 0.0, 0.0, 120), (2.0, 2.6, 0.03, 0.02, 25)):
        x = np.linspace(x0, x1, n)
        runs.append(np.column_stack((x, y0 + slope * (x - x0) + rng.normal(0.0, 0.01, n))))

    def tls(p):
        c = p.mean(0)
        _, sv, vt = np.linalg.svd(p - c, full_matrices=False)
        u = vt[0]
        t = (p - c) @ u
        return LineSegment(*(c + t.min() * u), *(c + t.max() * u), len(p), float(sv[1] / math.sqrt(len(p))))
    a, b = (tls(p) for p in runs)
    ref = tls(np.vstack(runs))
    f = fuse_moments(a, b, extend=True, weights=(a.n_points, b.n_points))
    n_ref = np.array([-(ref.y2 - ref.y1), ref.x2 - ref.x1]) / ref.length
    for x, y in ((f.x1, f.y1), (f.x2, f.y2)):           # both ends on the reference line
        assert abs((x - ref.x1) * n_ref[0] + (y - ref.y1) * n_ref[1]) < 5e-4
    assert abs(f.angle - ref.angle) < math.radians(0.05)
    assert f.rms == pytest.approx(ref.rms, rel=0.1) and f.n_points == 145
    # the lecture's construction with the same weights lies farther from the points
    lec = fuse_lecture(a, b, extend=True, weights=(a.n_points, b.n_points))
    assert abs(lec.angle - ref.angle) > 5 * abs(f.angle - ref.angle)


def test_a_longer_observation_does_not_move_a_well_observed_line_where_it_was_measured():
    """A line x = 0..1 rising 2 cm, weight 100, fused with one longer observation at y = 0 (weight 1):
    by moments it stays within 1 mm of itself at x = 0.5; the lecture's construction carries its end
    offsets out to x = 4 and moves it by more than 5 mm there."""
    old, new = LineSegment(0.0, 0.0, 1.0, 0.02), LineSegment(0.0, 0.0, 4.0, 0.0)

    def y_at(s, x):
        return s.y1 + (x - s.x1) / (s.x2 - s.x1) * (s.y2 - s.y1)
    mom = fuse_moments(new, old, extend=True, weights=(1.0, 100.0))
    lec = fuse_lecture(new, old, extend=True, weights=(1.0, 100.0))
    assert abs(y_at(mom, 0.5) - 0.01) < 1e-3
    assert abs(y_at(lec, 0.5) - 0.01) > 5e-3


def test_moments_fusion_refuses_bad_input_and_linemap_uses_it():
    """Zero weights or a zero-length line raise InvalidInput; MatchConfig(fusion=...) is checked;
    LineMap(fusion="moments") fuses two observations of a wall into one line with count 2."""
    a, b = LineSegment(0.0, 0.0, 4.0, 0.0), LineSegment(1.0, 0.04, 3.0, 0.04)
    for bad in ((0.0, 0.0), (-1.0, 1.0), (math.inf, 1.0)):
        with pytest.raises(InvalidInput):
            fuse_moments(a, b, weights=bad)
    with pytest.raises(InvalidInput):
        fuse_moments(a, LineSegment(1.0, 0.0, 1.0, 0.0))
    with pytest.raises(InvalidInput):
        MatchConfig(fusion="median")
    with pytest.raises(InvalidInput):
        MatchConfig(evidence_points=0)
    w = LineMap(MatchConfig(fusion="moments", extend=False))
    w.add(a)
    assert w.add(b) == "fused" and len(w) == 1 and w.lines[0].count == 2
    assert w.lines[0].segment.y1 == pytest.approx(0.02) and w.lines[0].segment.y2 == pytest.approx(0.02)
    # where the two constructions differ, LineMap follows cfg.fusion
    old, new = LineSegment(0.0, 0.0, 1.0, 0.02), LineSegment(0.0, 0.0, 4.0, 0.0)
    for fusion, fn in (("moments", fuse_moments), ("lecture", fuse_lecture)):
        m = LineMap(MatchConfig(fusion=fusion))
        m.add(old)
        m.add(new)
        ref = fn(new, old, True, (1.0, 1.0))
        assert m.lines[0].segment.as_array() == pytest.approx(ref.as_array(), abs=1e-12)
    assert abs(fuse_moments(new, old, True).y2 - fuse_lecture(new, old, True).y2) > 1e-3


# ------------------------------------------------------------------ evidence from the scan's points
def cast_scan(x: float, y: float, walls, n_beams: int = 181, theta: float = math.pi / 2,
              beams: slice | None = None) -> ScanPoints:
    """Noise-free scan over 180 degrees from (x, y) facing ``theta`` against segments [x1, y1, x2, y2]
    (only the beams ``beams`` valid if given)."""
    phi = -math.pi / 2 + math.pi * np.arange(n_beams) / (n_beams - 1)
    dirs = np.column_stack((np.cos(theta + phi), np.sin(theta + phi)))
    r = np.full(n_beams, np.inf)
    for x1, y1, x2, y2 in walls:
        e = np.array([x2 - x1, y2 - y1])
        den = dirs[:, 0] * e[1] - dirs[:, 1] * e[0]
        with np.errstate(divide="ignore", invalid="ignore"):
            t = ((x1 - x) * e[1] - (y1 - y) * e[0]) / den
            s = ((x1 - x) * dirs[:, 1] - (y1 - y) * dirs[:, 0]) / den
        r = np.where((t > 0) & (s >= 0) & (s <= 1) & (t < r), t, r)
    if beams is not None:
        valid = np.zeros(n_beams, dtype=bool)
        valid[beams] = True
        r = np.where(valid, r, np.nan)
    return scan_to_points(r, -math.pi / 2, math.pi / (n_beams - 1), Pose2D(x, y, theta), 0.0, 20.0)


def test_scan_points_on_a_line_count_as_an_observation():
    """A wall seen once as a line; a later scan measures 9 points on it (too few beams for a line of
    its own here): count 2. A scan with 3 points on it (< evidence_points) leaves it seen once."""
    wall = (0.0, 3.0, 4.0, 3.0)
    few = cast_scan(2.0, 0.0, [wall], beams=slice(88, 91))
    some = cast_scan(2.0, 0.0, [wall], beams=slice(84, 93))
    assert len(few.world) == 3 and len(some.world) == 9
    w = LineMap(MatchConfig(evidence_points=5))
    ev = w.add_scan([LineSegment(*wall, n_points=50)], cast_scan(2.0, 0.0, [wall]))
    assert (ev.added, ev.observed, w.lines[0].count) == (1, 0, 1)       # its own points do not count again
    ev = w.add_scan([], few)
    assert (ev.observed, ev.seen_through, w.lines[0].count) == (0, 0, 1)
    ev = w.add_scan([], some)
    assert (ev.observed, w.lines[0].count, w.lines[0].misses) == (1, 2, 0)


def test_a_line_fused_in_a_scan_is_not_counted_again_from_its_points():
    """A wall seen in two scans as a line: count 2, not 3, although the second scan's points lie on it."""
    wall = (0.0, 3.0, 4.0, 3.0)
    w = LineMap()
    w.add_scan([LineSegment(*wall, n_points=50)], cast_scan(2.0, 0.0, [wall]))
    ev = w.add_scan([LineSegment(0.5, 3.01, 3.5, 3.01, n_points=40)], cast_scan(2.0, 0.5, [wall]))
    assert (ev.fused, ev.observed) == (1, 0) and len(w) == 1 and w.lines[0].count == 2


def test_a_line_seen_through_later_is_pruned_and_one_never_checked_is_kept():
    """A person (a 0.4 m line at y = 1.5) seen once, then the robot's beams pass through that place to the
    wall at y = 3: misses 1, pruned by prune(2, max_misses=0). A line behind the robot that no later scan
    looked at, and one hidden behind the wall (the beams end before it), stay seen once and unrefuted
    and are kept; prune(2) alone removes all four lines seen once (the wall too)."""
    wall = (-2.0, 3.0, 6.0, 3.0)
    person = LineSegment(1.8, 1.5, 2.2, 1.5, n_points=8)
    behind = LineSegment(0.0, -3.0, 1.0, -3.0, n_points=10)
    hidden = LineSegment(1.0, 4.0, 3.0, 4.0, n_points=20)
    w = LineMap(MatchConfig(evidence_points=5))
    for seg in (person, behind, hidden):
        w.add(seg)
    ev = w.add_scan([LineSegment(*wall, n_points=150)], cast_scan(2.0, 0.0, [wall]))
    assert ev.seen_through == 1
    by_y = {round(m.segment.y1, 1): m for m in w.lines}
    assert by_y[1.5].misses == 1 and by_y[1.5].count == 1
    assert by_y[-3.0].misses == 0 and by_y[4.0].misses == 0
    assert len(w.array(2, max_misses=0)) == 3 and len(w.segments(2)) == 0
    kept = LineMap(MatchConfig(evidence_points=5))
    for seg in (person, behind, hidden):
        kept.add(seg)
    kept.add_scan([LineSegment(*wall, n_points=150)], cast_scan(2.0, 0.0, [wall]))
    assert kept.prune(2, max_misses=0) == 1
    assert sorted(round(m.segment.y1, 1) for m in kept.lines) == [-3.0, 3.0, 4.0]
    assert w.prune(2) == 4 and len(w) == 0


def test_misses_add_up_when_lines_are_fused():
    """A line seen through once and then fused with a new observation keeps its miss (misses 1, count 2)."""
    w = LineMap()
    w.add(LineSegment(1.0, 1.5, 3.0, 1.5, n_points=20))
    w.add_scan([], cast_scan(2.0, 0.0, [(-2.0, 3.0, 6.0, 3.0)]))
    assert w.lines[0].misses == 1
    w.add(LineSegment(1.2, 1.52, 2.8, 1.52, n_points=15))
    assert len(w) == 1 and (w.lines[0].count, w.lines[0].misses) == (2, 1)
