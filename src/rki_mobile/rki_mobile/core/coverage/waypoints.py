"""Waypoints for driving a cell coverage plan (lecture 2.4) with a disc robot.

A plan (:class:`.henrich_graf.CoveragePlan`) is a sequence of cell centres. A
robot that follows them turning on the spot sweeps, along a straight run, a
band of width 2 r = s that covers the cells exactly; where the path turns
90 deg in a cell, the outer corner of that cell stays unswept (an area of
(1 - pi / 4) (s / 2)^2 for 2 r = s), and the turns of a spiral leave a
diagonal row of such holes. :func:`plan_waypoints` makes driving waypoints:

* corner fill: at a 90-deg turn from direction u to v in cell c, when the two
  cells on the outer side of the turn (c + u and c - v) are free in the plan's
  memory, the robot drives from the centre towards the outer corner K of the
  cell until its disc reaches K (a spike of length s / sqrt(2) - r) and back;
  the disc then stays inside the squares of c, c + u and c - v and touches the
  square of the outer diagonal cell at K only;
* clearance (with a map): every point is pushed away from the nearest
  boundary to at least r + margin (slack for a real controller);
* points on a straight line are dropped.
"""
from __future__ import annotations

import math

import numpy as np

from rki_mobile.core.coverage.henrich_graf import CoveragePlan
from rki_mobile.core.errors import InvalidInput
from rki_mobile.core.planning.polygon_map import PolygonMap

__all__ = ["plan_waypoints", "corner_fills"]


def corner_fills(plan: CoveragePlan) -> list[tuple[int, np.ndarray]]:
    """The spikes of the corner fill: (index into plan.cells of the turning cell, spike end (2,) [m]).

    Args:
        plan: The plan; its ``memory_blocked`` tells which cells are free.

    Returns:
        One entry per 90-deg turn whose two outer side cells are free, in path order.
    """
    g = plan.grid
    s, r = g.cell_size, g.robot_radius
    length = s / math.sqrt(2.0) - r
    c = plan.cells
    out: list[tuple[int, np.ndarray]] = []
    if length <= 1e-9 or len(c) < 3:
        return out
    free = ~plan.memory_blocked & g.free
    for i in range(1, len(c) - 1):
        u, v = c[i] - c[i - 1], c[i + 1] - c[i]
        if np.abs(u).sum() != 1 or np.abs(v).sum() != 1 or int(u @ v) != 0:
            continue
        a, b = tuple(c[i] + u), tuple(c[i] - v)
        if not (g.inside(a) and g.inside(b) and free[a] and free[b]):
            continue
        d = np.array([u[1] - v[1], u[0] - v[0]], dtype=float)  # (x, y) towards the outer corner
        out.append((i, g.centre(tuple(c[i])) + length * d / np.hypot(*d)))
    return out


def plan_waypoints(plan: CoveragePlan, pmap: PolygonMap | None = None, margin: float = 0.03,
                   corner_fill: bool = True) -> np.ndarray:
    """Driving waypoints of a cell plan: cell centres, corner fill, clearance, collinear points dropped.

    Args:
        plan: The plan.
        pmap: The map to keep clearance from (e.g. the known map, or the true map in a
            simulation); None: no pushing.
        margin: Points are pushed to at least r + margin from the nearest boundary of
            ``pmap`` [m] (r = the grid's robot radius).
        corner_fill: Add the corner-fill spikes (see the module docstring).

    Returns:
        Waypoints (N, 2) [m]; the first is the start cell's centre (pushed).

    Raises:
        InvalidInput: A negative or non-finite margin.
    """
    if not (math.isfinite(margin) and margin >= 0):
        raise InvalidInput(f"margin must be finite and >= 0 [m], got {margin}")
    base = plan.points.astype(float)
    if corner_fill:
        rows: list[np.ndarray] = []
        fills = dict(corner_fills(plan))
        for i, p in enumerate(base):
            rows.append(p[None, :])
            if i in fills:
                rows.append(np.vstack((fills[i], p)))
        pts = np.vstack(rows)
    else:
        pts = base.copy()
    if pmap is not None:
        need = plan.grid.robot_radius + margin
        for _ in range(6):
            dist, near = pmap.nearest_boundary(pts)
            low = dist < need - 1e-9
            if not np.any(low):
                break
            away = (pts[low] - near[low]) / np.maximum(dist[low], 1e-9)[:, None]
            pts[low] = near[low] + away * need
    keep = np.ones(len(pts), dtype=bool)
    keep[1:] = np.hypot(*np.diff(pts, axis=0).T) > 1e-9
    pts = pts[keep]
    if len(pts) > 2:
        d1, d2 = pts[1:-1] - pts[:-2], pts[2:] - pts[1:-1]
        turn = np.abs(d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0]) > 1e-9 * np.hypot(*d1.T) * np.hypot(*d2.T)
        back = (d1 * d2).sum(axis=1) < 0
        pts = pts[np.r_[True, turn | back, True]]
    return pts
