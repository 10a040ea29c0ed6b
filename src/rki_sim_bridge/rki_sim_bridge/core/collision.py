"""Continuous collision detection of a circular robot against wall segments.

The footprint is a disc of radius R. Within one internal step the centre moves
along a chord p(tau) = p0 + tau d, tau in [0, 1] (the arc of one 5 ms step
deviates from its chord by the sagitta s h omega / 8, micrometres at indoor
speeds). The disc touches segment [a, b] when the centre reaches the
capsule of radius R around it, i.e. either the band |n . (p - a)| = R with the
foot point inside the segment, or a circle |p - a| = R, |p - b| = R around an
end. Solving both in closed form for all segments at once gives the time of
impact; because the swept motion is tested, not only the end pose, the robot
cannot tunnel through a thin wall at any speed.

Bumper contacts (Lecture 2.2, Kraftsensoren und Taster: a belt of switches
around the robot) are reported per sector: sector k is centred at bearing
2 pi k / n relative to the heading (0 = front, counter-clockwise).
"""

from __future__ import annotations

import math

import numpy as np

from .geometry import point_segment_distances

__all__ = ["time_of_impact", "time_of_impact_list", "contact_bearings", "contact_bearings_list",
           "bearing_to_sector", "CollisionCache"]

_EPS_BACKOFF = 1e-6  # [m] distance kept from the contact to stay outside the capsule


def time_of_impact(p0: np.ndarray, d: np.ndarray, radius: float,
                   segments: np.ndarray) -> tuple[float, int]:
    """First contact of a disc moving linearly against segments.

    Args:
        p0: Start of the centre (x, y) [m], shape (2,).
        d: Displacement of the centre over the step [m], shape (2,).
        radius: Disc radius R [m].
        segments: Obstacle segments, shape (S, 4) [m].

    Returns:
        (tau, index): the largest admissible fraction of the step in [0, 1] (1 if free)
        and the index of the segment hit (-1 if none). If the disc already penetrates
        a segment, motion that does not increase the distance to it gives tau = 0.
    """
    if segments.shape[0] == 0:
        return 1.0, -1
    ax, ay = segments[:, 0], segments[:, 1]
    ex, ey = segments[:, 2] - ax, segments[:, 3] - ay
    len2 = ex * ex + ey * ey
    wx, wy = p0[0] - ax, p0[1] - ay
    dx, dy = float(d[0]), float(d[1])
    dd = dx * dx + dy * dy
    if dd == 0.0:
        return 1.0, -1
    r2 = radius * radius
    inv_len = 1.0 / np.sqrt(len2)
    # Band of the supporting line: signed distance s(tau) = s0 + tau sd.
    nx, ny = -ey * inv_len, ex * inv_len
    s0 = wx * nx + wy * ny
    sd = dx * nx + dy * ny
    with np.errstate(divide="ignore", invalid="ignore"):
        target = np.where(s0 >= 0.0, radius, -radius)
        tau_line = (target - s0) / sd
        hit_ok = (np.abs(s0) >= radius) & (s0 * sd < 0.0)
        ux = wx + tau_line * dx
        uy = wy + tau_line * dy
        u = (ux * ex + uy * ey) / len2
        tau_line = np.where(hit_ok & (u >= 0.0) & (u <= 1.0) & (tau_line >= 0.0), tau_line, np.inf)
        # End circles: |w_end + tau d|^2 = R^2.
        taus = [tau_line]
        for cx, cy in ((wx, wy), (wx - ex, wy - ey)):
            b = cx * dx + cy * dy
            c = cx * cx + cy * cy - r2
            disc = b * b - dd * c
            tau_c = (-b - np.sqrt(disc)) / dd
            ok = (c >= 0.0) & (b < 0.0) & (disc >= 0.0) & (tau_c >= 0.0)
            taus.append(np.where(ok, tau_c, np.inf))
    tau_all = np.minimum(np.minimum(taus[0], taus[1]), taus[2])
    # Already penetrating (start inside a capsule): block unless moving away.
    uu = np.clip((wx * ex + wy * ey) / len2, 0.0, 1.0)
    qx, qy = wx - uu * ex, wy - uu * ey
    dist2 = qx * qx + qy * qy
    inside = dist2 < r2 * (1.0 - 1e-12)
    if np.any(inside):
        # Inside a convex capsule the distance along a line is convex: moving away at the
        # start means it never decreases, so that segment cannot be hit during the step.
        approaching = qx * dx + qy * dy < 0.0
        tau_all = np.where(inside, np.where(approaching, 0.0, np.inf), tau_all)
    k = int(np.argmin(tau_all))
    tau = float(tau_all[k])
    if tau >= 1.0:
        return 1.0, -1
    step = math.sqrt(dd)
    return max(0.0, tau - _EPS_BACKOFF / step), k


