#!/usr/bin/env python3
"""Benchmark of area-covering path planning, lecture 2.4 (Henrich & Graf vs boustrophedon).

Rooms: the coverage world's Office and Storeroom and six rooms of the
lecture building (both floors). Each room is covered on its own with its door
closed (the room rectangle is the region and the map bounds). Grid: cells of
the robot's footprint, 0.5 m for the robot radius 0.25 m, anchored at the
room's lower-left corner; a cell is FREE only if its square is obstacle-free.
The start is the lowest-left FREE cell of the largest connected part, heading +y.

Per room, in the same run:

* Henrich & Graf, known map: the grid of the mapped obstacles; coverage
  against the cells reachable on that grid.
* Henrich & Graf, unknown map: the prior grid knows only the room; at every
  cell reached the simulator's laser model (rki_sim_bridge LaserModel, 1 deg,
  0.01 m noise, two half scans = the robot turns on the spot) scans the true
  world incl. unmapped obstacles. ``henrich_graf.scan_reading`` judges the eight
  neighbours: blocked if at least MIN_HITS = 2 beams end inside a neighbour's
  square or on its near face (within 0.03 m), free if none does and at least
  3 beams cross it; a diagonal whose side cells are not both seen free gets no
  free verdict and needs deep hits. The planner counts blocked and free readings
  per cell (a mark is revised when later readings see the cell free, the robot
  never enters a cell its current reading calls blocked) and ends with a check
  of cells blocked by a single net reading. Coverage against the cells
  reachable on the true grid. ``unknown_single_beam`` repeats this with
  MIN_HITS = 1 (every single short range is a blocked reading): what the
  revision of marks by later readings achieves on its own.
* Boustrophedon on the known grid (the baseline).
* Boundary pass (``core.coverage.boundary.boundary_pass``): after the
  unknown-mode cell coverage the robot follows the boundary of its free space -
  the room walls, the mapped obstacles and the obstacles it discovered (its laser
  hits farther than HIT_FILTER = 0.05 m from the mapped boundary, here the
  unmapped chair) - at clearance r + BOUNDARY_CLEARANCE = 0.26 m, so the
  footprint sweeps the strip that the cell centres leave out.
* Driven: the unknown-mode plan and then the boundary pass are driven in the
  core MobileSim (seed 3, default motion; the unused sensors sample on demand)
  by a follower on GROUND TRUTH pose (not the EKF): turn on the spot to
  HEADING_TOL = 0.05 rad, then drive along the segment with a cross-track
  correction. The cell waypoints (``core.coverage.waypoints.plan_waypoints``) are
  the cell centres with the corner fill (a short spike into the outer corner of a
  90-deg turn whose outer cells are free; a disc of r = s / 2 leaves that corner
  unswept otherwise), pushed to at least r + 0.03 m clearance (the simulator stops
  a translation at contact). Swept area: raster points of the room minus all
  obstacles within r of the driven ground-truth trajectory.

Driven figures (per room and pooled over the free area of all rooms):

* ``driven_coverage``: swept / free raster points on the 0.05 m raster (the
  issue's headline key, cell plan + boundary pass); ``driven_coverage_cells_only``:
  the same for the cell plan alone (what the bench measured before the pass).
* ``sweepable_fraction``: the share of the free area that a disc of radius r can
  sweep at all while keeping the margin m = BOUNDARY_CLEARANCE: points within r
  of a configuration with clearance >= r + m that is connected to the start
  (``metrics.sweepable_raster``). Room corners, gaps narrower than 2 (r + m) and
  the strip closer than m to every boundary lie outside it.
  ``driven_coverage_of_sweepable``: swept / sweepable points, i.e. how much of
  what is physically possible the drive gets. ``sweepable_fraction_margin_0`` /
  ``_margin_0.03``: the bound for a robot that may touch the walls, and for the
  0.03 m margin of the cell waypoints (without a closer pass the plan cannot beat it).
* ``driven_coverage_of_cells``, ``cell_area_fraction``: swept share of the area of
  the reachable FREE cells, and that area's share of the free area.
* ``*_fine``: the driven and sweepable shares on a FINE_RASTER = 0.01 m raster.
  The 0.05 m raster cannot see the strip of width m along the walls (its first
  points lie 0.025 m from a wall, so any pass with m < 0.025 m counts the strip
  as swept); the 0.01 m raster resolves it. ``unresolved_strip_fraction``
  (m times the loop length over the free area) estimates that strip.

Why m = 0.01 m: a driving margin m costs about m times the boundary length
(~0.8 % of the free area per cm here). With m = 0.02 m the headline on the 0.05 m
raster still reaches 0.99, but on the fine raster the sweepable bound itself is
below 0.98 (0.979); with 0.01 m both the headline and the fine figure pass.
Following a wall at 1 cm is what wall-following coverage robots do with their
side sensors; here the follower runs on ground truth without slip, and
``bumper_contact_samples`` counts any contact.

Usage (from the repository root)::

    .venv/bin/python bench/coverage.py

Prints a table, writes bench/results/coverage.json, coverage_office.png
(like lecture pictures 1-4, the last panel with the boundary pass on the known
map), coverage_rooms.png (unknown-mode plan and boundary pass per room) and
coverage_swept.png (swept, sweepable-but-missed and unsweepable free area).
"""
from __future__ import annotations

import datetime
import json
import math
import platform
import sys
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
for pkg in ("rki_mobile", "rki_sim_bridge"):
    try:
        __import__(pkg)
    except ImportError:
        sys.path.insert(0, str(REPO / "src" / pkg))
