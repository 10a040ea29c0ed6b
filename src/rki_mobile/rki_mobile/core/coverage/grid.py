"""The footprint grid of area-covering path planning (lecture 2.4, Henrich & Graf).

Lecture 2.4, "Flächenabdeckung": the environment is polygonal and covered by a
rectangular grid "dessen Elemente die Grundfläche des Roboters besitzen"; from
its cell the robot reaches eight neighbour cells. This module builds that grid
over a polygonal region (a room) of a :class:`PolygonMap`:

* a cell is OUTSIDE if its centre lies outside the region polygon or the
  region's boundary crosses the open cell square;
* a cell is BLOCKED ("nicht befahrbar") if an obstacle, wall or the map bounds
  cross its open square, its centre lies inside an obstacle, or the robot disc
  of radius r at its centre would collide (clearance < r; only possible for
  cells larger than 2 r);
* otherwise it is FREE: the robot standing at the centre is collision-free and,
  because its disc (r = s / 2 for footprint-sized cells) fits into the
  obstacle-free square, a straight move between two 4-adjacent FREE cells stays
  inside their two squares. A diagonal move is allowed only when both side
  cells are FREE too; the move then stays inside the obstacle-free 2 x 2 block
  (the convex hull of the two discs lies in that block). Touching an obstacle
  face or the map bounds along a cell side counts as free; a zero-thickness wall
  along a cell side blocks the cells on both sides (otherwise a move between
  them would cross it), which is conservative.

Cells are indexed (iy, ix) with iy the row (y) and ix the column (x); the eight
directions d = 0..7 point at d * 45 deg counter-clockwise from +x (0 = east,
2 = north, 4 = west, 6 = south).
"""
from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass
from typing import Iterable, Sequence

import numpy as np

from rki_mobile.core.errors import InvalidInput, StartBlocked
from rki_mobile.core.planning.polygon_map import PolygonMap, points_in_polygon

__all__ = ["FREE", "BLOCKED", "OUTSIDE", "DIRS", "Cell", "CoverageGrid", "EmptyRegion",
           "RegionTooSmall", "StartCellBlocked", "build_grid", "move_allowed", "reachable",
           "bfs_distances", "bfs_path", "squares_hit_by_segments"]

FREE, BLOCKED, OUTSIDE = 0, 1, 2
"""Cell states of :attr:`CoverageGrid.state`."""

DIRS: tuple[tuple[int, int], ...] = ((0, 1), (1, 1), (1, 0), (1, -1), (0, -1), (-1, -1), (-1, 0), (-1, 1))
"""(diy, dix) of direction d = 0..7 (d * 45 deg counter-clockwise from +x)."""

Cell = tuple[int, int]
"""A cell index (iy, ix)."""

_TOUCH = 1e-9  # [m] a segment along a cell side does not cross the open square


class EmptyRegion(InvalidInput):
    """The region has no area, or none of its cells is drivable."""


class RegionTooSmall(InvalidInput):
    """The region is narrower or lower than one cell, so not a single cell fits.

    Attributes:
        size: Width and height of the region's bounding box [m].
        cell_size: The cell side that was asked for [m].
    """

    def __init__(self, message: str, size: tuple[float, float], cell_size: float) -> None:
        super().__init__(message)
        self.size = size
        self.cell_size = cell_size


class StartCellBlocked(StartBlocked):
    """The start lies in a BLOCKED or OUTSIDE cell; ``cell`` is its index (or None off the grid)."""

    def __init__(self, message: str, point: tuple[float, float], cell: Cell | None) -> None:
        super().__init__(message, point=point)
        self.cell = cell


