"""Figures of merit of a covering path (lecture 2.4, "Flächenabdeckung").

* coverage: driven reachable FREE cells / reachable FREE cells;
* length_ratio: path cells (visits, start included) / reachable FREE cells
  (1.0 = every cell exactly once);
* repeat_ratio: repeated visits / distinct cells visited;
* turns: changes of the move direction (each turn on the spot counts once),
  with the total turned angle [rad];
* escapes: escapes to the nearest non-critical region (Henrich & Graf) or
  connections between sweep blocks (boustrophedon).

:func:`swept_raster` measures the area a disc-shaped robot sweeps along a
driven trajectory on a fine raster (the driven coverage).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from rki_mobile.core.coverage.henrich_graf import CoveragePlan
from rki_mobile.core.errors import InvalidInput

__all__ = ["CoverageMetrics", "evaluate", "count_turns", "swept_raster"]


@dataclass(frozen=True)
class CoverageMetrics:
    """Figures of one plan.

    Attributes:
        coverage: Covered / reachable FREE cells [1].
        length_ratio: Path cells / reachable FREE cells [1].
        repeat_ratio: Repeated visits / distinct visited cells [1].
        turns: Changes of the move direction [1].
        turn_angle: Total turned angle [rad].
        escapes: Escapes (or block connections) [1].
        path_cells: Cells in the path, start included [1].
        path_length: Length of the polyline through the cell centres [m].
        reachable_cells: Reachable FREE cells, the reference [1].
        covered_cells: Reachable FREE cells covered [1].
        unreachable_cells: Cells the planner reported as unreachable [1].
    """

    coverage: float
    length_ratio: float
    repeat_ratio: float
    turns: int
    turn_angle: float
    escapes: int
    path_cells: int
    path_length: float
    reachable_cells: int
    covered_cells: int
    unreachable_cells: int


def count_turns(cells: np.ndarray) -> tuple[int, float]:
    """Direction changes along a cell path and the total turned angle.

    Args:
        cells: Path cells, shape (N, 2) int (iy, ix); consecutive cells are neighbours.

    Returns:
        (number of turns [1], total angle [rad]).
    """
    c = np.asarray(cells).reshape(-1, 2)
    if len(c) < 3:
        return 0, 0.0
    d = np.diff(c, axis=0)
    ang = np.arctan2(d[:, 0], d[:, 1])
    delta = np.abs((np.diff(ang) + math.pi) % (2 * math.pi) - math.pi)
    return int(np.count_nonzero(delta > 1e-9)), float(delta.sum())


def evaluate(plan: CoveragePlan, reachable: np.ndarray) -> CoverageMetrics:
    """Coverage, length ratio, repeats, turns and escapes of a plan against a reachable set.

    Args:
        plan: The plan.
        reachable: True at the reachable FREE cells of the true grid, shape (ny, nx).

    Returns:
        The figures.

    Raises:
        InvalidInput: If the mask has another shape than the plan's grid or is empty.
    """
    reach = np.asarray(reachable, dtype=bool)
    if reach.shape != plan.covered.shape:
        raise InvalidInput(f"reachable mask has shape {reach.shape}, the plan's grid {plan.covered.shape}")
    n = int(np.count_nonzero(reach))
    if n == 0:
        raise InvalidInput("the reachable mask is empty; nothing to cover")
    cells = plan.cells
    distinct = len({(int(a), int(b)) for a, b in cells})
    turns, angle = count_turns(cells)
    step = np.abs(np.diff(cells, axis=0)).sum(axis=1) if len(cells) > 1 else np.zeros(0)
    s = plan.grid.cell_size
    length = float(np.sum(np.where(step == 2, s * math.sqrt(2.0), s)))
    covered = int(np.count_nonzero(plan.covered & reach))
    return CoverageMetrics(coverage=covered / n, length_ratio=len(cells) / n,
                           repeat_ratio=(len(cells) - distinct) / distinct, turns=turns, turn_angle=angle,
                           escapes=len(plan.escapes), path_cells=len(cells), path_length=length,
                           reachable_cells=n, covered_cells=covered, unreachable_cells=plan.n_unreachable)


def swept_raster(origin: tuple[float, float], step: float, shape: tuple[int, int], trajectory: np.ndarray,
                 radius: float) -> np.ndarray:
    """Raster points within ``radius`` of a trajectory (the area a disc robot swept).

    The trajectory is densified to at most step / 4 between samples, so every
    raster point within radius - step / 8 of the polyline is marked and none
    farther than radius from it.

    Args:
        origin: Position of raster point (0, 0) (x, y) [m].
        step: Raster spacing [m].
        shape: (ny, nx) raster points.
        trajectory: Robot centre positions, shape (T, 2) [m].
        radius: Footprint radius [m].

    Returns:
        Boolean mask, shape (ny, nx): True where a raster point was swept.
    """
    if not (math.isfinite(step) and step > 0 and math.isfinite(radius) and radius >= 0):
        raise InvalidInput(f"step must be > 0 and radius >= 0 [m], got {step}, {radius}")
    tr = np.asarray(trajectory, dtype=float).reshape(-1, 2)
    ny, nx = shape
    out = np.zeros((ny, nx), dtype=bool)
    if len(tr) == 0:
        return out
    pts = [tr[:1]]
    for a, b in zip(tr[:-1], tr[1:]):
        k = max(1, int(math.ceil(np.hypot(*(b - a)) / (step / 4))))
        t = (np.arange(1, k + 1) / k)[:, None]
        pts.append(a + t * (b - a))
    p = np.vstack(pts)
    w = int(math.ceil(radius / step)) + 1
    off = np.arange(-w, w + 1)
    oy, ox = np.meshgrid(off, off, indexing="ij")
    oy, ox = oy.ravel(), ox.ravel()
    base_x = np.round((p[:, 0] - origin[0]) / step).astype(np.int64)
    base_y = np.round((p[:, 1] - origin[1]) / step).astype(np.int64)
    chunk = max(1, 2_000_000 // len(ox))
    for i in range(0, len(p), chunk):
        ix = base_x[i:i + chunk, None] + ox[None, :]
        iy = base_y[i:i + chunk, None] + oy[None, :]
        dx = origin[0] + ix * step - p[i:i + chunk, 0:1]
        dy = origin[1] + iy * step - p[i:i + chunk, 1:2]
        ok = (dx * dx + dy * dy <= radius * radius) & (ix >= 0) & (ix < nx) & (iy >= 0) & (iy < ny)
        out[iy[ok], ix[ok]] = True
    return out
