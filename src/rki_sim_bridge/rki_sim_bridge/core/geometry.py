"""Small planar geometry toolkit used by the world model and the sensors.

Conventions: metres, radians, right-handed x/y plane, angles measured
counter-clockwise from +x. Segment arrays have shape ``(S, 4)`` with columns
``[x0, y0, x1, y1]``; polygons are ``(N, 2)`` vertex arrays without the closing
vertex repeated.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

import numpy as np

__all__ = [
    "Pose2D",
    "wrap_angle",
    "polygon_edges",
    "polyline_edges",
    "polygon_signed_area",
    "polygon_centroid",
    "polygon_problem",
    "point_in_polygon",
    "point_segment_distances",
    "segments_cross",
    "interior_point",
]

Point = tuple[float, float]


@dataclass(frozen=True)
class Pose2D:
    """Planar pose.

    Attributes:
        x: Position x [m].
        y: Position y [m].
        theta: Heading [rad], counter-clockwise from +x.
    """

    x: float
    y: float
    theta: float


def wrap_angle(angle: float) -> float:
    """Wrap an angle to [-pi, pi).

    Args:
        angle: Angle [rad].

    Returns:
        The equivalent angle in [-pi, pi) [rad].
    """
    return (angle + math.pi) % (2.0 * math.pi) - math.pi


def polygon_edges(vertices: np.ndarray) -> np.ndarray:
    """Edges of a closed polygon.

    Args:
        vertices: Polygon vertices, shape (N, 2) [m].

    Returns:
        Segments, shape (N, 4) [m], the last one closing the polygon.
    """
    v = np.asarray(vertices, dtype=float)
    return np.hstack([v, np.roll(v, -1, axis=0)])


def polyline_edges(vertices: np.ndarray) -> np.ndarray:
    """Edges of an open polyline.

    Args:
        vertices: Polyline vertices, shape (N, 2) [m], N >= 2.

    Returns:
        Segments, shape (N - 1, 4) [m].
    """
    v = np.asarray(vertices, dtype=float)
    return np.hstack([v[:-1], v[1:]])


def polygon_signed_area(vertices: np.ndarray) -> float:
    """Signed area by the shoelace formula (positive if counter-clockwise).

    Args:
        vertices: Polygon vertices, shape (N, 2) [m].

    Returns:
        Signed area [m^2].
    """
    v = np.asarray(vertices, dtype=float)
    x, y = v[:, 0], v[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))


def polygon_centroid(vertices: np.ndarray) -> tuple[float, float]:
    """Area centroid of a simple polygon.

    Args:
        vertices: Polygon vertices, shape (N, 2) [m], non-zero area.

    Returns:
        Centroid (x, y) [m].
    """
    v = np.asarray(vertices, dtype=float)
    x, y = v[:, 0], v[:, 1]
    xn, yn = np.roll(x, -1), np.roll(y, -1)
    cross = x * yn - xn * y
    a = 0.5 * cross.sum()
    cx = float(((x + xn) * cross).sum() / (6.0 * a))
    cy = float(((y + yn) * cross).sum() / (6.0 * a))
    return cx, cy


def _orient(ax: float, ay: float, bx: float, by: float, cx: float, cy: float) -> float:
    return (bx - ax) * (cy - ay) - (by - ay) * (cx - ax)


def segments_cross(a0: tuple[float, float], a1: tuple[float, float],
                   b0: tuple[float, float], b1: tuple[float, float],
                   eps: float = 1e-12) -> bool:
    """True if two closed segments share at least one point.

    Args:
        a0: First end of segment a [m].
        a1: Second end of segment a [m].
        b0: First end of segment b [m].
        b1: Second end of segment b [m].
        eps: Tolerance on the orientation determinants [m^2].

    Returns:
        Whether the segments intersect or touch (collinear overlap included).
    """
    d1 = _orient(*b0, *b1, *a0)
    d2 = _orient(*b0, *b1, *a1)
    d3 = _orient(*a0, *a1, *b0)
    d4 = _orient(*a0, *a1, *b1)
    if ((d1 > eps and d2 < -eps) or (d1 < -eps and d2 > eps)) and \
            ((d3 > eps and d4 < -eps) or (d3 < -eps and d4 > eps)):
        return True

    def on_seg(p: tuple[float, float], q0: tuple[float, float], q1: tuple[float, float],
               d: float) -> bool:
        return abs(d) <= eps and min(q0[0], q1[0]) - 1e-12 <= p[0] <= max(q0[0], q1[0]) + 1e-12 \
            and min(q0[1], q1[1]) - 1e-12 <= p[1] <= max(q0[1], q1[1]) + 1e-12

    return on_seg(a0, b0, b1, d1) or on_seg(a1, b0, b1, d2) or \
        on_seg(b0, a0, a1, d3) or on_seg(b1, a0, a1, d4)


def polygon_problem(vertices: np.ndarray, closed: bool = True,
                    min_edge: float = 1e-6, min_area: float = 1e-6) -> str | None:
    """Describe why a polygon or polyline is degenerate, or return None.

    Checks repeated consecutive vertices (zero-length edges), zero area (closed
    polygons) and self-intersection (any two non-adjacent edges touching).

    Args:
        vertices: Vertices, shape (N, 2) [m].
        closed: True for a polygon (N >= 3), False for a polyline (N >= 2).
        min_edge: Shortest admissible edge [m].
        min_area: Smallest admissible |area| of a polygon [m^2].

    Returns:
        None if the shape is valid, else a sentence saying what is wrong.
    """
    v = np.asarray(vertices, dtype=float)
    n = len(v)
    need = 3 if closed else 2
    if n < need:
        return f"needs at least {need} points, got {n}"
    edges = polygon_edges(v) if closed else polyline_edges(v)
    lengths = np.hypot(edges[:, 2] - edges[:, 0], edges[:, 3] - edges[:, 1])
    short = np.flatnonzero(lengths < min_edge)
    if short.size:
        i = int(short[0])
        return f"edge {i} has zero length (points {i} and {(i + 1) % n} coincide)"
    if closed and abs(polygon_signed_area(v)) < min_area:
        return f"polygon is degenerate (area {polygon_signed_area(v):.3g} m^2)"
    m = len(edges)
    for i in range(m):
        for j in range(i + 1, m):
            adjacent = j == i + 1 or (closed and i == 0 and j == m - 1)
            a0, a1 = (edges[i, 0], edges[i, 1]), (edges[i, 2], edges[i, 3])
            b0, b1 = (edges[j, 0], edges[j, 1]), (edges[j, 2], edges[j, 3])
            if adjacent:
                # Adjacent edges share one vertex; they may only overlap if they fold back.
                cross = (a1[0] - a0[0]) * (b1[1] - b0[1]) - (a1[1] - a0[1]) * (b1[0] - b0[0])
                dot = (a1[0] - a0[0]) * (b1[0] - b0[0]) + (a1[1] - a0[1]) * (b1[1] - b0[1])
                if abs(cross) <= 1e-12 and dot < 0:
                    return f"edges {i} and {j} fold back onto each other"
                continue
            if segments_cross(a0, a1, b0, b1):
                return f"self-intersecting: edges {i} and {j} cross"
    return None


def point_in_polygon(x: float, y: float, vertices: "np.ndarray | Sequence[Point]") -> bool:
    """Even-odd (crossing number) point-in-polygon test.

    Plain Python: for the small polygons of a building this is several times faster than
    a numpy version because it avoids array creation.

    Args:
        x: Query x [m].
        y: Query y [m].
        vertices: Polygon vertices, shape (N, 2) or a sequence of (x, y) [m].

    Returns:
        True if (x, y) is inside (points exactly on the boundary may go either way).
    """
    pts = vertices.tolist() if isinstance(vertices, np.ndarray) else vertices
    inside = False
    xj, yj = pts[-1]
    for xi, yi in pts:
        if (yi > y) != (yj > y) and x < (xj - xi) * (y - yi) / (yj - yi) + xi:
            inside = not inside
        xj, yj = xi, yi
    return inside


def point_segment_distances(x: float, y: float, segments: np.ndarray) -> np.ndarray:
    """Euclidean distance from a point to each segment.

    Args:
        x: Query x [m].
        y: Query y [m].
        segments: Segments, shape (S, 4) [m].

    Returns:
        Distances, shape (S,) [m].
    """
    s = np.asarray(segments, dtype=float)
    ex = s[:, 2] - s[:, 0]
    ey = s[:, 3] - s[:, 1]
    wx = x - s[:, 0]
    wy = y - s[:, 1]
    len2 = ex * ex + ey * ey
    with np.errstate(divide="ignore", invalid="ignore"):
        u = np.where(len2 > 0.0, (wx * ex + wy * ey) / len2, 0.0)
    u = np.clip(u, 0.0, 1.0)
    return np.hypot(wx - u * ex, wy - u * ey)


def interior_point(vertices: np.ndarray) -> tuple[float, float]:
    """A point strictly inside a simple polygon (the centroid if it is inside).

    Args:
        vertices: Polygon vertices, shape (N, 2) [m].

    Returns:
        (x, y) [m] inside the polygon.
    """
    v = np.asarray(vertices, dtype=float)
    cx, cy = polygon_centroid(v)
    if point_in_polygon(cx, cy, v):
        return cx, cy
    # Scan line through the centroid height (nudged off vertices): midpoint of first inside span.
    ys = np.unique(v[:, 1])
    y = cy if not np.any(np.isclose(ys, cy)) else cy + 1e-7 * (1.0 + abs(cy))
    xi, yi = v[:, 0], v[:, 1]
    xj, yj = np.roll(xi, 1), np.roll(yi, 1)
    crosses = (yi > y) != (yj > y)
    xs = np.sort(((xj - xi) * (y - yi) / np.where(crosses, yj - yi, 1.0) + xi)[crosses])
    if xs.size >= 2:
        return float(0.5 * (xs[0] + xs[1])), float(y)
    return cx, cy
