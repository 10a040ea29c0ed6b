"""Geometric path planning of lecture 2.4, "Bahnplanung" (ROS-free core).

Every planner has the signature ``plan(map, start, goal, robot_radius, **options)
-> PlanResult`` (see :mod:`.common`); :data:`PLANNERS` maps their names to them.

* ``visibility`` - visibility graph + A* (shortest path), :mod:`.visibility`
* ``visibility_dfs`` - depth-first search on the visibility graph, :mod:`.roadmap_dfs`
* ``voronoi`` - sampled Voronoi diagram with retraction, :mod:`.voronoi`
* ``cells_exact`` - vertical (trapezoidal) decomposition, :mod:`.cells_exact`
* ``grid`` / ``quadtree`` - approximate cell decomposition, :mod:`.cells_grid`
* ``potential`` - potential method with gradient descent, :mod:`.potential`
"""
from __future__ import annotations

from typing import Callable

from rki_mobile.core.planning import cells_exact, cells_grid, potential, roadmap_dfs, visibility, voronoi
from rki_mobile.core.planning.common import PlanResult, check_query
from rki_mobile.core.planning.polygon_map import GrownMap, PolygonMap, random_polygon_field

__all__ = ["PLANNERS", "PlanResult", "PolygonMap", "GrownMap", "check_query", "random_polygon_field"]

PLANNERS: dict[str, Callable[..., PlanResult]] = {
    "visibility": visibility.plan,
    "visibility_dfs": roadmap_dfs.plan,
    "voronoi": voronoi.plan,
    "cells_exact": cells_exact.plan,
    "grid": cells_grid.plan_grid,
    "quadtree": cells_grid.plan_quadtree,
    "potential": potential.plan,
}
"""Planner name -> ``plan(map, start, goal, robot_radius, **options)``."""
