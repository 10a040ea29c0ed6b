"""Boundary pass of a coverage plan: follow the edge of the free space at a small clearance.

Not a rule of lecture 2.4, but what a real coverage robot adds to it: a robot
that drives the centres of footprint cells (Henrich & Graf, boustrophedon)
leaves a strip along every wall and obstacle unswept - cells that an obstacle
only touches are BLOCKED, the corners of the room are out of reach of the disc,
and the centres of wall cells are pushed away from the wall for slack. After (or
before) the cell coverage the robot therefore drives once around the boundary
of its free space - the room walls and every obstacle, mapped or discovered -
keeping the clearance ``r + c`` (robot radius r plus a small driving margin c),
so its footprint sweeps the strip from c to 2 r + c off the boundary.

Construction (:func:`boundary_loops`):

1. The clearance field f(x) = distance to the nearest wall, obstacle edge,
   region edge or extra obstacle point (e.g. laser hits of obstacles not in the
   map), negative inside obstacles and outside the region, on a raster of
   spacing h (``resolution``).
2. The configurations with clearance, C = {x : f(x) >= L}, L = r + c (+ 1 mm);
   only the parts of C (4-connected on the raster) next to a seed point (e.g.
   the start or the cells the cell plan visited) are kept: the part of the free
   space the robot is in.
3. The boundary of C, traced by marching squares (saddles split the raster
   square), as closed loops with C on the left: the outer loop runs
   counter-clockwise along the walls, the loops around obstacles clockwise; the
   robot has the boundary on its right.
4. Each loop is thinned to a polygon (Douglas-Peucker with tolerance tol), and
   every edge is checked on the exact clearance field (sampled every h / 4); an
   edge that comes closer than ``r + c`` gets the traced point farthest from it
   back, so the loop keeps r + c up to the sampling.

:func:`boundary_pass` orders the loops into one path from a start point: to
the nearest loop vertex, once around that loop back to the vertex, then to the
nearest vertex of the next loop, and so on (greedy nearest loop). A connection is
a straight segment when it keeps the clearance, else a wavefront (breadth-first)
path through C on the raster, thinned the same way.

The area a disc of radius r can sweep at all, given the margin, is computed by
:func:`rki_mobile.core.coverage.metrics.sweepable_raster` from the same field.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

import numpy as np

from rki_mobile.core.coverage.grid import EmptyRegion
from rki_mobile.core.errors import InvalidInput, NoPathFound, StartBlocked
from rki_mobile.core.planning.polygon_map import PolygonMap, point_segment_distance, points_in_polygon

_OVER = 1e-3  # [m] the loops are traced this much above r + c (linear interpolation of a convex f errs low)

__all__ = ["BoundaryLoop", "BoundaryPass", "ClearanceField", "clearance_field", "boundary_loops",
           "boundary_pass", "component_mask"]


@dataclass(frozen=True)
class ClearanceField:
    """The signed clearance f(x) of a map, a region and extra obstacle points.

    Attributes:
        pmap: The map (walls, obstacles; its bounds act as walls).
        region: Region polygon (K, 2) [m] or None; outside it f < 0.
        points: Extra obstacle points (P, 2) [m].
        cutoff: The distance to the points is only evaluated up to this [m]: f is exact
            where it is <= cutoff, and > cutoff elsewhere (inf: everywhere exact).
    """

    pmap: PolygonMap
    region: np.ndarray | None
    points: np.ndarray
    cutoff: float = math.inf

    def __call__(self, xy: np.ndarray) -> np.ndarray:
        """f at points (Q, 2) [m]: distance to the nearest boundary, negative in obstacles, (Q,) [m]."""
        q = np.asarray(xy, dtype=float).reshape(-1, 2)
        out = np.empty(len(q))
        step = 20_000
        for i in range(0, len(q), step):
            out[i:i + step] = self._chunk(q[i:i + step])
        return out

    def _chunk(self, q: np.ndarray) -> np.ndarray:
        f = self.pmap.signed_clearance(q)
        if self.region is not None:
            reg = self.region
            d = point_segment_distance(q, np.hstack((reg, np.roll(reg, -1, axis=0))))
            f = np.minimum(f, np.where(points_in_polygon(q, reg), d, -d))
        if len(self.points) == 0:
            return f
        if math.isfinite(self.cutoff):
            # buckets of points; a query only meets the buckets within the cutoff
            size = max(self.cutoff, 0.05)
            key = np.floor(self.points / size).astype(np.int64)
            order = np.lexsort((key[:, 1], key[:, 0]))
            key, pts = key[order], self.points[order]
            cut = np.nonzero(np.any(np.diff(key, axis=0) != 0, axis=1))[0] + 1
            for grp in np.split(np.arange(len(pts)), cut):
                pj = pts[grp]
                lo, hi = pj.min(axis=0) - self.cutoff, pj.max(axis=0) + self.cutoff
                sel = np.nonzero(np.all((q >= lo) & (q <= hi), axis=1))[0]
                if len(sel):
                    d = np.sqrt(((q[sel, None, :] - pj[None, :, :]) ** 2).sum(axis=2)).min(axis=1)
                    f[sel] = np.minimum(f[sel], d)
            return f
        step = max(1, 4_000_000 // len(q))
        for j in range(0, len(self.points), step):
            pj = self.points[j:j + step]
            d = np.sqrt(((q[:, None, :] - pj[None, :, :]) ** 2).sum(axis=2)).min(axis=1)
            f = np.minimum(f, d)
        return f


def clearance_field(pmap: PolygonMap, region: Sequence[Sequence[float]] | None = None,
                    points: np.ndarray | None = None, thin: float = 0.005,
                    cutoff: float = math.inf) -> ClearanceField:
    """The clearance field of a map, an optional region and optional obstacle points.

    Args:
        pmap: The map.
        region: Polygon (K, 2) [m], K >= 3, or None (the map bounds only).
        points: Extra obstacle points (P, 2) [m], e.g. laser hits of obstacles
            that are not in the map; None for none.
        thin: Points are thinned to one per raster square of this size [m] (moves the
            field by at most thin * sqrt(2)); 0 keeps all.
        cutoff: See :attr:`ClearanceField.cutoff` [m].

    Raises:
        EmptyRegion: The region has fewer than 3 vertices, non-finite ones or no area.
        InvalidInput: Non-finite points, a non-positive cutoff.
    """
    reg = None
    if region is not None:
        reg = np.asarray(region, dtype=float)
        if reg.ndim != 2 or reg.shape[1] != 2 or len(reg) < 3 or not np.all(np.isfinite(reg)):
            raise EmptyRegion(f"region must be a finite polygon of shape (K, 2), K >= 3, got shape {reg.shape}")
        if abs(_area(reg)) < 1e-12:
            raise EmptyRegion(f"region polygon has zero area ({len(reg)} vertices)")
    if points is None:
        pts = np.zeros((0, 2))
    else:
        pts = np.asarray(points, dtype=float).reshape(-1, 2)
        if not np.all(np.isfinite(pts)):
            raise InvalidInput("obstacle points must be finite (x, y) [m]")
        if len(pts) and thin > 0:
            _, keep = np.unique(np.floor(pts / thin).astype(np.int64), axis=0, return_index=True)
            pts = pts[np.sort(keep)]
    if not (cutoff > 0):
        raise InvalidInput(f"cutoff must be > 0 [m], got {cutoff}")
    return ClearanceField(pmap, reg, pts, float(cutoff))


def _raster(field: ClearanceField, resolution: float, pad: int = 2) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(xs, ys, f) of the field on a raster over the map bounds, padded by ``pad`` steps."""
    x0, y0, x1, y1 = field.pmap.bounds
    if field.region is not None:
        lo, hi = field.region.min(axis=0), field.region.max(axis=0)
        x0, y0, x1, y1 = max(x0, lo[0]), max(y0, lo[1]), min(x1, hi[0]), min(y1, hi[1])
    h = resolution
    nx = int(math.ceil((x1 - x0) / h)) + 1 + 2 * pad
    ny = int(math.ceil((y1 - y0) / h)) + 1 + 2 * pad
    if nx * ny > 8_000_000:
        raise InvalidInput(f"a raster of {nx} x {ny} points of {h} m is too large; use a coarser resolution")
    xs = x0 - pad * h + h * np.arange(nx)
    ys = y0 - pad * h + h * np.arange(ny)
    gx, gy = np.meshgrid(xs, ys)
    f = field(np.column_stack((gx.ravel(), gy.ravel()))).reshape(ny, nx)
    return xs, ys, f


