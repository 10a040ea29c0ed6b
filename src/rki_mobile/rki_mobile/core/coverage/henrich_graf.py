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
cell reached and reports which neighbour cells it sees blocked, and with a
:class:`SensorReading` which it sees free; the memory starts with only the
prior grid's BLOCKED/OUTSIDE cells). In the unknown mode the robot never enters
a neighbour before it has sensed from its current cell, nor one that this
reading reports blocked.

Unknown mode, how the memory is kept (not in the lecture, which assumes a
perfect sensor): a range scanner with noise now and then calls a free cell
blocked (a range a few cm short on the far face of a cell along a wall, or the
corner of an obstacle in a side cell next to a diagonal neighbour). A false
mark turns a free cell into a critical one for good and can cut off whole
pockets. The memory therefore counts, per cell, the readings that saw it
blocked and free; the cell is blocked while the blocked readings are at least
as many. When nothing uncovered is left, a final check looks again at cells
blocked by only one net reading from a free 4-neighbour that has not read them
yet (moves "verify"), and the rules go on if that frees a cell. The rules
themselves (right, straight, left, escape by the potential method) are unchanged.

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

__all__ = ["RULE_ORDER", "SensorModel", "SensorReading", "Escape", "CoveragePlan", "choose_move",
           "grid_potential", "blocked_distance", "plan", "neighbour_sensor", "scan_points",
           "blocked_cells_from_scan", "scan_reading", "scan_sensor"]

RULE_ORDER: tuple[tuple[str, int], ...] = (
    ("right", -2), ("straight", 0), ("left", 2),
    ("right_front", -1), ("left_front", 1), ("right_back", -3), ("left_back", 3), ("back", 4))
"""(name, offset from the heading in 45-deg steps, + = counter-clockwise) in the order tried."""



@dataclass(frozen=True)
class SensorReading:
    """What one reading from a cell says: cells seen blocked and cells seen free.

    A cell in neither tuple was not judged (e.g. hidden). :func:`plan` counts the
    readings per cell, so a blocked mark can be revised by later free readings.

    Attributes:
        blocked: Cells (iy, ix) seen blocked.
        free: Cells (iy, ix) seen free.
    """

    blocked: tuple[Cell, ...] = ()
    free: tuple[Cell, ...] = ()


