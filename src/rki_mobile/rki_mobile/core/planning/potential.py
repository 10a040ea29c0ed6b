"""The potential method with gradient descent (lecture 2.4, "Potential-Verfahren").

Lecture 2.4: the robot, a massless particle, is pulled into the global minimum
of V_ges = V_an + V_ab with

    V_an(x) = 1/2 ζ ||x - x_B||^2,
    V_ab(x) = 1/2 η (1/d(x) - 1/d_0)^2  for d(x) <= d_0, else 0,

    F_an = -grad V_an = -ζ (x - x_B),
    F_ab = -grad V_ab = η (1/d(x) - 1/d_0) (1/d(x)^2) grad d(x)  for d(x) <= d_0,

and the path is found by gradient search x_{i+1} = x_i - h grad V_ges(x_i).
d(x) is the distance to the obstacles; for a robot of radius r this module uses
d(x) = clearance(x) - r (the distance to the grown obstacles), with
grad d(x) = (x - p*) / ||x - p*||, p* the nearest boundary point. The lecture
names the drawback: the descent can get stuck in a local minimum. It is
detected here when the gradient vanishes away from the goal, or when the
distance to the goal has not improved by ``min_progress`` within ``window``
steps, and raised as :class:`LocalMinimum` with the position.

Two safeguards not in the lecture formula, both stated as options: a step is
limited to ``max_step`` [m] and to half the current d(x), so that a discrete
step can never jump into or across an obstacle.
"""
from __future__ import annotations

import math
import time
from typing import Any, Sequence

import numpy as np

from rki_mobile.core.errors import InvalidInput, LocalMinimum
from rki_mobile.core.planning.common import PlanResult, check_query, make_result
from rki_mobile.core.planning.polygon_map import PolygonMap

__all__ = ["plan", "potential", "gradient"]


def potential(pmap: PolygonMap, x: np.ndarray, goal: np.ndarray, robot_radius: float,
              zeta: float = 1.0, eta: float = 1.0, d0: float = 1.0) -> np.ndarray:
    """V_ges = V_an + V_ab at points x (lecture 2.4).

    Args:
        pmap: The map.
        x: Points, shape (P, 2) [m].
        goal: x_B, shape (2,) [m].
        robot_radius: r [m]; d(x) = clearance(x) - r.
        zeta: ζ [1/s^2 per unit mass, here 1/m^0 scaling: V in m^2 for ζ = 1].
        eta: η [m^4 scaling of V_ab so that V is in m^2].
        d0: Range d_0 of the repulsion [m].

    Returns:
        Potential, shape (P,); infinite where d(x) <= 0.
    """
    p = np.asarray(x, dtype=float).reshape(-1, 2)
    d = pmap.signed_clearance(p) - robot_radius
    v_an = 0.5 * zeta * np.sum((p - goal) ** 2, axis=1)
    with np.errstate(divide="ignore"):
        v_ab = np.where(d <= d0, 0.5 * eta * (1.0 / np.maximum(d, 1e-300) - 1.0 / d0) ** 2, 0.0)
    return np.where(d > 0, v_an + v_ab, np.inf)


def gradient(pmap: PolygonMap, x: np.ndarray, goal: np.ndarray, robot_radius: float,
             zeta: float = 1.0, eta: float = 1.0, d0: float = 1.0) -> tuple[np.ndarray, float]:
    """grad V_ges at one point x (lecture 2.4) and d(x).

    Args:
        pmap: The map.
        x: Point, shape (2,) [m] (outside the grown obstacles).
        goal: x_B, shape (2,) [m].
        robot_radius: r [m].
        zeta: ζ of V_an.
        eta: η of V_ab.
        d0: d_0 [m].

    Returns:
        (grad V_ges, shape (2,) [m]; d(x) [m]).
    """
    dist, near = pmap.nearest_boundary(x.reshape(1, 2))
    d = float(dist[0]) - robot_radius
    g = zeta * (x - goal)
    if d <= d0 and dist[0] > 0:
        grad_d = (x - near[0]) / dist[0]
        g = g - eta * (1.0 / d - 1.0 / d0) / (d * d) * grad_d
    return g, d


