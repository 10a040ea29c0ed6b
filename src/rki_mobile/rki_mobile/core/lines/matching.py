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

Fusion by moments (``fusion="moments"``, not in the lecture; default "lecture"):
the lecture's construction transfers the shorter line's two end offsets (the
feet B, B') to the ends A, A' of the longer line, wherever along it the shorter
line lies. Its offset therefore acts on the whole length of the longer line, and
its direction is replaced by the one between its end offsets stretched over that
length: a wall line built from 100 short observations and fused with one longer
observation loses most of its direction and moves by several millimetres where
it was measured, however small the new line's weight (see the tests). The fused
line is instead the orthogonal least-squares line (of all lines the one with the
smallest mean squared orthogonal distance, the quantity the lecture's error
epsilon measures) through the points of both lines, each line taken as its
weight W_l, W_s ("weighting") spread evenly along it with its RMS distance
``rms`` across it: second moments W (L^2 / 12 u u^T + rms^2 n n^T) about its
midpoint [m^2], combined about the common centroid (parallel-axis theorem); the
fused line passes through the centroid along the principal axis
(:func:`fuse_moments`). A new observation then pulls the fused line in
proportion to its weight and where its points lie, as a least-squares fit through
all the points would. With equal weights, parallel lines and ``extend=False`` it gives
the lecture's C C'. On the real ACES log (bench/linemap.py, count weighting) it
raises the share of the scan points within 5 cm of the map from 0.850 to 0.858
(all lines, unpruned: 0.909 to 0.919) and shortens the length over which the
map holds a wall twice from 260 m to 187 m.

Observation counts from the scan's points (:meth:`LineMap.add_scan`, not in
the lecture): W counts the observations of each line so that lines seen once
can be pruned (above). Counting only fused *lines* undercounts: a wall seen again
as a run of points that did not become a line of its own (fewer than
min_points consecutive points, broken by clutter, or a short fragment whose
direction is too noisy for ``max_angle``) is seen again all the same, and a
line seen once is only suspect if a later scan looked at it and did *not* see
it. ``add_scan`` therefore also weighs the scan's points against every line of
W that none of the scan's lines was fused into: if at least
``evidence_points`` points lie within ``max_dist`` of the line (foot of the
perpendicular on the segment) and they outnumber the beams through it, the
scan observed the line (count + 1); else if at least ``evidence_points``
beams cross the line and end farther than ``max_dist`` behind it, the scan
saw through it (``MapLine.misses`` + 1) -- free-space evidence against it (a
person who walked on, a door that was opened). ``prune(min_count,
max_misses=0)`` then removes the lines seen fewer than min_count times that
some scan saw through, and keeps those that no later scan contradicted (looked
at again by none, e.g. a room seen once through its door, or hidden behind
something since). Real ACES log (440 scans): with the lines seen
once pruned, 0.850 of the scan points lie within 5 cm of the map (fusion by
moments: 0.858); with the counts from the points 0.890, and pruning only the lines
seen once that a scan saw through 0.918 (37 of 484 lines seen once removed, almost
all in the corridors); with the lecture's fusion (line_map_node's default) and both
evidence rules 0.905. The simulated building keeps its figures (bench/linemap.py).
Evidence comes from the scans after a line was added (W keeps no points), and a
line counts at most one observation or one miss per scan; the thresholds are a
line's worth of points (``evidence_points``) and the fusion tolerance
``max_dist``, nothing fitted to one log (there ``evidence_points`` = 3 .. 10
gives 0.918 .. 0.919, and ``max_dist`` = 0.10 instead of 0.08 still 0.902).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from rki_mobile.core.errors import InvalidInput
from rki_mobile.core.lines.scan import LineSegment, ScanPoints

__all__ = ["MatchConfig", "MapLine", "LineMap", "ScanEvidence", "fuse_lecture", "fuse_moments", "boxes_overlap",
           "line_match", "WEIGHTINGS", "FUSIONS"]