def _dilate8(m: np.ndarray) -> np.ndarray:
    out = m.copy()
    out[1:, :] |= m[:-1, :]
    out[:-1, :] |= m[1:, :]
    out[:, 1:] |= m[:, :-1]
    out[:, :-1] |= m[:, 1:]
    out[1:, 1:] |= m[:-1, :-1]
    out[1:, :-1] |= m[:-1, 1:]
    out[:-1, 1:] |= m[1:, :-1]
    out[:-1, :-1] |= m[1:, 1:]
    return out


def _label4(mask: np.ndarray) -> np.ndarray:
    """Labels 1.. of the 4-connected parts of a mask (0 = False), by runs per row and union-find."""
    ny, nx = mask.shape
    parent: list[int] = [0]

    def find(a: int) -> int:
        while parent[a] != a:
            parent[a] = parent[parent[a]]
            a = parent[a]
        return a
    runs: list[tuple[int, int, int, int]] = []  # (row, j0, j1 exclusive, label)
    prev: list[tuple[int, int, int]] = []
    pad = np.zeros(nx + 2, dtype=np.int8)
    for i in range(ny):
        pad[1:-1] = mask[i]
        d = np.diff(pad)
        starts, ends = np.nonzero(d == 1)[0], np.nonzero(d == -1)[0]
        row: list[tuple[int, int, int]] = []
        k = 0
        for j0, j1 in zip(starts.tolist(), ends.tolist()):
            lab = len(parent)
            parent.append(lab)
            while k < len(prev) and prev[k][1] <= j0:
                k += 1
            kk = k
            while kk < len(prev) and prev[kk][0] < j1:
                a, b = find(lab), find(prev[kk][2])
                if a != b:
                    parent[max(a, b)] = min(a, b)
                kk += 1
            row.append((j0, j1, lab))
            runs.append((i, j0, j1, lab))
        prev = row
    out = np.zeros((ny, nx), dtype=np.int64)
    for i, j0, j1, lab in runs:
        out[i, j0:j1] = find(lab)
    return out


