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
  world incl. unmapped obstacles; hits inside a neighbour's square (shrunk by
  0.03 m) mark it blocked. Coverage against the cells reachable on the true grid.
* Boustrophedon on the known grid (the baseline).
* Driven: the unknown-mode plan (it avoids the unmapped chair) is driven in the
  core MobileSim by a turn-on-the-spot / straight-line follower on GROUND TRUTH
  pose (not the EKF). Waypoints are the cell centres, pushed to at least
  r + 0.03 m clearance (the simulator stops a translation at contact). Swept
  area: raster points (0.05 m) of the room minus all obstacles within r of the
  driven ground-truth trajectory. Also reported: the share of that free area
  inside reachable FREE cells (the bound any plan on this grid can reach by
  driving cell centres) and the swept share of the area of the cells.

Usage (from the repository root)::

    .venv/bin/python bench/coverage.py

Prints a table, writes bench/results/coverage.json, coverage_office.png
(like lecture pictures 1-4) and coverage_rooms.png.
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
from rki_mobile.core.coverage import boustrophedon, henrich_graf  # noqa: E402
from rki_mobile.core.coverage.grid import BLOCKED, OUTSIDE, CoverageGrid, build_grid, reachable  # noqa: E402
from rki_mobile.core.coverage.henrich_graf import CoveragePlan, blocked_cells_from_scan  # noqa: E402
from rki_mobile.core.coverage.metrics import CoverageMetrics, evaluate, swept_raster  # noqa: E402
from rki_mobile.core.planning.polygon_map import PolygonMap  # noqa: E402
from rki_sim_bridge.core.geometry import Pose2D  # noqa: E402
from rki_sim_bridge.core.sensors import LaserConfig, LaserModel  # noqa: E402
from rki_sim_bridge.core.sim import BumperSample, MobileSim, SimConfig  # noqa: E402
from rki_sim_bridge.core.world import World, load_world  # noqa: E402

OUT = REPO / "bench" / "results"
ROBOT_RADIUS = 0.25
CELL = 0.5
WAYPOINT_MARGIN = 0.03
MARGIN = 0.03  # [m] grid safety margin: passages narrower than about 2 (r + MARGIN) are blocked
RASTER = 0.05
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


def laser_sensor(world: World, floor: int, grid: CoverageGrid, seed: int) -> tuple[henrich_graf.SensorModel, dict]:
    """A sensor model from the simulator's laser model: two half scans at the cell centre."""
    cfg = LaserConfig()
    model = LaserModel(cfg, np.random.default_rng(seed))
    opaque = world.geometry(floor).opaque
    count = {"scans": 0}

    def sense(cell: tuple[int, int], heading: int) -> list[tuple[int, int]]:
        x, y = grid.centre(cell)
        th = heading * math.pi / 4
        angles, ranges = [], []
        for a in (th, th + math.pi):  # the robot turns on the spot to look behind
            ranges.append(model.measure(float(x), float(y), a, opaque))
            angles.append(a + model.beam_angles)
            count["scans"] += 1
        return blocked_cells_from_scan(grid, cell, (x, y), np.concatenate(angles), np.concatenate(ranges),
                                       tolerance=0.03)
    return sense, count


# ----------------------------------------------------------------------------- driving
def waypoints(plan: CoveragePlan, truth: PolygonMap) -> np.ndarray:
    """Corners of the cell path (collinear cells dropped), pushed to r + margin clearance [m]."""
    c = plan.cells
    keep = [0]
    for i in range(1, len(c) - 1):
        if np.any((c[i] - c[i - 1]) != (c[i + 1] - c[i])):
            keep.append(i)
    keep.append(len(c) - 1)
    pts = plan.points[keep].copy()
    need = ROBOT_RADIUS + WAYPOINT_MARGIN
    for _ in range(4):
        dist, near = truth.nearest_boundary(pts)
        low = dist < need
        if not np.any(low):
            break
        away = (pts[low] - near[low]) / np.maximum(dist[low], 1e-9)[:, None]
        pts[low] = near[low] + away * need
    return pts