def plan(pmap: PolygonMap, start: Sequence[float], goal: Sequence[float], robot_radius: float,
         zeta: float = 1.0, eta: float = 0.05, d0: float = 0.6, h: float = 0.1,
         max_step: float = 0.1, goal_tol: float = 0.05, max_iter: int = 20000,
         window: int = 60, min_progress: float = 0.02, grad_tol: float = 1e-6,
         **_unused: Any) -> PlanResult:
    """Gradient descent x_{i+1} = x_i - h grad V_ges(x_i) from A to B (lecture 2.4).

    Args:
        pmap: The map.
        start: x_0 = A (x, y) [m].
        goal: x_B = B (x, y) [m].
        robot_radius: r [m].
        zeta: ζ, scale of the attraction [1].
        eta: η, scale of the repulsion [m^4] (V in m^2).
        d0: Range of the repulsion d_0 [m].
        h: Step factor [1] (step = h * grad V, grad V in m).
        max_step: Longest step [m].
        goal_tol: The goal counts as reached within this distance [m].
        max_iter: Most steps [1].
        window: Steps over which progress towards the goal is required [1].
        min_progress: Least improvement of the best goal distance per window [m].
        grad_tol: Gradient norm below which the descent has stopped [m].

    Returns:
        The descent path, ending exactly at B.

    Raises:
        InvalidInput, StartBlocked, GoalBlocked: See :func:`check_query`; also bad options.
        LocalMinimum: The descent stopped away from the goal (position in the message).
    """
    a, b = check_query(pmap, start, goal, robot_radius)
    for name, val in (("zeta", zeta), ("eta", eta), ("d0", d0), ("h", h), ("max_step", max_step),
                      ("goal_tol", goal_tol), ("min_progress", min_progress)):
        if not (math.isfinite(val) and val > 0):
            raise InvalidInput(f"{name} must be finite and > 0, got {val}")
    if int(max_iter) < 1 or int(window) < 1:
        raise InvalidInput(f"max_iter and window must be >= 1, got {max_iter}, {window}")
    t0 = time.perf_counter()
    r = float(robot_radius)
    x = a.copy()
    pts = [x.copy()]
    best = float(np.hypot(*(x - b)))
    best_at = 0
    reason = ""
    for i in range(int(max_iter)):
        dist_goal = float(np.hypot(*(x - b)))
        if dist_goal <= goal_tol:
            pts.append(b.copy())
            return make_result(pmap, np.array(pts), {"iterations": i, "time_s": time.perf_counter() - t0})
        g, d = gradient(pmap, x, b, r, zeta, eta, d0)
        gn = float(np.hypot(*g))
        if gn < grad_tol:
            reason = f"the gradient vanished (|grad V| = {gn:.2e} m)"
            break
        step = h * gn
        limit = min(max_step, 0.5 * d) if d > 0 else 0.0
        if limit <= 0.0:
            reason = "the descent reached the grown obstacle boundary"
            break
        x = x - (min(step, limit) / gn) * g
        pts.append(x.copy())
        dg = float(np.hypot(*(x - b)))
        if dg < best - min_progress:
            best, best_at = dg, i
        elif i - best_at >= window:
            reason = (f"no progress towards the goal for {window} steps "
                      f"(best distance {best:.3f} m)")
            break
    else:
        reason = f"max_iter = {max_iter} steps were used up"
    dg = float(np.hypot(*(x - b)))
    raise LocalMinimum(f"potential method stuck in a local minimum at ({x[0]:.3f}, {x[1]:.3f}), "
                       f"{dg:.3f} m from the goal ({b[0]:.3f}, {b[1]:.3f}): {reason}",
                       position=(float(x[0]), float(x[1])), distance_to_goal=dg,
                       iterations=len(pts) - 1, path=np.array(pts))