def component_mask(mask: np.ndarray, xs: np.ndarray, ys: np.ndarray, seeds: np.ndarray,
                   reach: float) -> np.ndarray:
    """The 4-connected parts of ``mask`` with a point within ``reach`` of a seed.

    Each seed picks the True raster point nearest to it if that lies within
    ``reach``; the result is everything 4-connected to a picked point.

    Args:
        mask: Raster mask, shape (ny, nx), point (i, j) at (xs[j], ys[i]).
        xs: Raster x coordinates (nx,) [m], evenly spaced.
        ys: Raster y coordinates (ny,) [m], evenly spaced with the same step.
        seeds: Points (S, 2) [m].
        reach: Largest distance of a seed to its raster point [m].

    Returns:
        Boolean mask, shape (ny, nx).
    """
    h = float(xs[1] - xs[0]) if len(xs) > 1 else 1.0
    labels = _label4(mask)
    picked: set[int] = set()
    w = int(math.ceil(reach / h)) + 1
    for s in np.asarray(seeds, dtype=float).reshape(-1, 2):
        j0 = int(round((s[0] - xs[0]) / h))
        i0 = int(round((s[1] - ys[0]) / h))
        i_lo, i_hi = max(0, i0 - w), min(mask.shape[0], i0 + w + 1)
        j_lo, j_hi = max(0, j0 - w), min(mask.shape[1], j0 + w + 1)
        if i_lo >= i_hi or j_lo >= j_hi:
            continue
        sub = labels[i_lo:i_hi, j_lo:j_hi]
        ii, jj = np.nonzero(sub)
        if len(ii) == 0:
            continue
        d = np.hypot(xs[j_lo + jj] - s[0], ys[i_lo + ii] - s[1])
        k = int(np.argmin(d))
        if d[k] <= reach + 1e-12:
            picked.add(int(sub[ii[k], jj[k]]))
    return np.isin(labels, sorted(picked)) & mask


