"""Exact cell decomposition: vertical (trapezoidal) decomposition (lecture 2.4).

Lecture 2.4, "Exact-cell-decomposition-Verfahren": the free space F is divided
into convex polygons (cells) that do not overlap and fill F completely; start A
and goal B are joined through the midpoints of the cell edges.

Construction: vertical lines through every corner of the grown obstacles (and
through every crossing of two overlapping grown polygons, and of a polygon edge
with the shrunk bounds) cut the domain into slabs. Inside a slab no corner and
no crossing lies, so the free part of the slab at its middle line is a list of
y-intervals, each bounded below and above by one obstacle edge (or the bounds):
a trapezoid. Trapezoids of neighbouring slabs with the same lower and upper
edge are merged: the cells are the trapezoids of the vertical decomposition,
convex by construction. Two cells are adjacent where their vertical sides
overlap; the midpoint of that shared piece is a node of the road graph, joined
to every other node on the boundary of the same cell (a straight line inside a
convex cell). A and B join the nodes of their own cells. The shortest path on
this graph is found with Dijkstra's algorithm.
"""
from __future__ import annotations

import bisect
import math
import time
from dataclasses import dataclass
from typing import Any, Sequence

import numpy as np

from rki_mobile.core.errors import NoPathFound
from rki_mobile.core.planning.common import PlanResult, check_query, make_result, shortest_path
from rki_mobile.core.planning.polygon_map import GrownMap, PolygonMap

__all__ = ["VerticalDecomposition", "decompose", "plan"]

_BOTTOM, _TOP = -1, -2
_EPS = 1e-9


@dataclass
class VerticalDecomposition:
    """The trapezoidal cells of the free space.

    Attributes:
        grown: The grown map.
        xs: Slab boundaries [m], shape (S+1,).
        slabs: Per slab, its free intervals as (bottom edge, top edge, cell id).
        cells: Per cell (x_start, x_end, bottom edge, top edge) [m, m, id, id];
            edge ids index ``edges``; -1/-2 are the bottom/top of the bounds.
        edges: Grown-polygon edges (x0, y0, x1, y1), shape (E, 4) [m].
        portals: Midpoints of shared cell sides, shape (P, 2) [m].
        portal_cells: The two cells of each portal, shape (P, 2).
    """

    grown: GrownMap
    xs: np.ndarray
    slabs: list[list[tuple[int, int, int]]]
    cells: list[tuple[float, float, int, int]]
    edges: np.ndarray
    portals: np.ndarray
    portal_cells: np.ndarray

    def y_of(self, edge: int, x: float) -> float:
        """y of an edge (or of the bounds' bottom/top) at x [m]."""
        if edge == _BOTTOM:
            return self.grown.domain[1]
        if edge == _TOP:
            return self.grown.domain[3]
        x0, y0, x1, y1 = self.edges[edge]
        return float(y0 + (x - x0) * (y1 - y0) / (x1 - x0))

    def cell_polygon(self, c: int) -> np.ndarray:
        """The trapezoid of cell c, CCW vertices of shape (4, 2) [m]."""
        xa, xb, lo, hi = self.cells[c]
        return np.array([[xa, self.y_of(lo, xa)], [xb, self.y_of(lo, xb)],
                         [xb, self.y_of(hi, xb)], [xa, self.y_of(hi, xa)]])

    def locate(self, p: np.ndarray) -> int:
        """Cell containing point p (shape (2,) [m]), or -1 if p is not in a free cell."""
        x, y = float(p[0]), float(p[1])
        if x < self.xs[0] - _EPS or x > self.xs[-1] + _EPS or len(self.slabs) == 0:
            return -1
        i = min(max(bisect.bisect_right(self.xs.tolist(), x) - 1, 0), len(self.slabs) - 1)
        for j in (i, i - 1, i + 1):
            if 0 <= j < len(self.slabs):
                for lo, hi, c in self.slabs[j]:
                    if self.y_of(lo, x) - 1e-7 <= y <= self.y_of(hi, x) + 1e-7 and \
                            self.xs[j] - 1e-7 <= x <= self.xs[j + 1] + 1e-7:
                        return c
        return -1