sys.path.insert(0, str(Path(__file__).resolve().parent))

from _png import Canvas, hstack, save_png  # noqa: E402
from rki_mobile.core.coverage import boundary, boustrophedon, henrich_graf  # noqa: E402
from rki_mobile.core.coverage.grid import BLOCKED, OUTSIDE, CoverageGrid, build_grid, reachable  # noqa: E402
from rki_mobile.core.coverage.henrich_graf import CoveragePlan  # noqa: E402
from rki_mobile.core.coverage.waypoints import plan_waypoints  # noqa: E402
from rki_mobile.core.coverage.metrics import CoverageMetrics, evaluate, sweepable_raster, swept_raster  # noqa: E402
from rki_mobile.core.planning.polygon_map import PolygonMap  # noqa: E402
from rki_sim_bridge.core.geometry import Pose2D  # noqa: E402
from rki_sim_bridge.core.sensors import (EncoderConfig, GyroConfig, LandmarkConfig, LaserConfig,  # noqa: E402
                                         LaserModel, SonarConfig)
from rki_sim_bridge.core.sim import BumperSample, MobileSim, SimConfig  # noqa: E402
from rki_sim_bridge.core.world import World, load_world  # noqa: E402

OUT = REPO / "bench" / "results"
# the drive uses ground truth and the bumper only: the other sensors sample on demand (rate 0), which
# leaves the motion of the default configuration unchanged and saves their ray casting
SIM_CONFIG = SimConfig(seed=3, encoders=EncoderConfig(rate_hz=0.0), gyro=GyroConfig(rate_hz=0.0),
                       laser=LaserConfig(rate_hz=0.0), sonar=SonarConfig(rate_hz=0.0),
                       landmarks=LandmarkConfig(rate_hz=0.0))
ROBOT_RADIUS = 0.25
CELL = 0.5
WAYPOINT_MARGIN = 0.03
MARGIN = 0.03  # [m] grid safety margin: passages narrower than about 2 (r + MARGIN) are blocked
RASTER = 0.05
FINE_RASTER = 0.01  # [m] the check raster of the _fine figures (resolves the strip of BOUNDARY_CLEARANCE)
MIN_HITS = 2  # beams that must end in a cell square to call it blocked (scan_reading)
BOUNDARY_CLEARANCE = 0.01  # [m] margin c of the boundary pass: it keeps r + c from every boundary
HIT_FILTER = 0.05  # [m] laser hits farther than this from the mapped boundary are discovered obstacles
HEADING_TOL = 0.05  # [rad] the follower turns on the spot until the heading error is below this
CORNER_FILL = True  # spikes into the outer corner of 90-deg turns (waypoints.plan_waypoints)
ROOMS = [("coverage_world", "Office"), ("coverage_world", "Storeroom"),
         ("lecture_building", "Room12"), ("lecture_building", "Lobby1"), ("lecture_building", "Kitchen1"),
         ("lecture_building", "Room21"), ("lecture_building", "Room24"), ("lecture_building", "Lab29")]
TARGETS = {"coverage_known": (">=", 1.0), "coverage_unknown": (">=", 0.99), "length_ratio": ("<=", 1.15),
           "driven_coverage": (">=", 0.98)}


# ------------------------------------------------------------------------------ maps
def _inside_box(poly: tuple, box: tuple[float, float, float, float]) -> bool:
    x0, y0, x1, y1 = box
    return all(x0 - 1e-9 <= p[0] <= x1 + 1e-9 and y0 - 1e-9 <= p[1] <= y1 + 1e-9 for p in poly)


def room_maps(world: World, room: str) -> tuple[PolygonMap, PolygonMap, np.ndarray, int]:
    """(mapped map, true map incl. unmapped obstacles, room polygon, floor) of one room.

    The room's bounding box is the map's bounds (walls with the door closed); obstacles
    must lie inside it (all do in these worlds; one that does not raises).
    """
    reg = world.region(room)
    box = reg.bbox
    mapped = [o.polygon for o in world.obstacles if o.floor == reg.floor and _overlaps(o.polygon, box)]
    unmapped = [o.polygon for o in world.unmapped_obstacles if o.floor == reg.floor and _overlaps(o.polygon, box)]
    for p in mapped + unmapped:
        if not _inside_box(p, box):
            raise ValueError(f"an obstacle crosses the boundary of {room}; clip it first")
    return (PolygonMap.create(box, mapped), PolygonMap.create(box, mapped + unmapped),
            np.asarray(reg.polygon, dtype=float), reg.floor)


def _overlaps(poly: tuple, box: tuple[float, float, float, float]) -> bool:
    v = np.asarray(poly)
    return bool(v[:, 0].max() > box[0] and v[:, 0].min() < box[2] and v[:, 1].max() > box[1]
                and v[:, 1].min() < box[3])