# ------------------------------------------------------------------------- marching squares
def _trace(inside: np.ndarray, g: np.ndarray, xs: np.ndarray, ys: np.ndarray) -> list[np.ndarray]:
    """Closed boundary loops of ``inside`` (level 0 of g), inside on the left; saddles split.

    Edge ids: horizontal edge (i, j)-(i, j+1) -> 2 (i nx + j); vertical (i, j)-(i+1, j) -> 2 (i nx + j) + 1.
    """
    ny, nx = inside.shape

    def point(eid: int) -> tuple[float, float]:
        k, vert = divmod(eid, 2)
        i, j = divmod(k, nx)
        i2, j2 = (i + 1, j) if vert else (i, j + 1)
        a, b = g[i, j], g[i2, j2]
        t = a / (a - b) if a != b else 0.5
        t = min(max(t, 0.0), 1.0)
        return (xs[j] + t * (xs[j2] - xs[j]), ys[i] + t * (ys[i2] - ys[i]))

    code = (inside[:-1, :-1].astype(np.int8) | (inside[:-1, 1:].astype(np.int8) << 1)
            | (inside[1:, 1:].astype(np.int8) << 2) | (inside[1:, :-1].astype(np.int8) << 3))
    nxt: dict[int, int] = {}
    for i, j in np.argwhere((code != 0) & (code != 15)):
        i, j = int(i), int(j)
        corner = [bool(inside[i, j]), bool(inside[i, j + 1]), bool(inside[i + 1, j + 1]), bool(inside[i + 1, j])]
        # edges counter-clockwise: bottom (BL->BR), right (BR->TR), top (TR->TL), left (TL->BL)
        edge = [2 * (i * nx + j), 2 * (i * nx + j + 1) + 1, 2 * ((i + 1) * nx + j), 2 * (i * nx + j) + 1]
        for k in range(4):
            if corner[k] and not corner[(k + 1) % 4]:      # leaves C: a segment starts here
                for back in range(1, 4):
                    e = (k - back) % 4
                    if not corner[e] and corner[(e + 1) % 4]:  # enters C: the segment ends here
                        nxt[edge[k]] = edge[e]
                        break
    loops: list[np.ndarray] = []
    seen: set[int] = set()
    for e0 in list(nxt):
        if e0 in seen:
            continue
        ring = [e0]
        seen.add(e0)
        e = nxt[e0]
        while e != e0 and e in nxt and e not in seen:
            ring.append(e)
            seen.add(e)
            e = nxt[e]
        if e == e0 and len(ring) >= 3:
            loops.append(np.array([point(x) for x in ring]))
    return loops


def _area(p: np.ndarray) -> float:
    q = np.roll(p, -1, axis=0)
    return 0.5 * float(np.sum(p[:, 0] * q[:, 1] - q[:, 0] * p[:, 1]))


