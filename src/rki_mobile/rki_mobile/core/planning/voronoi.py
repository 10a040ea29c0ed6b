"""Voronoi roadmap with retraction (lecture 2.4, "Voronoi-Diagramm-Verfahren").

Lecture 2.4 defines, with δF the boundary of the free space,

    clearance(x) = min_{p ∈ δF} ||x - p||,
    near(x)      = {p ∈ δF : ||x - p|| = clearance(x)},
    voronoi(F)   = {x ∈ F : card(near(x)) > 1},

a road network of maximum distance to all obstacles. A robot at A off the
diagram moves along the direction away from its nearest boundary point until it
meets the diagram at P (the retraction A -> P), likewise B -> P'; then it
travels on the diagram.

This module computes a *dense approximation* of voronoi(F) on a square grid of
side s (``resolution``) instead of its exact straight and parabolic pieces: for
every cell centre the nearest boundary point p*(c) is computed exactly
(vectorised over all walls, obstacle edges and bounds). A cell belongs to the
diagram if some 4-neighbour's nearest point lies farther than
``2 s sqrt(2)`` from its own: there card(near) > 1 between the two centres
(along one straight wall p* moves by at most s per cell). Diagram cells with
clearance below r + 0.75 s are dropped, so the steps between neighbouring cell
centres (<= s sqrt(2)) keep the robot radius. Accuracy: diagram points lie
within s/sqrt(2) of the true diagram; after the search each path vertex is
moved onto the perpendicular bisector of its two nearest boundary points
(kept only if that raises its clearance), which removes most of that error
near straight walls. Branches towards concave corners stop where the two
nearest points come closer than the threshold.

Search on the diagram (``criterion``): "widest" (default) first finds the
largest bottleneck clearance reachable from P to P' (max-min Dijkstra), then
the shortest path among the cells at least that wide; "shortest" takes the
shortest path on the diagram.
"""
from __future__ import annotations

import heapq
import math
import time
from dataclasses import dataclass
from typing import Any, Sequence

import numpy as np

from rki_mobile.core.errors import InvalidInput, NoPathFound
from rki_mobile.core.planning.common import CLEARANCE_TOL, PlanResult, check_query, make_result
from rki_mobile.core.planning.polygon_map import PolygonMap

__all__ = ["VoronoiGrid", "build_voronoi", "plan", "CRITERIA"]

CRITERIA = ("widest", "shortest")
_N8 = [(1, 0), (-1, 0), (0, 1), (0, -1), (1, 1), (1, -1), (-1, 1), (-1, -1)]


