"""Area-covering path planning of lecture 2.4, "Flächenabdeckung" (ROS-free core).

* :mod:`.grid` - the footprint grid over a polygonal region, the move rule, reachability;
* :mod:`.henrich_graf` - the rules of Henrich & Graf with the memory of critical
  cells and the potential-method escape, for a known or an unknown map;
* :mod:`.boustrophedon` - the back-and-forth sweep on the same grid (baseline);
* :mod:`.metrics` - coverage, length ratio, repeats, turns, escapes, swept area.
"""
from __future__ import annotations

from rki_mobile.core.coverage import boustrophedon, henrich_graf, metrics
from rki_mobile.core.coverage.grid import (BLOCKED, FREE, OUTSIDE, CoverageGrid, EmptyRegion, RegionTooSmall,
                                           StartCellBlocked, build_grid, reachable)
from rki_mobile.core.coverage.henrich_graf import CoveragePlan, Escape, SensorModel, neighbour_sensor
from rki_mobile.core.coverage.metrics import CoverageMetrics, evaluate

__all__ = ["FREE", "BLOCKED", "OUTSIDE", "CoverageGrid", "CoveragePlan", "CoverageMetrics", "Escape",
           "EmptyRegion", "RegionTooSmall", "SensorModel", "StartCellBlocked", "boustrophedon", "build_grid",
           "evaluate", "henrich_graf", "metrics", "neighbour_sensor", "reachable"]