def _dp(pts: np.ndarray, tol: float) -> list[int]:
    """Douglas-Peucker indices of an open polyline (first and last kept)."""
    keep = [0, len(pts) - 1]
    stack = [(0, len(pts) - 1)]
    while stack:
        a, b = stack.pop()
        if b - a < 2:
            continue
        seg = np.hstack((pts[a], pts[b]))[None, :]
        d = point_segment_distance(pts[a + 1:b], seg).reshape(-1)
        k = int(np.argmax(d))
        if d[k] > tol:
            m = a + 1 + k
            keep.append(m)
            stack.extend(((a, m), (m, b)))
    return sorted(set(keep))


def _segment_samples(a: np.ndarray, b: np.ndarray, step: float) -> np.ndarray:
    n = max(2, int(math.ceil(float(np.hypot(*(b - a))) / step)) + 1)
    t = np.linspace(0.0, 1.0, n)[:, None]
    return a + t * (b - a)


def _edge_min(field: ClearanceField, pts: np.ndarray, step: float, closed: bool = False) -> np.ndarray:
    """Smallest f along each edge of a polyline (closed: including the last-to-first edge), (E,) [m]."""
    p = np.vstack((pts, pts[:1])) if closed else pts
    if len(p) < 2:
        return field(p)
    samples = [_segment_samples(u, v, step) for u, v in zip(p[:-1], p[1:])]
    start = np.cumsum([0] + [len(x) for x in samples[:-1]])
    return np.minimum.reduceat(field(np.vstack(samples)), start)


def _thin(pts: np.ndarray, field: ClearanceField, need: float, tol: float, step: float,
          closed: bool) -> np.ndarray:
    """Douglas-Peucker, then put traced points back until every edge keeps ``need`` on the exact field."""
    n = len(pts)
    if closed:
        far = int(np.argmax(np.hypot(*(pts - pts[0]).T)))
        a = _dp(pts[:far + 1], tol)
        b = [far + i for i in _dp(np.vstack((pts[far:], pts[:1])), tol)]
        idx = sorted(set(a + b[:-1]))
    else:
        idx = _dp(pts, tol)
    for _ in range(50):
        ring = idx + ([idx[0] + n] if closed else [])
        low = _edge_min(field, pts[np.asarray(ring) % n], step) < need - 1e-9
        new = list(idx)
        for e in np.nonzero(low)[0]:
            u, v = ring[e], ring[e + 1]
            if v - u < 2:
                continue
            mid = np.arange(u + 1, v)
            seg = np.hstack((pts[u % n], pts[v % n]))[None, :]
            d = point_segment_distance(pts[mid % n], seg).reshape(-1)
            new.append(int(mid[int(np.argmax(d))] % n))
        if len(new) == len(idx):
            break
        idx = sorted(set(new))
    return pts[idx]


@dataclass(frozen=True)
class BoundaryLoop:
    """One closed loop of the boundary pass.

    Attributes:
        points: Vertices (K, 2) [m], the loop closes from the last back to the first;
            the free space is on the left (walls counter-clockwise, obstacles clockwise).
        kind: "outer" (the room walls) or "obstacle" (around an obstacle or island).
        length: Length of the closed loop [m].
        min_clearance: Smallest distance of the loop to the boundary of the free space [m].
    """

    points: np.ndarray
    kind: str
    length: float
    min_clearance: float


@dataclass(frozen=True)
class BoundaryPass:
    """The boundary pass as one path.

    Attributes:
        waypoints: Path from the start through every loop (N, 2) [m].
        kinds: Per segment (N - 1 entries) "connect" or "boundary".
        loops: The loops in the order driven.
        skipped: Loops that no connection reached (none when C is connected).
        clearance: The driving margin c [m] (the loops keep r + c).
        robot_radius: r [m].
        length: Length of the whole path [m].
        min_clearance: Smallest distance of any segment to the boundary of the free space [m]
            (the first connection from a start closer than r + c may be closer).
    """

    waypoints: np.ndarray
    kinds: tuple[str, ...]
    loops: tuple[BoundaryLoop, ...]
    skipped: tuple[BoundaryLoop, ...]
    clearance: float
    robot_radius: float
    length: float
    min_clearance: float