def time_of_impact_list(x0: float, y0: float, dx: float, dy: float, radius: float,
                        segments: list[tuple[float, float, float, float]]
                        ) -> tuple[float, int]:
    """Same closed form as :func:`time_of_impact`, in plain Python for few segments.

    Each segment is first rejected by comparing its bounding box, grown by the radius,
    with that of the chord; only the survivors (usually none or one) are solved. For the
    handful of segments near the robot this is several times faster than numpy.

    Args:
        x0: Start of the centre x [m].
        y0: Start of the centre y [m].
        dx: Displacement x over the step [m].
        dy: Displacement y over the step [m].
        radius: Disc radius R [m].
        segments: Segments as (x0, y0, x1, y1) tuples [m].

    Returns:
        (tau, index) as :func:`time_of_impact`.
    """
    dd = dx * dx + dy * dy
    if dd == 0.0:
        return 1.0, -1
    r2 = radius * radius
    cx0, cx1 = (x0, x0 + dx) if dx >= 0.0 else (x0 + dx, x0)
    cy0, cy1 = (y0, y0 + dy) if dy >= 0.0 else (y0 + dy, y0)
    cx0 -= radius
    cy0 -= radius
    cx1 += radius
    cy1 += radius
    best, best_k = 1.0, -1
    for k, (ax, ay, bx, by) in enumerate(segments):
        if (ax < cx0 and bx < cx0) or (ax > cx1 and bx > cx1) or \
                (ay < cy0 and by < cy0) or (ay > cy1 and by > cy1):
            continue
        ex, ey = bx - ax, by - ay
        len2 = ex * ex + ey * ey
        wx, wy = x0 - ax, y0 - ay
        u = (wx * ex + wy * ey) / len2
        u = 0.0 if u < 0.0 else (1.0 if u > 1.0 else u)
        qx, qy = wx - u * ex, wy - u * ey
        if qx * qx + qy * qy < r2 * (1.0 - 1e-12):
            # Already penetrating: block unless moving away from the segment.
            if qx * dx + qy * dy < 0.0:
                return 0.0, k
            continue
        tau = math.inf
        inv_len = 1.0 / math.sqrt(len2)
        nx, ny = -ey * inv_len, ex * inv_len
        s0 = wx * nx + wy * ny
        sd = dx * nx + dy * ny
        if s0 * sd < 0.0 and abs(s0) >= radius:
            t = ((radius if s0 >= 0.0 else -radius) - s0) / sd
            uu = ((wx + t * dx) * ex + (wy + t * dy) * ey) / len2
            if t >= 0.0 and 0.0 <= uu <= 1.0:
                tau = t
        for px, py in ((wx, wy), (wx - ex, wy - ey)):
            b = px * dx + py * dy
            c = px * px + py * py - r2
            if c >= 0.0 and b < 0.0:
                disc = b * b - dd * c
                if disc >= 0.0:
                    t = (-b - math.sqrt(disc)) / dd
                    if 0.0 <= t < tau:
                        tau = t
        if tau < best:
            best, best_k = tau, k
    if best_k < 0:
        return 1.0, -1
    return max(0.0, best - _EPS_BACKOFF / math.sqrt(dd)), best_k


def contact_bearings_list(x: float, y: float, theta: float, radius: float,
                          segments: list[tuple[float, float, float, float]],
                          tolerance: float) -> list[float]:
    """Plain-Python :func:`contact_bearings` for few segments.

    Args:
        x: Centre x [m].
        y: Centre y [m].
        theta: Heading [rad].
        radius: Footprint radius [m].
        segments: Segments as (x0, y0, x1, y1) tuples [m].
        tolerance: A segment within radius + tolerance counts as touching [m].

    Returns:
        Bearings of the nearest points of touching segments relative to the heading [rad].
    """
    reach = radius + tolerance
    r2 = reach * reach
    out = []
    for ax, ay, bx, by in segments:
        if (ax < x - reach and bx < x - reach) or (ax > x + reach and bx > x + reach) or \
                (ay < y - reach and by < y - reach) or (ay > y + reach and by > y + reach):
            continue
        ex, ey = bx - ax, by - ay
        u = ((x - ax) * ex + (y - ay) * ey) / (ex * ex + ey * ey)
        u = 0.0 if u < 0.0 else (1.0 if u > 1.0 else u)
        qx, qy = ax + u * ex - x, ay + u * ey - y
        if qx * qx + qy * qy <= r2:
            out.append(math.atan2(qy, qx) - theta)
    return out