def laser_sensor(world: World, floor: int, grid: CoverageGrid, seed: int,
                 min_hits: int = MIN_HITS) -> tuple[henrich_graf.SensorModel, dict]:
    """A sensor model from the simulator's laser model: two half scans at the cell centre.

    The scan is judged by :func:`henrich_graf.scan_reading` (blocked needs ``min_hits``
    beams, free 3 beams through the square), so the planner gets blocked and free
    readings. The hit points are kept in ``count["hits"]`` (the discovered obstacles
    of the boundary pass).
    """
    cfg = LaserConfig()
    model = LaserModel(cfg, np.random.default_rng(seed))
    opaque = world.geometry(floor).opaque
    count: dict = {"scans": 0, "hits": []}

    def take_scan(x: float, y: float, heading: int) -> tuple[np.ndarray, np.ndarray]:
        th = heading * math.pi / 4
        angles, ranges = [], []
        for a in (th, th + math.pi):  # the robot turns on the spot to look behind
            ranges.append(model.measure(x, y, a, opaque))
            angles.append(a + model.beam_angles)
            count["scans"] += 1
        a, r = np.concatenate(angles), np.concatenate(ranges)
        ok = np.isfinite(r)
        count["hits"].append(np.column_stack((x + r[ok] * np.cos(a[ok]), y + r[ok] * np.sin(a[ok]))))
        return a, r
    return henrich_graf.scan_sensor(grid, take_scan, tolerance=0.03, min_hits=min_hits), count


def discovered_points(mapped: PolygonMap, hits: list[np.ndarray]) -> np.ndarray:
    """Laser hits farther than HIT_FILTER from the mapped boundary: obstacles the map lacks [m]."""
    h = np.vstack(hits) if hits else np.zeros((0, 2))
    h = h[mapped.in_bounds(h)]
    return h[mapped.signed_clearance(h) > HIT_FILTER]


# ----------------------------------------------------------------------------- driving
def waypoints(plan: CoveragePlan, truth: PolygonMap) -> np.ndarray:
    """Driving waypoints of a cell plan (``waypoints.plan_waypoints``): cell centres with corner fill,
    pushed to r + WAYPOINT_MARGIN clearance on the true map, collinear points dropped [m]."""
    return plan_waypoints(plan, truth, WAYPOINT_MARGIN, corner_fill=CORNER_FILL)


def drive(world: World, floor: int, pts: np.ndarray, dt: float = 0.02) -> dict:
    """Follow waypoints in MobileSim on ground truth: turn on the spot, then drive along the segment.

    Per segment a -> b the robot turns on the spot until its heading error is below
    HEADING_TOL, then drives with the heading of the segment corrected by the
    cross-track error (atan(4 e)), aiming at b itself in the last 0.05 m; it stops
    within 0.01 m of b. Returns the trajectory and, per waypoint, the trajectory
    index at which it was reached.
    """
    th0 = math.atan2(pts[1, 1] - pts[0, 1], pts[1, 0] - pts[0, 0]) if len(pts) > 1 else 0.0
    sim = MobileSim(world, SIM_CONFIG, start_pose=Pose2D(float(pts[0, 0]), float(pts[0, 1]), th0),
                    start_floor=floor)
    traj = [pts[0].copy()]
    reached = [0]
    contacts = 0
    stuck = 0
    v_max, w_max = 0.5, 1.5
    for a, goal in zip(pts[:-1], pts[1:]):
        seg = goal - a
        seg_len = float(np.hypot(*seg))
        tang = seg / max(seg_len, 1e-12)
        th_line = math.atan2(tang[1], tang[0])
        t_seg = 0.0
        turned = False
        while True:
            p = sim.pose
            dx, dy = goal[0] - p.x, goal[1] - p.y
            dist = math.hypot(dx, dy)
            if dist < 0.01:
                break
            along = float(tang @ (goal - (p.x, p.y)))
            if along > 0.05 and seg_len > 0.05:
                e = float(-tang[1] * (p.x - a[0]) + tang[0] * (p.y - a[1]))  # left of the line > 0
                th_des = th_line - math.atan(4.0 * e)
            else:
                th_des = math.atan2(dy, dx)
            err = (th_des - p.theta + math.pi) % (2 * math.pi) - math.pi
            if abs(err) > (HEADING_TOL if not turned else 0.5):
                v, w = 0.0, max(-w_max, min(w_max, 3.0 * err + math.copysign(0.05, err)))
            else:
                turned = True
                v = min(v_max, 1.2 * dist + 0.02)
                w = max(-w_max, min(w_max, 4.0 * err))
            sim.set_cmd(v, w)
            for s in sim.step(dt):
                if isinstance(s, BumperSample) and np.any(s.touching):
                    contacts += 1
            traj.append((sim.pose.x, sim.pose.y))
            t_seg += dt
            if t_seg > 60.0:
                stuck += 1
                break
        reached.append(len(traj) - 1)
    return {"trajectory": np.array(traj), "reached": reached, "sim_time_s": sim.time,
            "bumper_contact_samples": contacts, "waypoints_given_up": stuck}


def raster_of(truth: PolygonMap, step: float = RASTER) -> tuple[tuple[float, float], tuple[int, int], np.ndarray]:
    """(origin, (ny, nx), free mask) of a raster over a room: points not inside an obstacle."""
    x0, y0, x1, y1 = truth.bounds
    nx, ny = int(round((x1 - x0) / step)), int(round((y1 - y0) / step))
    origin = (x0 + step / 2, y0 + step / 2)
    gx, gy = np.meshgrid(origin[0] + np.arange(nx) * step, origin[1] + np.arange(ny) * step)
    free = ~truth.inside_obstacle(np.column_stack((gx.ravel(), gy.ravel()))).reshape(ny, nx)
    return origin, (ny, nx), free