def _check(robot_radius: float, clearance: float, resolution: float, tolerance: float) -> None:
    for name, v, lo in (("robot_radius", robot_radius, 0.0), ("clearance", clearance, 0.0)):
        if not (math.isfinite(v) and v >= lo):
            raise InvalidInput(f"{name} must be finite and >= {lo} [m], got {v}")
    if not (math.isfinite(resolution) and resolution > 0):
        raise InvalidInput(f"resolution must be finite and > 0 [m], got {resolution}")
    if not (math.isfinite(tolerance) and 0 < tolerance <= resolution):
        raise InvalidInput(f"tolerance must be finite with 0 < tolerance <= resolution [m], got {tolerance}")


def _seeds(seeds: Sequence[float] | np.ndarray) -> np.ndarray:
    s = np.asarray(seeds, dtype=float).reshape(-1, 2)
    if len(s) == 0 or not np.all(np.isfinite(s)):
        raise InvalidInput("seeds/start must be finite (x, y) points [m], at least one")
    return s


def boundary_loops(pmap: PolygonMap, seeds: Sequence[float] | np.ndarray, robot_radius: float,
                   clearance: float = 0.02, region: Sequence[Sequence[float]] | None = None,
                   points: np.ndarray | None = None, resolution: float = 0.02,
                   tolerance: float = 0.005) -> tuple[tuple[BoundaryLoop, ...], ClearanceField, dict]:
    """The closed loops at clearance r + c around the free space the seeds are in.

    Args:
        pmap: The map (obstacles, walls; its bounds act as walls).
        seeds: Point(s) (2,) or (S, 2) [m] in the free space to follow, e.g. the start
            or the cell centres a coverage plan visited; a seed may lie closer than
            r + c to a wall (it picks the nearest raster point of C within c + 3 h).
        robot_radius: r [m].
        clearance: Driving margin c [m] >= 0: the loops keep r + c from every boundary.
        region: Region polygon (K, 2) [m] (e.g. the room); None: the map bounds.
        points: Extra obstacle points (P, 2) [m], e.g. laser hits of discovered obstacles.
        resolution: Raster spacing h of the field [m].
        tolerance: Thinning tolerance tol [m], 0 < tol <= h (Douglas-Peucker; edges that
            would come closer than r + c get traced points back).

    Returns:
        (loops, the clearance field, raster dict with "xs", "ys", "f", "inside").

    Raises:
        InvalidInput: Bad sizes or points.
        EmptyRegion: A region without area.
        NoPathFound: The map is narrower than 2 (r + c), or no seed lies near a configuration
            with clearance r + c.
    """
    _check(robot_radius, clearance, resolution, tolerance)
    s = _seeds(seeds)
    if 2 * (robot_radius + clearance) >= min(pmap.bounds[2] - pmap.bounds[0], pmap.bounds[3] - pmap.bounds[1]):
        raise NoPathFound(f"the map bounds {list(pmap.bounds)} are narrower than 2 (r + c) = "
                          f"{2 * (robot_radius + clearance):.3f} m: no place keeps the clearance r + c")
    field = clearance_field(pmap, region, points, thin=min(tolerance, resolution / 4),
                            cutoff=robot_radius + clearance + tolerance + 4 * resolution)
    xs, ys, f = _raster(field, resolution)
    level = robot_radius + clearance + _OVER
    inside = component_mask(f >= level, xs, ys, s, clearance + 3 * resolution)
    if not np.any(inside):
        raise NoPathFound(f"no seed lies within {clearance + 3 * resolution:.3f} m of a place with "
                          f"clearance r + c = {robot_radius + clearance:.3f} m; the free space is too narrow "
                          f"for the robot there (nearest seed at {tuple(np.round(s[0], 3))})")
    # outside C: f - level < 0; points of C in parts not followed are set below the level
    g = np.where(inside, f - level, np.where(f >= level, -resolution, f - level))
    traced = _trace(inside, g, xs, ys)
    need = robot_radius + clearance
    loops: list[BoundaryLoop] = []
    areas = [_area(p) for p in traced]
    for p, a in zip(traced, areas):
        q = _thin(p, field, need, tolerance, resolution / 4, closed=True)
        ring = np.vstack((q, q[:1]))
        length = float(np.hypot(*np.diff(ring, axis=0).T).sum())
        mc = float(_edge_min(field, q, resolution / 4, closed=True).min())
        loops.append(BoundaryLoop(points=q, kind="outer" if a > 0 else "obstacle", length=length, min_clearance=mc))
    return tuple(loops), field, {"xs": xs, "ys": ys, "f": f, "inside": inside}


