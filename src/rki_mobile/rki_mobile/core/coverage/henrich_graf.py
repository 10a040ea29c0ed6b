"""Area-covering path planning after Henrich & Graf (lecture 2.4, "Flächenabdeckung").

Lecture 2.4: the environment is covered by a grid whose cells have the robot's
footprint; the robot reaches eight neighbour cells and can turn on the spot.
Cells that are not drivable or already driven are *critical*; a memory
("Speicher") records which cells are critical. The rules, in this order:

1. drive only into cells that are not critical;
2. drive right;
3. drive straight on if right is not possible;
4. drive left if neither right nor straight on is possible.

If no non-critical neighbour is left, a path found with the potential method
leads the robot to the nearest region of non-critical cells, and the rules
start again there (lecture pictures 1-4).

How this module reads the rules:

* The heading is one of the eight directions (see :mod:`.grid`); "right",
  "straight", "left" are heading - 90 deg, heading, heading + 90 deg. After a
  move the heading is the direction of that move (the robot turned on the spot
  before it).
* The lecture requires the escape only when *every* neighbour is critical. The
  three named directions are therefore followed by the remaining neighbours in
  the fixed order right-front (-45 deg), left-front (+45 deg), right-back
  (-135 deg), left-back (+135 deg), back (180 deg); :data:`RULE_ORDER` lists it.
  A diagonal move needs both side cells drivable (:func:`.grid.move_allowed`).
* Escape: the goal is the uncovered drivable cell nearest by wavefront steps
  (the "nearest region of non-critical cells"). The potential of lecture 2.4,
  V_ges = V_an + V_ab with V_an = 1/2 ζ ||x - x_B||^2 and
  V_ab = 1/2 η (1/d(x) - 1/d_0)^2 for d(x) <= d_0 (else 0), is evaluated at
  the cell centres (:func:`grid_potential`, the formula of
  :func:`rki_mobile.core.planning.potential.potential`), with d(x) the distance
  of the centre to the nearest cell the memory knows as blocked (or to the grid
  edge). The robot descends it cell by cell (the discrete gradient search: the
  neighbour with the lowest V_ges) through drivable cells, already driven ones
  included, until it enters an uncovered cell.
* Local minima, the drawback the lecture names: if no neighbour has a lower
  V_ges, the descent is stuck. The escape then continues on the wavefront
  (breadth-first distance) to the nearest uncovered cell, which has no local
  minima; such escapes are counted separately (``escapes_wavefront``).

Two modes: a fully known map (``sensor=None``: the memory starts with every
BLOCKED cell), and an unknown map (a :data:`SensorModel` is called at every
cell reached and reports which neighbour cells it sees blocked; the memory
starts with only the prior grid's BLOCKED/OUTSIDE cells). In the unknown mode
the robot never enters a neighbour before it has sensed from its current cell.

Reference: D. Henrich, R. Graf, "Flächenabdeckende Bahnplanung in vollständig
oder nichtbekannten Umgebungen", Fachgespräche AMS '98, Springer, pp. 188-198.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable, Iterable, Sequence

import numpy as np

from rki_mobile.core.coverage.grid import (DIRS, FREE, Cell, CoverageGrid, bfs_distances, bfs_path,
                                           move_allowed)
from rki_mobile.core.errors import InvalidInput

__all__ = ["RULE_ORDER", "SensorModel", "Escape", "CoveragePlan", "choose_move", "grid_potential",
           "blocked_distance", "plan", "neighbour_sensor", "scan_points", "blocked_cells_from_scan"]

RULE_ORDER: tuple[tuple[str, int], ...] = (
    ("right", -2), ("straight", 0), ("left", 2),
    ("right_front", -1), ("left_front", 1), ("right_back", -3), ("left_back", 3), ("back", 4))
"""(name, offset from the heading in 45-deg steps, + = counter-clockwise) in the order tried."""

SensorModel = Callable[[Cell, int], Iterable[Cell]]
"""``sensor(cell, heading) -> cells seen blocked``: called whenever the robot reaches a cell.