@dataclass(frozen=True)
class VoronoiGrid:
    """The sampled Voronoi diagram.

    Attributes:
        origin: Lower-left corner of the grid (x, y) [m].
        size: Cell side s [m].
        clearance: clearance(c) per cell centre, 0 inside H, shape (ny, nx) [m].
        nearest: Nearest boundary point per cell, shape (ny, nx, 2) [m].
        diagram: True where the cell belongs to voronoi(F), shape (ny, nx).
        road: Diagram cells wide enough for the robot radius, shape (ny, nx).
        robot_radius: r [m] the road was built for.
    """

    origin: tuple[float, float]
    size: float
    clearance: np.ndarray
    nearest: np.ndarray
    diagram: np.ndarray
    road: np.ndarray
    robot_radius: float

    def cell_of(self, p: np.ndarray) -> tuple[int, int]:
        """(iy, ix) of the cell containing p [m], clipped to the grid."""
        ny, nx = self.clearance.shape
        ix = int(min(nx - 1, max(0, (p[0] - self.origin[0]) // self.size)))
        iy = int(min(ny - 1, max(0, (p[1] - self.origin[1]) // self.size)))
        return iy, ix

    def centre(self, iy: int, ix: int) -> np.ndarray:
        """Centre of cell (iy, ix), shape (2,) [m]."""
        return np.array([self.origin[0] + (ix + 0.5) * self.size, self.origin[1] + (iy + 0.5) * self.size])


def build_voronoi(pmap: PolygonMap, robot_radius: float, resolution: float = 0.05) -> VoronoiGrid:
    """Sample voronoi(F) on a grid (lecture 2.4 definition, see the module docstring).

    Args:
        pmap: The map.
        robot_radius: r [m].
        resolution: Cell side s [m].

    Raises:
        InvalidInput: For a non-positive resolution or more than 4e6 cells.
    """
    s = float(resolution)
    if not (math.isfinite(s) and s > 0):
        raise InvalidInput(f"resolution must be finite and > 0 [m], got {resolution}")
    x0, y0, x1, y1 = pmap.bounds
    nx, ny = math.ceil((x1 - x0) / s - 1e-9), math.ceil((y1 - y0) / s - 1e-9)
    if nx * ny > 4_000_000:
        raise InvalidInput(f"resolution {s} m gives {nx * ny} cells; at most 4e6 are allowed")
    gx, gy = np.meshgrid(x0 + (np.arange(nx) + 0.5) * s, y0 + (np.arange(ny) + 0.5) * s)
    c = np.column_stack((gx.ravel(), gy.ravel()))
    dist, near = pmap.nearest_boundary(c)
    blocked = pmap.inside_obstacle(c) | ~pmap.in_bounds(c)
    clr = np.where(blocked, 0.0, dist).reshape(ny, nx)
    near = near.reshape(ny, nx, 2)
    thr = 2.0 * s * math.sqrt(2.0)
    diag = np.zeros((ny, nx), dtype=bool)
    ok = clr > 0
    for axis in (0, 1):
        a = [slice(None), slice(None)]
        b = [slice(None), slice(None)]
        a[axis], b[axis] = slice(0, -1), slice(1, None)
        jump = np.hypot(*(near[tuple(a)] - near[tuple(b)]).transpose(2, 0, 1)) > thr
        jump &= ok[tuple(a)] & ok[tuple(b)]
        diag[tuple(a)] |= jump
        diag[tuple(b)] |= jump
    road = diag & (clr >= robot_radius + 0.75 * s)
    for arr in (clr, near, diag, road):
        arr.setflags(write=False)
    return VoronoiGrid((x0, y0), s, clr, near, diag, road, float(robot_radius))


def _retract(pmap: PolygonMap, vg: VoronoiGrid, p: np.ndarray, what: str) -> tuple[tuple[int, int], np.ndarray]:
    """Lecture 2.4 retraction: from p away from its nearest boundary point until the diagram."""
    d, q = pmap.nearest_boundary(p.reshape(1, 2))
    u = p - q[0]
    n = float(np.hypot(*u))
    ny, nx = vg.road.shape
    if n > 1e-12:
        u /= n
        step = 0.5 * vg.size
        x0, y0, x1, y1 = pmap.bounds
        for k in range(int(math.hypot(x1 - x0, y1 - y0) / step) + 1):
            x = p + k * step * u
            if not pmap.in_bounds(x)[0]:
                break
            iy, ix = vg.cell_of(x)
            if vg.road[iy, ix]:
                if pmap.path_clearance(np.vstack((p, x))) >= vg.robot_radius - CLEARANCE_TOL:
                    return (iy, ix), x
                break
    # fall-back: the nearest road cell that p sees with enough clearance
    ys, xs = np.nonzero(vg.road)
    if len(ys):
        cen = np.column_stack((vg.origin[0] + (xs + 0.5) * vg.size, vg.origin[1] + (ys + 0.5) * vg.size))
        order = np.argsort(np.hypot(*(cen - p).T))
        for k in order[:200]:
            if pmap.path_clearance(np.vstack((p, cen[k]))) >= vg.robot_radius - CLEARANCE_TOL:
                return (int(ys[k]), int(xs[k])), cen[k]
    raise NoPathFound(f"the retraction of the {what} ({p[0]:.3f}, {p[1]:.3f}) meets no part of the "
                      f"Voronoi diagram wide enough for robot radius {vg.robot_radius:.3f} m")


def _search(vg: VoronoiGrid, src: tuple[int, int], dst: tuple[int, int], criterion: str) -> tuple[list[tuple[int, int]], float]:
    road, clr = vg.road, vg.clearance
    ny, nx = road.shape
    floor = -math.inf
    if criterion == "widest":   # max-min Dijkstra for the bottleneck
        best = {src: clr[src]}
        heap = [(-clr[src], src)]
        done = set()
        while heap:
            nb, u = heapq.heappop(heap)
            if u in done:
                continue
            done.add(u)
            if u == dst:
                floor = -nb - 1e-12
                break
            for dy, dx in _N8:
                v = (u[0] + dy, u[1] + dx)
                if 0 <= v[0] < ny and 0 <= v[1] < nx and road[v]:
                    w = min(-nb, clr[v])
                    if w > best.get(v, -math.inf):
                        best[v] = w
                        heapq.heappush(heap, (-w, v))
        if dst not in done:
            raise NoPathFound("start and goal lie on unconnected parts of the Voronoi diagram")
    dist = {src: 0.0}
    prev: dict[tuple[int, int], tuple[int, int]] = {}
    heap2 = [(0.0, 0.0, src)]
    done2 = set()
    while heap2:
        _, g, u = heapq.heappop(heap2)
        if u in done2:
            continue
        done2.add(u)
        if u == dst:
            cells = [u]
            while cells[-1] != src:
                cells.append(prev[cells[-1]])
            return cells[::-1], (floor if criterion == "widest" else min(clr[c] for c in cells))
        for dy, dx in _N8:
            v = (u[0] + dy, u[1] + dx)
            if 0 <= v[0] < ny and 0 <= v[1] < nx and road[v] and clr[v] >= floor:
                ng = g + (1.4142135623730951 if dy and dx else 1.0)
                if ng < dist.get(v, math.inf):
                    dist[v] = ng
                    prev[v] = u
                    heapq.heappush(heap2, (ng + math.hypot(v[0] - dst[0], v[1] - dst[1]), ng, v))
    raise NoPathFound("start and goal lie on unconnected parts of the Voronoi diagram")


def _centre_on_bisector(pmap: PolygonMap, vg: VoronoiGrid, pts: np.ndarray) -> np.ndarray:
    """Move points onto the bisector of their two nearest boundary points if that helps."""
    if len(pts) == 0:
        return pts
    d0, p1 = pmap.nearest_boundary(pts)
    ny, nx = vg.road.shape
    out = pts.copy()
    for k, x in enumerate(pts):
        iy, ix = vg.cell_of(x)
        cand = [vg.nearest[iy + dy, ix + dx] for dy in (-1, 0, 1) for dx in (-1, 0, 1)
                if 0 <= iy + dy < ny and 0 <= ix + dx < nx and vg.clearance[iy + dy, ix + dx] > 0]
        if not cand:
            continue
        cand = np.array(cand)
        j = int(np.argmax(np.hypot(*(cand - p1[k]).T)))
        p2 = cand[j]
        dv = p2 - p1[k]
        ln = float(np.hypot(*dv))
        if ln <= 2.0 * vg.size:
            continue
        nvec = dv / ln
        mid = 0.5 * (p1[k] + p2)
        y = x - float(np.dot(x - mid, nvec)) * nvec
        if float(np.hypot(*(y - x))) <= vg.size and pmap.clearance(y)[0] > d0[k]:
            out[k] = y
    return out


def plan(pmap: PolygonMap, start: Sequence[float], goal: Sequence[float], robot_radius: float,
         resolution: float = 0.05, criterion: str = "widest", diagram: VoronoiGrid | None = None,
         **_unused: Any) -> PlanResult:
    """Path A -> P -> (Voronoi diagram) -> P' -> B (lecture 2.4).

    Args:
        pmap: The map.
        start: A (x, y) [m].
        goal: B (x, y) [m].
        robot_radius: r [m].
        resolution: Cell side of the sampled diagram [m] (ignored if ``diagram`` is given).
        criterion: "widest" (largest bottleneck clearance, then shortest) or "shortest".
        diagram: A prebuilt diagram of the same map and radius.

    Raises:
        InvalidInput, StartBlocked, GoalBlocked: See :func:`check_query`; unknown criterion.
        NoPathFound: If the retractions meet unconnected parts of the diagram.
    """
    a, b = check_query(pmap, start, goal, robot_radius)
    if criterion not in CRITERIA:
        raise InvalidInput(f"unknown criterion '{criterion}'; valid: {list(CRITERIA)}")
    t0 = time.perf_counter()
    vg = diagram or build_voronoi(pmap, float(robot_radius), resolution)
    t1 = time.perf_counter()
    ca, pa = _retract(pmap, vg, a, "start")
    cb, pb = _retract(pmap, vg, b, "goal")
    cells, bottleneck = _search(vg, ca, cb, criterion)
    centres = np.array([vg.centre(*c) for c in cells])
    centres = _centre_on_bisector(pmap, vg, centres)
    path = np.vstack((a, pa, centres[1:-1], pb, b)) if len(centres) > 2 else np.vstack((a, pa, pb, b))
    return make_result(pmap, path, {"cells": int(vg.road.size), "diagram_cells": int(vg.diagram.sum()),
                                    "road_cells": int(vg.road.sum()), "bottleneck_m": float(bottleneck),
                                    "retraction_start": pa.tolist(), "retraction_goal": pb.tolist(),
                                    "build_s": t1 - t0, "search_s": time.perf_counter() - t1})