def _wavefront_path(mask: np.ndarray, xs: np.ndarray, ys: np.ndarray, a: np.ndarray, b: np.ndarray
                    ) -> np.ndarray | None:
    """8-connected breadth-first path on the raster mask from the point nearest a to the one nearest b."""

    def idx(p: np.ndarray) -> tuple[int, int] | None:
        ii, jj = np.nonzero(mask)
        if len(ii) == 0:
            return None
        k = int(np.argmin(np.hypot(xs[jj] - p[0], ys[ii] - p[1])))
        return int(ii[k]), int(jj[k])
    sa, sb = idx(a), idx(b)
    if sa is None or sb is None:
        return None
    dist = np.full(mask.shape, -1, dtype=np.int64)
    dist[sa] = 0
    front = np.zeros(mask.shape, dtype=bool)
    front[sa] = True
    reached = np.zeros(mask.shape, dtype=bool)
    reached[sa] = True
    k = 0
    while not reached[sb]:
        k += 1
        front = _dilate8(front) & mask & ~reached
        if not np.any(front):
            return None
        dist[front] = k
        reached |= front
    path = [sb]
    cur = sb
    ny, nx = mask.shape
    while dist[cur] > 0:
        best = None
        for di in (-1, 0, 1):
            for dj in (-1, 0, 1):
                i, j = cur[0] + di, cur[1] + dj
                if (di or dj) and 0 <= i < ny and 0 <= j < nx and dist[i, j] == dist[cur] - 1:
                    if best is None or (di == 0 or dj == 0):
                        best = (i, j)
        cur = best  # type: ignore[assignment]
        path.append(cur)
    return np.array([(xs[j], ys[i]) for i, j in path[::-1]])


