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
driven trajectory on a fine raster (the driven coverage); :func:`sweepable_raster`
the area it can sweep at all: the points within r of a configuration that keeps
the clearance r + m and is connected to the start (the bound of the driven coverage).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

import numpy as np

from rki_mobile.core.coverage.boundary import _dp, clearance_field, component_mask
from rki_mobile.core.coverage.henrich_graf import CoveragePlan
from rki_mobile.core.errors import InvalidInput
from rki_mobile.core.planning.polygon_map import PolygonMap

__all__ = ["CoverageMetrics", "evaluate", "count_turns", "swept_raster", "sweepable_raster"]

_SIMPLIFY = 1e-4  # [m] thinning of a trajectory before the swept area is measured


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

    The distance of every raster point to the trajectory polyline is computed
    exactly (tiles of the raster against the segments near them) after thinning
    the polyline to 0.1 mm (Douglas-Peucker), so a point is marked if it lies
    within ``radius`` - 0.1 mm of the trajectory and never if farther than
    ``radius`` + 0.1 mm.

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
    keep = np.ones(len(tr), dtype=bool)
    keep[1:] = np.hypot(*np.diff(tr, axis=0).T) > 1e-9
    tr = tr[keep]
    if len(tr) > 2:  # Douglas-Peucker to 0.1 mm: a driven trajectory is mostly straight
        tr = tr[_dp(tr, _SIMPLIFY)]
    a = tr[:-1] if len(tr) > 1 else tr
    b = tr[1:] if len(tr) > 1 else tr
    lo, hi = np.minimum(a, b) - radius, np.maximum(a, b) + radius
    d = b - a
    ll = np.where((d * d).sum(axis=1) > 0, (d * d).sum(axis=1), 1.0)
    r2 = radius * radius + 1e-12
    t = max(8, int(math.ceil(max(4 * radius, 0.5) / step)))  # tile side in raster points
    for i0 in range(0, ny, t):
        for j0 in range(0, nx, t):
            i1, j1 = min(ny, i0 + t), min(nx, j0 + t)
            bx0, by0 = origin[0] + j0 * step, origin[1] + i0 * step
            bx1, by1 = origin[0] + (j1 - 1) * step, origin[1] + (i1 - 1) * step
            near = np.nonzero((lo[:, 0] <= bx1) & (hi[:, 0] >= bx0) & (lo[:, 1] <= by1) & (hi[:, 1] >= by0))[0]
            if len(near) == 0:
                continue
            gx, gy = np.meshgrid(origin[0] + np.arange(j0, j1) * step, origin[1] + np.arange(i0, i1) * step)
            px, py = gx.ravel(), gy.ravel()
            hit = np.zeros(len(px), dtype=bool)
            chunk = max(1, 2_000_000 // len(px))
            for k in range(0, len(near), chunk):
                sel = near[k:k + chunk]
                ax, ay, dx, dy = a[sel, 0], a[sel, 1], d[sel, 0], d[sel, 1]
                u = np.clip(((px[:, None] - ax) * dx + (py[:, None] - ay) * dy) / ll[sel], 0.0, 1.0)
                ex, ey = px[:, None] - ax - u * dx, py[:, None] - ay - u * dy
                hit |= np.any(ex * ex + ey * ey <= r2, axis=1)
            out[i0:i1, j0:j1] = hit.reshape(i1 - i0, j1 - j0)
    return out


def sweepable_raster(pmap: PolygonMap, origin: tuple[float, float], step: float, shape: tuple[int, int],
                     radius: float, margin: float | Sequence[float], seeds: np.ndarray,
                     region: Sequence[Sequence[float]] | None = None, points: np.ndarray | None = None,
                     config_step: float | None = None) -> np.ndarray:
    """Raster points a disc robot can sweep at all: within r of a reachable configuration with clearance r + m.

    A configuration is a centre position x with f(x) >= r + m (f: distance to the
    nearest wall, obstacle, region edge or obstacle point, see
    :func:`.boundary.clearance_field`); the reachable ones are those 4-connected, on
    a raster of spacing ``config_step``, to the configuration nearest a seed (within
    m + 2 config_step of it). A point is sweepable if it lies within r of a
    reachable configuration; such a point is free by construction. This is the
    bound of the driven coverage of any plan that keeps the margin m.

    Args:
        pmap: The true map (all obstacles).
        origin: Position of raster point (0, 0) (x, y) [m] (as for :func:`swept_raster`).
        step: Raster spacing [m].
        shape: (ny, nx) raster points.
        radius: Footprint radius r [m].
        margin: Driving margin m [m] >= 0, or several (then the result has a leading axis).
        seeds: Start point(s) (2,) or (S, 2) [m].
        region: Region polygon (K, 2) [m] or None.
        points: Extra obstacle points (P, 2) [m] or None.
        config_step: Spacing of the configuration raster [m] (default step / 2; the
            configuration raster contains the points of the result raster).

    Returns:
        Boolean mask (ny, nx), or (M, ny, nx) for M margins.

    Raises:
        InvalidInput: Non-positive step or negative radius/margin.
    """
    if not (math.isfinite(step) and step > 0 and math.isfinite(radius) and radius >= 0):
        raise InvalidInput(f"step must be > 0 and radius >= 0 [m], got {step}, {radius}")
    ms = np.atleast_1d(np.asarray(margin, dtype=float))
    if not np.all(np.isfinite(ms) & (ms >= 0)):
        raise InvalidInput(f"margin must be finite and >= 0 [m], got {margin}")
    cs = step / 2 if config_step is None else float(config_step)
    k = max(1, int(round(step / cs)))
    cs = step / k
    ny, nx = shape
    pad = int(math.ceil(radius / cs)) + 2
    xs = origin[0] + cs * np.arange(-pad, k * (nx - 1) + pad + 1)
    ys = origin[1] + cs * np.arange(-pad, k * (ny - 1) + pad + 1)
    gx, gy = np.meshgrid(xs, ys)
    f = clearance_field(pmap, region, points)(np.column_stack((gx.ravel(), gy.ravel()))).reshape(len(ys), len(xs))
    w = int(math.floor(radius / cs + 1e-9))
    off = [(di, dj) for di in range(-w, w + 1) for dj in range(-w, w + 1)
           if (di * di + dj * dj) * cs * cs <= radius * radius + 1e-12]
    out = np.zeros((len(ms), ny, nx), dtype=bool)
    for n, m in enumerate(ms):
        conf = component_mask(f >= radius + m - 1e-12, xs, ys, seeds, float(m) + 2 * cs)
        reach = np.zeros_like(conf)
        for di, dj in off:  # dilation by the disc
            src = conf[max(0, -di):conf.shape[0] - max(0, di), max(0, -dj):conf.shape[1] - max(0, dj)]
            reach[max(0, di):conf.shape[0] - max(0, -di), max(0, dj):conf.shape[1] - max(0, -dj)] |= src
        out[n] = reach[pad:pad + k * (ny - 1) + 1:k, pad:pad + k * (nx - 1) + 1:k]
    return out[0] if np.ndim(margin) == 0 else out