def driven_figures(truth: PolygonMap, region: np.ndarray, truth_grid: CoverageGrid, reach: np.ndarray,
                   traj: np.ndarray, i_boundary: int, start: tuple[float, float]) -> tuple[dict, dict]:
    """Swept share of the free area (room minus obstacles) on a RASTER grid; the sweepable bound.

    ``traj[:i_boundary + 1]`` is the cell plan, the rest the boundary pass. The
    ``_fine`` figures repeat the swept and sweepable shares on a FINE_RASTER grid.
    Returns (figures, masks for the picture).
    """
    origin, shape, free = raster_of(truth)
    ny, nx = shape
    gx, gy = np.meshgrid(origin[0] + np.arange(nx) * RASTER, origin[1] + np.arange(ny) * RASTER)
    pts = np.column_stack((gx.ravel(), gy.ravel()))
    swept = swept_raster(origin, RASTER, shape, traj, ROBOT_RADIUS)
    swept_cells = swept_raster(origin, RASTER, shape, traj[:i_boundary + 1], ROBOT_RADIUS)
    sweep = sweepable_raster(truth, origin, RASTER, shape, ROBOT_RADIUS, [BOUNDARY_CLEARANCE, 0.0, WAYPOINT_MARGIN],
                             np.asarray(start), region=region)
    ix = np.floor((pts[:, 0] - truth_grid.origin[0]) / CELL).astype(int)
    iy = np.floor((pts[:, 1] - truth_grid.origin[1]) / CELL).astype(int)
    ok = (ix >= 0) & (iy >= 0) & (ix < truth_grid.shape[1]) & (iy < truth_grid.shape[0])
    in_cells = np.zeros(len(pts), dtype=bool)
    in_cells[ok] = reach[iy[ok], ix[ok]]
    in_cells = in_cells.reshape(ny, nx) & free
    n_free = np.count_nonzero(free)
    sw = sweep[0] & free
    o_f, shape_f, free_f = raster_of(truth, FINE_RASTER)
    swept_f = swept_raster(o_f, FINE_RASTER, shape_f, traj, ROBOT_RADIUS) & free_f
    sw_f = sweepable_raster(truth, o_f, FINE_RASTER, shape_f, ROBOT_RADIUS, BOUNDARY_CLEARANCE, np.asarray(start),
                            region=region, config_step=FINE_RASTER) & free_f
    n_free_f = np.count_nonzero(free_f)
    fig = {"driven_coverage": float(np.count_nonzero(swept & free) / n_free),
           "driven_coverage_cells_only": float(np.count_nonzero(swept_cells & free) / n_free),
           "driven_coverage_of_sweepable": float(np.count_nonzero(swept & sw) / max(1, np.count_nonzero(sw))),
           "sweepable_fraction": float(np.count_nonzero(sw) / n_free),
           "sweepable_fraction_margin_0": float(np.count_nonzero(sweep[1] & free) / n_free),
           "sweepable_fraction_margin_0.03": float(np.count_nonzero(sweep[2] & free) / n_free),
           "swept_outside_sweepable_m2": float(np.count_nonzero(swept & free & ~sw) * RASTER ** 2),
           "driven_coverage_fine": float(np.count_nonzero(swept_f) / n_free_f),
           "sweepable_fraction_fine": float(np.count_nonzero(sw_f) / n_free_f),
           "driven_coverage_of_sweepable_fine": float(np.count_nonzero(swept_f & sw_f)
                                                      / max(1, np.count_nonzero(sw_f))),
           "driven_coverage_of_cells": float(np.count_nonzero(swept & in_cells) / max(1, np.count_nonzero(in_cells))),
           "cell_area_fraction": float(np.count_nonzero(in_cells) / n_free),
           "free_area_m2": float(n_free * RASTER ** 2),
           "sweepable_area_m2": float(np.count_nonzero(sw) * RASTER ** 2),
           "sweepable_area_fine_m2": float(np.count_nonzero(sw_f) * FINE_RASTER ** 2)}
    return fig, {"origin": origin, "free": free, "swept": swept, "sweepable": sw}


# ------------------------------------------------------------------------------ figures
def draw(plan: CoveragePlan, upto: int | None = None, truth: CoverageGrid | None = None,
         width: int = 300, bpass: boundary.BoundaryPass | None = None) -> np.ndarray:
    """Grid, driven cells and path up to move ``upto`` (lecture pictures 1-4 style), optional boundary pass."""
    g = plan.grid
    ny, nx = g.shape
    s = g.cell_size
    x0, y0 = g.origin
    cv = Canvas((x0, y0, x0 + nx * s, y0 + ny * s), width)
    n = len(plan.cells) if upto is None else upto + 1
    cov = np.zeros(g.shape, dtype=bool)
    cov[plan.cells[:n, 0], plan.cells[:n, 1]] = True
    st = truth.state if truth is not None else g.state
    for iy in range(ny):
        for ix in range(nx):
            lo = np.array([x0 + ix * s, y0 + iy * s])
            sq = np.array([lo, lo + (s, 0), lo + (s, s), lo + (0, s)])
            if st[iy, ix] == OUTSIDE:
                col = (60, 60, 60)
            elif st[iy, ix] == BLOCKED:
                col = (230, 150, 40) if (truth is not None and g.state[iy, ix] != BLOCKED) else (120, 120, 120)
            elif cov[iy, ix]:
                col = (190, 215, 250)
            else:
                col = (255, 255, 255)
            cv.polygon(sq, col)
    for ix in range(nx + 1):
        cv.line(np.array([x0 + ix * s, y0]), np.array([x0 + ix * s, y0 + ny * s]), (200, 200, 200))
    for iy in range(ny + 1):
        cv.line(np.array([x0, y0 + iy * s]), np.array([x0 + nx * s, y0 + iy * s]), (200, 200, 200))
    p = plan.points
    for i in range(min(n, len(p)) - 1):
        col = (220, 30, 30) if plan.moves[i] in ("escape", "connect", "verify") else (30, 70, 200)
        cv.line(p[i], p[i + 1], col, 2)
    if bpass is not None:
        w = bpass.waypoints
        for i in range(len(w) - 1):
            cv.line(w[i], w[i + 1], (150, 40, 170) if bpass.kinds[i] == "boundary" else (240, 120, 200), 2)
    cv.line(p[0] - 0.12, p[0] + 0.12, (0, 160, 0), 5)
    q = p[min(n, len(p)) - 1]
    cv.line(q - 0.1, q + 0.1, (0, 0, 0), 5)
    return cv.img