def _crossing_xs(e: np.ndarray, pid: np.ndarray) -> np.ndarray:
    """x of proper crossings between edges of different polygons."""
    out: list[np.ndarray] = []
    n = len(e)
    step = max(1, 2_000_000 // max(1, n))
    bx0, by0, bx1, by1 = e[:, 0], e[:, 1], e[:, 2], e[:, 3]
    bxl, bxh = np.minimum(bx0, bx1), np.maximum(bx0, bx1)
    byl, byh = np.minimum(by0, by1), np.maximum(by0, by1)
    for i in range(0, n, step):
        a = e[i:i + step]
        ax0, ay0, ax1, ay1 = (a[:, k:k + 1] for k in range(4))
        box = (np.minimum(ax0, ax1) <= bxh) & (np.maximum(ax0, ax1) >= bxl) & \
              (np.minimum(ay0, ay1) <= byh) & (np.maximum(ay0, ay1) >= byl) & \
              (pid[i:i + step, None] < pid[None, :])
        r, c = np.nonzero(box)
        if len(r) == 0:
            continue
        p, q = e[i + r], e[c]
        d1x, d1y = p[:, 2] - p[:, 0], p[:, 3] - p[:, 1]
        d2x, d2y = q[:, 2] - q[:, 0], q[:, 3] - q[:, 1]
        den = d1x * d2y - d1y * d2x
        ok = np.abs(den) > 1e-15
        wx, wy = q[:, 0] - p[:, 0], q[:, 1] - p[:, 1]
        t = np.where(ok, (wx * d2y - wy * d2x) / np.where(ok, den, 1), -1)
        u = np.where(ok, (wx * d1y - wy * d1x) / np.where(ok, den, 1), -1)
        hit = ok & (t > 0) & (t < 1) & (u > 0) & (u < 1)
        out.append(p[hit, 0] + t[hit] * d1x[hit])
    return np.concatenate(out) if out else np.zeros(0)


def decompose(grown: GrownMap) -> VerticalDecomposition:
    """Vertical decomposition of the grown map's free space into trapezoids (lecture 2.4).

    Args:
        grown: Grown obstacles (see :meth:`PolygonMap.grow`).
    """
    X0, Y0, X1, Y1 = grown.domain
    rows, pids = [], []
    for k, poly in enumerate(grown.polygons):
        rows.append(np.hstack((poly, np.roll(poly, -1, axis=0))))
        pids.append(np.full(len(poly), k))
    e = np.vstack(rows) if rows else np.zeros((0, 4))
    pid = np.concatenate(pids) if pids else np.zeros(0, dtype=int)
    ev = [e[:, 0], np.array([X0, X1]), _crossing_xs(e, pid)]
    for yb in (Y0, Y1):   # edges crossing the bounds' bottom/top
        dy = e[:, 3] - e[:, 1]
        with np.errstate(divide="ignore", invalid="ignore"):
            t = (yb - e[:, 1]) / dy
        ok = (np.abs(dy) > 0) & (t > 0) & (t < 1)
        ev.append(e[ok, 0] + t[ok] * (e[ok, 2] - e[ok, 0]))
    xs = np.unique(np.concatenate(ev))
    xs = xs[(xs >= X0) & (xs <= X1)]
    keep = np.r_[True, np.diff(xs) > _EPS]
    xs = xs[keep]
    xlo, xhi = np.minimum(e[:, 0], e[:, 2]), np.maximum(e[:, 0], e[:, 2])
    slabs: list[list[tuple[int, int, int]]] = []
    cells: list[list[Any]] = []
    open_cells: dict[tuple[int, int], int] = {}
    portals: list[tuple[float, float]] = []
    pcells: list[tuple[int, int]] = []
    for i in range(len(xs) - 1):
        xa, xb = float(xs[i]), float(xs[i + 1])
        xm = 0.5 * (xa + xb)
        cr = np.nonzero((xlo < xm) & (xhi > xm))[0]
        ys = e[cr, 1] + (xm - e[cr, 0]) * (e[cr, 3] - e[cr, 1]) / (e[cr, 2] - e[cr, 0])
        # inside intervals of each polygon, then their union
        order = np.lexsort((ys, pid[cr]))
        cr, ys, pp = cr[order], ys[order], pid[cr][order]
        ivs: list[tuple[float, float, int, int]] = []
        j = 0
        while j < len(cr):
            k = j
            while k < len(cr) and pp[k] == pp[j]:
                k += 1
            for m in range(j, k - 1, 2):
                ivs.append((float(ys[m]), float(ys[m + 1]), int(cr[m]), int(cr[m + 1])))
            j = k
        ivs.sort()
        free: list[tuple[int, int]] = []
        cur_y, cur_e = Y0, _BOTTOM
        for ylo, yhi, elo, ehi in ivs:
            if yhi <= cur_y:
                continue
            if ylo > cur_y and ylo > Y0:
                lo_y = max(cur_y, Y0)
                if min(ylo, Y1) > lo_y + _EPS:
                    free.append((cur_e, elo if ylo < Y1 else _TOP))
            if yhi > cur_y:
                cur_y, cur_e = yhi, ehi
            if cur_y >= Y1:
                break
        if cur_y < Y1 - _EPS:
            free.append((cur_e if cur_y > Y0 else _BOTTOM, _TOP))
        slab: list[tuple[int, int, int]] = []
        new_open: dict[tuple[int, int], int] = {}
        for key in free:
            c = open_cells.get(key)
            if c is None:
                c = len(cells)
                cells.append([xa, xb, key[0], key[1]])
            else:
                cells[c][1] = xb
            new_open[key] = c
            slab.append((key[0], key[1], c))
        # portals on the line x = xa between the previous slab and this one
        if slabs:
            dec_prev = slabs[-1]
            for lo1, hi1, c1 in dec_prev:
                for lo2, hi2, c2 in slab:
                    if c1 == c2:
                        continue
                    ya = max(_y(e, lo1, xa, Y0, Y1), _y(e, lo2, xa, Y0, Y1))
                    yb = min(_y(e, hi1, xa, Y0, Y1), _y(e, hi2, xa, Y0, Y1))
                    if yb - ya > 1e-7:
                        portals.append((xa, 0.5 * (ya + yb)))
                        pcells.append((c1, c2))
        open_cells = new_open
        slabs.append(slab)
    return VerticalDecomposition(grown, xs, slabs, [tuple(c) for c in cells], e,
                                 np.array(portals).reshape(-1, 2), np.array(pcells, dtype=int).reshape(-1, 2))


def _y(e: np.ndarray, edge: int, x: float, y0: float, y1: float) -> float:
    if edge == _BOTTOM:
        return y0
    if edge == _TOP:
        return y1
    ex0, ey0, ex1, ey1 = e[edge]
    return float(ey0 + (x - ex0) * (ey1 - ey0) / (ex1 - ex0))


def plan(pmap: PolygonMap, start: Sequence[float], goal: Sequence[float], robot_radius: float,
         arc_vertices: int = 12, decomposition: VerticalDecomposition | None = None,
         **_unused: Any) -> PlanResult:
    """Path through the midpoints of shared cell sides of the vertical decomposition.

    Args:
        pmap: The map.
        start: A (x, y) [m].
        goal: B (x, y) [m].
        robot_radius: r [m].
        arc_vertices: Vertices per full circle of the grown arcs [1].
        decomposition: A prebuilt decomposition for the same map and radius.

    Raises:
        InvalidInput, StartBlocked, GoalBlocked: See :func:`check_query`.
        NoPathFound: If the cells of A and B are not connected.
    """
    a, b = check_query(pmap, start, goal, robot_radius)
    t0 = time.perf_counter()
    dec = decomposition or decompose(pmap.grow(float(robot_radius), arc_vertices))
    t1 = time.perf_counter()
    ca, cb = dec.locate(a), dec.locate(b)
    for c, p, what in ((ca, a, "start"), (cb, b, "goal")):
        if c < 0:
            raise NoPathFound(f"the {what} ({p[0]:.3f}, {p[1]:.3f}) lies in no free cell of the grown map "
                              f"(on a grown obstacle's boundary arc)")
    stats = {"cells": len(dec.cells), "portals": len(dec.portals), "build_s": t1 - t0}
    if ca == cb:
        return make_result(pmap, np.vstack((a, b)), {**stats, "search_s": time.perf_counter() - t1})
    npt = len(dec.portals)
    pts = np.vstack((dec.portals, a, b))
    ia, ib = npt, npt + 1
    of_cell: dict[int, list[int]] = {}
    for k, (c1, c2) in enumerate(dec.portal_cells.tolist()):
        of_cell.setdefault(c1, []).append(k)
        of_cell.setdefault(c2, []).append(k)
    of_cell.setdefault(ca, []).append(ia)
    of_cell.setdefault(cb, []).append(ib)
    adj: list[list[tuple[int, float]]] = [[] for _ in range(len(pts))]
    for members in of_cell.values():
        m = np.array(members)
        d = np.hypot(pts[m, 0][:, None] - pts[m, 0][None, :], pts[m, 1][:, None] - pts[m, 1][None, :])
        for x, u in enumerate(members):
            adj[u].extend((v, float(d[x, y])) for y, v in enumerate(members) if v != u)
    try:
        nodes, _, expanded = shortest_path(adj, ia, ib, lambda n: float(np.hypot(*(pts[n] - pts[ib]))))
    except NoPathFound:
        raise NoPathFound(f"vertical decomposition ({len(dec.cells)} cells): the cell of the start "
                          f"({a[0]:.3f}, {a[1]:.3f}) is not connected to that of the goal "
                          f"({b[0]:.3f}, {b[1]:.3f})") from None
    return make_result(pmap, pts[nodes], {**stats, "expanded": expanded,
                                          "search_s": time.perf_counter() - t1})
