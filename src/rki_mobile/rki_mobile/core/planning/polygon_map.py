"""The planar map of the path planners: polygonal obstacles and walls (lecture 2.1, 2.4).

Lecture 2.4, "Bahnplanung", assumes "eine Umgebung, in der alle Hindernisse
durch Polygone beschrieben sind": the obstacle region H is a union of polygons
and the free space is F = R^2 \\ H. Here H consists of

* obstacles: simple polygons (any orientation on input, stored CCW),
* walls: zero-thickness segments (as in the simulator's world files),
* the map's bounding rectangle, whose four sides count as walls.

A robot of radius r is treated as a point in the grown obstacle region
H ⊕ disc(r) (the configuration-space obstacles). :meth:`PolygonMap.grow`
builds it as polygons: a convex obstacle becomes its offset polygon, a wall a
capsule, a non-convex obstacle the union of itself and the capsules of its
edges (P ⊕ D = P ∪ ⋃ (edge ⊕ D)). Circular arcs are replaced by
*circumscribed* polygon pieces with at most ``2π / arc_vertices`` [rad] per
piece, so the grown polygons contain the true offset and a path outside them
keeps at least r from H; the radial overshoot is at most
``r (1 / cos(π / arc_vertices) - 1)`` (3.5 % of r for 12 vertices).
The grown polygons may overlap; the planners handle overlaps.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Iterable, Sequence

import numpy as np

from rki_mobile.core.errors import InvalidInput

__all__ = ["PolygonMap", "GrownMap", "point_segment_distance", "nearest_on_segments",
           "points_in_polygon", "points_in_any_polygon", "segments_min_distance", "polygon_problem"]

_EPS = 1e-9
_CHUNK = 2_000_000  # elements per vectorised block


def _cross(ax: np.ndarray, ay: np.ndarray, bx: np.ndarray, by: np.ndarray) -> np.ndarray:
    return ax * by - ay * bx


def nearest_on_segments(points: np.ndarray, segs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Nearest point on a set of segments for each query point.

    Args:
        points: Query points, shape (P, 2) [m].
        segs: Segments (x0, y0, x1, y1), shape (S, 4) [m], S >= 1.

    Returns:
        (distance, nearest): shapes (P,) [m] and (P, 2) [m].
    """
    pts = np.asarray(points, dtype=float).reshape(-1, 2)
    s = np.asarray(segs, dtype=float).reshape(-1, 4)
    out_d = np.empty(len(pts))
    out_p = np.empty((len(pts), 2))
    ax, ay = s[:, 0], s[:, 1]
    dx, dy = s[:, 2] - ax, s[:, 3] - ay
    ll = dx * dx + dy * dy
    ll = np.where(ll > 0, ll, 1.0)
    step = max(1, _CHUNK // max(1, len(s)))
    for i in range(0, len(pts), step):
        px = pts[i:i + step, 0:1]
        py = pts[i:i + step, 1:2]
        t = np.clip(((px - ax) * dx + (py - ay) * dy) / ll, 0.0, 1.0)
        qx = ax + t * dx
        qy = ay + t * dy
        d2 = (px - qx) ** 2 + (py - qy) ** 2
        j = np.argmin(d2, axis=1)
        r = np.arange(len(j))
        out_d[i:i + step] = np.sqrt(d2[r, j])
        out_p[i:i + step, 0] = qx[r, j]
        out_p[i:i + step, 1] = qy[r, j]
    return out_d, out_p


def point_segment_distance(points: np.ndarray, segs: np.ndarray) -> np.ndarray:
    """Distance from each point to the nearest of the segments, shape (P,) [m]."""
    return nearest_on_segments(points, segs)[0]


def points_in_polygon(points: np.ndarray, poly: np.ndarray) -> np.ndarray:
    """Crossing-number test: True where a point lies strictly inside ``poly``.

    Args:
        points: Shape (P, 2) [m].
        poly: Polygon vertices, shape (K, 2) [m].

    Returns:
        Boolean array, shape (P,). Points on the boundary may go either way.
    """
    pts = np.asarray(points, dtype=float).reshape(-1, 2)
    v = np.asarray(poly, dtype=float)
    x0, y0 = v[:, 0], v[:, 1]
    x1, y1 = np.roll(x0, -1), np.roll(y0, -1)
    inside = np.zeros(len(pts), dtype=bool)
    step = max(1, _CHUNK // max(1, len(v)))
    for i in range(0, len(pts), step):
        px = pts[i:i + step, 0:1]
        py = pts[i:i + step, 1:2]
        cond = (y0 > py) != (y1 > py)
        with np.errstate(divide="ignore", invalid="ignore"):
            xc = x0 + (py - y0) * (x1 - x0) / (y1 - y0)
        inside[i:i + step] = (np.count_nonzero(cond & (px < xc), axis=1) % 2) == 1
    return inside


def points_in_any_polygon(points: np.ndarray, polygons) -> np.ndarray:
    """True where a point lies strictly inside one of ``polygons`` (bounding boxes first), shape (P,)."""
    p = np.asarray(points, dtype=float).reshape(-1, 2)
    hit = np.zeros(len(p), dtype=bool)
    for poly in polygons:
        lo, hi = poly.min(axis=0), poly.max(axis=0)
        box = np.all((p > lo) & (p < hi), axis=1)
        if np.any(box):
            idx = np.nonzero(box)[0]
            hit[idx] |= points_in_polygon(p[idx], poly)
    return hit


def segments_min_distance(a: np.ndarray, b: np.ndarray) -> float:
    """Smallest distance between any segment of ``a`` and any of ``b`` [m] (0 if they cross).

    Args:
        a: Segments, shape (M, 4) [m].
        b: Segments, shape (S, 4) [m].
    """
    a = np.asarray(a, dtype=float).reshape(-1, 4)
    b = np.asarray(b, dtype=float).reshape(-1, 4)
    if len(a) == 0 or len(b) == 0:
        return math.inf
    best = math.inf
    step = max(1, _CHUNK // len(b))
    bx0, by0, bx1, by1 = b[:, 0], b[:, 1], b[:, 2], b[:, 3]
    for i in range(0, len(a), step):
        s = a[i:i + step]
        ax0, ay0, ax1, ay1 = (s[:, k:k + 1] for k in range(4))
        d1 = _cross(ax1 - ax0, ay1 - ay0, bx0 - ax0, by0 - ay0)
        d2 = _cross(ax1 - ax0, ay1 - ay0, bx1 - ax0, by1 - ay0)
        d3 = _cross(bx1 - bx0, by1 - by0, ax0 - bx0, ay0 - by0)
        d4 = _cross(bx1 - bx0, by1 - by0, ax1 - bx0, ay1 - by0)
        if np.any((d1 * d2 < 0) & (d3 * d4 < 0)):
            return 0.0
        dd = min(point_segment_distance(s[:, 0:2], b).min(), point_segment_distance(s[:, 2:4], b).min(),
                 point_segment_distance(b[:, 0:2], s).min(), point_segment_distance(b[:, 2:4], s).min())
        best = min(best, float(dd))
    return best


def polygon_problem(poly: np.ndarray) -> str | None:
    """Say what makes ``poly`` unusable as an obstacle, or None if it is a simple polygon.

    Args:
        poly: Vertices, shape (K, 2) [m] (not repeating the first vertex).
    """
    v = np.asarray(poly, dtype=float)
    if v.ndim != 2 or v.shape[1] != 2:
        return f"vertices must have shape (K, 2), got {v.shape}"
    if len(v) < 3:
        return f"a polygon needs at least 3 vertices, got {len(v)}"
    if not np.all(np.isfinite(v)):
        return "vertices contain NaN or infinity"
    nxt = np.roll(v, -1, axis=0)
    if np.any(np.hypot(*(nxt - v).T) < 1e-12):
        return "two consecutive vertices coincide"
    area = 0.5 * float(np.sum(v[:, 0] * nxt[:, 1] - nxt[:, 0] * v[:, 1]))
    if abs(area) < 1e-12:
        return "the polygon has zero area"
    k = len(v)
    if k > 3:
        a0, a1 = v[:, None, :], nxt[:, None, :]
        b0, b1 = v[None, :, :], nxt[None, :, :]

        def orient(p: np.ndarray, q: np.ndarray, r: np.ndarray) -> np.ndarray:
            return (q[..., 0] - p[..., 0]) * (r[..., 1] - p[..., 1]) - (q[..., 1] - p[..., 1]) * (r[..., 0] - p[..., 0])

        o1, o2 = orient(a0, a1, b0), orient(a0, a1, b1)
        o3, o4 = orient(b0, b1, a0), orient(b0, b1, a1)
        i = np.arange(k)
        adjacent = (np.abs(i[:, None] - i[None, :]) <= 1) | (np.abs(i[:, None] - i[None, :]) == k - 1)
        hit = (o1 * o2 <= 0) & (o3 * o4 <= 0) & ~adjacent
        # collinear, disjoint pieces have all four orientations zero: check their overlap
        col = hit & (o1 == 0) & (o2 == 0)
        if np.any(col):
            for a, b in zip(*np.nonzero(col)):
                lo1, hi1 = np.minimum(v[a], nxt[a]), np.maximum(v[a], nxt[a])
                lo2, hi2 = np.minimum(v[b], nxt[b]), np.maximum(v[b], nxt[b])
                if not np.all((lo1 <= hi2) & (lo2 <= hi1)):
                    hit[a, b] = False
        if np.any(hit):
            a, b = np.argwhere(hit)[0]
            return f"the polygon intersects itself (edges {a} and {b})"
    return None


def _is_convex(v: np.ndarray) -> bool:
    d = np.roll(v, -1, axis=0) - v
    c = _cross(d[:, 0], d[:, 1], np.roll(d[:, 0], -1), np.roll(d[:, 1], -1))
    return bool(np.all(c >= -1e-12))


def _offset_ring(v: np.ndarray, r: float, arc_vertices: int) -> np.ndarray:
    """Offset of a convex CCW ring (K >= 2 vertices) by r with circumscribed arcs."""
    k = len(v)
    d = np.roll(v, -1, axis=0) - v                      # edge i: v[i] -> v[i+1]
    d /= np.hypot(d[:, 0], d[:, 1])[:, None]
    normal_angle = np.arctan2(-d[:, 0], d[:, 1])         # outward normal (dy, -dx)
    max_piece = 2.0 * math.pi / arc_vertices
    out: list[np.ndarray] = []
    for i in range(k):
        a_in = normal_angle[i - 1]
        theta = (normal_angle[i] - a_in) % (2.0 * math.pi)
        if theta < 1e-12:
            continue  # collinear vertex: the offset edge runs straight on
        n = max(1, math.ceil(theta / max_piece - 1e-9))
        delta = theta / n
        ang = a_in + (np.arange(n) + 0.5) * delta
        rr = r / math.cos(delta / 2.0)
        out.append(v[i] + rr * np.column_stack((np.cos(ang), np.sin(ang))))
    return np.vstack(out)


def _capsule(p: np.ndarray, q: np.ndarray, r: float, arc_vertices: int) -> np.ndarray:
    return _offset_ring(np.vstack((p, q)), r, arc_vertices)


@dataclass(frozen=True)
class GrownMap:
    """The obstacle region grown by the robot radius (configuration-space obstacles).

    Attributes:
        source: The ungrown map.
        radius: Robot radius r [m].
        arc_vertices: Polygon vertices per full circle of the arc approximation.
        polygons: Grown obstacles, CCW vertex arrays of shape (K_i, 2) [m]; may overlap.
        domain: Bounds shrunk by r: (xmin, ymin, xmax, ymax) [m]; the free space is
            the part of this rectangle outside every polygon.
    """

    source: "PolygonMap"
    radius: float
    arc_vertices: int
    polygons: tuple[np.ndarray, ...]
    domain: tuple[float, float, float, float]
    _edges: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        rows = [np.hstack((p, np.roll(p, -1, axis=0))) for p in self.polygons]
        e = np.vstack(rows) if rows else np.zeros((0, 4))
        e.setflags(write=False)
        object.__setattr__(self, "_edges", e)

    @property
    def edges(self) -> np.ndarray:
        """All polygon edges (x0, y0, x1, y1), shape (E, 4) [m]."""
        return self._edges

    @property
    def n_corners(self) -> int:
        """Number of polygon corners [1]."""
        return sum(len(p) for p in self.polygons)

    def in_domain(self, points: np.ndarray, strict: bool = True) -> np.ndarray:
        """True where points lie inside the shrunk bounds, shape (P,)."""
        p = np.asarray(points, dtype=float).reshape(-1, 2)
        x0, y0, x1, y1 = self.domain
        e = _EPS if strict else -_EPS
        return (p[:, 0] > x0 + e) & (p[:, 0] < x1 - e) & (p[:, 1] > y0 + e) & (p[:, 1] < y1 - e)

    def inside_any(self, points: np.ndarray) -> np.ndarray:
        """True where points lie strictly inside some grown polygon, shape (P,)."""
        return points_in_any_polygon(points, self.polygons)


@dataclass(frozen=True)
class PolygonMap:
    """A planar map: polygonal obstacles and zero-thickness walls inside a rectangle.

    Build it with :meth:`create`, which validates and normalises the input.

    Attributes:
        bounds: (xmin, ymin, xmax, ymax) [m]; its sides act as walls.
        obstacles: Simple polygons, CCW, each of shape (K_i, 2) [m].
        walls: Wall segments (x0, y0, x1, y1), shape (W, 4) [m].
    """

    bounds: tuple[float, float, float, float]
    obstacles: tuple[np.ndarray, ...]
    walls: np.ndarray
    _segments: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        x0, y0, x1, y1 = self.bounds
        box = np.array([[x0, y0, x1, y0], [x1, y0, x1, y1], [x1, y1, x0, y1], [x0, y1, x0, y0]])
        rows = [box, self.walls] + [np.hstack((p, np.roll(p, -1, axis=0))) for p in self.obstacles]
        seg = np.vstack(rows)
        seg.setflags(write=False)
        object.__setattr__(self, "_segments", seg)

    @classmethod
    def create(cls, bounds: Sequence[float], obstacles: Iterable[Sequence[Sequence[float]]] = (),
               walls: Iterable[Sequence[float]] = ()) -> "PolygonMap":
        """Validate and build a map.

        Args:
            bounds: (xmin, ymin, xmax, ymax) [m], xmin < xmax, ymin < ymax.
            obstacles: Polygons, each a sequence of (x, y) [m]; simple, non-degenerate.
            walls: Segments (x0, y0, x1, y1) [m] of positive length.

        Raises:
            InvalidInput: On NaN, degenerate or self-intersecting polygons, zero-length
                walls or geometry outside the bounds; the message names the item.
        """
        b = np.asarray(bounds, dtype=float).reshape(-1)
        if b.shape != (4,) or not np.all(np.isfinite(b)) or b[0] >= b[2] or b[1] >= b[3]:
            raise InvalidInput(f"bounds must be finite (xmin, ymin, xmax, ymax) with xmin < xmax "
                               f"and ymin < ymax, got {list(b)}")
        lo, hi = b[:2] - 1e-9, b[2:] + 1e-9
        polys: list[np.ndarray] = []
        for i, p in enumerate(obstacles):
            v = np.asarray(p, dtype=float)
            if v.ndim == 2 and len(v) > 1 and np.all(v[0] == v[-1]):
                v = v[:-1]
            problem = polygon_problem(v)
            if problem:
                raise InvalidInput(f"obstacle {i}: {problem}")
            if np.any(v < lo) or np.any(v > hi):
                raise InvalidInput(f"obstacle {i} leaves the bounds {list(b)}")
            nxt = np.roll(v, -1, axis=0)
            if np.sum(v[:, 0] * nxt[:, 1] - nxt[:, 0] * v[:, 1]) < 0:
                v = v[::-1].copy()
            v.setflags(write=False)
            polys.append(v)
        w = np.asarray(list(walls), dtype=float).reshape(-1, 4)
        if not np.all(np.isfinite(w)):
            raise InvalidInput(f"wall {int(np.argwhere(~np.isfinite(w))[0, 0])} contains NaN or infinity")
        short = np.hypot(w[:, 2] - w[:, 0], w[:, 3] - w[:, 1]) < 1e-12
        if np.any(short):
            raise InvalidInput(f"wall {int(np.argmax(short))} has zero length")
        if np.any(w[:, [0, 2]] < lo[0]) or np.any(w[:, [0, 2]] > hi[0]) or \
                np.any(w[:, [1, 3]] < lo[1]) or np.any(w[:, [1, 3]] > hi[1]):
            raise InvalidInput(f"a wall leaves the bounds {list(b)}")
        w.setflags(write=False)
        return cls(bounds=(float(b[0]), float(b[1]), float(b[2]), float(b[3])),
                   obstacles=tuple(polys), walls=w)

    @property
    def segments(self) -> np.ndarray:
        """Every boundary segment of H: bounds, walls, obstacle edges, shape (S, 4) [m]."""
        return self._segments

    @property
    def n_corners(self) -> int:
        """Obstacle corners plus wall end points [1]."""
        return sum(len(p) for p in self.obstacles) + 2 * len(self.walls)

    def in_bounds(self, points: np.ndarray) -> np.ndarray:
        """True where points lie within the bounds (closed), shape (P,)."""
        p = np.asarray(points, dtype=float).reshape(-1, 2)
        x0, y0, x1, y1 = self.bounds
        return (p[:, 0] >= x0) & (p[:, 0] <= x1) & (p[:, 1] >= y0) & (p[:, 1] <= y1)

    def inside_obstacle(self, points: np.ndarray) -> np.ndarray:
        """True where points lie strictly inside an obstacle polygon, shape (P,)."""
        return points_in_any_polygon(points, self.obstacles)

    def signed_clearance(self, points: np.ndarray) -> np.ndarray:
        """Distance to the boundary of H, negative inside H (obstacles, outside bounds), (P,) [m].

        This is the lecture's clearance(x) = min_{p ∈ δF} ||x - p|| (2.4, Voronoi
        definition) and the d(x) of the potential method, with a sign.
        """
        p = np.asarray(points, dtype=float).reshape(-1, 2)
        d = point_segment_distance(p, self._segments)
        blocked = self.inside_obstacle(p) | ~self.in_bounds(p)
        return np.where(blocked, -d, d)

    def clearance(self, points: np.ndarray) -> np.ndarray:
        """Distance to the nearest obstacle, wall or bound; 0 inside H, shape (P,) [m]."""
        return np.maximum(self.signed_clearance(points), 0.0)

    def nearest_boundary(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Distance (P,) [m] and nearest point (P, 2) [m] on the boundary of H."""
        return nearest_on_segments(points, self._segments)

    def path_clearance(self, path: np.ndarray) -> float:
        """Smallest distance of a polyline to H [m]; 0 if it touches or enters H.

        Args:
            path: Polyline vertices, shape (N, 2) [m], N >= 1.
        """
        p = np.asarray(path, dtype=float).reshape(-1, 2)
        c = float(self.clearance(p).min())
        if len(p) < 2 or c <= 0.0:
            return c
        return min(c, segments_min_distance(np.hstack((p[:-1], p[1:])), self._segments))

    def grow(self, radius: float, arc_vertices: int = 12, min_wall_radius: float = 1e-6) -> GrownMap:
        """Grow H by the robot radius (Minkowski sum with a disc, arcs circumscribed).

        Args:
            radius: Robot radius r [m], >= 0.
            arc_vertices: Polygon vertices per full circle [1], >= 6.
            min_wall_radius: Walls are grown by at least this [m] so that they bound an area.

        Returns:
            The grown map; see the module docstring for the construction.

        Raises:
            InvalidInput: If radius is negative/non-finite or arc_vertices < 6.
        """
        if not math.isfinite(radius) or radius < 0.0:
            raise InvalidInput(f"robot_radius must be finite and >= 0 [m], got {radius}")
        if int(arc_vertices) < 6:
            raise InvalidInput(f"arc_vertices must be >= 6, got {arc_vertices}")
        n = int(arc_vertices)
        out: list[np.ndarray] = []
        for poly in self.obstacles:
            if radius == 0.0:
                out.append(poly)
            elif _is_convex(poly):
                out.append(_offset_ring(poly, radius, n))
            else:
                out.append(poly)
                nxt = np.roll(poly, -1, axis=0)
                out.extend(_capsule(a, b, radius, n) for a, b in zip(poly, nxt))
        rw = max(radius, min_wall_radius)
        for s in self.walls:
            out.append(_capsule(s[:2], s[2:], rw, n))
        for p in out:
            p.setflags(write=False)
        x0, y0, x1, y1 = self.bounds
        if 2 * radius >= min(x1 - x0, y1 - y0):
            raise InvalidInput(f"robot_radius {radius} m leaves no room inside bounds {list(self.bounds)}")
        return GrownMap(source=self, radius=float(radius), arc_vertices=n, polygons=tuple(out),
                        domain=(x0 + radius, y0 + radius, x1 - radius, y1 - radius))


def random_polygon_field(n_obstacles: int, seed: int, bounds: Sequence[float] = (0.0, 0.0, 40.0, 40.0),
                         corners: int = 6, radius_range: tuple[float, float] = (0.5, 1.5),
                         gap: float = 0.8) -> PolygonMap:
    """A reproducible field of disjoint random convex polygons (a benchmark/test fixture).

    Each obstacle is a convex polygon of ``corners`` vertices at jittered angles on a
    circle of random radius; placements closer than ``gap`` [m] to another obstacle
    or the bounds are rejected.

    Args:
        n_obstacles: Number of obstacles wanted [1] (fewer if the field fills up).
        seed: Seed of the generator.
        bounds: (xmin, ymin, xmax, ymax) [m].
        corners: Vertices per polygon [1], >= 3.
        radius_range: Circumradius range [m].
        gap: Smallest clearance between obstacles [m].
    """
    rng = np.random.default_rng(seed)
    x0, y0, x1, y1 = bounds
    centres: list[np.ndarray] = []
    radii: list[float] = []
    polys: list[np.ndarray] = []
    tries = 0
    while len(polys) < n_obstacles and tries < 200 * n_obstacles:
        tries += 1
        rad = float(rng.uniform(*radius_range))
        c = rng.uniform((x0 + rad + gap, y0 + rad + gap), (x1 - rad - gap, y1 - rad - gap))
        if any(np.hypot(*(c - cc)) < rad + rr + gap for cc, rr in zip(centres, radii)):
            continue
        ang = np.sort((np.arange(corners) + rng.uniform(-0.35, 0.35, corners)) * 2 * math.pi / corners
                      + rng.uniform(0, 2 * math.pi))
        polys.append(c + rad * np.column_stack((np.cos(ang), np.sin(ang))))
        centres.append(c)
        radii.append(rad)
    return PolygonMap.create(bounds, polys)
