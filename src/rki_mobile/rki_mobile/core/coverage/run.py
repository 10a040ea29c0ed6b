"""One coverage run of a robot driving a plan: progress, obstacles found in the scans, replans (lecture 2.4; no ROS).

The planners of this package plan the cells; a robot that drives the plan
needs more: which cells its footprint has passed (the lecture's memory of
driven cells), which cells its laser finds blocked that the map did not know
(the unknown mode of Henrich & Graf, judged while driving, not at a stop in
every cell), and a replan from its own cell with the driven cells critical
when a cell still to come turns out blocked. :class:`CoverageRun` holds that
state; ``coverage_node`` feeds it poses and scans, and a replay of a bag can
feed it the same messages without ROS.

Scans are judged from the robot's cell with :func:`henrich_graf.scan_reading`
(a neighbour square with at least two beam ends is seen blocked, one that
beams cross is seen free); beam ends within ``explained`` of the known map are
left out (the map explains them, and a pose a little off would turn them into
false obstacles next to the walls). Readings are counted per cell; a cell not
yet driven that is seen blocked at least twice and more often blocked than
free is taken as blocked.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from rki_mobile.core.coverage import henrich_graf
from rki_mobile.core.coverage.grid import BLOCKED, FREE, CoverageGrid, reachable
from rki_mobile.core.coverage.henrich_graf import CoveragePlan, scan_reading
from rki_mobile.core.coverage.metrics import CoverageMetrics, evaluate
from rki_mobile.core.coverage.waypoints import plan_waypoints
from rki_mobile.core.errors import InvalidInput
from rki_mobile.core.planning import PolygonMap

__all__ = ["RunConfig", "ScanResult", "CoverageRun", "RUNNING", "DONE", "FAILED"]

RUNNING, DONE, FAILED = "running", "done", "failed"


@dataclass(frozen=True)
class RunConfig:
    """Parameters of a run.

    Attributes:
        reach_tolerance: Distance at which a waypoint counts as passed [m] (the last: at most 0.1 m).
        waypoint_margin: Waypoints keep r + this from the map's walls and obstacles [m].
        max_replans: Replans after discovered obstacles [1]; one more discovery fails the run.
        explained: Beam ends this close to the known map are explained by it [m].
        found_resolution: Raster of the unexplained beam ends the waypoints keep off [m].
    """

    reach_tolerance: float = 0.3
    waypoint_margin: float = 0.15
    max_replans: int = 30
    explained: float = 0.05
    found_resolution: float = 0.05

    def __post_init__(self) -> None:
        for name in ("reach_tolerance", "explained", "found_resolution"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v > 0.0):
                raise InvalidInput(f"{name} must be positive and finite, got {v}")
        if not (math.isfinite(self.waypoint_margin) and self.waypoint_margin >= 0.0):
            raise InvalidInput(f"waypoint_margin must be >= 0 and finite, got {self.waypoint_margin}")
        if self.max_replans < 0:
            raise InvalidInput(f"max_replans must be >= 0, got {self.max_replans}")


@dataclass
class ScanResult:
    """What one scan told the run.

    Attributes:
        blocked: Cells newly taken as blocked (a replan is due when not empty).
        front_gap: Distance from the footprint to the nearest unexplained hit within +-40 deg ahead [m]
            (inf: none); None when the scan was not judged (no run, robot not in a FREE cell).
    """

    blocked: list = field(default_factory=list)
    front_gap: float | None = None


class CoverageRun:
    """The state of driving one coverage plan.

    Args:
        region: Name of the region covered.
        grid: The footprint grid the plan was made on.
        pmap: The room's polygon map the grid was built from (walls, known obstacles).
        plan: The cell plan.
        start: Start point of the plan [m].
        config: Run parameters.
    """

    def __init__(self, region: str, grid: CoverageGrid, pmap: PolygonMap, plan: CoveragePlan,
                 start: tuple[float, float], config: RunConfig = RunConfig()) -> None:
        self.region, self.config = region, config
        self.grid, self.pmap, self.plan = grid, pmap, plan
        self.target = reachable(grid, grid.start_cell(start))
        self.metrics: CoverageMetrics = evaluate(plan, self.target)
        self.unreachable = grid.n_free - int(np.count_nonzero(self.target))
        self.covered = np.zeros(grid.shape, dtype=bool)
        self.state = RUNNING
        self.driven = 0.0
        self.last: tuple[float, float] | None = None
        self.n_blocked = np.zeros(grid.shape, dtype=np.int64)   # readings per cell
        self.n_free = np.zeros(grid.shape, dtype=np.int64)
        self.replans = 0
        self.discovered = 0
        self.centres = grid.centres()
        self.found_points: set[tuple[int, int]] = set()
        self.set_plan(plan)    # waypoints; next (first not yet passed) and drive_index (a direct drive's) = 1

    # ------------------------------------------------------------------ plan
    def set_plan(self, plan: CoveragePlan) -> None:
        """Take ``plan``: its driving waypoints (corner fills, kept off walls and found obstacles) from the first."""
        self.plan = plan
        pts = plan_waypoints(plan, self.pmap, margin=self.config.waypoint_margin)
        pts = self._keep_off_found(pts, self.grid.robot_radius + self.config.waypoint_margin)
        self.waypoints, self.next, self.drive_index = pts, 1, 1

    def _keep_off_found(self, pts: np.ndarray, need: float) -> np.ndarray:
        """Push waypoints to ``need`` [m] from the obstacle points found in the scans (not in the map)."""
        if not self.found_points or not len(pts):
            return pts
        obs = np.array(sorted(self.found_points), dtype=float) * self.config.found_resolution
        pts = pts.copy()
        for _ in range(4):
            d = np.hypot(pts[:, None, 0] - obs[None, :, 0], pts[:, None, 1] - obs[None, :, 1])
            k = np.argmin(d, axis=1)
            dmin = d[np.arange(len(pts)), k]
            low = dmin < need
            if not np.any(low):
                break
            away = (pts[low] - obs[k[low]]) / np.maximum(dmin[low], 1e-9)[:, None]
            pts[low] = obs[k[low]] + away * need
        return pts

    # ------------------------------------------------------------------ progress
    def on_pose(self, x: float, y: float) -> bool:
        """Count the cells whose centre the footprint at (x, y) covers; True when this pose ended the run."""
        if self.state != RUNNING:
            return False
        near = np.hypot(self.centres[..., 0] - x, self.centres[..., 1] - y) <= self.grid.robot_radius
        self.covered |= near & self.target
        if self.last is not None:
            self.driven += math.hypot(x - self.last[0], y - self.last[1])
        self.last = (x, y)
        wps, k, tol = self.waypoints, self.next, self.config.reach_tolerance
        for j in range(k, min(k + 6, len(wps))):   # in order; a corner cut short may be skipped
            if math.hypot(x - wps[j][0], y - wps[j][1]) < (tol if j + 1 < len(wps) else min(tol, 0.1)):
                self.next = k = j + 1
        if np.all(self.covered[self.target]) or k >= len(wps) or self.drive_index >= len(wps):
            self.state = DONE
            return True
        return False

    def counts(self) -> dict[str, float]:
        """Cells reachable, covered, blocked (mapped and discovered), unreachable; distance driven [m]."""
        return {"reachable": int(self.metrics.reachable_cells),
                "covered": int(np.count_nonzero(self.covered & self.target)),
                "blocked": int(np.count_nonzero(self.grid.state == BLOCKED)),
                "unreachable": int(self.unreachable), "driven": float(self.driven)}

    # ------------------------------------------------------------------ scans
    def on_scan(self, origin: tuple[float, float], robot: tuple[float, float, float], angles: np.ndarray,
                ranges: np.ndarray) -> ScanResult:
        """Judge one scan taken at ``origin`` (the laser) with the robot at ``robot`` = (x, y, yaw).

        Args:
            origin: Laser position in the map frame [m].
            robot: Robot pose (x, y, yaw) at the scan's stamp [m, m, rad].
            angles: Beam directions in the map frame [rad].
            ranges: Ranges [m]; inf or NaN for no return (invalid beams are the caller's to set to inf).

        Returns:
            The newly blocked cells (replan with :meth:`replan`) and the free gap ahead.
        """
        if self.state != RUNNING:
            return ScanResult()
        x, y, yaw = robot
        grid = self.grid
        cell = grid.cell_of((x, y))
        if cell is None or grid.state[cell] != FREE:
            return ScanResult()
        ranges = np.array(ranges, dtype=float)
        fin = np.isfinite(ranges)
        ends = np.column_stack((origin[0] + ranges[fin] * np.cos(angles[fin]),
                                origin[1] + ranges[fin] * np.sin(angles[fin])))
        explained = np.zeros(len(ranges), dtype=bool)
        explained[np.flatnonzero(fin)] = self.pmap.clearance(ends) < self.config.explained
        ranges[explained] = np.nan
        rel = (angles[fin] - yaw + math.pi) % (2 * math.pi) - math.pi
        front = ~explained[fin] & (np.abs(rel) < math.radians(40))
        gap = float(np.min(ranges[np.flatnonzero(fin)][front])) - grid.robot_radius if np.any(front) else math.inf
        if len(self.found_points) < 20000:   # unexplained hits on a raster: the waypoints keep off them
            res = self.config.found_resolution
            self.found_points.update(map(tuple, np.round(ends[~explained[fin]] / res).astype(int).tolist()))
        reading = scan_reading(grid, cell, origin, angles, ranges)
        for q in reading.blocked:
            self.n_blocked[q] += 1
        for q in reading.free:
            self.n_free[q] += 1
        new = [q for q in reading.blocked if grid.state[q] == FREE and not self.covered[q] and q != cell
               and self.n_blocked[q] >= 2 and self.n_blocked[q] > self.n_free[q]]
        return ScanResult(new, gap)

    def on_laser(self, robot: tuple[float, float, float], laser_mount: tuple[float, float, float],
                 ranges, angle_min: float, angle_increment: float, range_min: float,
                 range_max: float) -> ScanResult:
        """:meth:`on_scan` for a laser scan as it comes (sensor_msgs/LaserScan fields).

        Args:
            robot: Robot pose (x, y, yaw) at the scan's stamp [m, m, rad].
            laser_mount: Laser position and yaw in the robot frame [m, m, rad].
            ranges: Ranges [m]; values outside [range_min, range_max] (and NaN) are no return.
            angle_min, angle_increment: Beam angles in the laser frame [rad].
            range_min, range_max: Valid range interval [m].
        """
        x, y, yaw = robot
        mx, my, myaw = laser_mount
        c, s = math.cos(yaw), math.sin(yaw)
        r = np.asarray(ranges, dtype=float)
        angles = yaw + myaw + angle_min + angle_increment * np.arange(len(r))
        with np.errstate(invalid="ignore"):
            r = np.where((r >= range_min) & (r <= range_max), r, np.inf)
        return self.on_scan((x + c * mx - s * my, y + s * mx + c * my), robot, angles, r)

    # ------------------------------------------------------------------ replanning
    def replan(self, cells: list, here: tuple[int, int]) -> bool:
        """Mark ``cells`` blocked and plan the rest from cell ``here``, the driven cells critical.

        Returns:
            True with a new plan (:attr:`plan`, :attr:`waypoints`); False when ``max_replans`` was
            exhausted: the run has failed.
        """
        grid = self.grid
        state = np.array(grid.state)
        for q in cells:
            state[q] = BLOCKED
        state.setflags(write=False)
        grid2 = CoverageGrid(grid.origin, grid.cell_size, grid.robot_radius, state, grid.region, grid.margin)
        self.grid = grid2
        self.discovered += len(cells)
        self.target &= state == FREE
        if self.replans >= self.config.max_replans:
            self.state = FAILED
            return False
        self.replans += 1
        plan = henrich_graf.plan(grid2, tuple(grid2.centre(here)), covered=self.covered)
        target = reachable(grid2, here) | (self.covered & (state == FREE))
        self.unreachable = grid2.n_free - int(np.count_nonzero(target))
        self.target = target
        self.metrics = evaluate(plan, target)
        self.set_plan(plan)
        return True

    @property
    def cells_to_go(self) -> int:
        """Reachable cells not yet driven."""
        return int(np.count_nonzero(self.target & ~self.covered))