It must report every blocked (not drivable) cell among the eight neighbours of
``cell``; cells further away may be reported too. ``heading`` is 0..7.
"""


@dataclass(frozen=True)
class Escape:
    """One escape to the nearest region of non-critical cells.

    Attributes:
        start: Index into :attr:`CoveragePlan.cells` where the escape begins.
        end: Index of the first uncovered cell it reached.
        goal: The goal cell chosen at the start (iy, ix).
        method: "potential" if the descent on V_ges got there, "wavefront" if it
            stuck in a local minimum and the wavefront finished the escape.
        potential_steps: Steps made by descending V_ges [1].
    """

    start: int
    end: int
    goal: Cell
    method: str
    potential_steps: int


@dataclass(frozen=True)
class CoveragePlan:
    """A covering path on a footprint grid.

    Attributes:
        grid: The grid planned on (in the unknown mode: the prior grid).
        cells: Visited cells in order, shape (N, 2) int (iy, ix); consecutive cells are neighbours.
        points: Their centres, shape (N, 2) [m].
        moves: Per move (N - 1 entries) the rule that chose it (a :data:`RULE_ORDER` name),
            "escape" for escape moves or "connect" (boustrophedon connections).
        escapes: The escapes in order.
        covered: True where a cell was driven, shape (ny, nx).
        memory_blocked: The memory's blocked cells at the end, shape (ny, nx).
        unreachable: Cells free in the memory but never reached, shape (M, 2) int; the
            planner found no path to them (counted, not dropped).
        discovered: Number of blocked cells the sensor reported that the prior grid had FREE [1].
        mode: "known", "unknown" or "boustrophedon".
    """

    grid: CoverageGrid
    cells: np.ndarray
    points: np.ndarray
    moves: tuple[str, ...]
    escapes: tuple[Escape, ...]
    covered: np.ndarray
    memory_blocked: np.ndarray
    unreachable: np.ndarray
    discovered: int
    mode: str
    stats: dict = field(default_factory=dict)

    @property
    def n_unreachable(self) -> int:
        """Number of cells free in the memory but never reached [1]."""
        return int(len(self.unreachable))


def choose_move(critical: np.ndarray, blocked: np.ndarray, cell: Cell, heading: int) -> tuple[str, int] | None:
    """Apply the rules of lecture 2.4 once: the first non-critical neighbour in :data:`RULE_ORDER`.

    Args:
        critical: True where a cell is critical (blocked or already driven), shape (ny, nx).
        blocked: True where a cell is not drivable, shape (ny, nx) (side cells of a diagonal move).
        cell: Current cell (iy, ix).
        heading: Current heading 0..7.

    Returns:
        (rule name, direction 0..7) or None if every neighbour is critical.
    """
    free = ~blocked
    ny, nx = critical.shape
    for name, off in RULE_ORDER:
        d = (heading + off) % 8
        ty, tx = cell[0] + DIRS[d][0], cell[1] + DIRS[d][1]
        if 0 <= ty < ny and 0 <= tx < nx and not critical[ty, tx] and move_allowed(free, cell, d):
            return name, d
    return None


def grid_potential(points: np.ndarray, goal: np.ndarray, d: np.ndarray, zeta: float = 1.0,
                   eta: float = 0.05, d0: float = 1.0) -> np.ndarray:
    """V_ges = V_an + V_ab of lecture 2.4 at given points with given obstacle distances.

    V_an = 1/2 ζ ||x - x_B||^2; V_ab = 1/2 η (1/d - 1/d_0)^2 for d <= d_0, else 0;
    the same formula as :func:`rki_mobile.core.planning.potential.potential`,
    which computes d from a polygon map instead.

    Args:
        points: x, shape (P, 2) [m].
        goal: x_B, shape (2,) [m].
        d: Distance to the nearest obstacle d(x), shape (P,) [m].
        zeta: ζ [1] (V in m^2).
        eta: η [m^4].
        d0: d_0 [m].

    Returns:
        V_ges, shape (P,) [m^2]; infinite where d <= 0.
    """
    p = np.asarray(points, dtype=float).reshape(-1, 2)
    dd = np.asarray(d, dtype=float).reshape(-1)
    v_an = 0.5 * zeta * np.sum((p - np.asarray(goal, dtype=float)) ** 2, axis=1)
    pos = dd > 0
    inv = 1.0 / np.where(pos, dd, 1.0)
    v_ab = np.where(dd <= d0, 0.5 * eta * (inv - 1.0 / d0) ** 2, 0.0)
    return np.where(pos, v_an + v_ab, np.inf)


def blocked_distance(grid: CoverageGrid, blocked: np.ndarray) -> np.ndarray:
    """d(x) on the grid: distance of each cell centre to the nearest blocked square or the grid edge.

    Args:
        grid: The grid.
        blocked: True where the memory knows a cell as blocked, shape (ny, nx).

    Returns:
        Distances, shape (ny, nx) [m] (0 for blocked cells).
    """
    ny, nx = grid.shape
    s = grid.cell_size
    c = grid.centres().reshape(-1, 2)
    x0, y0 = grid.origin
    edge = np.minimum.reduce([c[:, 0] - x0, x0 + nx * s - c[:, 0], c[:, 1] - y0, y0 + ny * s - c[:, 1]])
    b = np.argwhere(blocked)
    out = edge.copy()
    if len(b):
        cb = grid.centres(b)
        step = max(1, 2_000_000 // len(cb))
        for i in range(0, len(c), step):
            diff = np.abs(c[i:i + step, None, :] - cb[None, :, :]) - s / 2
            dist = np.hypot(np.maximum(diff[..., 0], 0), np.maximum(diff[..., 1], 0))
            out[i:i + step] = np.minimum(out[i:i + step], dist.min(axis=1))
    out = out.reshape(ny, nx)
    out[blocked] = 0.0
    return out


def neighbour_sensor(truth: CoverageGrid) -> SensorModel:
    """An ideal sensor: reports the eight neighbours that are not FREE in ``truth``.

    Args:
        truth: The true grid (same shape and origin as the planner's grid).
    """
    st = truth.state

    def sense(cell: Cell, heading: int) -> list[Cell]:
        out = []
        for dy, dx in DIRS:
            t = (cell[0] + dy, cell[1] + dx)
            if truth.inside(t) and st[t] != FREE:
                out.append(t)
        return out
    return sense


def scan_points(x: float, y: float, theta: float, angle_min: float, angle_increment: float,
                ranges: np.ndarray) -> np.ndarray:
    """End points of a range scan (REP 117: non-finite ranges carry no point).

    Args:
        x: Scanner x [m].
        y: Scanner y [m].
        theta: Scanner heading [rad].
        angle_min: Angle of the first beam relative to the heading [rad].
        angle_increment: Angle between beams [rad].
        ranges: Ranges, shape (B,) [m].

    Returns:
        Hit points, shape (H, 2) [m].
    """
    r = np.asarray(ranges, dtype=float).reshape(-1)
    a = theta + angle_min + angle_increment * np.arange(len(r))
    ok = np.isfinite(r)
    return np.column_stack((x + r[ok] * np.cos(a[ok]), y + r[ok] * np.sin(a[ok])))


def blocked_cells_from_scan(grid: CoverageGrid, cell: Cell, origin: Sequence[float], angles: np.ndarray,
                            ranges: np.ndarray, tolerance: float = 0.03) -> list[Cell]:
    """Neighbour cells of ``cell`` that a range scan from the cell shows to be blocked.

    For each beam and neighbour square, the beam enters the square at t_in and
    leaves it at t_out (ray/box clipping). The neighbour is blocked if a beam
    ends in [t_in - tol, t_out - tol): inside the square or on the face the beam
    enters (an obstacle flush with the shared side hides its inside), but not on
    the far face (a wall along the far side leaves the cell free). If the grid
    has a margin m, the neighbour is also blocked when no point c + m (i, j),
    i, j in {-1, 0, 1}, keeps r + m / 2 from the hits (a squeeze, as in
    :func:`.grid.build_grid`; the 5th-nearest hit is used against range noise). From a FREE cell the inside of a 4-neighbour is in
    line of sight (the two squares form a convex obstacle-free rectangle), and so
    is that of a diagonal neighbour whose side cells are free, so a dense
    360-deg scan reveals what the move rule needs.

    Args:
        grid: The grid.
        cell: The current cell (iy, ix); the scan is taken from ``origin``.
        origin: Scanner position (x, y) [m], normally the cell centre.
        angles: Beam directions in the map frame, shape (B,) [rad].
        ranges: Ranges, shape (B,) [m]; non-finite ones (REP 117) are ignored.
        tolerance: Margin tol [m], e.g. 3 times the range noise.

    Returns:
        The neighbour cells seen blocked.
    """
    a = np.asarray(angles, dtype=float).reshape(-1)
    rr = np.asarray(ranges, dtype=float).reshape(-1)
    ok = np.isfinite(rr)
    a, rr = a[ok], rr[ok]
    out: list[Cell] = []
    if len(rr) == 0:
        return out
    o = np.asarray(origin, dtype=float).reshape(2)
    ux, uy = np.cos(a), np.sin(a)
    hits = o + rr[:, None] * np.column_stack((ux, uy))
    half = grid.cell_size / 2
    r, m, tol = grid.robot_radius, grid.margin, float(tolerance)
    for dy, dx in DIRS:
        t = (cell[0] + dy, cell[1] + dx)
        if not grid.inside(t):
            continue
        c = grid.centre(t)
        t_in = np.full(len(a), -np.inf)
        t_out = np.full(len(a), np.inf)
        for u, lo, hi in ((ux, c[0] - half - o[0], c[0] + half - o[0]), (uy, c[1] - half - o[1], c[1] + half - o[1])):
            par = np.abs(u) < 1e-12
            with np.errstate(divide="ignore", invalid="ignore"):
                t1, t2 = lo / np.where(par, 1.0, u), hi / np.where(par, 1.0, u)
            t_in = np.where(par, np.where((lo <= 0) & (hi >= 0), t_in, np.inf), np.maximum(t_in, np.minimum(t1, t2)))
            t_out = np.where(par, np.where((lo <= 0) & (hi >= 0), t_out, -np.inf),
                             np.minimum(t_out, np.maximum(t1, t2)))
        seen = (t_in < t_out) & (rr >= t_in - tol) & (rr < t_out - tol)
        if np.any(seen):
            out.append(t)
            continue
        if m > 0:
            near = hits[np.hypot(*(hits - c).T) < r + 2 * m + half]
            if len(near):
                k = min(5, len(near)) - 1  # the 5th-nearest hit: robust against single noisy ranges
                best = max(float(np.partition(np.hypot(*(near - (c + m * np.array([i, j]))).T), k)[k])
                           for i in (-1, 0, 1) for j in (-1, 0, 1))
                if best < r + m / 2:
                    out.append(t)
    return out


def plan(grid: CoverageGrid, start: Sequence[float], sensor: SensorModel | None = None, heading: int = 2,
         zeta: float = 1.0, eta: float = 0.05, d0: float = 1.0, max_steps: int | None = None) -> CoveragePlan:
    """Cover the grid with the rules of Henrich & Graf (lecture 2.4).

    Args:
        grid: The footprint grid. Known mode: its BLOCKED cells are the map. Unknown
            mode: the prior knowledge (e.g. the region only); the sensor reveals the rest.
        start: Start point (x, y) [m]; the robot starts in the cell containing it.
        sensor: None for the fully known map; otherwise the sensor model of the unknown mode.
        heading: Initial heading 0..7 (2 = +y).
        zeta: ζ of V_an [1].
        eta: η of V_ab [m^4].
        d0: d_0, range of V_ab [m].
        max_steps: Safety cap on moves [1] (default 20 times the number of cells).

    Returns:
        The plan; unreached free cells are listed in ``unreachable``.

    Raises:
        InvalidInput: Bad heading or potential parameters.
        StartCellBlocked: The start lies in a BLOCKED or OUTSIDE cell.
    """
    if int(heading) != heading or not 0 <= heading < 8:
        raise InvalidInput(f"heading must be an integer 0..7 (multiples of 45 deg from +x), got {heading}")
    for name, val in (("zeta", zeta), ("eta", eta), ("d0", d0)):
        if not (math.isfinite(val) and val > 0):
            raise InvalidInput(f"{name} must be finite and > 0, got {val}")
    cur = grid.start_cell(start)
    ny, nx = grid.shape
    cap = 20 * ny * nx if max_steps is None else int(max_steps)
    blocked = grid.state != FREE
    prior = blocked.copy()
    visited = np.zeros((ny, nx), dtype=bool)
    visited[cur] = True
    cells: list[Cell] = [cur]
    moves: list[str] = []
    escapes: list[Escape] = []
    rule_count = {name: 0 for name, _ in RULE_ORDER}
    centres = grid.centres().reshape(-1, 2)
    state = {"dist": None}

    def sense(c: Cell, h: int) -> None:
        if sensor is None:
            return
        changed = False
        for t in sensor(c, h):
            t = (int(t[0]), int(t[1]))
            if grid.inside(t) and t != c and not blocked[t]:
                blocked[t] = True
                changed = True
        if changed:
            state["dist"] = None

    def go(d: int, kind: str) -> None:
        nonlocal cur, h
        cur = (cur[0] + DIRS[d][0], cur[1] + DIRS[d][1])
        h = d
        cells.append(cur)
        moves.append(kind)
        sense(cur, h)

    h = int(heading)
    sense(cur, h)
    truncated = False
    while True:
        if len(moves) >= cap:
            truncated = True
            break
        mv = choose_move(blocked | visited, blocked, cur, h)
        if mv is not None:
            rule_count[mv[0]] += 1
            go(mv[1], mv[0])
            visited[cur] = True
            continue
        # every neighbour is critical: escape to the nearest region of non-critical cells
        begin = len(cells) - 1
        method, pot_steps, goal = "potential", 0, None
        arrived = False
        while not arrived and len(moves) < cap:
            passable = ~blocked
            targets = passable & ~visited
            if goal is None or blocked[goal]:
                dist = bfs_distances(passable, [cur])
                cand = np.argwhere(targets & (dist >= 0))
                if len(cand) == 0:
                    break
                e = np.hypot(*(grid.centres(cand) - grid.centre(cur)).T)
                k = int(np.lexsort((e, dist[cand[:, 0], cand[:, 1]]))[0])
                goal = (int(cand[k, 0]), int(cand[k, 1]))
                if state["dist"] is None:
                    state["dist"] = blocked_distance(grid, blocked)
                pot = grid_potential(centres, grid.centre(goal), state["dist"].reshape(-1),
                                     zeta, eta, d0).reshape(ny, nx)
            if state["dist"] is None:  # the sensor changed the memory: refresh d(x) and V
                state["dist"] = blocked_distance(grid, blocked)
                pot = grid_potential(centres, grid.centre(goal), state["dist"].reshape(-1),
                                     zeta, eta, d0).reshape(ny, nx)
            step = None
            if method == "potential":
                best = pot[cur]
                for d in range(8):
                    if move_allowed(passable, cur, d):
                        t = (cur[0] + DIRS[d][0], cur[1] + DIRS[d][1])
                        if pot[t] < best - 1e-12:
                            best, step = pot[t], d
                if step is None:
                    method = "wavefront"  # local minimum of V_ges
                else:
                    pot_steps += 1
            if method == "wavefront":
                path = bfs_path(passable, cur, targets)
                if path is None:
                    break
                dy, dx = path[1][0] - cur[0], path[1][1] - cur[1]
                step = DIRS.index((dy, dx))
            go(step, "escape")
            if not visited[cur]:
                arrived = True
            visited[cur] = True
        if not arrived:
            break
        escapes.append(Escape(begin, len(cells) - 1, goal, method, pot_steps))
    arr = np.array(cells, dtype=np.int64).reshape(-1, 2)
    unreached = np.argwhere(~blocked & ~visited)
    return CoveragePlan(
        grid=grid, cells=arr, points=grid.centres(arr), moves=tuple(moves), escapes=tuple(escapes),
        covered=visited, memory_blocked=blocked, unreachable=unreached,
        discovered=int(np.count_nonzero(blocked & ~prior)), mode="known" if sensor is None else "unknown",
        stats={"rule_moves": rule_count, "truncated": truncated, "max_steps": cap,
               "escapes_potential": sum(e.method == "potential" for e in escapes),
               "escapes_wavefront": sum(e.method == "wavefront" for e in escapes)})
