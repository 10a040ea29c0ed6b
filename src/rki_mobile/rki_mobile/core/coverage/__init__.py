"""Area-covering path planning of lecture 2.4, "Flächenabdeckung" (ROS-free core).

* :mod:`.grid` - the footprint grid over a polygonal region, the move rule, reachability;
* :mod:`.henrich_graf` - the rules of Henrich & Graf with the memory of critical
  cells and the potential-method escape, for a known or an unknown map (laser
  readings weighed per cell, marks revisable, final check);
* :mod:`.boustrophedon` - the back-and-forth sweep on the same grid (baseline);
* :mod:`.boundary` - the boundary pass: loops along the walls and every obstacle at
  clearance r + c that sweep the strip the cells leave out;
* :mod:`.waypoints` - driving waypoints of a cell plan (corner fill, clearance);
* :mod:`.metrics` - coverage, length ratio, repeats, turns, escapes, swept and sweepable area;
* :mod:`.run` - one run of a robot driving a plan: progress, obstacles judged in its scans, replans.

A coverage run for a robot: ``henrich_graf.plan`` (cells), ``waypoints.plan_waypoints``
(drive them), then ``boundary.boundary_pass`` from the last waypoint (drive the loops).
"""
from __future__ import annotations

from rki_mobile.core.coverage import boundary, boustrophedon, henrich_graf, metrics, run, waypoints
from rki_mobile.core.coverage.boundary import BoundaryLoop, BoundaryPass, boundary_pass
from rki_mobile.core.coverage.grid import (BLOCKED, FREE, OUTSIDE, CoverageGrid, EmptyRegion, RegionTooSmall,
                                           StartCellBlocked, build_grid, reachable)
from rki_mobile.core.coverage.henrich_graf import (CoveragePlan, Escape, SensorModel, SensorReading,
                                                   neighbour_sensor, scan_reading, scan_sensor)
from rki_mobile.core.coverage.metrics import CoverageMetrics, evaluate
from rki_mobile.core.coverage.waypoints import plan_waypoints

__all__ = ["FREE", "BLOCKED", "OUTSIDE", "BoundaryLoop", "BoundaryPass", "CoverageGrid", "CoveragePlan",
           "CoverageMetrics", "Escape", "EmptyRegion", "RegionTooSmall", "SensorModel", "SensorReading",
           "StartCellBlocked", "boundary", "boundary_pass", "boustrophedon", "build_grid", "evaluate",
           "henrich_graf", "metrics", "neighbour_sensor", "plan_waypoints", "reachable", "run", "scan_reading",
           "scan_sensor", "waypoints"]