SensorModel = Callable[[Cell, int], Iterable[Cell] | SensorReading]
"""``sensor(cell, heading) -> cells seen blocked`` or a :class:`SensorReading`.

Called whenever the robot reaches a cell; ``heading`` is 0..7. A plain iterable
must hold every blocked (not drivable) cell among the eight neighbours of
``cell`` (cells further away may be reported too); these marks are final. A
:class:`SensorReading` also names the cells seen free; its marks are evidence
that later readings can outvote (see :func:`plan`).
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
            "escape" for escape moves, "verify" for the final check of the unknown mode
            (see :func:`plan`) or "connect" (boustrophedon connections).
        escapes: The escapes in order.
        covered: True where a cell was driven, shape (ny, nx).
        memory_blocked: The memory's blocked cells at the end, shape (ny, nx).
        unreachable: Cells free in the memory but never reached, shape (M, 2) int; the
            planner found no path to them (counted, not dropped).
        discovered: Number of cells blocked in the final memory that the prior grid had FREE [1].
        mode: "known", "unknown" or "boustrophedon".
        stats: Planner figures. Boustrophedon: "blocks". Henrich & Graf: "rule_moves"
            (moves per rule), "escapes_potential", "escapes_wavefront", "truncated",
            "max_steps", "revised_free" (blocked marks later outvoted by free readings),
            "revised_cells" (cells that were blocked once and are free at the end),
            "verify_trips", "verify_moves" (final check) and "readings_blocked",
            "readings_free" (readings per cell, shape (ny, nx) int; zero in the known mode).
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


def _beam_box(ux: np.ndarray, uy: np.ndarray, o: np.ndarray, c: np.ndarray, half: float
              ) -> tuple[np.ndarray, np.ndarray]:
    """Ray parameters (t_in, t_out) where beams from ``o`` enter and leave the square around ``c``."""
    t_in = np.full(len(ux), -np.inf)
    t_out = np.full(len(ux), np.inf)
    for u, lo, hi in ((ux, c[0] - half - o[0], c[0] + half - o[0]), (uy, c[1] - half - o[1], c[1] + half - o[1])):
        par = np.abs(u) < 1e-12
        with np.errstate(divide="ignore", invalid="ignore"):
            t1, t2 = lo / np.where(par, 1.0, u), hi / np.where(par, 1.0, u)
        t_in = np.where(par, np.where((lo <= 0) & (hi >= 0), t_in, np.inf), np.maximum(t_in, np.minimum(t1, t2)))
        t_out = np.where(par, np.where((lo <= 0) & (hi >= 0), t_out, -np.inf), np.minimum(t_out, np.maximum(t1, t2)))
    return t_in, t_out


def scan_reading(grid: CoverageGrid, cell: Cell, origin: Sequence[float], angles: np.ndarray,
                 ranges: np.ndarray, tolerance: float = 0.03, min_hits: int = 2,
                 min_free_beams: int = 3) -> SensorReading:
    """What a range scan from ``cell`` shows about its eight neighbours: blocked, free or nothing.

    Per beam and neighbour square the beam enters the square at t_in and leaves
    it at t_out (ray/box clipping).

    * A 4-neighbour is *blocked* if at least ``min_hits`` beams end in
      [t_in - tol, t_out - tol) (inside the square or on the face the beam enters:
      an obstacle flush with the shared side hides its inside; not on the far
      face: a wall along the far side leaves the cell free), or if the margin
      test below fails. It is *free* if it is not blocked and at least
      ``min_free_beams`` beams cross the whole square (end at or beyond t_out - tol).
      From a FREE cell the whole inside of a 4-neighbour is in line of sight (the two
      squares form an obstacle-free convex rectangle), so "free" is an observation.
    * A diagonal neighbour whose two side cells this scan sees free is judged the same
      way (the 2 x 2 block is convex). If a side cell is not seen free, the inside of
      the diagonal square may be hidden and hits of the side cell's obstacle near the
      common corner fall into [t_in - tol, t_in): the diagonal is then blocked only by
      ``min_hits`` hits deep inside, in [t_in + tol, t_out - tol), or the margin test,
      and never reported free (the move rule forbids that diagonal move anyway).
    * Margin test (grid margin m > 0): blocked when no point c + m (i, j),
      i, j in {-1, 0, 1}, keeps r + m / 2 from the hits (a squeeze, as in
      :func:`.grid.build_grid`; the 5th-nearest hit is used against range noise).

    ``min_hits`` >= 2 makes a single noisy range (a far-face hit measured more than
    tol short) no evidence; :func:`plan` further weighs the readings of several cells.

    Args:
        grid: The grid.
        cell: The current cell (iy, ix); the scan is taken from ``origin``.
        origin: Scanner position (x, y) [m], normally the cell centre.
        angles: Beam directions in the map frame, shape (B,) [rad].
        ranges: Ranges, shape (B,) [m]; non-finite ones (REP 117) are ignored.
        tolerance: Margin tol [m], e.g. 3 times the range noise.
        min_hits: Beams that must end in a square to call it blocked [1], >= 1.
        min_free_beams: Beams that must cross a square to call it free [1], >= 1.

    Returns:
        The neighbours seen blocked and seen free (the rest: no verdict).

    Raises:
        InvalidInput: If ``min_hits`` or ``min_free_beams`` is < 1 or tolerance is negative.
    """
    if int(min_hits) != min_hits or min_hits < 1 or int(min_free_beams) != min_free_beams or min_free_beams < 1:
        raise InvalidInput(f"min_hits and min_free_beams must be integers >= 1, got {min_hits}, {min_free_beams}")
    tol = float(tolerance)
    if not (math.isfinite(tol) and tol >= 0):
        raise InvalidInput(f"tolerance must be finite and >= 0 [m], got {tolerance}")
    a = np.asarray(angles, dtype=float).reshape(-1)
    rr = np.asarray(ranges, dtype=float).reshape(-1)
    if a.shape != rr.shape:
        raise InvalidInput(f"angles and ranges differ in length: {a.shape} vs {rr.shape}")
    ok = np.isfinite(rr) & np.isfinite(a)
    a, rr = a[ok], rr[ok]
    if len(rr) == 0:
        return SensorReading()
    o = np.asarray(origin, dtype=float).reshape(2)
    ux, uy = np.cos(a), np.sin(a)
    hits = o + rr[:, None] * np.column_stack((ux, uy))
    half = grid.cell_size / 2
    r, m = grid.robot_radius, grid.margin

    def squeezed(c: np.ndarray) -> bool:
        if m <= 0:
            return False
        near = hits[np.hypot(*(hits - c).T) < r + 2 * m + half]
        if len(near) == 0:
            return False
        k = min(5, len(near)) - 1  # the 5th-nearest hit: robust against single noisy ranges
        best = max(float(np.partition(np.hypot(*(near - (c + m * np.array([i, j]))).T), k)[k])
                   for i in (-1, 0, 1) for j in (-1, 0, 1))
        return best < r + m / 2

    verdict: dict[Cell, bool] = {}  # True = blocked, False = free
    for d in (0, 2, 4, 6, 1, 3, 5, 7):  # the 4-neighbours first: the diagonals need their verdicts
        dy, dx = DIRS[d]
        t = (cell[0] + dy, cell[1] + dx)
        if not grid.inside(t):
            continue
        c = grid.centre(t)
        t_in, t_out = _beam_box(ux, uy, o, c, half)
        through = t_in < t_out
        sides_free = True
        if d % 2:
            sides_free = verdict.get((cell[0] + dy, cell[1])) is False and verdict.get((cell[0], cell[1] + dx)) is False
        lo = t_in - tol if sides_free else t_in + tol
        n_in = int(np.count_nonzero(through & (rr >= lo) & (rr < t_out - tol)))
        if n_in >= min_hits or squeezed(c):
            verdict[t] = True
        elif sides_free and int(np.count_nonzero(through & (rr >= t_out - tol))) >= min_free_beams:
            verdict[t] = False
    return SensorReading(blocked=tuple(t for t, b in verdict.items() if b),
                         free=tuple(t for t, b in verdict.items() if not b))


def blocked_cells_from_scan(grid: CoverageGrid, cell: Cell, origin: Sequence[float], angles: np.ndarray,
                            ranges: np.ndarray, tolerance: float = 0.03, min_hits: int = 1) -> list[Cell]:
    """Neighbour cells of ``cell`` that a range scan from the cell shows to be blocked.

    The blocked part of :func:`scan_reading` (see there for the tests); with the
    default ``min_hits=1`` a single beam ending in a square blocks it. Use
    :func:`scan_reading` (or :func:`scan_sensor`) to give :func:`plan` the free
    observations as well, so that it can revise a blocked mark.

    Args:
        grid: The grid.
        cell: The current cell (iy, ix); the scan is taken from ``origin``.
        origin: Scanner position (x, y) [m], normally the cell centre.
        angles: Beam directions in the map frame, shape (B,) [rad].
        ranges: Ranges, shape (B,) [m]; non-finite ones (REP 117) are ignored.
        tolerance: Margin tol [m], e.g. 3 times the range noise.
        min_hits: Beams that must end in a square to call it blocked [1].

    Returns:
        The neighbour cells seen blocked.
    """
    return list(scan_reading(grid, cell, origin, angles, ranges, tolerance, min_hits).blocked)


def scan_sensor(grid: CoverageGrid, take_scan: Callable[[float, float, int], tuple[np.ndarray, np.ndarray]],
                tolerance: float = 0.03, min_hits: int = 2, min_free_beams: int = 3) -> SensorModel:
    """A :data:`SensorModel` from a range scanner: :func:`scan_reading` at every cell reached.

    Args:
        grid: The grid the planner uses.
        take_scan: ``take_scan(x, y, heading) -> (angles, ranges)``: a 360-deg scan at
            the cell centre (x, y) [m] with the robot heading 0..7 (d * 45 deg);
            beam directions in the map frame [rad], ranges [m] (REP 117).
        tolerance: See :func:`scan_reading` [m].
        min_hits: See :func:`scan_reading` [1].
        min_free_beams: See :func:`scan_reading` [1].
    """
    def sense(cell: Cell, heading: int) -> SensorReading:
        x, y = grid.centre(cell)
        angles, ranges = take_scan(float(x), float(y), int(heading))
        return scan_reading(grid, cell, (x, y), angles, ranges, tolerance, min_hits, min_free_beams)
    return sense


def plan(grid: CoverageGrid, start: Sequence[float], sensor: SensorModel | None = None, heading: int = 2,
         zeta: float = 1.0, eta: float = 0.05, d0: float = 1.0, max_steps: int | None = None,
         verify: bool = True, confirm: int = 2, covered: np.ndarray | None = None) -> CoveragePlan:
    """Cover the grid with the rules of Henrich & Graf (lecture 2.4).

    Unknown mode (``sensor`` given): the memory holds, per cell, the number of
    readings that saw it blocked (n_b) and free (n_f) (:class:`SensorReading`).
    A cell is critical-as-blocked while n_b >= n_f and n_b > 0, so a mark from
    one noisy reading is revised when later readings from other cells see the
    cell free, and an uncovered cell freed that way becomes a goal of the rules or
    an escape again. The robot never enters a cell that the reading of its current
    cell reports blocked, even if older readings outvote it. Cells a sensor
    reports as a plain list of cells (the original contract) stay blocked.

    Final check (``verify``, readings only): when neither the rules nor an
    escape find an uncovered cell, cells blocked by fewer than ``confirm`` net
    readings (n_b - n_f < confirm) are looked at again from a reachable free
    4-neighbour that has not read them yet (the nearest such cell by wavefront
    steps, moves "verify"); then the rules start again. Each pair of cell and
    viewpoint is used once, so this ends.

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
        verify: Run the final check of doubtful blocked cells (unknown mode with readings).
        confirm: Net blocked readings that make a blocked mark certain for the final check [1], >= 1.
        covered: Cells already driven before this plan, shape (ny, nx) bool (a replan of a run
            that discovered an obstacle): they start in the memory as critical, as driven cells do.

    Returns:
        The plan; unreached free cells are listed in ``unreachable``.

    Raises:
        InvalidInput: Bad heading, potential parameters or ``confirm``.
        StartCellBlocked: The start lies in a BLOCKED or OUTSIDE cell.
    """
    if int(heading) != heading or not 0 <= heading < 8:
        raise InvalidInput(f"heading must be an integer 0..7 (multiples of 45 deg from +x), got {heading}")
    for name, val in (("zeta", zeta), ("eta", eta), ("d0", d0)):
        if not (math.isfinite(val) and val > 0):
            raise InvalidInput(f"{name} must be finite and > 0, got {val}")
    if int(confirm) != confirm or confirm < 1:
        raise InvalidInput(f"confirm must be an integer >= 1, got {confirm}")
    cur = grid.start_cell(start)
    ny, nx = grid.shape
    cap = 20 * ny * nx if max_steps is None else int(max_steps)
    blocked = grid.state != FREE
    prior = blocked.copy()
    fixed = prior.copy()          # blocked for good: prior cells and plain-list reports
    n_b = np.zeros((ny, nx), dtype=np.int64)
    n_f = np.zeros((ny, nx), dtype=np.int64)
    ever_blocked = np.zeros((ny, nx), dtype=bool)
    viewed: dict[Cell, set[Cell]] = {}
    veto = np.zeros((ny, nx), dtype=bool)
    visited = np.zeros((ny, nx), dtype=bool)
    if covered is not None:
        pre = np.asarray(covered, dtype=bool)
        if pre.shape != (ny, nx):
            raise InvalidInput(f"covered has shape {pre.shape}, the grid {(ny, nx)}")
        visited |= pre & (grid.state == FREE)
    visited[cur] = True
    cells: list[Cell] = [cur]
    moves: list[str] = []
    escapes: list[Escape] = []
    rule_count = {name: 0 for name, _ in RULE_ORDER}
    centres = grid.centres().reshape(-1, 2)
    state = {"dist": None, "revised": 0, "readings": False}

    def sense(c: Cell, h: int) -> None:
        if sensor is None:
            return
        out = sensor(c, h)
        veto[:] = False
        touched: list[Cell] = []
        if isinstance(out, SensorReading):
            state["readings"] = True
            for cells_, count, is_blocked in ((out.blocked, n_b, True), (out.free, n_f, False)):
                for t in cells_:
                    t = (int(t[0]), int(t[1]))
                    if grid.inside(t) and t != c and not fixed[t]:
                        count[t] += 1
                        viewed.setdefault(t, set()).add(c)
                        touched.append(t)
                        if is_blocked:
                            veto[t] = True
        else:
            for t in out:
                t = (int(t[0]), int(t[1]))
                if grid.inside(t) and t != c and not fixed[t]:
                    fixed[t] = True
                    touched.append(t)
        changed = False
        for t in touched:
            now = bool(fixed[t] or n_b[t] > n_f[t])
            if now != blocked[t]:
                if not now:
                    state["revised"] += 1
                blocked[t] = now
                changed = True
            ever_blocked[t] |= now
        if changed:
            state["dist"] = None

    def go(d: int, kind: str) -> None:
        nonlocal cur, h
        cur = (cur[0] + DIRS[d][0], cur[1] + DIRS[d][1])
        h = d
        cells.append(cur)
        moves.append(kind)
        sense(cur, h)

    def verify_target() -> Cell | None:
        """The nearest free 4-neighbour of a doubtful blocked cell that has not read it."""
        doubt = blocked & ~fixed & (n_b - n_f < confirm)
        if not np.any(doubt):
            return None
        passable = ~(blocked | veto)
        dist = bfs_distances(passable, [cur])
        best: tuple[int, Cell] | None = None
        for t in map(tuple, np.argwhere(doubt)):
            seen_from = viewed.get((int(t[0]), int(t[1])), set())
            for dy, dx in DIRS[::2]:
                v = (int(t[0]) + dy, int(t[1]) + dx)
                if grid.inside(v) and dist[v] >= 0 and v not in seen_from and (best is None or dist[v] < best[0]):
                    best = (int(dist[v]), v)
        return None if best is None else best[1]

    h = int(heading)
    sense(cur, h)
    truncated = False
    verify_trips = verify_moves = 0
    while True:
        if len(moves) >= cap:
            truncated = True
            break
        avoid = blocked | veto
        mv = choose_move(avoid | visited, avoid, cur, h)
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
            passable = ~(blocked | veto)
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
        if arrived:
            escapes.append(Escape(begin, len(cells) - 1, goal, method, pot_steps))
            continue
        if not (verify and state["readings"]) or len(moves) >= cap:
            break
        # final check: look again at doubtful blocked cells, then the rules start again
        v = verify_target()
        if v is None:
            break
        verify_trips += 1
        if cur == v:  # the current cell has not judged it: read again from here
            sense(cur, h)
        while cur != v and len(moves) < cap:
            goal_mask = np.zeros((ny, nx), dtype=bool)
            goal_mask[v] = True
            path = bfs_path(~(blocked | veto), cur, goal_mask)
            if path is None:
                break
            dy, dx = path[1][0] - cur[0], path[1][1] - cur[1]
            go(DIRS.index((dy, dx)), "verify")
            visited[cur] = True
            verify_moves += 1
        for dy, dx in DIRS[::2]:  # reached or not (the way closed): this viewpoint is used up
            t = (v[0] + dy, v[1] + dx)
            if grid.inside(t):
                viewed.setdefault(t, set()).add(v)
    arr = np.array(cells, dtype=np.int64).reshape(-1, 2)
    unreached = np.argwhere(~blocked & ~visited)
    return CoveragePlan(
        grid=grid, cells=arr, points=grid.centres(arr), moves=tuple(moves), escapes=tuple(escapes),
        covered=visited, memory_blocked=blocked, unreachable=unreached,
        discovered=int(np.count_nonzero(blocked & ~prior)), mode="known" if sensor is None else "unknown",
        stats={"rule_moves": rule_count, "truncated": truncated, "max_steps": cap,
               "escapes_potential": sum(e.method == "potential" for e in escapes),
               "escapes_wavefront": sum(e.method == "wavefront" for e in escapes),
               "revised_free": int(state["revised"]),
               "revised_cells": int(np.count_nonzero(ever_blocked & ~blocked & ~fixed)),
               "verify_trips": verify_trips, "verify_moves": verify_moves,
               "readings_blocked": n_b, "readings_free": n_f})
