"""Depth-first search on a roadmap (lecture 2.4, "Tiefensuche").

Lecture 2.4, the simple search for a way from A to B in the visibility graph:
starting at A, go to a neighbour, from there to a neighbour, and so on; every
node passed is marked at once and a marked node is not entered again. Either B
is reached (a way, not necessarily the shortest), or a node without unmarked
neighbours that is not B: then go back along the way taken until a node is
reached from which an unmarked neighbour can be entered.

:func:`depth_first_search` is exactly that on any graph; :func:`plan` runs it on
the visibility graph of :mod:`.visibility`. Which neighbour is taken first is a
free choice in the lecture; ``order="goal"`` (default) tries the neighbour
nearest to B first, ``order="index"`` the neighbours in node order.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Any, Sequence

import numpy as np

from rki_mobile.core.errors import InvalidInput, NoPathFound
from rki_mobile.core.planning.common import PlanResult, check_query, make_result
from rki_mobile.core.planning.polygon_map import PolygonMap
from rki_mobile.core.planning.visibility import build_visibility_graph

__all__ = ["DfsTrace", "depth_first_search", "plan", "ORDERS"]

ORDERS = ("goal", "index")


@dataclass(frozen=True)
class DfsTrace:
    """The course of a depth-first search.

    Attributes:
        path: Nodes of the way found, from start to goal.
        marked: Nodes in the order they were marked.
        backtracks: Nodes stepped back from (dead ends), in order.
    """

    path: tuple[int, ...]
    marked: tuple[int, ...]
    backtracks: tuple[int, ...]


def depth_first_search(neighbours: Sequence[Sequence[int]], start: int, goal: int) -> DfsTrace:
    """Lecture 2.4 depth-first search: mark, go on to an unmarked neighbour, back-track.

    Args:
        neighbours: For each node, its neighbours in the order they are to be tried.
        start: Node A.
        goal: Node B.

    Returns:
        The way found and the marking order.

    Raises:
        InvalidInput: If start or goal is not a node.
        NoPathFound: If every node reachable from A is marked without reaching B.
    """
    n = len(neighbours)
    for v, what in ((start, "start"), (goal, "goal")):
        if not 0 <= v < n:
            raise InvalidInput(f"{what} node {v} is not in the graph (nodes 0..{n - 1})")
    marked = [False] * n
    marked[start] = True
    order = [start]
    back: list[int] = []
    stack = [start]
    nxt = [0] * n   # next neighbour position to try per node
    while stack:
        u = stack[-1]
        if u == goal:
            return DfsTrace(tuple(stack), tuple(order), tuple(back))
        nb = neighbours[u]
        while nxt[u] < len(nb) and marked[nb[nxt[u]]]:
            nxt[u] += 1
        if nxt[u] < len(nb):
            v = nb[nxt[u]]
            marked[v] = True
            order.append(v)
            stack.append(v)
        else:
            back.append(stack.pop())
    raise NoPathFound(f"depth-first search marked all {len(order)} nodes reachable from node {start} "
                      f"without reaching node {goal}")


def plan(pmap: PolygonMap, start: Sequence[float], goal: Sequence[float], robot_radius: float,
         order: str = "goal", method: str = "sweep", arc_vertices: int = 12,
         **_unused: Any) -> PlanResult:
    """A way A -> B on the visibility graph found by depth-first search (lecture 2.4).

    Args:
        pmap: The map.
        start: A (x, y) [m].
        goal: B (x, y) [m].
        robot_radius: r [m].
        order: Neighbour order, "goal" (nearest to B first) or "index".
        method: Visibility-graph construction, "sweep" or "naive".
        arc_vertices: Vertices per full circle of the grown arcs [1].

    Raises:
        InvalidInput, StartBlocked, GoalBlocked: See :func:`check_query`; unknown order.
        NoPathFound: If B is not reachable.
    """
    a, b = check_query(pmap, start, goal, robot_radius)
    if order not in ORDERS:
        raise InvalidInput(f"unknown neighbour order '{order}'; valid: {list(ORDERS)}")
    t0 = time.perf_counter()
    g = build_visibility_graph(pmap.grow(float(robot_radius), arc_vertices), np.vstack((a, b)), method)
    t1 = time.perf_counter()
    ia, ib = len(g.points) - 2, len(g.points) - 1
    nbs: list[list[int]] = [[] for _ in range(len(g.points))]
    for i, j in g.edges.tolist():
        nbs[i].append(j)
        nbs[j].append(i)
    if order == "goal":
        dg = np.hypot(*(g.points - b).T)
        nbs = [sorted(x, key=lambda k: (dg[k], k)) for x in nbs]
    else:
        nbs = [sorted(x) for x in nbs]
    try:
        tr = depth_first_search(nbs, ia, ib)
    except NoPathFound as e:
        raise NoPathFound(f"visibility graph ({len(g.points)} nodes): {e}") from None
    return make_result(pmap, g.points[list(tr.path)], {
        "nodes": len(g.points), "edges": len(g.edges), "marked": len(tr.marked),
        "backtracks": len(tr.backtracks), "build_s": t1 - t0, "search_s": time.perf_counter() - t1})
