"""Approximate cell decomposition: uniform grid and quadtree (lecture 2.4, 2.1).

Lecture 2.4, "Approximate-cell-decomposition-Verfahren": standardised cells,
e.g. squares, describe F only approximately. Lecture 2.1 names the quadtree as
an environment model: a square is split into four while it is mixed (partly
free, partly occupied), down to a finest resolution.

Classification of a square cell of half side s/2 with centre c, robot radius r
and the signed distance sd(c) to the obstacle boundary (negative inside H,
1-Lipschitz): it is *free* if sd(c) - s/√2 >= r (every point of the cell keeps r),
*full* if sd(c) + s/√2 <= r, and *mixed* otherwise. Mixed cells of the finest
size count as blocked, so every path through free cells is collision-free
(conservative: a passage must be about r + s/√2 wide on each side of a cell
centre line to stay open).

Search: the uniform grid is searched with A* over 8-connected free cells
(a diagonal step only if both side neighbours are free, so it stays inside the
free cells); the quadtree with A* over free leaves that share a side, moving
from a cell's centre to the midpoint of the shared side and on to the
neighbour's centre (each piece inside one convex cell). Start and goal are
joined to a free cell whose centre they see with clearance >= r.
"""
from __future__ import annotations

import heapq
import math
import time
from dataclasses import dataclass
from typing import Any, Sequence

import numpy as np

from rki_mobile.core.errors import InvalidInput, NoPathFound
from rki_mobile.core.planning.common import CLEARANCE_TOL, PlanResult, check_query, make_result, shortest_path
from rki_mobile.core.planning.polygon_map import PolygonMap

__all__ = ["Quadtree", "UniformGrid", "build_grid", "build_quadtree", "plan_grid", "plan_quadtree"]

FREE, MIXED, FULL = 0, 1, 2


def _classify(pmap: PolygonMap, centres: np.ndarray, size: float, r: float) -> np.ndarray:
    sd = pmap.signed_clearance(centres)
    hd = size / math.sqrt(2.0)
    out = np.full(len(centres), MIXED, dtype=np.int8)
    out[sd - hd >= r] = FREE
    out[sd + hd <= r] = FULL
    return out


@dataclass(frozen=True)
class UniformGrid:
    """A uniform grid of square cells anchored at the bounds' lower-left corner.

    Attributes:
        origin: Lower-left corner (x, y) [m].
        size: Cell side [m].
        state: FREE/MIXED/FULL per cell, shape (ny, nx).
    """

    origin: tuple[float, float]
    size: float
    state: np.ndarray

    @property
    def n_cells(self) -> int:
        """Number of cells [1]."""
        return int(self.state.size)

    def centre(self, iy: int, ix: int) -> np.ndarray:
        """Centre of cell (iy, ix), shape (2,) [m]."""
        return np.array([self.origin[0] + (ix + 0.5) * self.size, self.origin[1] + (iy + 0.5) * self.size])


def _check_resolution(resolution: float) -> float:
    if not (math.isfinite(resolution) and resolution > 0):
        raise InvalidInput(f"resolution must be finite and > 0 [m], got {resolution}")
    return float(resolution)


def build_grid(pmap: PolygonMap, robot_radius: float, resolution: float = 0.1) -> UniformGrid:
    """Classify a uniform grid over the map (lecture 2.4, approximate cells).

    Args:
        pmap: The map.
        robot_radius: r [m].
        resolution: Cell side [m].
    """
    s = _check_resolution(resolution)
    x0, y0, x1, y1 = pmap.bounds
    nx, ny = math.ceil((x1 - x0) / s - 1e-9), math.ceil((y1 - y0) / s - 1e-9)
    if nx * ny > 20_000_000:
        raise InvalidInput(f"resolution {s} m gives {nx * ny} cells; at most 2e7 are allowed")
    xs = x0 + (np.arange(nx) + 0.5) * s
    ys = y0 + (np.arange(ny) + 0.5) * s
    gx, gy = np.meshgrid(xs, ys)
    state = _classify(pmap, np.column_stack((gx.ravel(), gy.ravel())), s, robot_radius).reshape(ny, nx)
    state.setflags(write=False)
    return UniformGrid((x0, y0), s, state)


def _attach(pmap: PolygonMap, p: np.ndarray, centres: np.ndarray, ids: np.ndarray, r: float,
            what: str) -> tuple[int, np.ndarray]:
    """Nearest candidate cell whose centre p sees with clearance >= r: (cell id, centre)."""
    order = np.argsort(np.hypot(*(centres - p).T))
    for k in order[:64]:
        seg = np.vstack((p, centres[k]))
        if pmap.path_clearance(seg) >= r - CLEARANCE_TOL:
            return int(ids[k]), centres[k]
    raise NoPathFound(f"no free cell is reachable in a straight line from the {what} "
                      f"({p[0]:.3f}, {p[1]:.3f}); a finer resolution may help")


