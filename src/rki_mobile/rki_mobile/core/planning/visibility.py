"""Visibility graph and shortest path (lecture 2.4, "Visibility-Graph-Methode").

Definition (lecture 2.4): the undirected graph with A, B and the polygon corners
of H as nodes and all connections between nodes "die eine Kante von H bilden
oder vollständig in F liegen" is the visibility graph; the path is the shortest
way from A to B along its edges. Here H is the grown obstacle region of
:meth:`PolygonMap.grow` (the robot a point), F its closed complement inside the
shrunk bounds, so paths may touch the grown obstacles. Corners that lie inside
another (overlapping) grown polygon or outside the shrunk bounds are not nodes.

Two constructions give the same edge set:

* ``naive``: the lecture's "Berechnung aller Verbindungen und die nachfolgende
  Überprüfung": every pair of nodes is tested against every obstacle edge,
  O(n^3) tests (vectorised with numpy per node).
* ``sweep`` (default): an expanding-circle sweep about each node u. The obstacle
  edges are sorted by their distance from u and processed in chunks of doubling
  size; a candidate v is dropped as soon as an edge blocks u-v, and it needs no
  further edges once they are all farther from u than |uv| (no such edge can
  meet the segment). Candidates pointing into u's own polygon are removed first
  by the corner's interior cone. In cluttered maps almost every candidate is
  blocked by the first chunks, so the work per node is close to O(n log n)
  (the sort) plus O(k n) for the nearest k edges; the worst case (all nodes
  mutually visible, e.g. few obstacles) stays O(n^2) per node, like the output.
  Lee's rotational sweep was not used because the grown polygons overlap
  (wall capsules at junctions) and the sweep's ordered edge list needs
  non-crossing edges; the distance sweep needs no union of the polygons.

Blocking test for a segment u-v and a grown polygon P (closed free space): the
segment is blocked if it properly crosses an edge of P, or passes through a
corner w of P with direction ±(v - u) strictly inside P's interior angle at w,
or leaves its end point u (a corner of P) into P's interior angle. Moving along
an edge of P or touching a corner is allowed.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Any, Sequence

import numpy as np

from rki_mobile.core.errors import InvalidInput, NoPathFound
from rki_mobile.core.planning.common import PlanResult, check_query, make_result, shortest_path
from rki_mobile.core.planning.polygon_map import GrownMap, PolygonMap, points_in_polygon

__all__ = ["VisibilityGraph", "build_visibility_graph", "plan", "METHODS"]

METHODS = ("sweep", "naive")
_TOL = 1e-9
_CHUNK = 1_500_000


@dataclass
class _Blockers:
    """Every grown-polygon corner w with its next corner b and cone directions."""

    w: np.ndarray     # (E, 2) corner = edge start
    b: np.ndarray     # (E, 2) edge end (next corner)
    e1: np.ndarray    # (E, 2) unit direction to the next corner
    e2: np.ndarray    # (E, 2) unit direction to the previous corner
    convex: np.ndarray  # (E,) bool: interior angle <= pi
    next_of: np.ndarray  # (E,) index of the next corner of the same polygon
    tol: float        # absolute tolerance for cross products of unnormalised vectors [m^2]


def _blockers(grown: GrownMap) -> _Blockers:
    ws, bs, ps, nx = [], [], [], []
    start = 0
    for poly in grown.polygons:
        nx.append(start + (np.arange(len(poly)) + 1) % len(poly))
        start += len(poly)
        ws.append(poly)
        bs.append(np.roll(poly, -1, axis=0))
        ps.append(np.roll(poly, 1, axis=0))
    w = np.vstack(ws) if ws else np.zeros((0, 2))
    b = np.vstack(bs) if bs else np.zeros((0, 2))
    p = np.vstack(ps) if ps else np.zeros((0, 2))
    e1 = b - w
    e1 /= np.maximum(np.hypot(e1[:, 0], e1[:, 1]), 1e-300)[:, None]
    e2 = p - w
    e2 /= np.maximum(np.hypot(e2[:, 0], e2[:, 1]), 1e-300)[:, None]
    convex = e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0] >= 0.0
    x0, y0, x1, y1 = grown.source.bounds
    scale = max(x1 - x0, y1 - y0, 1.0)
    next_of = np.concatenate(nx) if nx else np.zeros(0, dtype=int)
    return _Blockers(w, b, e1, e2, convex, next_of, 1e-12 * scale * scale)


def _in_cone(e1: np.ndarray, e2: np.ndarray, convex: np.ndarray, dx: np.ndarray,
             dy: np.ndarray) -> np.ndarray:
    """True where the unit direction (dx, dy) lies strictly inside the interior angle.

    The interior angle at a CCW corner runs counter-clockwise from e1 (to the next
    corner) to e2 (to the previous one). Arrays broadcast.
    """
    c1 = e1[..., 0] * dy - e1[..., 1] * dx          # cross(e1, d)
    c2 = dx * e2[..., 1] - dy * e2[..., 0]          # cross(d, e2)
    inside_convex = (c1 > _TOL) & (c2 > _TOL)
    inside_reflex = ~((c2 <= _TOL) & (c1 <= _TOL))  # not in the closed exterior cone
    return np.where(convex, inside_convex, inside_reflex)


def _blocked_by(u: np.ndarray, v: np.ndarray, bl: _Blockers, idx: np.ndarray) -> np.ndarray:
    """Which segments u-v[j] are blocked by the corners/edges bl[idx]; shape (M,).

    Only edges that face u (u strictly on their outer side) need to be passed:
    a segment from u can enter a polygon's interior only through such an edge or
    through a corner of one.
    """
    out = np.zeros(len(v), dtype=bool)
    if len(idx) == 0 or len(v) == 0:
        return out
    step = max(1, _CHUNK // len(idx))
    w, b = bl.w[idx], bl.b[idx]
    awx, awy = w[:, 0] - u[0], w[:, 1] - u[1]        # (K,)
    abx, aby = b[:, 0] - u[0], b[:, 1] - u[1]
    ex, ey = b[:, 0] - w[:, 0], b[:, 1] - w[:, 1]
    o3 = ey * awx - ex * awy                         # cross(b - w, u - w)
    pos3 = o3 > bl.tol
    neg3 = o3 < -bl.tol
    tol = bl.tol
    for i in range(0, len(v), step):
        dx = (v[i:i + step, 0] - u[0])[:, None]
        dy = (v[i:i + step, 1] - u[1])[:, None]
        o1 = dx * awy - dy * awx                     # cross(d, w - u)
        o2 = dx * aby - dy * abx                     # cross(d, b - u)
        o4 = ex * dy - ey * dx + o3                  # cross(b - w, v - w)
        hit = ((o1 > tol) & (o2 < -tol)) | ((o1 < -tol) & (o2 > tol))
        hit &= (pos3 & (o4 < -tol)) | (neg3 & (o4 > tol))
        # through a corner w strictly between u and v, entering the interior
        on = np.abs(o1) <= tol
        if np.any(on):
            r, c = np.nonzero(on)
            ddx, ddy = dx[r, 0], dy[r, 0]
            dd = ddx * ddx + ddy * ddy
            t = (awx[c] * ddx + awy[c] * ddy) / dd
            ok = (t > 1e-9) & (t < 1.0 - 1e-9)
            r, c, ddx, ddy, dd = r[ok], c[ok], ddx[ok], ddy[ok], dd[ok]
            if len(r):
                n = np.sqrt(dd)
                ux, uy = ddx / n, ddy / n
                k = idx[c]
                e1, e2, cv = bl.e1[k], bl.e2[k], bl.convex[k]
                enter = _in_cone(e1, e2, cv, ux, uy) | _in_cone(e1, e2, cv, -ux, -uy)
                hit[r[enter], c[enter]] = True
        out[i:i + step] = hit.any(axis=1)
    return out


@dataclass
class VisibilityGraph:
    """A visibility graph over grown obstacles.

    Attributes:
        grown: The grown map it was built on.
        points: Node positions, shape (n, 2) [m]; corners first, then extra points.
        corner_of: Index into the blocker corners for each node, -1 for extra points.
        edges: Node index pairs (i < j), shape (m, 2).
        method: "sweep" or "naive".
        build_s: Construction time [s].
    """

    grown: GrownMap
    points: np.ndarray
    corner_of: np.ndarray
    edges: np.ndarray
    method: str
    build_s: float
    _bl: _Blockers = field(repr=False)

    def edge_set(self) -> set[tuple[int, int]]:
        """The edges as a set of (i, j) pairs with i < j."""
        return {(int(a), int(b)) for a, b in self.edges}

    def adjacency(self) -> list[list[tuple[int, float]]]:
        """Per node, its (neighbour, Euclidean length [m]) pairs."""
        adj: list[list[tuple[int, float]]] = [[] for _ in range(len(self.points))]
        if len(self.edges):
            a, b = self.edges[:, 0], self.edges[:, 1]
            ln = np.hypot(*(self.points[a] - self.points[b]).T)
            for i, j, c in zip(a.tolist(), b.tolist(), ln.tolist()):
                adj[i].append((j, c))
                adj[j].append((i, c))
        return adj

    def connect(self, extra: np.ndarray) -> "VisibilityGraph":
        """Return a new graph with the points ``extra`` (shape (k, 2) [m]) added as nodes.

        Points must lie in the free space (not checked here; see :func:`plan`).
        """
        t0 = time.perf_counter()
        extra = np.asarray(extra, dtype=float).reshape(-1, 2)
        n0 = len(self.points)
        pts = np.vstack((self.points, extra))
        corner = np.concatenate((self.corner_of, np.full(len(extra), -1)))
        new: list[np.ndarray] = [self.edges]
        for k in range(len(extra)):
            u = n0 + k
            cand = np.arange(u)
            vis = _visible(pts, corner, u, cand, self._bl, self.method)
            new.append(np.column_stack((cand[vis], np.full(int(vis.sum()), u))))
        edges = np.vstack(new).astype(int)
        return VisibilityGraph(self.grown, pts, corner, edges, self.method,
                               self.build_s + time.perf_counter() - t0, self._bl)


def _visible(pts: np.ndarray, corner: np.ndarray, u: int, cand: np.ndarray, bl: _Blockers,
             method: str) -> np.ndarray:
    """Which of the nodes ``cand`` see node ``u``; boolean array of shape (len(cand),)."""
    pu = pts[u]
    pv = pts[cand]
    d = pv - pu
    n = np.hypot(d[:, 0], d[:, 1])
    alive = n > 1e-12
    ux = np.where(alive, d[:, 0] / np.where(alive, n, 1.0), 0.0)
    uy = np.where(alive, d[:, 1] / np.where(alive, n, 1.0), 0.0)
    cu = corner[u]
    if cu >= 0:  # leave u into its own polygon's interior?
        alive &= ~_in_cone(bl.e1[cu], bl.e2[cu], bl.convex[cu], ux, uy)
    cv = corner[cand]
    has = cv >= 0
    if np.any(has):  # arrive at v from inside v's polygon?
        k = cv[has]
        alive[has] &= ~_in_cone(bl.e1[k], bl.e2[k], bl.convex[k], -ux[has], -uy[has])
    e_all = np.arange(len(bl.w))
    if method == "naive":
        idx = np.nonzero(alive)[0]
        alive[idx] &= ~_blocked_by(pu, pv[idx], bl, e_all)
        return alive
    # expanding-circle sweep: edges by distance from u, chunks of doubling size
    ax, ay = bl.w[:, 0] - pu[0], bl.w[:, 1] - pu[1]
    ex, ey = bl.b[:, 0] - bl.w[:, 0], bl.b[:, 1] - bl.w[:, 1]
    ll = np.maximum(ex * ex + ey * ey, 1e-300)
    t = np.clip(-(ax * ex + ay * ey) / ll, 0.0, 1.0)
    ed = np.hypot(ax + t * ex, ay + t * ey)
    facing = np.nonzero(ey * ax - ex * ay < -bl.tol)[0]   # u on the outer side of the edge
    facing_corner = np.zeros(len(bl.w), dtype=bool)
    facing_corner[facing] = True
    facing_corner[bl.next_of[facing]] = True              # the edge's end corner as well
    keep = np.nonzero(facing_corner)[0]
    order = keep[np.argsort(ed[keep], kind="stable")]
    ed_sorted = ed[order]
    e_all = order
    lo, size = 0, 32
    while lo < len(order):
        idx = np.nonzero(alive)[0]
        if len(idx) == 0:
            break
        if ed_sorted[lo] > n[idx].max() + 1e-9:
            break
        hi = min(len(order), lo + size)
        need = idx[n[idx] + 1e-9 >= ed_sorted[lo]]
        if len(need):
            alive[need] &= ~_blocked_by(pu, pv[need], bl, order[lo:hi])
        lo, size = hi, size * 2
    return alive


def build_visibility_graph(grown: GrownMap, extra_points: Sequence[Sequence[float]] | np.ndarray = (),
                           method: str = "sweep") -> VisibilityGraph:
    """Build the visibility graph of the grown obstacles (lecture 2.4 definition).

    Args:
        grown: Grown obstacle region (see :meth:`PolygonMap.grow`).
        extra_points: Further nodes such as A and B, shape (k, 2) [m], in free space.
        method: "sweep" (fast) or "naive" (all pairs against all edges).

    Returns:
        The graph; nodes are the free corners followed by ``extra_points``.

    Raises:
        InvalidInput: For an unknown method.
    """
    if method not in METHODS:
        raise InvalidInput(f"unknown visibility-graph method '{method}'; valid: {list(METHODS)}")
    t0 = time.perf_counter()
    bl = _blockers(grown)
    # corners that are free: inside the shrunk bounds and not inside another polygon
    free = grown.in_domain(bl.w)
    start = 0
    for poly in grown.polygons:
        k = len(poly)
        others = np.ones(len(bl.w), dtype=bool)
        others[start:start + k] = False
        lo, hi = poly.min(axis=0), poly.max(axis=0)
        cand = np.nonzero(free & others & np.all((bl.w > lo) & (bl.w < hi), axis=1))[0]
        if len(cand):
            free[cand[points_in_polygon(bl.w[cand], poly)]] = False
        start += k
    corner = np.nonzero(free)[0]
    extra = np.asarray(extra_points, dtype=float).reshape(-1, 2)
    pts = np.vstack((bl.w[corner], extra))
    corner_of = np.concatenate((corner, np.full(len(extra), -1))).astype(int)
    rows: list[np.ndarray] = []
    for u in range(len(pts) - 1):
        cand = np.arange(u + 1, len(pts))
        vis = _visible(pts, corner_of, u, cand, bl, method)
        if np.any(vis):
            rows.append(np.column_stack((np.full(int(vis.sum()), u), cand[vis])))
    edges = np.vstack(rows).astype(int) if rows else np.zeros((0, 2), dtype=int)
    return VisibilityGraph(grown, pts, corner_of, edges, method, time.perf_counter() - t0, bl)


def plan(pmap: PolygonMap, start: Sequence[float], goal: Sequence[float], robot_radius: float,
         method: str = "sweep", arc_vertices: int = 12, graph: VisibilityGraph | None = None,
         **_unused: Any) -> PlanResult:
    """Shortest path A -> B on the visibility graph (lecture 2.4), searched with A*.

    Args:
        pmap: The map.
        start: A (x, y) [m].
        goal: B (x, y) [m].
        robot_radius: r [m]; obstacles are grown by it.
        method: Graph construction, "sweep" or "naive".
        arc_vertices: Vertices per full circle of the grown arcs [1].
        graph: A prebuilt graph of the same map and radius without A and B (reused).

    Returns:
        The shortest path; stats hold the graph size and the build time [s].

    Raises:
        InvalidInput, StartBlocked, GoalBlocked: See :func:`check_query`.
        NoPathFound: If A and B lie in different components of the free space.
    """
    a, b = check_query(pmap, start, goal, robot_radius)
    t0 = time.perf_counter()
    if graph is None:
        grown = pmap.grow(float(robot_radius), arc_vertices)
        g = build_visibility_graph(grown, np.vstack((a, b)), method)
    else:
        if abs(graph.grown.radius - float(robot_radius)) > 1e-12 or graph.grown.source is not pmap:
            raise InvalidInput("the prebuilt graph belongs to another map or robot radius")
        g = graph.connect(np.vstack((a, b)))
    t1 = time.perf_counter()
    ia, ib = len(g.points) - 2, len(g.points) - 1
    pts = g.points
    try:
        nodes, cost, expanded = shortest_path(g.adjacency(), ia, ib,
                                              lambda n: float(math.hypot(*(pts[n] - pts[ib]))))
    except NoPathFound:
        raise NoPathFound(f"visibility graph ({len(pts)} nodes, {len(g.edges)} edges): goal "
                          f"({b[0]:.3f}, {b[1]:.3f}) not reachable from start ({a[0]:.3f}, {a[1]:.3f}) "
                          f"for robot radius {float(robot_radius):.3f} m") from None
    return make_result(pmap, pts[nodes], {
        "nodes": len(pts), "edges": len(g.edges), "build_s": g.build_s,
        "search_s": time.perf_counter() - t1, "expanded": expanded, "graph_cost": cost,
        "corners": g.grown.n_corners, "method": g.method, "setup_s": t1 - t0})