WEIGHTINGS = ("lecture", "count", "points")
FUSIONS = ("lecture", "moments")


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
            observations alike. With ``fusion="moments"`` the weights are the lines' masses.
        fusion: "lecture" fuses by the lecture's construction (:func:`fuse_lecture`),
            "moments" by the least-squares line through both lines' points
            (:func:`fuse_moments`, see the module doc).
        evidence_points: Fewest points of a scan within ``max_dist`` of a line of W for
            :meth:`LineMap.add_scan` to count the scan as an observation of it, and fewest
            beams through it to count the scan as having seen through it [1] (>= 1; about
            a line's worth of points, e.g. the tracker's min_points).
    """

    box_margin: float = 0.1
    max_angle: float = math.radians(5.0)
    max_dist: float = 0.08
    extend: bool = True
    max_refuse: int = 8
    weighting: str = "count"
    fusion: str = "lecture"
    evidence_points: int = 5

    def __post_init__(self) -> None:
        if self.weighting not in WEIGHTINGS:
            raise InvalidInput(f"MatchConfig.weighting={self.weighting!r}; valid: {', '.join(WEIGHTINGS)}")
        if self.fusion not in FUSIONS:
            raise InvalidInput(f"MatchConfig.fusion={self.fusion!r}; valid: {', '.join(FUSIONS)}")
        if not (isinstance(self.evidence_points, int) and self.evidence_points >= 1):
            raise InvalidInput(f"MatchConfig.evidence_points={self.evidence_points!r}; valid: integer >= 1")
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
        count: Observations of it [1]: lines fused into it, and with :meth:`LineMap.add_scan`
            also scans whose points lay on it.
        misses: Scans that saw through it [1] (:meth:`LineMap.add_scan`: beams crossing it
            and ending behind it, see the module doc); summed over fused lines.
    """

    segment: LineSegment
    count: int = 1
    misses: int = 0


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


def fuse_moments(longer: LineSegment, shorter: LineSegment, extend: bool = False,
                 weights: tuple[float, float] | None = None) -> LineSegment:
    """Fuse two lines into the least-squares line through both lines' points (see the module doc).

    Each line i (midpoint m_i, unit direction u_i, unit normal n_i, length L_i, RMS
    distance rms_i of its points, weight W_i) stands for its points, spread evenly
    along it: their second moments about m_i are W_i (L_i^2 / 12 u_i u_i^T + rms_i^2
    n_i n_i^T). With the centroid c = (W_l m_l + W_s m_s) / (W_l + W_s) the moments
    about c are M = sum_i [W_i (...) + W_i (m_i - c)(m_i - c)^T]; the fused line
    passes through c along the eigenvector of M with the larger eigenvalue (the
    orthogonal least-squares line: smallest mean squared orthogonal distance, the
    quantity of the lecture's epsilon), and its RMS distance is
    sqrt(lambda_min / (W_l + W_s)).

    Args:
        longer: The longer line (fixes the extent without ``extend`` and the direction sense).
        shorter: The other line.
        extend: Cover the projections of all four endpoints (else those of ``longer``'s,
            as long as the lecture's C C').
        weights: (weight of the longer, weight of the shorter line), finite, >= 0, not
            both 0; None: equal weights.

    Returns:
        The fused line (n_points summed).

    Raises:
        InvalidInput: If a line has zero length or the weights are invalid.
    """
    wl, ws = (1.0, 1.0) if weights is None else (float(weights[0]), float(weights[1]))
    if not (math.isfinite(wl) and math.isfinite(ws) and wl >= 0.0 and ws >= 0.0 and wl + ws > 0.0):
        raise InvalidInput(f"fusion weights {weights!r} are invalid; valid: finite, >= 0, not both 0")
    segs = (longer, shorter)
    ends = np.array([[g.x1, g.y1, g.x2, g.y2] for g in segs], dtype=float)
    d = ends[:, 2:] - ends[:, :2]
    lengths = np.hypot(d[:, 0], d[:, 1])
    if not (lengths > 0.0).all():
        raise InvalidInput(f"cannot fuse a zero-length line: {longer}, {shorter}")
    u = d / lengths[:, None]
    n = np.column_stack((-u[:, 1], u[:, 0]))
    mid = 0.5 * (ends[:, :2] + ends[:, 2:])
    w = np.array([wl, ws])
    total = wl + ws
    c = (w[:, None] * mid).sum(0) / total
    rms = np.array([g.rms for g in segs])
    m = np.zeros((2, 2))
    for i in range(2):
        r = mid[i] - c
        m += w[i] * (lengths[i] ** 2 / 12.0 * np.outer(u[i], u[i]) + rms[i] ** 2 * np.outer(n[i], n[i])
                     + np.outer(r, r))
    lam, vec = np.linalg.eigh(m)
    e = vec[:, 1]
    if e @ u[0] < 0.0:
        e = -e
    pts = ends.reshape(-1, 2) if extend else ends[0].reshape(-1, 2)
    t = (pts - c) @ e
    p0, p1 = c + t.min() * e, c + t.max() * e
    return LineSegment(float(p0[0]), float(p0[1]), float(p1[0]), float(p1[1]),
                       longer.n_points + shorter.n_points, math.sqrt(max(float(lam[0]), 0.0) / total))