def drive(world: World, floor: int, pts: np.ndarray, dt: float = 0.02) -> dict:
    """Follow waypoints in MobileSim on ground truth: turn on the spot, then drive straight."""
    th0 = math.atan2(pts[1, 1] - pts[0, 1], pts[1, 0] - pts[0, 0]) if len(pts) > 1 else 0.0
    sim = MobileSim(world, SimConfig(seed=3), start_pose=Pose2D(float(pts[0, 0]), float(pts[0, 1]), th0),
                    start_floor=floor)
    traj = [pts[0].copy()]
    contacts = 0
    stuck = 0
    v_max, w_max = 0.5, 1.5
    for goal in pts[1:]:
        t_seg = 0.0
        while True:
            p = sim.pose
            dx, dy = goal[0] - p.x, goal[1] - p.y
            dist = math.hypot(dx, dy)
            if dist < 0.02:
                break
            err = (math.atan2(dy, dx) - p.theta + math.pi) % (2 * math.pi) - math.pi
            if abs(err) > 0.15:
                v, w = 0.0, max(-w_max, min(w_max, 3.0 * err))
            else:
                v = min(v_max, 1.2 * dist + 0.05)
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
    return {"trajectory": np.array(traj), "sim_time_s": sim.time, "bumper_contact_samples": contacts,
            "waypoints_given_up": stuck}


def driven_figures(truth: PolygonMap, truth_grid: CoverageGrid, reach: np.ndarray, traj: np.ndarray) -> dict:
    """Swept share of the free area (room minus obstacles) on a RASTER grid."""
    x0, y0, x1, y1 = truth.bounds
    nx, ny = int(round((x1 - x0) / RASTER)), int(round((y1 - y0) / RASTER))
    origin = (x0 + RASTER / 2, y0 + RASTER / 2)
    gx, gy = np.meshgrid(origin[0] + np.arange(nx) * RASTER, origin[1] + np.arange(ny) * RASTER)
    pts = np.column_stack((gx.ravel(), gy.ravel()))
    free = ~truth.inside_obstacle(pts).reshape(ny, nx)
    swept = swept_raster(origin, RASTER, (ny, nx), traj, ROBOT_RADIUS)
    ix = np.floor((pts[:, 0] - truth_grid.origin[0]) / CELL).astype(int)
    iy = np.floor((pts[:, 1] - truth_grid.origin[1]) / CELL).astype(int)
    ok = (ix >= 0) & (iy >= 0) & (ix < truth_grid.shape[1]) & (iy < truth_grid.shape[0])
    in_cells = np.zeros(len(pts), dtype=bool)
    in_cells[ok] = reach[iy[ok], ix[ok]]
    in_cells = in_cells.reshape(ny, nx) & free
    return {"driven_coverage": float(np.count_nonzero(swept & free) / np.count_nonzero(free)),
            "driven_coverage_of_cells": float(np.count_nonzero(swept & in_cells) / max(1, np.count_nonzero(in_cells))),
            "cell_area_fraction": float(np.count_nonzero(in_cells) / np.count_nonzero(free)),
            "free_area_m2": float(np.count_nonzero(free) * RASTER ** 2)}


# ------------------------------------------------------------------------------ figures
def draw(plan: CoveragePlan, upto: int | None = None, truth: CoverageGrid | None = None,
         width: int = 300) -> np.ndarray:
    """Grid, driven cells and path up to move ``upto`` (lecture pictures 1-4 style)."""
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
        col = (220, 30, 30) if plan.moves[i] in ("escape", "connect") else (30, 70, 200)
        cv.line(p[i], p[i + 1], col, 2)
    cv.line(p[0] - 0.12, p[0] + 0.12, (0, 160, 0), 5)
    q = p[min(n, len(p)) - 1]
    cv.line(q - 0.1, q + 0.1, (0, 0, 0), 5)
    return cv.img