def contact_bearings(x: float, y: float, theta: float, radius: float, segments: np.ndarray,
                     tolerance: float) -> np.ndarray:
    """Bearings of all segments touching the footprint.

    Args:
        x: Centre x [m].
        y: Centre y [m].
        theta: Heading [rad].
        radius: Footprint radius [m].
        segments: Segments, shape (S, 4) [m].
        tolerance: A segment within radius + tolerance counts as touching [m].

    Returns:
        Bearings of the nearest points relative to the heading, shape (K,) [rad].
    """
    if segments.shape[0] == 0:
        return np.zeros(0)
    ax, ay = segments[:, 0], segments[:, 1]
    ex, ey = segments[:, 2] - ax, segments[:, 3] - ay
    len2 = ex * ex + ey * ey
    u = np.clip(((x - ax) * ex + (y - ay) * ey) / len2, 0.0, 1.0)
    qx, qy = ax + u * ex - x, ay + u * ey - y
    touch = qx * qx + qy * qy <= (radius + tolerance) ** 2
    return np.arctan2(qy[touch], qx[touch]) - theta


def bearing_to_sector(bearing: float, n_sectors: int) -> int:
    """Bumper sector index of a bearing (sector 0 centred at the front, counter-clockwise).

    Args:
        bearing: Bearing relative to the heading [rad].
        n_sectors: Number of sectors of the belt.

    Returns:
        Sector index in [0, n_sectors).
    """
    width = 2.0 * math.pi / n_sectors
    return int(math.floor((bearing + 0.5 * width) / width)) % n_sectors


class CollisionCache:
    """Broad phase: the segments near the robot and a clearance bound.

    At a rebuild at centre c the distance of every segment of the floor to c is computed
    once; ``clearance`` is the smallest. While the swept disc stays within
    ``clearance - R`` of c no contact is possible and the narrow phase is skipped; while
    it stays within ``margin`` of c only the segments within ``R + 2 margin`` of c can be
    touched.
    """

    def __init__(self, segments: np.ndarray, radius: float, margin: float = 0.5) -> None:
        """Create the cache.

        Args:
            segments: All collision segments of the floor, shape (S, 4) [m].
            radius: Footprint radius R [m].
            margin: Validity radius of one rebuild [m].
        """
        self.segments = segments
        self.radius = radius
        self.margin = margin
        self.cx = math.nan
        self.cy = math.nan
        self.clearance = 0.0
        self.near = np.zeros((0, 4))
        self.near_list: list[tuple[float, float, float, float]] = []

    def rebuild(self, x: float, y: float) -> None:
        """Recompute the near set and clearance around (x, y) [m]."""
        self.cx, self.cy = x, y
        if self.segments.shape[0] == 0:
            self.clearance = math.inf
            self.near = self.segments
            self.near_list = []
            return
        dist = point_segment_distances(x, y, self.segments)
        self.clearance = float(dist.min())
        self.near = np.ascontiguousarray(self.segments[dist <= self.radius + 2.0 * self.margin])
        self.near_list = [tuple(r) for r in self.near.tolist()]

    def candidates(self, x0: float, y0: float, x1: float, y1: float
                   ) -> list[tuple[float, float, float, float]] | None:
        """Segments to test for a chord from (x0, y0) to (x1, y1) [m].

        If the clearance bound of the current cache cannot prove the chord free, the cache is
        rebuilt at the chord start (one vectorised distance computation, cheaper than the
        narrow phase) and the test repeated, so the narrow phase only runs when the disc is
        within one step of a contact.

        Returns:
            None if the chord is certainly free, else the segments to test as
            (x0, y0, x1, y1) tuples [m].
        """
        reach = max(math.hypot(x0 - self.cx, y0 - self.cy), math.hypot(x1 - self.cx, y1 - self.cy))
        if reach + self.radius < self.clearance - 1e-9:
            return None
        if reach > 1e-3 or not reach <= self.margin:  # not reach <= margin also catches NaN
            self.rebuild(x0, y0)
            reach = math.hypot(x1 - x0, y1 - y0)
            if reach > self.margin:  # a step longer than the margin: test everything
                return [tuple(r) for r in self.segments.tolist()]
            if reach + self.radius < self.clearance - 1e-9:
                return None
        return self.near_list

    def may_touch(self, x: float, y: float, tolerance: float) -> bool:
        """False if no segment can be within radius + tolerance of (x, y) [m]."""
        reach = math.hypot(x - self.cx, y - self.cy)
        return not (reach + self.radius + tolerance < self.clearance and reach <= self.margin)