@dataclass(frozen=True)
class CoverageGrid:
    """A footprint grid over a region (lecture 2.4, Henrich & Graf).

    Attributes:
        origin: Lower-left corner of cell (0, 0) (x, y) [m].
        cell_size: Cell side s [m].
        robot_radius: Robot radius r [m], 2 r <= s.
        state: FREE / BLOCKED / OUTSIDE per cell, shape (ny, nx), read-only.
        region: Region polygon, shape (K, 2) [m].
        margin: Safety margin the FREE cells were classified with [m] (see :func:`build_grid`).
    """

    origin: tuple[float, float]
    cell_size: float
    robot_radius: float
    state: np.ndarray
    region: np.ndarray
    margin: float = 0.0

    @property
    def shape(self) -> tuple[int, int]:
        """(ny, nx) [1]."""
        return (int(self.state.shape[0]), int(self.state.shape[1]))

    @property
    def free(self) -> np.ndarray:
        """True where the cell is FREE, shape (ny, nx)."""
        return self.state == FREE

    @property
    def n_free(self) -> int:
        """Number of FREE cells [1]."""
        return int(np.count_nonzero(self.state == FREE))

    def inside(self, cell: Cell) -> bool:
        """True if the index lies on the grid."""
        return 0 <= cell[0] < self.state.shape[0] and 0 <= cell[1] < self.state.shape[1]

    def centre(self, cell: Cell) -> np.ndarray:
        """Centre of a cell, shape (2,) [m]."""
        return np.array([self.origin[0] + (cell[1] + 0.5) * self.cell_size,
                         self.origin[1] + (cell[0] + 0.5) * self.cell_size])

    def centres(self, cells: np.ndarray | None = None) -> np.ndarray:
        """Centres of cells (N, 2) int (iy, ix), or of all cells as (ny, nx, 2) if None [m]."""
        s = self.cell_size
        if cells is None:
            ny, nx = self.shape
            gx, gy = np.meshgrid(self.origin[0] + (np.arange(nx) + 0.5) * s,
                                 self.origin[1] + (np.arange(ny) + 0.5) * s)
            return np.stack((gx, gy), axis=-1)
        c = np.asarray(cells, dtype=float).reshape(-1, 2)
        return np.column_stack((self.origin[0] + (c[:, 1] + 0.5) * s, self.origin[1] + (c[:, 0] + 0.5) * s))

    def cell_of(self, point: Sequence[float]) -> Cell | None:
        """Index of the cell containing a point (x, y) [m], or None off the grid."""
        ix = math.floor((float(point[0]) - self.origin[0]) / self.cell_size)
        iy = math.floor((float(point[1]) - self.origin[1]) / self.cell_size)
        return (iy, ix) if self.inside((iy, ix)) else None

    def start_cell(self, point: Sequence[float]) -> Cell:
        """The FREE cell containing a start point (x, y) [m].

        Raises:
            InvalidInput: If the point is not finite.
            StartCellBlocked: If it lies off the grid, outside the region or in a BLOCKED cell.
        """
        p = (float(point[0]), float(point[1]))
        if not all(math.isfinite(v) for v in p):
            raise InvalidInput(f"start must be finite (x, y) [m], got {point}")
        cell = self.cell_of(p)
        if cell is None:
            x1 = self.origin[0] + self.shape[1] * self.cell_size
            y1 = self.origin[1] + self.shape[0] * self.cell_size
            raise StartCellBlocked(f"start ({p[0]:.3f}, {p[1]:.3f}) lies off the grid "
                                   f"[{self.origin[0]:.3f}, {x1:.3f}] x [{self.origin[1]:.3f}, {y1:.3f}] m",
                                   p, None)
        st = int(self.state[cell])
        if st != FREE:
            what = "an obstacle (BLOCKED cell)" if st == BLOCKED else "outside the region"
            raise StartCellBlocked(f"start ({p[0]:.3f}, {p[1]:.3f}) lies in cell {cell} which is {what}; "
                                   f"the start needs a FREE cell ({self.n_free} exist)", p, cell)
        return cell


def squares_hit_by_segments(lo: np.ndarray, hi: np.ndarray, segs: np.ndarray, tol: float = _TOUCH) -> np.ndarray:
    """True for each axis-aligned square whose open interior a segment crosses (Liang-Barsky).

    Args:
        lo: Lower-left corners, shape (C, 2) [m].
        hi: Upper-right corners, shape (C, 2) [m].
        segs: Segments (x0, y0, x1, y1), shape (S, 4) [m].
        tol: The squares are shrunk by this [m] so that touching a side is no hit.

    Returns:
        Boolean array, shape (C,).
    """
    lo = np.asarray(lo, dtype=float).reshape(-1, 2) + tol
    hi = np.asarray(hi, dtype=float).reshape(-1, 2) - tol
    s = np.asarray(segs, dtype=float).reshape(-1, 4)
    hit = np.zeros(len(lo), dtype=bool)
    if len(s) == 0 or len(lo) == 0:
        return hit
    x0, y0 = s[None, :, 0], s[None, :, 1]
    dx, dy = s[None, :, 2] - x0, s[None, :, 3] - y0
    t0 = np.zeros((len(lo), len(s)))
    t1 = np.ones((len(lo), len(s)))
    ok = np.ones((len(lo), len(s)), dtype=bool)
    for p, q in ((-dx, x0 - lo[:, 0:1]), (dx, hi[:, 0:1] - x0), (-dy, y0 - lo[:, 1:2]), (dy, hi[:, 1:2] - y0)):
        p = np.broadcast_to(p, t0.shape)
        q = np.broadcast_to(q, t0.shape)
        par = np.abs(p) < 1e-15
        ok &= ~(par & (q < 0))
        with np.errstate(divide="ignore", invalid="ignore"):
            r = np.where(par, 0.0, q / np.where(par, 1.0, p))
        t0 = np.where(~par & (p < 0), np.maximum(t0, r), t0)
        t1 = np.where(~par & (p > 0), np.minimum(t1, r), t1)
    hit = np.any(ok & (t0 <= t1), axis=1)
    return hit