def office_pictures(plan: CoveragePlan, truth: CoverageGrid) -> np.ndarray:
    """Four stages: early, the first cell with every neighbour critical, after that escape, end."""
    n = len(plan.cells) - 1
    if plan.escapes:
        e = plan.escapes[0]
        stages = [max(1, e.start // 3), e.start, e.end, n]
    else:
        stages = [n // 4, n // 2, 3 * n // 4, n]
    return hstack([draw(plan, k, truth) for k in stages])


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


def main() -> int:
    OUT.mkdir(parents=True, exist_ok=True)
    t_start = time.perf_counter()
    worlds = {n: load_world(n) for n in {w for w, _ in ROOMS}}
    rooms: dict[str, dict] = {}
    known, unknown, bous = [], [], []
    escapes_pot = escapes_wave = 0
    swept_free = free_total = 0.0
    panels = []
    office_png = None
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
        p_bous = boustrophedon.plan(g_known, start)
        m_k, m_u, m_b = evaluate(p_known, reach_known), evaluate(p_unknown, reach_truth), evaluate(p_bous, reach_known)
        known.append(m_k)
        unknown.append(m_u)
        bous.append(m_b)
        escapes_pot += p_known.stats["escapes_potential"]
        escapes_wave += p_known.stats["escapes_wavefront"]
        entered_blocked = int(np.count_nonzero(p_unknown.covered & (g_truth.state != 0)))
        false_blocked = int(np.count_nonzero(p_unknown.memory_blocked & g_truth.free))
        t0 = time.perf_counter()
        run = drive(world, floor, waypoints(p_unknown, truth))
        t_drive = time.perf_counter() - t0
        fig = driven_figures(truth, g_truth, reach_truth, run["trajectory"])
        swept_free += fig["driven_coverage"] * fig["free_area_m2"]
        free_total += fig["free_area_m2"]
        rooms[f"{wname}/{room}"] = {
            "grid": list(g_known.shape), "free_cells_known": g_known.n_free, "free_cells_true": g_truth.n_free,
            "start": [float(start[0]), float(start[1])],
            "henrich_graf_known": as_dict(m_k) | {"escapes_potential": p_known.stats["escapes_potential"],
                                                  "escapes_wavefront": p_known.stats["escapes_wavefront"],
                                                  "rule_moves": p_known.stats["rule_moves"], "plan_s": t_known},
            "henrich_graf_unknown": as_dict(m_u) | {"discovered_blocked_cells": p_unknown.discovered,
                                                    "never_seen_cells": p_unknown.n_unreachable,
                                                    "entered_truly_blocked_cells": entered_blocked,
                                                    "free_cells_seen_blocked": false_blocked,
                                                    "escapes_potential": p_unknown.stats["escapes_potential"],
                                                    "escapes_wavefront": p_unknown.stats["escapes_wavefront"],
                                                    "laser_scans": cnt["scans"], "plan_s": t_unknown},
            "boustrophedon": as_dict(m_b) | {"blocks": p_bous.stats["blocks"]},
            "unreachable_free_cells_known": int(np.count_nonzero(g_known.free & ~reach_known)),
            "unreachable_free_cells_true": int(np.count_nonzero(g_truth.free & ~reach_truth)),
            "driven": fig | {"sim_time_s": run["sim_time_s"], "bumper_contact_samples": run["bumper_contact_samples"],
                             "waypoints_given_up": run["waypoints_given_up"], "wall_s": t_drive},
        }
        if room == "Office":
            office_png = office_pictures(p_known, None)
            save_png(OUT / "coverage_office.png", office_png)
        panels.append(draw(p_unknown, None, g_truth, 220))
        print(f"  {wname}/{room}: known {m_k.coverage:.3f}, unknown {m_u.coverage:.3f}, "
              f"driven {fig['driven_coverage']:.3f} ({time.perf_counter() - t_start:.1f} s)")
    save_png(OUT / "coverage_rooms.png", hstack(panels))
    hk, hu, hb = pooled(known), pooled(unknown), pooled(bous)
    result = {
        "coverage_known": hk["coverage"], "coverage_unknown": hu["coverage"],
        "length_ratio": hk["length_ratio"], "repeat_ratio": hk["repeat_ratio"], "turns": hk["turns"],
        "escapes": hk["escapes"], "escapes_potential": escapes_pot, "escapes_wavefront": escapes_wave,
        "unknown": {k: hu[k] for k in ("length_ratio", "repeat_ratio", "turns", "escapes")},
        "boustrophedon": {"coverage_known": hb["coverage"], "length_ratio": hb["length_ratio"],
                          "repeat_ratio": hb["repeat_ratio"], "turns": hb["turns"], "escapes": hb["escapes"]},
        "driven_coverage": swept_free / free_total,
        "driven_coverage_of_cells": float(np.mean([r["driven"]["driven_coverage_of_cells"] for r in rooms.values()])),
        "cell_area_fraction": float(sum(r["driven"]["cell_area_fraction"] * r["driven"]["free_area_m2"]
                                        for r in rooms.values()) / free_total),
        "rooms": rooms,
        "targets": {k: {"op": op, "value": v} for k, (op, v) in TARGETS.items()},
        "meta": {
            "date": datetime.datetime.now().isoformat(timespec="seconds"),
            "python": platform.python_version(), "numpy": np.__version__, "machine": platform.machine(),
            "robot_radius_m": ROBOT_RADIUS, "cell_size_m": CELL, "raster_m": RASTER,
            "waypoint_margin_m": WAYPOINT_MARGIN,
            "pooling": "top-level ratios are ratios of sums over all rooms; turns/escapes are totals",
            "coverage_known": "covered / reachable FREE cells of the mapped grid",
            "coverage_unknown": "covered / reachable FREE cells of the true grid (incl. unmapped obstacles), "
                                "exploring with the simulator's laser model",
            "length_ratio": "path cells (start included) / reachable FREE cells, Henrich & Graf known map",
            "escapes": "Henrich & Graf: escapes to the nearest uncovered region (potential + wavefront "
                       "fallback, counted separately); boustrophedon: connections between sweep blocks",
            "driven": "unknown-mode plan driven in the core MobileSim (seed 3, default config) by a "
                      "turn-on-the-spot / straight-line follower on GROUND TRUTH pose (no EKF)",
            "driven_coverage": "swept raster points (within r of the ground-truth trajectory) / raster points "
                               "of the rooms minus all obstacles, area-weighted over rooms",
            "cell_area_fraction": "share of that free area inside reachable FREE cells: what driving the cell "
                                  "centres can sweep at most on this grid",
            "total_s": time.perf_counter() - t_start,
        },
    }
    (OUT / "coverage.json").write_text(json.dumps(result, indent=2))

    print(f"\n{'room':<28}{'cells':>6}{'HG known':>9}{'HG unkn':>9}{'len':>7}{'rep':>7}{'turns':>6}"
          f"{'esc':>5}{'BO len':>8}{'BO esc':>7}{'driven':>8}{'bound':>7}")
    for name, r in rooms.items():
        a, u, b, d = r["henrich_graf_known"], r["henrich_graf_unknown"], r["boustrophedon"], r["driven"]
        print(f"{name:<28}{a['reachable_cells']:>6}{a['coverage']:>9.3f}{u['coverage']:>9.3f}"
              f"{a['length_ratio']:>7.3f}{a['repeat_ratio']:>7.3f}{a['turns']:>6}{a['escapes']:>5}"
              f"{b['length_ratio']:>8.3f}{b['escapes']:>7}{d['driven_coverage']:>8.3f}{d['cell_area_fraction']:>7.3f}")
    print()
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
    print(f"{'cell_area_fraction':<22}{result['cell_area_fraction']:>9.4f}  (bound of driven_coverage on this grid)")
    print(f"{'driven_cov_of_cells':<22}{result['driven_coverage_of_cells']:>9.4f}")
    print(f"wrote {OUT / 'coverage.json'}, coverage_office.png, coverage_rooms.png "
          f"({time.perf_counter() - t_start:.0f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
