"""What every planner of lecture 2.4 shares: the result type, query checks, graph search.

Every planner has the signature ``plan(map, start, goal, robot_radius, **options)
-> PlanResult`` and raises

* :class:`InvalidInput` for NaN, points outside the map, bad options,
* :class:`StartBlocked` / :class:`GoalBlocked` if start or goal lies inside the
  grown obstacle region (closer than ``robot_radius`` to H),
* :class:`NoPathFound` if the method finds no path (the potential method raises
  its subclass :class:`LocalMinimum`).
"""
from __future__ import annotations

import heapq
import math
from dataclasses import dataclass, field
from typing import Any, Callable, Mapping, Sequence

import numpy as np

from rki_mobile.core.errors import GoalBlocked, InvalidInput, NoPathFound, StartBlocked
from rki_mobile.core.planning.polygon_map import PolygonMap

__all__ = ["PlanResult", "check_query", "make_result", "polyline_length", "shortest_path",
           "CLEARANCE_TOL"]

CLEARANCE_TOL = 1e-7
"""Tolerance [m] when comparing a clearance with the robot radius."""


@dataclass(frozen=True)
class PlanResult:
    """A planned path.

    Attributes:
        path: Vertices from start to goal, shape (N, 2) [m], N >= 2.
        length: Length of the polyline [m].
        min_clearance: Smallest distance of the polyline to the ungrown obstacles,
            walls and bounds [m].
        stats: Planner-specific figures (graph sizes, iterations, times [s]).
    """

    path: np.ndarray
    length: float
    min_clearance: float
    stats: Mapping[str, Any] = field(default_factory=dict)


def polyline_length(path: np.ndarray) -> float:
    """Length of a polyline with vertices of shape (N, 2) [m]."""
    p = np.asarray(path, dtype=float).reshape(-1, 2)
    return float(np.sum(np.hypot(*np.diff(p, axis=0).T))) if len(p) > 1 else 0.0


def _point(value: Sequence[float], what: str) -> np.ndarray:
    p = np.asarray(value, dtype=float).reshape(-1)
    if p.shape != (2,) or not np.all(np.isfinite(p)):
        raise InvalidInput(f"{what} must be two finite numbers (x, y) [m], got {value!r}")
    return p


def check_query(pmap: PolygonMap, start: Sequence[float], goal: Sequence[float],
                robot_radius: float) -> tuple[np.ndarray, np.ndarray]:
    """Validate a planning query.

    Args:
        pmap: The map.
        start: Start A (x, y) [m].
        goal: Goal B (x, y) [m].
        robot_radius: r [m], finite and >= 0.

    Returns:
        start and goal as float arrays of shape (2,) [m].

    Raises:
        InvalidInput: Malformed input or a point outside the bounds.
        StartBlocked: The start is closer than r to H.
        GoalBlocked: The goal is closer than r to H.
    """
    if not isinstance(pmap, PolygonMap):
        raise InvalidInput(f"map must be a PolygonMap, got {type(pmap).__name__}")
    try:
        r = float(robot_radius)
    except (TypeError, ValueError):
        raise InvalidInput(f"robot_radius must be a number [m], got {robot_radius!r}") from None
    if not math.isfinite(r) or r < 0.0:
        raise InvalidInput(f"robot_radius must be finite and >= 0 [m], got {robot_radius!r}")
    a, b = _point(start, "start"), _point(goal, "goal")
    for p, what in ((a, "start"), (b, "goal")):
        if not pmap.in_bounds(p)[0]:
            raise InvalidInput(f"{what} ({p[0]:.3f}, {p[1]:.3f}) lies outside the map bounds "
                               f"{list(pmap.bounds)}")
    for p, what, err in ((a, "start", StartBlocked), (b, "goal", GoalBlocked)):
        c = float(pmap.clearance(p)[0])
        if c < r - CLEARANCE_TOL:
            where = "inside an obstacle" if c == 0.0 else f"only {c:.3f} m from an obstacle"
            raise err(f"{what} ({p[0]:.3f}, {p[1]:.3f}) is blocked: {where}, robot radius {r:.3f} m",
                      point=(float(p[0]), float(p[1])), clearance=c, robot_radius=r)
    return a, b


def make_result(pmap: PolygonMap, path: np.ndarray, stats: Mapping[str, Any]) -> PlanResult:
    """Build a :class:`PlanResult`, dropping repeated vertices and measuring the clearance."""
    p = np.asarray(path, dtype=float).reshape(-1, 2)
    keep = np.ones(len(p), dtype=bool)
    keep[1:] = np.hypot(*np.diff(p, axis=0).T) > 1e-12
    p = p[keep]
    if len(p) == 1:
        p = np.vstack((p, p))
    p.setflags(write=False)
    return PlanResult(path=p, length=polyline_length(p), min_clearance=pmap.path_clearance(p),
                      stats=dict(stats))


def shortest_path(adjacency: Sequence[Sequence[tuple[int, float]]], source: int, target: int,
                  heuristic: Callable[[int], float] | None = None) -> tuple[list[int], float, int]:
    """Dijkstra's algorithm, or A* with an admissible heuristic (lecture 2.4 searches).

    Args:
        adjacency: For each node, its (neighbour, cost >= 0) pairs.
        source: Start node.
        target: Goal node.
        heuristic: Lower bound of the remaining cost from a node (None: Dijkstra).

    Returns:
        (nodes from source to target, total cost, number of nodes expanded).

    Raises:
        NoPathFound: If target cannot be reached from source.
    """
    h = heuristic or (lambda _n: 0.0)
    dist = {source: 0.0}
    prev: dict[int, int] = {}
    heap = [(h(source), 0.0, source)]
    done: set[int] = set()
    while heap:
        _, g, u = heapq.heappop(heap)
        if u in done:
            continue
        done.add(u)
        if u == target:
            nodes = [u]
            while nodes[-1] != source:
                nodes.append(prev[nodes[-1]])
            return nodes[::-1], g, len(done)
        for v, c in adjacency[u]:
            ng = g + c
            if ng < dist.get(v, math.inf):
                dist[v] = ng
                prev[v] = u
                heapq.heappush(heap, (ng + h(v), ng, v))
    raise NoPathFound(f"the goal node is not reachable from the start node "
                      f"({len(done)} nodes reachable)")
