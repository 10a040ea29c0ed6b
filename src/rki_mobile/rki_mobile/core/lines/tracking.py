"""Line tracking (lecture 2.3, "Messdatenaggregation", Line Tracking).

While the points (x_i, y_i) of a scan come in, a line a x + b y = c is laid
through each new point and the n - 1 previous points of the current line,
with (all sums over i = 1..n)

    a = sum x_i * sum y_i^2 - sum y_i * sum x_i y_i,
    b = sum y_i * sum x_i^2 - sum x_i * sum x_i y_i,
    c = sum x_i^2 * sum y_i^2 - (sum x_i y_i)^2,

and the points are taken to belong to one line until the error

    epsilon = c (n c - a sum x_i - b sum y_i) / (n (a^2 + b^2))

exceeds a given threshold. Then the line is closed (without the new point)
and a new one starts at the new point.

What the formulas are: (a/c, b/c) is the least-squares solution of
a' x_i + b' y_i = 1, and epsilon equals the mean squared orthogonal distance of
the n points from that line [m^2] (since sum (a' x_i + b' y_i - 1)^2 =
n - a' sum x_i - b' sum y_i at the optimum). The fit is degenerate
(a^2 + b^2 = 0, which here means c = 0) exactly when the points lie on a line
through the origin; the points are therefore fitted in the *sensor* frame,
where a wall never passes through the scanner, and the segments are then
moved into the map frame.

Speed: with prefix (cumulative) sums of x, y, x^2, y^2, x y the sums of any
run of points are five differences, so each incremental fit is O(1); the first
point at which epsilon exceeds the threshold is found with vectorised
comparisons over a window of new points that grows geometrically (not per point).

Extension beyond the lecture (optional, on by default): a line is also closed
when the new point lies farther than ``point_max`` from the line through the
previous points; without it a few points round a corner are absorbed before
the *mean* error epsilon grows past its threshold. ``point_max=None`` gives the
lecture's criterion alone. The point test starts only once the line has
``point_max_from`` points (default: ``min_points``): the line through two or
three neighbouring points has an arbitrary direction when the point spacing is
comparable to the range noise (real scanner: 1 degree, ~3.5 cm spacing at 2 m,
ranges quantised to 5 cm), and testing against it broke real walls into
fragments shorter than ``min_points`` that were then dropped. A line shorter
than ``point_max_from`` is closed by the lecture's epsilon alone.

Extension (``restart``, on by default): the lecture starts the next line at the
point that closed the current one. If that point is an outlier (a single stray
return, a leg, the edge of a door frame) the new line through it closes again
after one or two points, and those points are lost with it. A line that cannot
reach ``min_points`` points therefore drops only its first point, and tracking
restarts at the following point; a line that reaches ``min_points`` closes as in
the lecture. ``restart=False`` gives the plain tracker. (Each dropped point is
counted in ``SkipCounts.too_few_points`` as a one-point candidate line.)
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from rki_mobile.core.errors import InvalidInput
from rki_mobile.core.geometry2d import Pose2D
from rki_mobile.core.lines.scan import LineSegment, ScanPoints, SkipCounts

__all__ = ["TrackingConfig", "LineExtraction", "lecture_fit", "lecture_fit_from_sums",
           "track_lines", "extract_lines_tracking", "split_runs", "segment_from_points"]

_DEGENERATE_REL = 1e-12


@dataclass(frozen=True)
class TrackingConfig:
    """Parameters of line tracking (and of the run splitting shared with split-and-merge).

    Attributes:
        eps_max: Threshold of the lecture's error epsilon (mean squared orthogonal
            distance) [m^2]; too small splits noisy walls, too large merges corners.
        point_max: Largest distance of a new point from the line so far [m], or None
            for the lecture's epsilon criterion alone.
        min_points: Fewest points of a kept line [1] (>= 2).
        min_length: Shortest kept line [m] (> 0; shorter and zero-length lines are skipped).
        gap_abs: Consecutive points farther apart than gap_abs + gap_rel * range
            never share a line [m].
        gap_rel: Range-proportional part of the gap [1].
        max_missing_beams: Consecutive invalid beams tolerated inside one line [1].
        point_max_from: Points a line must have before the point_max test applies [1]
            (>= 2; None: ``min_points``); shorter lines are closed by epsilon alone.
        restart: If a line is closed with fewer than ``min_points`` points (it would be
            dropped), drop only its first point and start the next line at the following
            point, instead of at the point that closed it (see module doc); False gives
            the plain tracker.
    """

    eps_max: float = 4e-4
    point_max: float | None = 0.06
    min_points: int = 6
    min_length: float = 0.2
    gap_abs: float = 0.2
    gap_rel: float = 0.05
    max_missing_beams: int = 2
    point_max_from: int | None = None
    restart: bool = True

    @property
    def point_max_start(self) -> int:
        """Points a line must have before the point_max test applies (point_max_from resolved) [1]."""
        return self.min_points if self.point_max_from is None else self.point_max_from

    def __post_init__(self) -> None:
        checks = [
            ("eps_max", self.eps_max > 0.0 and math.isfinite(self.eps_max), "finite and > 0 [m^2]"),
            ("point_max", self.point_max is None or (self.point_max > 0.0 and math.isfinite(self.point_max)),
             "None or finite and > 0 [m]"),
            ("min_points", isinstance(self.min_points, int) and self.min_points >= 2, "integer >= 2"),
            ("min_length", self.min_length > 0.0 and math.isfinite(self.min_length), "finite and > 0 [m]"),
            ("gap_abs", self.gap_abs > 0.0 and math.isfinite(self.gap_abs), "finite and > 0 [m]"),
            ("gap_rel", self.gap_rel >= 0.0 and math.isfinite(self.gap_rel), "finite and >= 0"),
            ("max_missing_beams", isinstance(self.max_missing_beams, int) and self.max_missing_beams >= 0,
             "integer >= 0"),
            ("point_max_from", self.point_max_from is None
             or (isinstance(self.point_max_from, int) and self.point_max_from >= 2), "None or integer >= 2"),
            ("restart", isinstance(self.restart, bool), "True or False"),
        ]
        for name, ok, valid in checks:
            if not ok:
                raise InvalidInput(f"TrackingConfig.{name}={getattr(self, name)!r} is invalid; valid: {valid}")


@dataclass
class LineExtraction:
    """Lines of one scan.

    Attributes:
        local: Segments in the sensor frame.
        world: The same segments in the map frame.
        spans: Point index range [start, end) of each segment in the ScanPoints arrays.
        skipped: What was skipped and why.
    """

    local: list[LineSegment] = field(default_factory=list)
    world: list[LineSegment] = field(default_factory=list)
    spans: list[tuple[int, int]] = field(default_factory=list)
    skipped: SkipCounts = field(default_factory=SkipCounts)


def lecture_fit_from_sums(n, sx, sy, sxx, syy, sxy):
    """The lecture's a, b, c and epsilon from the point sums (Line Tracking, lecture 2.3).

    All arguments are arrays of the same shape (or scalars): n the number of points,
    sx = sum x_i, sy = sum y_i, sxx = sum x_i^2, syy = sum y_i^2, sxy = sum x_i y_i [m, m^2].

    Returns:
        (a, b, c, eps, degenerate): the line a x + b y = c (a, b [m^3], c [m^4]), the error
        epsilon [m^2] (NaN where degenerate) and the mask where a^2 + b^2 = 0 up to rounding.
    """
    a = sx * syy - sy * sxy
    b = sy * sxx - sx * sxy
    c = sxx * syy - sxy * sxy
    ab2 = a * a + b * b
    degenerate = ~(c > _DEGENERATE_REL * sxx * syy) | ~(ab2 > 0.0)
    with np.errstate(invalid="ignore", divide="ignore"):
        eps = np.where(degenerate, np.nan, c * (n * c - a * sx - b * sy) / (n * np.where(degenerate, 1.0, ab2)))
    return a, b, c, eps, degenerate


def lecture_fit(x: np.ndarray, y: np.ndarray) -> tuple[float, float, float, float]:
    """The lecture's line a x + b y = c through points and its error epsilon.

    Args:
        x: Point x coordinates, shape (n,) [m].
        y: Point y coordinates, shape (n,) [m].

    Returns:
        (a, b, c, eps) as in :func:`lecture_fit_from_sums` (eps NaN if degenerate).
    """
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    a, b, c, eps, _ = lecture_fit_from_sums(float(x.size), x.sum(), y.sum(), (x * x).sum(),
                                            (y * y).sum(), (x * y).sum())
    return float(a), float(b), float(c), float(eps)


def split_runs(local: np.ndarray, ranges: np.ndarray, beam: np.ndarray,
               cfg: TrackingConfig) -> list[tuple[int, int]]:
    """Split scan points into runs [start, end) that may share lines.

    A run breaks where consecutive points are farther apart than
    gap_abs + gap_rel * range or more than max_missing_beams beams are missing.
    """
    m = len(local)
    if m == 0:
        return []
    d = np.hypot(np.diff(local[:, 0]), np.diff(local[:, 1]))
    limit = cfg.gap_abs + cfg.gap_rel * np.minimum(ranges[:-1], ranges[1:])
    brk = (d > limit) | (np.diff(beam) > cfg.max_missing_beams + 1)
    cuts = np.flatnonzero(brk) + 1
    edges = np.concatenate(([0], cuts, [m]))
    return [(int(s), int(e)) for s, e in zip(edges[:-1], edges[1:])]


def segment_from_points(x: np.ndarray, y: np.ndarray, cfg: TrackingConfig,
                        skipped: SkipCounts) -> LineSegment | None:
    """Fit the lecture's line to points and cut it at the projections of the first and last point.

    Returns None (and counts the reason in ``skipped``) for too few points, a degenerate
    fit or a line shorter than ``cfg.min_length``.
    """
    n = x.size
    if n < cfg.min_points:
        skipped.too_few_points += 1
        return None
    a, b, c, eps = lecture_fit(x, y)
    if not math.isfinite(eps):
        skipped.degenerate += 1
        return None
    norm = math.hypot(a, b)
    nx, ny, d = a / norm, b / norm, c / norm
    ends = []
    for px, py in ((x[0], y[0]), (x[-1], y[-1])):
        off = nx * px + ny * py - d
        ends.append((float(px - off * nx), float(py - off * ny)))
    seg = LineSegment(ends[0][0], ends[0][1], ends[1][0], ends[1][1], int(n), math.sqrt(max(eps, 0.0)))
    if not seg.length >= cfg.min_length:
        skipped.too_short += 1
        return None
    return seg


def track_lines(local: np.ndarray, start: int, end: int, cfg: TrackingConfig,
                prefix: np.ndarray | None = None) -> list[tuple[int, int]]:
    """Line tracking over the points local[start:end] (one run); returns point spans [s, e).

    Args:
        local: Points in the sensor frame, shape (N, 2) [m].
        start: First point of the run.
        end: One past the last point of the run.
        cfg: Thresholds.
        prefix: Optional prefix sums of (x, y, x^2, y^2, x y), shape (N + 1, 5).

    Returns:
        Spans of consecutive points that the tracker assigns to one line (not yet
        filtered by min_points/min_length). With ``cfg.restart`` a point dropped as
        the start of a line that could not reach ``min_points`` is a span of one point.
    """
    if prefix is None:
        prefix = _prefix(local)
    spans = []
    s = start
    while s < end:
        if end - s < 2:
            spans.append((s, end))
            break
        e = _line_end(local, prefix, s, end, cfg)
        if cfg.restart and e - s < cfg.min_points and e < end:
            spans.append((s, s + 1))      # s cannot start a line: drop it, try again from s + 1
            s += 1
            continue
        spans.append((s, e))
        s = e
    return spans


def _line_end(local: np.ndarray, prefix: np.ndarray, s: int, end: int, cfg: TrackingConfig) -> int:
    """First point (index) that closes the line starting at s, or ``end``.

    Looks at a window of new points first and widens it only if the line is still
    open at its end, so a short line costs O(its length), not O(run length).
    """
    pm = cfg.point_max
    k_from = max(2, cfg.point_max_start)
    lo = s + 1
    width = max(32, 4 * cfg.min_points)
    while True:
        hi = min(end, lo + width)
        # fits through points s..j for j = lo - 1 .. hi - 1: element k + 1 is the line with
        # the new point i = lo + k, element k the line through the points before it
        j = np.arange(lo - 1, hi)
        sums = prefix[j + 1] - prefix[s]
        n = (j - s + 1).astype(float)
        a, b, c, eps, deg = lecture_fit_from_sums(n, sums[:, 0], sums[:, 1], sums[:, 2], sums[:, 3], sums[:, 4])
        i = j[1:]
        exceed = deg[1:] | (eps[1:] > cfg.eps_max)
        if pm is not None:
            # distance of point i from the line through points s..i-1, once those are
            # at least point_max_from (>= 2) points
            ap, bp, cp, dg = a[:-1], b[:-1], c[:-1], deg[:-1]
            with np.errstate(invalid="ignore", divide="ignore"):
                dist = np.abs(ap * local[i, 0] + bp * local[i, 1] - cp) / np.sqrt(ap * ap + bp * bp)
            exceed |= ~dg & (dist > pm) & (i - s >= k_from)
        hit = np.flatnonzero(exceed)
        if hit.size:
            return int(i[hit[0]])
        if hi >= end:
            return end
        lo, width = hi, 4 * width


def _prefix(local: np.ndarray) -> np.ndarray:
    x, y = local[:, 0], local[:, 1]
    cols = np.column_stack((x, y, x * x, y * y, x * y))
    out = np.zeros((len(local) + 1, 5))
    np.cumsum(cols, axis=0, out=out[1:])
    return out


def extract_lines_tracking(points: ScanPoints, cfg: TrackingConfig | None = None) -> LineExtraction:
    """Extract the lines of one scan by line tracking (lecture 2.3).

    Args:
        points: Scan points (see :func:`rki_mobile.core.lines.scan.scan_to_points`).
        cfg: Thresholds (defaults if None).

    Returns:
        Segments in the sensor and map frames, their point spans and the skip counts
        (invalid beams are taken over from ``points``).
    """
    cfg = cfg or TrackingConfig()
    out = LineExtraction()
    out.skipped.invalid_beams = points.n_invalid
    local = points.local
    if len(local) == 0:
        return out
    prefix = _prefix(local)
    for rs, re in split_runs(local, points.ranges, points.beam, cfg):
        for s, e in track_lines(local, rs, re, cfg, prefix):
            _emit(out, local, s, e, cfg, points.pose)
    return out


def _emit(out: LineExtraction, local: np.ndarray, s: int, e: int, cfg: TrackingConfig,
          pose: Pose2D) -> None:
    seg = segment_from_points(local[s:e, 0], local[s:e, 1], cfg, out.skipped)
    if seg is None:
        return
    out.local.append(seg)
    out.world.append(seg.transformed(pose))
    out.spans.append((s, e))
