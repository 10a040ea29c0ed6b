"""Line matching: incremental building of the world model W = {m_1, ..., m_n} (lecture 2.3).

For a new line m_j (lecture 2.3, "Geometrische Weltmodellierung", Line Matching):

1. Candidates are the lines m_i in W whose "Linienumrahmung" overlaps that of m_j.
   The Linienumrahmung of a line is taken here as the rectangle around the
   segment, ``box_margin`` wider on each side and longer at each end; overlap is
   tested exactly (separating axes of two oriented rectangles).
2. m_i and m_j are fused when the slope-angle difference
   delta_phi = phi_{m_i} - phi_{m_j} (modulo pi) and the maximum distance d_max
   (of the shorter line's endpoints from the longer line) lie within tolerance.
3. Fusion: a helper line parallel to the longer line A A' and as long as it; the
   perpendiculars between helper line and longer line (i.e. through A and A');
   onto them the perpendicular is dropped from one endpoint of the shorter line
   each, giving the feet B and B'; halving A B and A' B' gives C and C'; the
   fused line is C C' (:func:`fuse_lecture`).

Otherwise m_j is added to W. Each line counts how many observations it fused
(observation count); lines seen fewer than ``min_count`` times can be pruned.

Weighting (``weighting``, default "count"): the lecture halves A B and A' B',
i.e. gives both lines the same weight. Applied incrementally that is a running
average with weight 1/2 on the newest observation: a wall line built from 100
scans moves half-way towards every new (noisy, possibly short and tilted)
observation, and its two ends drift independently, so long walls ended up tilted
and offset by several centimetres (real ACES log: 0.750 -> 0.824 of the scan
points within 5 cm of the map by this change alone; simulated building: a 2.6 m
wall beside a door tilted by 1.5 degrees). With weights W_l (longer line) and
W_s (shorter line) the construction stays the lecture's -- same helper line,
feet B, B' -- but C divides A B, and C' divides A' B', in the ratio W_s : W_l,
i.e. C = A + W_s / (W_l + W_s) (B - A). "count" uses the observation counts (two
single observations are halved exactly as in the lecture; the fused line's
offsets become a running mean over all its observations), "points" the numbers of scan
points, "lecture" always halves.

Extension beyond the lecture (``extend=True``, default): the lecture's C C' is
as long as the longer line, so a wall seen piecewise would never grow; the
fused line is therefore extended along C C' to cover the projections of all four
endpoints. ``extend=False`` keeps exactly C C'. After a fusion the fused line is
matched again against the remaining lines, so that an observation bridging two
pieces of a wall joins them.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from rki_mobile.core.errors import InvalidInput
from rki_mobile.core.lines.scan import LineSegment

__all__ = ["MatchConfig", "MapLine", "LineMap", "fuse_lecture", "boxes_overlap", "line_match", "WEIGHTINGS"]

WEIGHTINGS = ("lecture", "count", "points")


@dataclass(frozen=True)
class MatchConfig:
    """Tolerances of line matching.

    Attributes:
        box_margin: Half-width of the Linienumrahmung and its overhang at the ends [m].
        max_angle: Largest slope-angle difference |delta_phi| for fusion [rad].
        max_dist: Largest distance d_max of the shorter line's endpoints from the longer line [m].
        extend: Extend the fused line C C' to the union of both lines (see module doc).
        max_refuse: Most re-matches of one fused line against the rest of W per insertion [1].
        weighting: How C divides A B (and C' divides A' B') in a fusion: "lecture" halves
            them (the lecture's construction), "count" divides them in the ratio of the
            observation counts of the two lines, "points" in the ratio of their scan-point
            numbers (see :func:`fuse_lecture`). "lecture" and "count" fuse two single
            observations alike.
    """

    box_margin: float = 0.1
    max_angle: float = math.radians(5.0)
    max_dist: float = 0.08
    extend: bool = True
    max_refuse: int = 8
    weighting: str = "count"

    def __post_init__(self) -> None:
        if self.weighting not in WEIGHTINGS:
            raise InvalidInput(f"MatchConfig.weighting={self.weighting!r}; valid: {', '.join(WEIGHTINGS)}")
        for name in ("box_margin", "max_angle", "max_dist"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v >= 0.0):
                raise InvalidInput(f"MatchConfig.{name}={v!r} is invalid; valid: finite and >= 0")
        if not (isinstance(self.max_refuse, int) and self.max_refuse >= 0):
            raise InvalidInput(f"MatchConfig.max_refuse={self.max_refuse!r}; valid: integer >= 0")


@dataclass(frozen=True)
class MapLine:
    """A line of the world model W.

    Attributes:
        segment: The line [m].
        count: Observations fused into it [1].
    """

    segment: LineSegment
    count: int = 1


def fuse_lecture(longer: LineSegment, shorter: LineSegment, extend: bool = False,
                 weights: tuple[float, float] | None = None) -> LineSegment:
    """Fuse two lines by the lecture's construction (lecture 2.3, Line Matching, step 3).

    With A A' the longer line, u its unit direction and n its unit normal, the
    perpendiculars through A and A' are A + s n and A' + s n. The shorter line's
    endpoints P, P' (ordered along u) have the feet B = A + ((P - A) . n) n and
    B' = A' + ((P' - A') . n) n on them; C = (A + B) / 2, C' = (A' + B') / 2.

    With ``weights = (W_l, W_s)`` C divides A B (and C' divides A' B') in the ratio
    W_s : W_l instead of halving it: C = A + W_s / (W_l + W_s) (B - A) (see the
    module doc); ``None`` or equal weights give the lecture's midpoints.

    Args:
        longer: The longer line A A' (the caller decides which is longer).
        shorter: The shorter line.
        extend: Extend C C' to cover the projections of all four endpoints (not in the lecture).
        weights: (weight of the longer, weight of the shorter line), finite, >= 0,
            not both 0; None halves (the lecture).

    Returns:
        The fused line C C' (n_points summed, rms the larger of both).

    Raises:
        InvalidInput: If the longer line has zero length or the weights are invalid.
    """
    ax, ay, a2x, a2y = longer.x1, longer.y1, longer.x2, longer.y2
    L = math.hypot(a2x - ax, a2y - ay)
    if not L > 0.0:
        raise InvalidInput(f"cannot fuse onto a zero-length line {longer}")
    ux, uy = (a2x - ax) / L, (a2y - ay) / L
    nx, ny = -uy, ux
    p, q = (shorter.x1, shorter.y1), (shorter.x2, shorter.y2)
    if (p[0] - ax) * ux + (p[1] - ay) * uy > (q[0] - ax) * ux + (q[1] - ay) * uy:
        p, q = q, p
    sb = (p[0] - ax) * nx + (p[1] - ay) * ny
    sb2 = (q[0] - a2x) * nx + (q[1] - a2y) * ny
    bx, by = ax + sb * nx, ay + sb * ny
    b2x, b2y = a2x + sb2 * nx, a2y + sb2 * ny
    w = 0.5
    if weights is not None:
        wl, ws = float(weights[0]), float(weights[1])
        if not (math.isfinite(wl) and math.isfinite(ws) and wl >= 0.0 and ws >= 0.0 and wl + ws > 0.0):
            raise InvalidInput(f"fusion weights {weights!r} are invalid; valid: finite, >= 0, not both 0")
        w = ws / (wl + ws)
    cx, cy = ax + w * (bx - ax), ay + w * (by - ay)
    c2x, c2y = a2x + w * (b2x - a2x), a2y + w * (b2y - a2y)
    n_pts = longer.n_points + shorter.n_points
    rms = max(longer.rms, shorter.rms)
    if not extend:
        return LineSegment(cx, cy, c2x, c2y, n_pts, rms)
    dx, dy = c2x - cx, c2y - cy
    lc = math.hypot(dx, dy)
    ex, ey = dx / lc, dy / lc
    ts = [(px - cx) * ex + (py - cy) * ey
          for px, py in ((ax, ay), (a2x, a2y), p, q)]
    t0, t1 = min(ts), max(ts)
    return LineSegment(cx + t0 * ex, cy + t0 * ey, cx + t1 * ex, cy + t1 * ey, n_pts, rms)


def _rect(seg: np.ndarray, margin: float):
    d = seg[..., 2:] - seg[..., :2]
    L = np.hypot(d[..., 0], d[..., 1])
    u = d / np.maximum(L, 1e-12)[..., None]
    n = np.stack((-u[..., 1], u[..., 0]), axis=-1)
    c = 0.5 * (seg[..., :2] + seg[..., 2:])
    return c, u, n, 0.5 * L + margin, np.full_like(L, margin)


def boxes_overlap(seg: np.ndarray, others: np.ndarray, margin: float) -> np.ndarray:
    """Whether the Linienumrahmung of ``seg`` overlaps those of ``others``.

    Args:
        seg: One segment [x1, y1, x2, y2], shape (4,) [m].
        others: Segments, shape (S, 4) [m].
        margin: Half-width of each rectangle and overhang at the ends [m].

    Returns:
        Boolean mask, shape (S,) (separating-axis test of oriented rectangles).
    """
    c1, u1, n1, e1u, e1n = _rect(np.asarray(seg, float)[None, :], margin)
    c2, u2, n2, e2u, e2n = _rect(np.asarray(others, float).reshape(-1, 4), margin)
    t = c2 - c1
    sep = np.zeros(len(c2), dtype=bool)
    for axis in (np.broadcast_to(u1, u2.shape), np.broadcast_to(n1, u2.shape), u2, n2):
        dist = np.abs((t * axis).sum(-1))
        r1 = e1u * np.abs((u1 * axis).sum(-1)) + e1n * np.abs((n1 * axis).sum(-1))
        r2 = e2u * np.abs((u2 * axis).sum(-1)) + e2n * np.abs((n2 * axis).sum(-1))
        sep |= dist > r1 + r2
    return ~sep


def line_match(seg: LineSegment, others: np.ndarray, cfg: MatchConfig) -> tuple[np.ndarray, np.ndarray]:
    """Which lines of W may be fused with ``seg`` (steps 1 and 2 of Line Matching).

    Returns:
        (mask, d_max): fusable lines, shape (S,), and d_max of each pair [m]
        (the shorter line's endpoints measured from the longer line).
    """
    others = np.asarray(others, float).reshape(-1, 4)
    s = seg.as_array()
    # the Linienumrahmung lies within the segment's axis-aligned box grown by margin * sqrt(2):
    # test that first and the oriented rectangles only where those boxes overlap
    g = 2.0 * cfg.box_margin * math.sqrt(2.0) + 1e-9
    ok = ((np.minimum(others[:, 0], others[:, 2]) <= max(s[0], s[2]) + g)
          & (np.maximum(others[:, 0], others[:, 2]) >= min(s[0], s[2]) - g)
          & (np.minimum(others[:, 1], others[:, 3]) <= max(s[1], s[3]) + g)
          & (np.maximum(others[:, 1], others[:, 3]) >= min(s[1], s[3]) - g))
    cand = np.flatnonzero(ok)
    if cand.size:
        ok[cand] = boxes_overlap(s, others[cand], cfg.box_margin)
    d_o = others[:, 2:] - others[:, :2]
    len_o = np.hypot(d_o[:, 0], d_o[:, 1])
    ang_o = np.arctan2(d_o[:, 1], d_o[:, 0])
    dphi = np.abs((math.atan2(s[3] - s[1], s[2] - s[0]) - ang_o + math.pi / 2) % math.pi - math.pi / 2)
    ok &= dphi <= cfg.max_angle
    L = seg.length
    # d_max: endpoints of the shorter measured from the (infinite) longer line
    n_o = np.stack((-d_o[:, 1], d_o[:, 0]), -1) / np.maximum(len_o, 1e-12)[:, None]
    dist_seg_from_o = np.maximum(np.abs(((s[:2] - others[:, :2]) * n_o).sum(-1)),
                                 np.abs(((s[2:] - others[:, :2]) * n_o).sum(-1)))
    if L > 0:
        ns = np.array([-(s[3] - s[1]), s[2] - s[0]]) / L
        dist_o_from_seg = np.maximum(np.abs((others[:, :2] - s[:2]) @ ns), np.abs((others[:, 2:] - s[:2]) @ ns))
    else:
        dist_o_from_seg = np.full(len(others), np.inf)
    d_max = np.where(len_o >= L, dist_seg_from_o, dist_o_from_seg)
    ok &= d_max <= cfg.max_dist
    return ok, d_max


class LineMap:
    """The world model W = {m_1, ..., m_n} built incrementally by line matching (lecture 2.3).

    Args:
        cfg: Matching tolerances (defaults if None).
    """

    def __init__(self, cfg: MatchConfig | None = None) -> None:
        self.cfg = cfg or MatchConfig()
        self._lines: list[MapLine] = []
        self._arr = np.zeros((0, 4))
        self.fused = 0
        self.added = 0

    def __len__(self) -> int:
        return len(self._lines)

    @property
    def lines(self) -> tuple[MapLine, ...]:
        """The lines of W with their observation counts."""
        return tuple(self._lines)

    def segments(self, min_count: int = 1) -> list[LineSegment]:
        """Segments of the lines seen at least ``min_count`` times."""
        return [m.segment for m in self._lines if m.count >= min_count]

    def array(self, min_count: int = 1) -> np.ndarray:
        """Endpoints of the lines seen at least ``min_count`` times, shape (S, 4) [m]."""
        return np.array([m.segment.as_array() for m in self._lines if m.count >= min_count]).reshape(-1, 4)

    def add(self, seg: LineSegment, count: int = 1) -> str:
        """Insert a new line m_j: fuse it with matching lines of W or add it.

        Args:
            seg: The new line (map frame) [m]; non-finite or zero-length lines are rejected.
            count: Observations it stands for [1].

        Returns:
            "fused" or "added".

        Raises:
            InvalidInput: For a non-finite or zero-length line.
        """
        vals = (seg.x1, seg.y1, seg.x2, seg.y2)
        if not all(math.isfinite(v) for v in vals) or not seg.length > 0.0:
            raise InvalidInput(f"line {seg} must have finite endpoints and a length > 0 [m]")
        current, cnt, result = seg, count, "added"
        for _ in range(self.cfg.max_refuse + 1):
            if not self._lines:
                break
            ok, d_max = line_match(current, self._arr, self.cfg)
            if not ok.any():
                break
            k = int(np.flatnonzero(ok)[np.argmin(d_max[ok])])
            other = self._lines[k]
            wo, wc = self._weight(other.segment, other.count), self._weight(current, cnt)
            if other.segment.length >= current.length:
                current = fuse_lecture(other.segment, current, self.cfg.extend, (wo, wc))
            else:
                current = fuse_lecture(current, other.segment, self.cfg.extend, (wc, wo))
            cnt += other.count
            self._remove(k)
            result = "fused"
        self._lines.append(MapLine(current, cnt))
        self._arr = np.vstack((self._arr, current.as_array()[None, :]))
        if result == "fused":
            self.fused += 1
        else:
            self.added += 1
        return result

    def _weight(self, seg: LineSegment, count: int) -> float:
        """Weight of a line in a fusion, per ``cfg.weighting``."""
        w = self.cfg.weighting
        if w == "lecture":
            return 1.0
        if w == "points" and seg.n_points > 0:
            return float(seg.n_points)
        return float(count)

    def add_many(self, segments) -> int:
        """Insert several lines; returns how many were fused."""
        return sum(self.add(s) == "fused" for s in segments)

    def prune(self, min_count: int = 2, min_points: int | None = None) -> int:
        """Remove lines observed fewer than ``min_count`` times; returns how many were removed.

        Args:
            min_count: Fewest observations of a kept line [1].
            min_points: If given, a line with at least this many scan points (``n_points``)
                is kept even if observed fewer than ``min_count`` times [1].
        """
        keep = [m for m in self._lines
                if m.count >= min_count or (min_points is not None and m.segment.n_points >= min_points)]
        removed = len(self._lines) - len(keep)
        self._lines = keep
        self._arr = np.array([m.segment.as_array() for m in keep]).reshape(-1, 4)
        return removed

    def _remove(self, k: int) -> None:
        del self._lines[k]
        self._arr = np.delete(self._arr, k, axis=0)