def build_grid(pmap: PolygonMap, region: Sequence[Sequence[float]], cell_size: float, robot_radius: float,
               origin: Sequence[float] | None = None, margin: float = 0.0) -> CoverageGrid:
    """Lay the footprint grid over a region and classify every cell (lecture 2.4).

    Args:
        pmap: The map with obstacles and walls (its bounds act as walls).
        region: The polygon to cover, shape (K, 2) [m], K >= 3 (e.g. a room).
        cell_size: Cell side s [m], the robot's footprint (e.g. 0.5 m for r = 0.25 m).
        robot_radius: r [m], 0 <= 2 r <= s.
        origin: Lower-left corner of cell (0, 0) [m]; default: the region's bounding-box corner.
        margin: Safety margin m [m], 0 <= m < s / 4: a FREE cell must also hold the robot with
            clearance r + m at its centre shifted by at most m in x and y (one of the nine
            points c + m (i, j), i, j in {-1, 0, 1}). A cell along one wall or in a corner
            stays FREE; a passage narrower than about 2 (r + m) is BLOCKED, so a real
            robot that needs slack can drive every FREE cell.

    Returns:
        The grid; cells that only partly fit into the region at its upper/right
        edge are left out (``floor(width / s)`` columns).

    Raises:
        InvalidInput: Non-finite or non-positive sizes, 2 r > s.
        EmptyRegion: The region polygon has no area, or no cell is FREE.
        RegionTooSmall: The region is narrower or lower than one cell.
    """
    s, r = float(cell_size), float(robot_radius)
    if not (math.isfinite(s) and s > 0):
        raise InvalidInput(f"cell_size must be finite and > 0 [m], got {cell_size}")
    if not (math.isfinite(r) and r >= 0):
        raise InvalidInput(f"robot_radius must be finite and >= 0 [m], got {robot_radius}")
    if 2 * r > s * (1 + 1e-9):
        raise InvalidInput(f"the robot disc (2 r = {2 * r} m) must fit into a cell of {s} m: a move between "
                           f"free cells is only collision-free then; use cell_size >= {2 * r} m")
    m = float(margin)
    if not (math.isfinite(m) and 0 <= m < s / 4):
        raise InvalidInput(f"margin must be finite with 0 <= margin < cell_size / 4 = {s / 4} [m], got {margin}")
    poly = np.asarray(region, dtype=float)
    if poly.ndim != 2 or poly.shape[1] != 2 or len(poly) < 3 or not np.all(np.isfinite(poly)):
        raise EmptyRegion(f"region must be a finite polygon of shape (K, 2), K >= 3, got shape {poly.shape}")
    nxt = np.roll(poly, -1, axis=0)
    area = 0.5 * abs(float(np.sum(poly[:, 0] * nxt[:, 1] - nxt[:, 0] * poly[:, 1])))
    if area < 1e-12:
        raise EmptyRegion(f"region polygon has zero area ({len(poly)} vertices)")
    lo, hi = poly.min(axis=0), poly.max(axis=0)
    o = lo if origin is None else np.asarray(origin, dtype=float).reshape(2)
    if not np.all(np.isfinite(o)):
        raise InvalidInput(f"origin must be finite (x, y) [m], got {origin}")
    nx = int(math.floor((hi[0] - o[0]) / s + 1e-9))
    ny = int(math.floor((hi[1] - o[1]) / s + 1e-9))
    if nx < 1 or ny < 1:
        size = (float(hi[0] - lo[0]), float(hi[1] - lo[1]))
        raise RegionTooSmall(f"region of {size[0]:.3f} m x {size[1]:.3f} m holds no cell of {s} m "
                             f"(from origin ({o[0]:.3f}, {o[1]:.3f})); it must be at least one cell wide and high",
                             size, s)
    if nx * ny > 4_000_000:
        raise InvalidInput(f"{nx} x {ny} cells of {s} m are too many (at most 4e6)")
    gx, gy = np.meshgrid(o[0] + (np.arange(nx) + 0.5) * s, o[1] + (np.arange(ny) + 0.5) * s)
    c = np.column_stack((gx.ravel(), gy.ravel()))
    lo_c, hi_c = c - s / 2, c + s / 2
    state = np.full(len(c), FREE, dtype=np.int8)
    region_edges = np.hstack((poly, nxt))
    out = ~points_in_polygon(c, poly) | squares_hit_by_segments(lo_c, hi_c, region_edges)
    sd = pmap.signed_clearance(c)
    blocked = (sd < r - 1e-9) | pmap.inside_obstacle(c) | ~pmap.in_bounds(c)
    near = np.nonzero(~blocked & ~out & (sd < s / math.sqrt(2.0) + 1e-9))[0]
    if len(near):
        solid = np.vstack([pmap.segments[:4]] + [pmap.segments[4 + len(pmap.walls):]])
        blocked[near] |= squares_hit_by_segments(lo_c[near], hi_c[near], solid)
        if len(pmap.walls):  # a zero-thickness wall along a cell side blocks that cell (closed test)
            blocked[near] |= squares_hit_by_segments(lo_c[near], hi_c[near], pmap.walls, tol=-_TOUCH)
    if m > 0:
        cand = np.nonzero(~blocked & ~out)[0]
        best = np.full(len(cand), -np.inf)
        for i in (-1, 0, 1):
            for j in (-1, 0, 1):
                best = np.maximum(best, pmap.signed_clearance(c[cand] + m * np.array([i, j])))
        blocked[cand[best < r + m - 1e-9]] = True
    state[blocked] = BLOCKED
    state[out] = OUTSIDE
    state = state.reshape(ny, nx)
    state.setflags(write=False)
    grid = CoverageGrid((float(o[0]), float(o[1])), s, r, state, poly.copy(), m)
    if grid.n_free == 0:
        raise EmptyRegion(f"none of the {nx * ny} cells of {s} m in the region is drivable "
                          f"({int(np.count_nonzero(state == BLOCKED))} blocked, "
                          f"{int(np.count_nonzero(state == OUTSIDE))} outside)")
    return grid