def plan_grid(pmap: PolygonMap, start: Sequence[float], goal: Sequence[float], robot_radius: float,
              resolution: float = 0.1, grid: UniformGrid | None = None, **_unused: Any) -> PlanResult:
    """A* over the free cells of a uniform grid (lecture 2.4, approximate cells).

    Args:
        pmap: The map.
        start: A (x, y) [m].
        goal: B (x, y) [m].
        robot_radius: r [m].
        resolution: Cell side [m] (ignored if ``grid`` is given).
        grid: A prebuilt grid for the same map and radius.

    Raises:
        InvalidInput, StartBlocked, GoalBlocked: See :func:`check_query`.
        NoPathFound: If no chain of free cells joins start and goal.
    """
    a, b = check_query(pmap, start, goal, robot_radius)
    r = float(robot_radius)
    t0 = time.perf_counter()
    g = grid or build_grid(pmap, r, resolution)
    t1 = time.perf_counter()
    ny, nx = g.state.shape
    free = g.state == FREE
    s = g.size
    ox, oy = g.origin

    def near_ids(p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        ix, iy = int((p[0] - ox) // s), int((p[1] - oy) // s)
        k = 3
        jy, jx = np.mgrid[max(0, iy - k):min(ny, iy + k + 1), max(0, ix - k):min(nx, ix + k + 1)]
        jy, jx = jy.ravel(), jx.ravel()
        ok = free[jy, jx]
        jy, jx = jy[ok], jx[ok]
        c = np.column_stack((ox + (jx + 0.5) * s, oy + (jy + 0.5) * s))
        return c, jy * nx + jx

    ca, ia = near_ids(a)
    cb, ib = near_ids(b)
    if len(ia) == 0:
        raise NoPathFound(f"no free grid cell near the start ({a[0]:.3f}, {a[1]:.3f}) at resolution {s} m")
    if len(ib) == 0:
        raise NoPathFound(f"no free grid cell near the goal ({b[0]:.3f}, {b[1]:.3f}) at resolution {s} m")
    sa, pa = _attach(pmap, a, ca, ia, r, "start")
    sb, pb = _attach(pmap, b, cb, ib, r, "goal")
    # A* over the flattened grid
    fl = free.ravel()
    gx_b, gy_b = sb % nx, sb // nx
    moves = [(1, 0, 1.0), (-1, 0, 1.0), (0, 1, 1.0), (0, -1, 1.0),
             (1, 1, math.sqrt(2)), (1, -1, math.sqrt(2)), (-1, 1, math.sqrt(2)), (-1, -1, math.sqrt(2))]
    dist = {sa: 0.0}
    prev: dict[int, int] = {}
    heap = [(0.0, 0.0, sa)]
    done = set()
    found = False
    while heap:
        _, gc, u = heapq.heappop(heap)
        if u in done:
            continue
        done.add(u)
        if u == sb:
            found = True
            break
        ux, uy = u % nx, u // nx
        for dx, dy, c in moves:
            vx, vy = ux + dx, uy + dy
            if not (0 <= vx < nx and 0 <= vy < ny):
                continue
            v = vy * nx + vx
            if not fl[v]:
                continue
            if dx and dy and not (fl[uy * nx + vx] and fl[vy * nx + ux]):
                continue
            ng = gc + c
            if ng < dist.get(v, math.inf):
                dist[v] = ng
                prev[v] = u
                hh = math.hypot(vx - gx_b, vy - gy_b)
                heapq.heappush(heap, (ng + hh, ng, v))
    if not found:
        raise NoPathFound(f"uniform grid ({nx}x{ny} cells of {s} m, {int(fl.sum())} free): no chain of "
                          f"free cells joins start ({a[0]:.3f}, {a[1]:.3f}) and goal ({b[0]:.3f}, {b[1]:.3f})")
    cells = [sb]
    while cells[-1] != sa:
        cells.append(prev[cells[-1]])
    cells.reverse()
    cl = np.array(cells)
    centres = np.column_stack((ox + (cl % nx + 0.5) * s, oy + (cl // nx + 0.5) * s))
    path = _drop_collinear(np.vstack((a, centres, b)))
    return make_result(pmap, path, {"cells": g.n_cells, "free_cells": int(fl.sum()), "expanded": len(done),
                                    "build_s": t1 - t0, "search_s": time.perf_counter() - t1})


def _drop_collinear(p: np.ndarray) -> np.ndarray:
    if len(p) < 3:
        return p
    d1 = p[1:-1] - p[:-2]
    d2 = p[2:] - p[1:-1]
    cr = d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0]
    dot = np.sum(d1 * d2, axis=1)
    keep = np.ones(len(p), dtype=bool)
    keep[1:-1] = (np.abs(cr) > 1e-12) | (dot <= 0)
    return p[keep]


@dataclass(frozen=True)
class Quadtree:
    """Leaves of a quadtree over the map (lecture 2.1 environment model, 2.4 cells).

    Attributes:
        origin: Lower-left corner of the root square (x, y) [m].
        finest: Side of the smallest cells [m].
        depth: Root side = finest * 2**depth.
        x: Leaf lower-left x [m], shape (L,).
        y: Leaf lower-left y [m], shape (L,).
        size: Leaf side [m], shape (L,).
        state: FREE/MIXED/FULL per leaf, shape (L,).
        leaf_at: Leaf index of every finest cell, shape (2**depth, 2**depth) (row = y).
    """

    origin: tuple[float, float]
    finest: float
    depth: int
    x: np.ndarray
    y: np.ndarray
    size: np.ndarray
    state: np.ndarray
    leaf_at: np.ndarray

    @property
    def n_leaves(self) -> int:
        """Number of leaves [1]."""
        return int(len(self.size))

    def centres(self) -> np.ndarray:
        """Leaf centres, shape (L, 2) [m]."""
        return np.column_stack((self.x + self.size / 2, self.y + self.size / 2))


def build_quadtree(pmap: PolygonMap, robot_radius: float, finest: float = 0.1) -> Quadtree:
    """Split mixed squares into four down to ``finest`` (lecture 2.1 quadtree, 2.4).

    The root is the smallest square of side finest * 2**k that covers the bounds,
    anchored at their lower-left corner, so that the finest cells coincide with
    the cells of :func:`build_grid` at the same resolution.

    Args:
        pmap: The map.
        robot_radius: r [m].
        finest: Side of the smallest cells [m].
    """
    s = _check_resolution(finest)
    x0, y0, x1, y1 = pmap.bounds
    depth = max(0, math.ceil(math.log2(max(x1 - x0, y1 - y0) / s) - 1e-9))
    if depth > 14:
        raise InvalidInput(f"finest {s} m needs a quadtree of depth {depth}; at most 14 is allowed")
    n = 2 ** depth
    leaf_at = np.full((n, n), -1, dtype=np.int64)
    lx: list[np.ndarray] = []
    ly: list[np.ndarray] = []
    ls: list[np.ndarray] = []
    lst: list[np.ndarray] = []
    ix = np.array([0])
    iy = np.array([0])
    level = depth
    count = 0
    while len(ix):
        cells = 2 ** level                        # side in finest cells
        size = cells * s
        cx = x0 + (ix + 0.5 * cells) * s
        cy = y0 + (iy + 0.5 * cells) * s
        st = _classify(pmap, np.column_stack((cx, cy)), size, robot_radius)
        outside = (x0 + ix * s >= x1) | (y0 + iy * s >= y1)
        st[outside] = FULL
        split = (st == MIXED) & (level > 0)
        leaf = ~split
        li = np.nonzero(leaf)[0]
        for k, j in enumerate(li):
            leaf_at[iy[j]:iy[j] + cells, ix[j]:ix[j] + cells] = count + k
        count += len(li)
        lx.append(x0 + ix[li] * s)
        ly.append(y0 + iy[li] * s)
        ls.append(np.full(len(li), size))
        lst.append(st[li])
        sp = np.nonzero(split)[0]
        h = cells // 2
        ix = np.concatenate([ix[sp], ix[sp] + h, ix[sp], ix[sp] + h])
        iy = np.concatenate([iy[sp], iy[sp], iy[sp] + h, iy[sp] + h])
        level -= 1
    return Quadtree((x0, y0), s, depth, np.concatenate(lx), np.concatenate(ly), np.concatenate(ls),
                    np.concatenate(lst), leaf_at)


def _quadtree_graph(q: Quadtree) -> list[list[tuple[int, float, np.ndarray]]]:
    """Side adjacency of free leaves: (neighbour, cost [m], shared-side midpoint [m])."""
    la = q.leaf_at
    n = la.shape[0]
    s = q.finest
    free = q.state == FREE
    adj: list[list[tuple[int, float, np.ndarray]]] = [[] for _ in range(q.n_leaves)]
    cen = q.centres()
    # horizontal neighbours: finest cells (row, col) and (row, col+1) in different leaves
    for axis in (1, 0):
        a = la[:, :-1] if axis == 1 else la[:-1, :]
        b = la[:, 1:] if axis == 1 else la[1:, :]
        diff = (a != b) & free[a] & free[b]
        rows, cols = np.nonzero(diff)
        if len(rows) == 0:
            continue
        pa, pb = a[rows, cols], b[rows, cols]
        # group the finest-cell contacts per leaf pair; the shared side is their union
        key = pa * q.n_leaves + pb
        order = np.argsort(key, kind="stable")
        key, rows, cols, pa, pb = key[order], rows[order], cols[order], pa[order], pb[order]
        starts = np.r_[0, np.nonzero(np.diff(key))[0] + 1]
        ends = np.r_[starts[1:], len(key)]
        for i0, i1 in zip(starts.tolist(), ends.tolist()):
            u, v = int(pa[i0]), int(pb[i0])
            if axis == 1:   # shared vertical side at x = origin + (col+1) s
                xm = q.origin[0] + (cols[i0] + 1) * s
                ym = q.origin[1] + (rows[i0:i1].min() + rows[i0:i1].max() + 1) * s / 2
            else:
                ym = q.origin[1] + (rows[i0] + 1) * s
                xm = q.origin[0] + (cols[i0:i1].min() + cols[i0:i1].max() + 1) * s / 2
            m = np.array([xm, ym])
            c = float(np.hypot(*(cen[u] - m)) + np.hypot(*(cen[v] - m)))
            adj[u].append((v, c, m))
            adj[v].append((u, c, m))
    return adj


def plan_quadtree(pmap: PolygonMap, start: Sequence[float], goal: Sequence[float], robot_radius: float,
                  finest: float = 0.1, tree: Quadtree | None = None, **_unused: Any) -> PlanResult:
    """A* over the free leaves of a quadtree via shared-side midpoints (lecture 2.4).

    Args:
        pmap: The map.
        start: A (x, y) [m].
        goal: B (x, y) [m].
        robot_radius: r [m].
        finest: Smallest cell side [m] (ignored if ``tree`` is given).
        tree: A prebuilt quadtree for the same map and radius.

    Raises:
        InvalidInput, StartBlocked, GoalBlocked: See :func:`check_query`.
        NoPathFound: If no chain of free leaves joins start and goal.
    """
    a, b = check_query(pmap, start, goal, robot_radius)
    r = float(robot_radius)
    t0 = time.perf_counter()
    q = tree or build_quadtree(pmap, r, finest)
    adj3 = _quadtree_graph(q)
    t1 = time.perf_counter()
    cen = q.centres()
    n = q.leaf_at.shape[0]

    def near(p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        ix = min(n - 1, int((p[0] - q.origin[0]) // q.finest))
        iy = min(n - 1, int((p[1] - q.origin[1]) // q.finest))
        blk = q.leaf_at[max(0, iy - 3):iy + 4, max(0, ix - 3):ix + 4]
        ids = np.unique(blk)
        ids = ids[q.state[ids] == FREE]
        return cen[ids], ids

    ca, ia = near(a)
    cb, ib = near(b)
    if len(ia) == 0 or len(ib) == 0:
        what = "start" if len(ia) == 0 else "goal"
        raise NoPathFound(f"no free quadtree leaf near the {what} at finest resolution {q.finest} m")
    sa, _ = _attach(pmap, a, ca, ia, r, "start")
    sb, _ = _attach(pmap, b, cb, ib, r, "goal")
    adj = [[(v, c) for v, c, _ in row] for row in adj3]
    try:
        nodes, _, expanded = shortest_path(adj, sa, sb, lambda k: float(np.hypot(*(cen[k] - cen[sb]))))
    except NoPathFound:
        raise NoPathFound(f"quadtree ({q.n_leaves} leaves, {int((q.state == FREE).sum())} free): no chain "
                          f"of free leaves joins start ({a[0]:.3f}, {a[1]:.3f}) and goal "
                          f"({b[0]:.3f}, {b[1]:.3f})") from None
    pts = [a, cen[nodes[0]]]
    for u, v in zip(nodes[:-1], nodes[1:]):
        m = next(mm for w, _, mm in adj3[u] if w == v)
        pts += [m, cen[v]]
    pts.append(b)
    path = _drop_collinear(np.vstack(pts))
    return make_result(pmap, path, {"leaves": q.n_leaves, "free_leaves": int((q.state == FREE).sum()),
                                    "expanded": expanded, "build_s": t1 - t0,
                                    "search_s": time.perf_counter() - t1})