@dataclass
class ScanEvidence:
    """What one scan did to W (:meth:`LineMap.add_scan`) [1].

    Attributes:
        added: Lines of the scan added to W as new lines.
        fused: Lines of the scan fused with lines of W.
        observed: Lines of W (none of the scan's lines fused into them) that the scan's
            points lay on: their count went up by one.
        seen_through: Lines of W that the scan's beams passed through: their misses went up by one.
        refused: Lines of the scan refused (non-finite or zero length), skipped.
        reasons: What was wrong with the refused lines.
    """

    added: int = 0
    fused: int = 0
    observed: int = 0
    seen_through: int = 0
    refused: int = 0
    reasons: list = field(default_factory=list)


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

    def kept(self, min_count: int = 1, max_misses: int | None = None) -> list[MapLine]:
        """The lines that :meth:`prune` with these arguments would keep (W itself unchanged)."""
        return [m for m in self._lines if _kept(m, min_count, None, max_misses)]

    def segments(self, min_count: int = 1, max_misses: int | None = None) -> list[LineSegment]:
        """Segments of the lines that :meth:`prune` with these arguments would keep."""
        return [m.segment for m in self.kept(min_count, max_misses)]

    def array(self, min_count: int = 1, max_misses: int | None = None) -> np.ndarray:
        """Endpoints of the lines that :meth:`prune` with these arguments would keep, shape (S, 4) [m]."""
        return np.array([m.segment.as_array() for m in self.kept(min_count, max_misses)]).reshape(-1, 4)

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
        current, cnt, misses, result = seg, count, 0, "added"
        fuse = fuse_moments if self.cfg.fusion == "moments" else fuse_lecture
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
                current = fuse(other.segment, current, self.cfg.extend, (wo, wc))
            else:
                current = fuse(current, other.segment, self.cfg.extend, (wc, wo))
            cnt += other.count
            misses += other.misses
            self._remove(k)
            result = "fused"
        self._lines.append(MapLine(current, cnt, misses))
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

    def add_scan(self, segments, points: ScanPoints) -> ScanEvidence:
        """Insert the lines of one scan, then weigh its points against the other lines of W.

        Every segment is inserted with :meth:`add`. Then, for every line of W that none of
        the scan's lines went into and that lies near the scan (see the module doc;
        tolerance ``cfg.max_dist``, threshold ``cfg.evidence_points``): the points whose
        perpendicular foot lies on the line within ``max_dist`` of it are hits, the beams
        (sensor -> point) that cross the line away from its ends (``max_dist`` from either
        end) and end more than ``max_dist`` behind it are beams through it. At least
        evidence_points hits, more than beams through: the scan observed the line (count
        + 1); otherwise at least evidence_points beams through: it saw through the line
        (misses + 1). At most one of the two per line and scan.

        Args:
            segments: The scan's lines in the map frame [m] (e.g. ``extract_lines_tracking(points).world``).
            points: The same scan's valid points (``world`` and the sensor ``pose`` are used).

        Returns:
            Counts of what the scan did to W.

        A non-finite or zero-length line (see :meth:`add`) is skipped and counted in
        ``refused``; the scan's other lines and points still count.
        """
        ev = ScanEvidence()
        own = []                       # the MapLine objects the scan's lines went into
        for seg in segments:
            try:
                result = self.add(seg)
            except InvalidInput as exc:
                ev.refused += 1
                ev.reasons.append(str(exc))
                continue
            if result == "fused":
                ev.fused += 1
            else:
                ev.added += 1
            own.append(self._lines[-1])
        pts = np.asarray(points.world, dtype=float).reshape(-1, 2)
        if not self._lines or not len(pts):
            return ev
        tol, k_min = self.cfg.max_dist, self.cfg.evidence_points
        origin = np.array([points.pose.x, points.pose.y])
        lo = np.minimum(pts.min(0), origin) - tol
        hi = np.maximum(pts.max(0), origin) + tol
        a = self._arr
        near = ((np.maximum(a[:, 0], a[:, 2]) >= lo[0]) & (np.minimum(a[:, 0], a[:, 2]) <= hi[0])
                & (np.maximum(a[:, 1], a[:, 3]) >= lo[1]) & (np.minimum(a[:, 1], a[:, 3]) <= hi[1]))
        own_ids = {id(m) for m in own}     # held in ``own``, so no id is reused meanwhile
        cand = np.array([i for i in np.flatnonzero(near) if id(self._lines[i]) not in own_ids], dtype=int)
        if not cand.size:
            return ev
        hits, through = _scan_evidence(a[cand], origin, pts, tol)
        for i, h, t in zip(cand, hits, through):
            m = self._lines[i]
            if h >= k_min and h > t:
                self._lines[i] = MapLine(m.segment, m.count + 1, m.misses)
                ev.observed += 1
            elif t >= k_min:
                self._lines[i] = MapLine(m.segment, m.count, m.misses + 1)
                ev.seen_through += 1
        return ev

    def prune(self, min_count: int = 2, min_points: int | None = None, max_misses: int | None = None) -> int:
        """Remove lines observed fewer than ``min_count`` times; returns how many were removed.

        Args:
            min_count: Fewest observations of a kept line [1].
            min_points: If given, a line with at least this many scan points (``n_points``)
                is kept even if observed fewer than ``min_count`` times [1].
            max_misses: If given, a line observed fewer than ``min_count`` times is removed
                only if more than ``max_misses`` scans saw through it (``MapLine.misses``,
                from :meth:`add_scan`); 0: remove the lines seen fewer than min_count times
                that some scan saw through, keep those that no scan contradicted [1].
        """
        keep = [m for m in self._lines if _kept(m, min_count, min_points, max_misses)]
        removed = len(self._lines) - len(keep)
        self._lines = keep
        self._arr = np.array([m.segment.as_array() for m in keep]).reshape(-1, 4)
        return removed

    def _remove(self, k: int) -> None:
        del self._lines[k]
        self._arr = np.delete(self._arr, k, axis=0)