def boundary_pass(pmap: PolygonMap, start: Sequence[float], robot_radius: float, clearance: float = 0.02,
                  region: Sequence[Sequence[float]] | None = None, points: np.ndarray | None = None,
                  seeds: np.ndarray | None = None, resolution: float = 0.02,
                  tolerance: float = 0.005) -> BoundaryPass:
    """Waypoints that drive once around every boundary loop of the free space (the boundary pass).

    Args:
        pmap: The map (obstacles, walls; its bounds act as walls), e.g. the known map.
        start: Where the pass begins (x, y) [m], e.g. the last point of the cell coverage.
        robot_radius: r [m].
        clearance: Driving margin c [m]: every loop keeps r + c from the boundary.
        region: Region polygon (K, 2) [m] (e.g. the room); None: the map bounds.
        points: Extra obstacle points (P, 2) [m], e.g. laser hits of obstacles found while
            covering that the map lacks; they are followed like mapped obstacles.
        seeds: Points (S, 2) [m] whose free space is followed (default: the start), e.g.
            the cell centres of the coverage plan, so that every part it reached is included.
        resolution: Raster spacing h of the clearance field [m].
        tolerance: Thinning tolerance [m] (see :func:`boundary_loops`).

    Returns:
        The pass; ``waypoints[0]`` is the start.

    Raises:
        InvalidInput: Bad sizes, non-finite start.
        EmptyRegion: A region without area.
        StartBlocked: The start lies inside an obstacle, outside the region or closer than r to a boundary.
        NoPathFound: No configuration with clearance r + c lies near the start or the seeds.
    """
    st = _seeds(start)
    if len(st) != 1:
        raise InvalidInput(f"start must be one point (x, y) [m], got {len(st)}")
    st = st[0]
    sd = st[None, :] if seeds is None else np.vstack((st[None, :], _seeds(seeds)))
    f0 = float(clearance_field(pmap, region, points)(st[None, :])[0])
    if f0 < robot_radius:
        where = ("inside an obstacle or outside the region" if f0 <= 0
                 else f"only {f0:.3f} m from the nearest wall or obstacle")
        raise StartBlocked(f"start ({st[0]:.3f}, {st[1]:.3f}) lies {where}; the robot (r = {robot_radius} m) "
                           f"does not fit there", point=(float(st[0]), float(st[1])), clearance=max(f0, 0.0),
                           robot_radius=float(robot_radius))
    loops, field, ras = boundary_loops(pmap, sd, robot_radius, clearance, region, points, resolution, tolerance)
    xs, ys, inside = ras["xs"], ras["ys"], ras["inside"]
    need = robot_radius + clearance
    todo = list(loops)
    order: list[BoundaryLoop] = []
    skipped: list[BoundaryLoop] = []
    wps: list[np.ndarray] = [st[None, :]]
    kinds: list[str] = []
    cur = st.copy()
    f_start = float(field(st[None, :])[0])

    def connect(a: np.ndarray, b: np.ndarray, first: bool) -> np.ndarray | None:
        ok_level = min(need, f_start) if first else need
        s = _segment_samples(a, b, resolution / 4)
        if float(field(s).min()) >= ok_level - 1e-9:
            return b[None, :]
        path = _wavefront_path(inside, xs, ys, a, b)
        if path is None:
            return None
        path = np.vstack((a, path, b))
        q = _thin(path, field, ok_level if first else need, tolerance, resolution / 4, closed=False)
        return q[1:]

    first = True
    while todo:
        best = None
        for li, lp in enumerate(todo):
            d = np.hypot(*(lp.points - cur).T)
            k = int(np.argmin(d))
            if best is None or d[k] < best[0]:
                best = (float(d[k]), li, k)
        assert best is not None
        _, li, k = best
        lp = todo.pop(li)
        entry = lp.points[k]
        leg = connect(cur, entry, first)
        if leg is None:
            skipped.append(lp)
            continue
        first = False
        if np.hypot(*(leg[-1] - cur)) > 1e-12 or len(leg) > 1:
            wps.append(leg)
            kinds.extend(["connect"] * len(leg))
        ring = np.vstack((np.roll(lp.points, -k, axis=0)[1:], entry[None, :]))
        wps.append(ring)
        kinds.extend(["boundary"] * len(ring))
        order.append(lp)
        cur = entry.copy()
    w = np.vstack(wps)
    # drop zero-length segments
    keep = np.ones(len(w), dtype=bool)
    keep[1:] = np.hypot(*np.diff(w, axis=0).T) > 1e-9
    kinds_arr = [k for k, kp in zip(kinds, keep[1:]) if kp]
    w = w[keep]
    length = float(np.hypot(*np.diff(w, axis=0).T).sum()) if len(w) > 1 else 0.0
    mc = float(_edge_min(field, w, resolution / 4).min())
    return BoundaryPass(waypoints=w, kinds=tuple(kinds_arr), loops=tuple(order), skipped=tuple(skipped),
                        clearance=float(clearance), robot_radius=float(robot_radius), length=length,
                        min_clearance=mc)