def move_allowed(passable: np.ndarray, cell: Cell, d: int) -> bool:
    """Whether the robot may move from ``cell`` in direction d (the grid's move rule).

    Args:
        passable: True where a cell may be entered or passed, shape (ny, nx).
        cell: The current cell (iy, ix).
        d: Direction 0..7.

    Returns:
        True if the target is on the grid and passable and, for a diagonal move,
        both side cells are passable as well.
    """
    ny, nx = passable.shape
    dy, dx = DIRS[d % 8]
    ty, tx = cell[0] + dy, cell[1] + dx
    if not (0 <= ty < ny and 0 <= tx < nx) or not passable[ty, tx]:
        return False
    if dy != 0 and dx != 0:
        return bool(passable[cell[0] + dy, cell[1]] and passable[cell[0], cell[1] + dx])
    return True


def bfs_distances(passable: np.ndarray, sources: Iterable[Cell]) -> np.ndarray:
    """Wavefront (breadth-first) step counts from source cells under the move rule.

    Args:
        passable: True where a cell may be entered, shape (ny, nx).
        sources: Start cells (distance 0).

    Returns:
        Steps to the nearest source, shape (ny, nx) int; -1 where unreachable.
    """
    dist = np.full(passable.shape, -1, dtype=np.int64)
    q: deque[Cell] = deque()
    for src in sources:
        if dist[src] < 0:
            dist[src] = 0
            q.append(src)
    while q:
        cell = q.popleft()
        dc = dist[cell] + 1
        for d in range(8):
            if move_allowed(passable, cell, d):
                t = (cell[0] + DIRS[d][0], cell[1] + DIRS[d][1])
                if dist[t] < 0:
                    dist[t] = dc
                    q.append(t)
    return dist


def reachable(grid: CoverageGrid, start: Cell, passable: np.ndarray | None = None) -> np.ndarray:
    """Cells reachable from ``start`` through FREE cells (8 neighbours, move rule).

    Args:
        grid: The grid.
        start: Start cell.
        passable: Override of the passable cells (default: FREE), shape (ny, nx).

    Returns:
        Boolean mask, shape (ny, nx); includes the start.
    """
    p = grid.free if passable is None else passable
    return bfs_distances(p, [start]) >= 0


def bfs_path(passable: np.ndarray, start: Cell, targets: np.ndarray) -> list[Cell] | None:
    """Shortest 8-neighbour path (wavefront) from ``start`` to the nearest target cell.

    Args:
        passable: True where a cell may be entered, shape (ny, nx).
        start: Start cell (need not be passable itself).
        targets: True at goal cells, shape (ny, nx).

    Returns:
        Cells from start to the target (both included), or None if none is reachable.
        Ties between directions go to the lower direction index, so the result is deterministic.
    """
    prev: dict[Cell, Cell | None] = {start: None}
    q: deque[Cell] = deque([start])
    while q:
        cell = q.popleft()
        if targets[cell] and cell != start:
            out = [cell]
            while prev[out[-1]] is not None:
                out.append(prev[out[-1]])  # type: ignore[arg-type]
            return out[::-1]
        for d in range(8):
            if move_allowed(passable, cell, d):
                t = (cell[0] + DIRS[d][0], cell[1] + DIRS[d][1])
                if t not in prev:
                    prev[t] = cell
                    q.append(t)
    return None