def _kept(m: MapLine, min_count: int, min_points: int | None, max_misses: int | None) -> bool:
    """Whether :meth:`LineMap.prune` keeps the line ``m``."""
    return (m.count >= min_count or (min_points is not None and m.segment.n_points >= min_points)
            or (max_misses is not None and m.misses <= max_misses))


def _scan_evidence(segs: np.ndarray, origin: np.ndarray, pts: np.ndarray,
                   tol: float) -> tuple[np.ndarray, np.ndarray]:
    """Hits and beams through of one scan for each segment (see :meth:`LineMap.add_scan`).

    Args:
        segs: Segments, shape (S, 4) [m].
        origin: Sensor position, shape (2,) [m].
        pts: The scan's points, shape (P, 2) [m].
        tol: Distance tolerance [m].

    Returns:
        (hits, through), each shape (S,) [1].
    """
    a = segs[:, :2]
    d = segs[:, 2:] - a
    length = np.hypot(d[:, 0], d[:, 1])
    u = d / np.maximum(length, 1e-12)[:, None]
    nrm = np.column_stack((-u[:, 1], u[:, 0]))
    rel = pts[:, None, :] - a[None, :, :]                   # (P, S, 2)
    along = (rel * u[None]).sum(-1)                         # position of each point's foot along each line [m]
    across = (rel * nrm[None]).sum(-1)                      # signed distance from each line [m]
    on = (along >= 0.0) & (along <= length[None]) & (np.abs(across) <= tol)
    hits = on.sum(0)
    # beam o -> p crosses the line where the signed distance changes sign; the crossing
    # lies at the fraction s = so / (so - sp) of the beam, at position along_o + s (along_p - along_o)
    so = ((origin[None, :] - a) * nrm).sum(-1)              # signed distance of the sensor [m]
    ao = ((origin[None, :] - a) * u).sum(-1)
    behind = (np.sign(across) == -np.sign(so)[None]) & (np.abs(across) > tol) & (np.abs(so) > tol)[None]
    with np.errstate(invalid="ignore", divide="ignore"):
        s = so[None] / (so[None] - across)
        cross = ao[None] + s * (along - ao[None])
    through = (behind & (cross >= tol) & (cross <= length[None] - tol)).sum(0)
    return hits, through