def office_pictures(plan: CoveragePlan, truth: CoverageGrid | None, bpass: boundary.BoundaryPass) -> np.ndarray:
    """Four stages: early, the first cell with every neighbour critical, after that escape, end + boundary pass."""
    n = len(plan.cells) - 1
    if plan.escapes:
        e = plan.escapes[0]
        stages = [max(1, e.start // 3), e.start, e.end, n]
    else:
        stages = [n // 4, n // 2, 3 * n // 4, n]
    return hstack([draw(plan, k, truth, bpass=bpass if k == n else None) for k in stages])


def swept_picture(truth: PolygonMap, masks: dict, width: int = 220) -> np.ndarray:
    """Raster of a room: swept (light blue), sweepable but missed (red), free but unsweepable (orange)."""
    x0, y0, x1, y1 = truth.bounds
    cv = Canvas((x0, y0, x1, y1), width)
    free, swept, sw = masks["free"], masks["swept"], masks["sweepable"]
    ox, oy = masks["origin"]
    half = RASTER / 2
    for col, m in (((190, 215, 250), free & swept), ((220, 30, 30), free & sw & ~swept),
                   ((240, 160, 40), free & ~sw & ~swept)):
        for iy, ix in np.argwhere(m):
            c = np.array([ox + ix * RASTER, oy + iy * RASTER])
            cv.polygon(np.array([c - half, c + (half, -half), c + half, c + (-half, half)]), col)
    for o in truth.obstacles:
        cv.polygon(o, (90, 90, 90))
    return cv.img


# --------------------------------------------------------------------------------- main
def pooled(ms: list[CoverageMetrics]) -> dict:
    """Figures over all rooms: ratios of sums, totals of counts."""
    reach = sum(m.reachable_cells for m in ms)
    cells = sum(m.path_cells for m in ms)
    distinct = sum(m.path_cells / (1 + m.repeat_ratio) for m in ms)
    return {"coverage": sum(m.covered_cells for m in ms) / reach, "length_ratio": cells / reach,
            "repeat_ratio": (cells - distinct) / distinct, "turns": sum(m.turns for m in ms),
            "escapes": sum(m.escapes for m in ms), "min_room_coverage": min(m.coverage for m in ms),
            "max_room_length_ratio": max(m.length_ratio for m in ms)}


def as_dict(m: CoverageMetrics) -> dict:
    """Metrics as JSON-friendly dict."""
    return {k: (float(v) if isinstance(v, float) else int(v)) for k, v in m.__dict__.items()}


def area_pooled(rooms: dict, key: str, weight: str = "free_area_m2") -> float:
    """Area-weighted mean of a per-room driven figure."""
    tot = sum(r["driven"][weight] for r in rooms.values())
    return float(sum(r["driven"][key] * r["driven"][weight] for r in rooms.values()) / tot)


def main() -> int:
    OUT.mkdir(parents=True, exist_ok=True)
    t_start = time.perf_counter()
    worlds = {n: load_world(n) for n in {w for w, _ in ROOMS}}
    rooms: dict[str, dict] = {}
    known, unknown, bous, single = [], [], [], []
    escapes_pot = escapes_wave = 0
    panels, swept_panels = [], []
    for k, (wname, room) in enumerate(ROOMS):
        world = worlds[wname]
        mapped, truth, region, floor = room_maps(world, room)
        g_known = build_grid(mapped, region, CELL, ROBOT_RADIUS, margin=MARGIN)
        g_truth = build_grid(truth, region, CELL, ROBOT_RADIUS, margin=MARGIN)
        g_prior = build_grid(PolygonMap.create(mapped.bounds), region, CELL, ROBOT_RADIUS, margin=MARGIN)
        both = g_known.free & g_truth.free
        comp = [reachable(g_truth, (int(c[0]), int(c[1])), both) for c in np.argwhere(both)[:40]]
        start_cell = tuple(int(v) for v in np.argwhere(max(comp, key=lambda c: int(c.sum())))[0])
        start = tuple(g_known.centre(start_cell))
        reach_known = reachable(g_known, start_cell)
        reach_truth = reachable(g_truth, start_cell)
        t0 = time.perf_counter()
        p_known = henrich_graf.plan(g_known, start)
        t_known = time.perf_counter() - t0
        sensor, cnt = laser_sensor(world, floor, g_prior, seed=10 + k)
        t0 = time.perf_counter()
        p_unknown = henrich_graf.plan(g_prior, start, sensor=sensor)
        t_unknown = time.perf_counter() - t0
        sensor1, _ = laser_sensor(world, floor, g_prior, seed=10 + k, min_hits=1)
        p_single = henrich_graf.plan(g_prior, start, sensor=sensor1)
        p_bous = boustrophedon.plan(g_known, start)
        m_k, m_u, m_b = evaluate(p_known, reach_known), evaluate(p_unknown, reach_truth), evaluate(p_bous, reach_known)
        m_1 = evaluate(p_single, reach_truth)
        known.append(m_k)
        unknown.append(m_u)
        bous.append(m_b)
        single.append(m_1)
        escapes_pot += p_known.stats["escapes_potential"]
        escapes_wave += p_known.stats["escapes_wavefront"]
        entered_blocked = int(np.count_nonzero(p_unknown.covered & (g_truth.state != 0)))
        false_blocked = int(np.count_nonzero(p_unknown.memory_blocked & g_truth.free))
        unread = (p_unknown.stats["readings_blocked"] == 0) & (p_unknown.stats["readings_free"] == 0) & g_prior.free
        # boundary pass on the known map plus the discovered obstacles, from the end of the cell plan
        wp = waypoints(p_unknown, truth)
        disc = discovered_points(mapped, cnt["hits"])
        t0 = time.perf_counter()
        bp = boundary.boundary_pass(mapped, wp[-1], ROBOT_RADIUS, BOUNDARY_CLEARANCE, region=region, points=disc,
                                    seeds=p_unknown.points)
        t_bp = time.perf_counter() - t0
        true_clear = float(min(truth.path_clearance(lp.points[np.r_[np.arange(len(lp.points)), 0]])
                               for lp in bp.loops))
        t0 = time.perf_counter()
        run = drive(world, floor, np.vstack((wp, bp.waypoints[1:])))
        t_drive = time.perf_counter() - t0
        i_b = run["reached"][len(wp) - 1]
        fig, masks = driven_figures(truth, region, g_truth, reach_truth, run["trajectory"], i_b, start)
        loop_len = float(sum(lp.length for lp in bp.loops))
        rooms[f"{wname}/{room}"] = {
            "grid": list(g_known.shape), "free_cells_known": g_known.n_free, "free_cells_true": g_truth.n_free,
            "start": [float(start[0]), float(start[1])],
            "henrich_graf_known": as_dict(m_k) | {"escapes_potential": p_known.stats["escapes_potential"],
                                                  "escapes_wavefront": p_known.stats["escapes_wavefront"],
                                                  "rule_moves": p_known.stats["rule_moves"], "plan_s": t_known},
            "henrich_graf_unknown": as_dict(m_u) | {
                "discovered_blocked_cells": p_unknown.discovered,
                "never_seen_cells": int(np.count_nonzero(unread & ~p_unknown.covered)),
                "never_seen_reachable_free_cells": int(np.count_nonzero(unread & ~p_unknown.covered & reach_truth)),
                "entered_truly_blocked_cells": entered_blocked,
                "free_cells_seen_blocked": false_blocked,
                "revised_free": p_unknown.stats["revised_free"],
                "verify_trips": p_unknown.stats["verify_trips"],
                "escapes_potential": p_unknown.stats["escapes_potential"],
                "escapes_wavefront": p_unknown.stats["escapes_wavefront"],
                "laser_scans": cnt["scans"], "plan_s": t_unknown},
            "henrich_graf_unknown_single_beam": {
                "coverage": m_1.coverage, "length_ratio": m_1.length_ratio,
                "free_cells_seen_blocked": int(np.count_nonzero(p_single.memory_blocked & g_truth.free)),
                "entered_truly_blocked_cells": int(np.count_nonzero(p_single.covered & (g_truth.state != 0))),
                "revised_free": p_single.stats["revised_free"], "verify_trips": p_single.stats["verify_trips"]},
            "boustrophedon": as_dict(m_b) | {"blocks": p_bous.stats["blocks"]},
            "unreachable_free_cells_known": int(np.count_nonzero(g_known.free & ~reach_known)),
            "unreachable_free_cells_true": int(np.count_nonzero(g_truth.free & ~reach_truth)),
            "boundary_pass": {"loops": len(bp.loops), "skipped_loops": len(bp.skipped),
                              "waypoints": int(len(bp.waypoints)), "length_m": bp.length, "loop_length_m": loop_len,
                              "min_clearance_planned_m": float(min(lp.min_clearance for lp in bp.loops)),
                              "min_clearance_true_m": true_clear, "discovered_points": int(len(disc)),
                              "plan_s": t_bp},
            "driven": fig | {"unresolved_strip_m2": BOUNDARY_CLEARANCE * loop_len,
                             "sim_time_s": run["sim_time_s"], "bumper_contact_samples": run["bumper_contact_samples"],
                             "waypoints_given_up": run["waypoints_given_up"], "wall_s": t_drive},
        }
        if room == "Office":
            bp_known = boundary.boundary_pass(mapped, p_known.points[-1], ROBOT_RADIUS, BOUNDARY_CLEARANCE,
                                              region=region, seeds=p_known.points)
            save_png(OUT / "coverage_office.png", office_pictures(p_known, None, bp_known))
        panels.append(draw(p_unknown, None, g_truth, 220, bpass=bp))
        swept_panels.append(swept_picture(truth, masks, 220))
        print(f"  {wname}/{room}: known {m_k.coverage:.3f}, unknown {m_u.coverage:.3f}, "
              f"driven {fig['driven_coverage']:.3f} (cells only {fig['driven_coverage_cells_only']:.3f}, "
              f"sweepable {fig['sweepable_fraction']:.3f}) ({time.perf_counter() - t_start:.1f} s)")
    save_png(OUT / "coverage_rooms.png", hstack(panels))
    save_png(OUT / "coverage_swept.png", hstack(swept_panels))
    hk, hu, hb, h1 = pooled(known), pooled(unknown), pooled(bous), pooled(single)
    free_total = sum(r["driven"]["free_area_m2"] for r in rooms.values())
    sweep_total = sum(r["driven"]["sweepable_area_m2"] for r in rooms.values())
    strip = sum(r["driven"]["unresolved_strip_m2"] for r in rooms.values())
    result = {
        "coverage_known": hk["coverage"], "coverage_unknown": hu["coverage"],
        "length_ratio": hk["length_ratio"], "repeat_ratio": hk["repeat_ratio"], "turns": hk["turns"],
        "escapes": hk["escapes"], "escapes_potential": escapes_pot, "escapes_wavefront": escapes_wave,
        "unknown": {k: hu[k] for k in ("length_ratio", "repeat_ratio", "turns", "escapes")}
        | {"free_cells_seen_blocked": sum(r["henrich_graf_unknown"]["free_cells_seen_blocked"] for r in rooms.values()),
           "entered_truly_blocked_cells": sum(r["henrich_graf_unknown"]["entered_truly_blocked_cells"]
                                              for r in rooms.values())},
        "unknown_single_beam": {"coverage": h1["coverage"], "length_ratio": h1["length_ratio"],
                                "revised_free": sum(r["henrich_graf_unknown_single_beam"]["revised_free"]
                                                    for r in rooms.values()),
                                "free_cells_seen_blocked": sum(r["henrich_graf_unknown_single_beam"]
                                                               ["free_cells_seen_blocked"] for r in rooms.values()),
                                "entered_truly_blocked_cells": sum(r["henrich_graf_unknown_single_beam"]
                                                                   ["entered_truly_blocked_cells"]
                                                                   for r in rooms.values())},
        "boustrophedon": {"coverage_known": hb["coverage"], "length_ratio": hb["length_ratio"],
                          "repeat_ratio": hb["repeat_ratio"], "turns": hb["turns"], "escapes": hb["escapes"]},
        "driven_coverage": area_pooled(rooms, "driven_coverage"),
        "driven_coverage_cells_only": area_pooled(rooms, "driven_coverage_cells_only"),
        "driven_coverage_of_sweepable": area_pooled(rooms, "driven_coverage_of_sweepable", "sweepable_area_m2"),
        "sweepable_fraction": sweep_total / free_total,
        "sweepable_fraction_margin_0": area_pooled(rooms, "sweepable_fraction_margin_0"),
        "sweepable_fraction_margin_0.03": area_pooled(rooms, "sweepable_fraction_margin_0.03"),
        "driven_coverage_fine": area_pooled(rooms, "driven_coverage_fine"),
        "sweepable_fraction_fine": area_pooled(rooms, "sweepable_fraction_fine"),
        "driven_coverage_of_sweepable_fine": area_pooled(rooms, "driven_coverage_of_sweepable_fine",
                                                         "sweepable_area_fine_m2"),
        "driven_coverage_of_cells": float(np.mean([r["driven"]["driven_coverage_of_cells"] for r in rooms.values()])),
        "cell_area_fraction": area_pooled(rooms, "cell_area_fraction"),
        "unresolved_strip_fraction": strip / free_total,
        "rooms": rooms,
        "targets": {k: {"op": op, "value": v} for k, (op, v) in TARGETS.items()},
        "meta": {
            "date": datetime.datetime.now().isoformat(timespec="seconds"),
            "python": platform.python_version(), "numpy": np.__version__, "machine": platform.machine(),
            "robot_radius_m": ROBOT_RADIUS, "cell_size_m": CELL, "raster_m": RASTER, "fine_raster_m": FINE_RASTER,
            "waypoint_margin_m": WAYPOINT_MARGIN, "boundary_clearance_m": BOUNDARY_CLEARANCE,
            "min_hits": MIN_HITS, "hit_filter_m": HIT_FILTER, "heading_tol_rad": HEADING_TOL,
            "corner_fill": CORNER_FILL,
            "pooling": "top-level ratios are ratios of sums over all rooms; turns/escapes are totals; driven "
                       "figures are weighted by the free area (of_sweepable: by the sweepable area)",
            "coverage_known": "covered / reachable FREE cells of the mapped grid",
            "coverage_unknown": "covered / reachable FREE cells of the true grid (incl. unmapped obstacles), "
                                "exploring with the simulator's laser model; readings judged by scan_reading "
                                f"(min_hits {MIN_HITS}), blocked marks revised by later free readings",
            "unknown_single_beam": "the same with min_hits 1 (a single short range is a blocked reading)",
            "length_ratio": "path cells (start included) / reachable FREE cells, Henrich & Graf known map",
            "escapes": "Henrich & Graf: escapes to the nearest uncovered region (potential + wavefront "
                       "fallback, counted separately); boustrophedon: connections between sweep blocks",
            "driven": "unknown-mode plan (cell centres with corner fill, pushed to r + 0.03 m) and then the "
                      f"boundary pass (known map + discovered laser hits, clearance r + {BOUNDARY_CLEARANCE} m) "
                      "driven in the core MobileSim (seed 3, default motion, unused sensors on demand) by a "
                      "turn-on-the-spot / line-following follower on GROUND TRUTH pose (no EKF)",
            "driven_coverage": "swept raster points (within r of the ground-truth trajectory) / raster points "
                               "of the rooms minus all obstacles, area-weighted over rooms",
            "driven_coverage_cells_only": "the same for the cell plan alone (without the boundary pass)",
            "sweepable_fraction": "raster points within r of a configuration with clearance >= r + "
                                  f"{BOUNDARY_CLEARANCE} m connected to the start / free raster points",
            "driven_coverage_of_sweepable": "swept sweepable points / sweepable points",
            "cell_area_fraction": "share of the free area inside reachable FREE cells: what driving the cell "
                                  "centres can sweep at most on this grid",
            "driven_coverage_fine": f"driven_coverage on a {FINE_RASTER} m raster (resolves the margin strip)",
            "sweepable_fraction_fine": f"sweepable_fraction on a {FINE_RASTER} m raster",
            "unresolved_strip_fraction": f"boundary_clearance x loop length / free area: the strip of width "
                                         f"{BOUNDARY_CLEARANCE} m along the walls that stays unswept but lies "
                                         f"closer to the walls than the first raster points ({RASTER / 2} m)",
        },
    }
    result["meta"]["total_s"] = time.perf_counter() - t_start
    (OUT / "coverage.json").write_text(json.dumps(result, indent=2))

    print(f"\n{'room':<28}{'cells':>6}{'HG known':>9}{'HG unkn':>9}{'len':>7}{'rep':>7}{'turns':>6}"
          f"{'esc':>5}{'BO len':>8}{'BO esc':>7}{'cells':>7}{'driven':>8}{'sweep':>7}{'of sw':>7}")
    for name, r in rooms.items():
        a, u, b, d = r["henrich_graf_known"], r["henrich_graf_unknown"], r["boustrophedon"], r["driven"]
        print(f"{name:<28}{a['reachable_cells']:>6}{a['coverage']:>9.3f}{u['coverage']:>9.3f}"
              f"{a['length_ratio']:>7.3f}{a['repeat_ratio']:>7.3f}{a['turns']:>6}{a['escapes']:>5}"
              f"{b['length_ratio']:>8.3f}{b['escapes']:>7}{d['driven_coverage_cells_only']:>7.3f}"
              f"{d['driven_coverage']:>8.3f}{d['sweepable_fraction']:>7.3f}{d['driven_coverage_of_sweepable']:>7.3f}")
    print("(cells: driven coverage of the cell plan alone; driven: with the boundary pass; sweep: sweepable "
          "fraction; of sw: driven coverage of the sweepable area)\n")
    rows = [("coverage_known", result["coverage_known"]), ("coverage_unknown", result["coverage_unknown"]),
            ("length_ratio", result["length_ratio"]), ("driven_coverage", result["driven_coverage"])]
    for key, val in rows:
        op, tgt = TARGETS[key]
        ok = "ok" if (val >= tgt - 1e-12 if op == ">=" else val <= tgt + 1e-12) else "MISSED"
        print(f"{key:<22}{val:>9.4f}  {op} {tgt:<6} {ok}")
    print(f"{'repeat_ratio':<22}{result['repeat_ratio']:>9.4f}  (boustrophedon {hb['repeat_ratio']:.4f})")
    print(f"{'turns':<22}{result['turns']:>9}  (boustrophedon {hb['turns']})")
    print(f"{'escapes':<22}{result['escapes']:>9}  (potential {escapes_pot}, wavefront fallback {escapes_wave}; "
          f"boustrophedon connections {hb['escapes']})")
    print(f"{'boustrophedon length':<22}{hb['length_ratio']:>9.4f}  coverage {hb['coverage']:.4f}")
    print(f"{'unknown, 1-beam marks':<22}{h1['coverage']:>9.4f}  coverage with min_hits 1 "
          f"({result['unknown_single_beam']['revised_free']} marks revised by later readings)")
    print(f"{'driven_cov_cells_only':<22}{result['driven_coverage_cells_only']:>9.4f}  (without the boundary pass)")
    print(f"{'sweepable_fraction':<22}{result['sweepable_fraction']:>9.4f}  (bound of driven_coverage at margin "
          f"{BOUNDARY_CLEARANCE} m; {result['sweepable_fraction_margin_0']:.4f} at 0 m, "
          f"{result['sweepable_fraction_margin_0.03']:.4f} at 0.03 m)")
    print(f"{'driven_cov_of_sweep':<22}{result['driven_coverage_of_sweepable']:>9.4f}")
    print(f"{'cell_area_fraction':<22}{result['cell_area_fraction']:>9.4f}  (bound of the cell plan alone "
          "on this grid)")
    print(f"{'driven_cov_of_cells':<22}{result['driven_coverage_of_cells']:>9.4f}")
    print(f"{'driven_cov_fine':<22}{result['driven_coverage_fine']:>9.4f}  (on a {FINE_RASTER} m raster; sweepable "
          f"{result['sweepable_fraction_fine']:.4f}, of sweepable {result['driven_coverage_of_sweepable_fine']:.4f})")
    print(f"{'unresolved_strip':<22}{result['unresolved_strip_fraction']:>9.4f}  (strip of {BOUNDARY_CLEARANCE} m "
          f"along the loops, finer than the {RASTER} m raster)")
    print(f"wrote {OUT / 'coverage.json'}, coverage_office.png, coverage_rooms.png, coverage_swept.png "
          f"({time.perf_counter() - t_start:.0f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
