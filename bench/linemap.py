#!/usr/bin/env python3
"""Benchmark of line extraction and line-map building (lecture 2.3, rki_mobile.core.lines).

1. Simulated building (rki_sim_bridge core MobileSim, default sensor noise,
   lecture_building floor 2): a waypoint follower on the *ground-truth* pose
   drives a full tour (every region centre of the floor, a full turn on the spot
   in each, paths planned on a 10 cm grid); every laser scan is placed with the
   ground-truth pose (no pose error), lines are tracked and fused into W
   (``LineMap.add_scan`` with line_map_node's defaults: the lecture's fusion,
   observations counted from the scan's points, see rki_mobile.core.lines.matching),
   and the lines seen once that a later scan saw through are pruned (``PRUNE``;
   line_map_node publishes the same lines). ``MatchConfig(fusion="moments")``
   (line_map_node ``fusion:=moments``) gives real_points_within_5cm 0.918 instead
   of 0.905 on the ACES log (measured 2026-12-13). Figures:
   * wall_coverage: of the true wall length (mapped, non-glass walls of floor 2)
     that the laser saw, the fraction lying within 5 cm and 2 degrees of a map
     line. Visibility: walls are cut into 5 cm bins; a bin is visible if at least
     one noise-free beam hit (ray cast from the ground-truth pose) ended on it.
     wall_coverage_whole_walls counts whole wall segments hit by >= 1 beam instead.
   * spurious_ratio: map line length farther than 5 cm from every true surface
     the laser can see (walls and obstacles, mapped or not) / total map line
     length; spurious_ratio_walls_only measures against walls alone.
   * doors: topology from the line map and the world's regions, precision /
     recall of the doors of floor 2.
2. Speed: scans/s of line tracking and split-and-merge on the tour's 181-beam scans.
3. Real data (ACES, CARMEN log with corrected poses), the same pipeline and
   pruning as 1.: real_lines, real_points_within_5cm
   (fraction of the valid scan points -- ranges below 20 m -- within 5 cm of a
   map line segment; the headline, as issue #5 defines it) and real_runtime_s
   (parse excluded; extraction + matching + pruning). Secondary figures, to say
   what the remaining points are (all fractions of the valid points):
   * real_points_within_5cm_unpruned: the same against all lines, incl. the pruned ones.
   * real_points_within_5cm_count_pruned: the same against the lines observed at
     least twice (the pruning by the observation count alone; the observations
     still counted from the scans' points); real_lines_seen_once_kept: lines
     observed once that the headline's map keeps because no scan saw through them,
     real_lines_seen_through: lines observed once and seen through (pruned).
   * real_points_line_like: points that are locally line-like -- some window of 5
     consecutive points of their own scan (consecutive beams, neighbours at most
     0.3 m + 5 % of the range apart) containing them has an RMS distance of at most
     3 cm from its orthogonal least-squares line (1.5 x the range noise measured on
     the log's walls, sigma ~ 2 cm). The rest is clutter no line can explain
     (chair and table legs, people, plants, scattered returns, edges seen end-on).
   * real_points_isolated: points in runs (same neighbour rule) of fewer than 5 points.
   * real_points_within_5cm_line_like: the headline restricted to line-like points.
   * real_line_length_m / real_duplicate_overlap_m: total map line length, and the
     length over which two map lines run side by side (direction within 3 degrees,
     less than 8 cm apart): the same wall mapped twice. Looser fusion tolerances
     that keep pose-smeared copies of a wall apart raise real_points_within_5cm
     *and* this figure; it is reported so that such a gain is visible as such.
   * real_points_within_5cm_without_copies: the headline after dropping, longest
     line first, every line that runs side by side with a longer kept one (as
     above) over at least half its length -- a lower bound that copies cannot raise.
   * real_far_breakdown: the points farther than 5 cm from the map, split into
     pruned_line (within 5 cm of a pruned line), not_line_like (clutter),
     line_like_5_10cm (on a wall, but 5-10 cm from its map line: range noise
     and pose error between scans) and line_like_beyond_10cm.

Usage (from the repository root)::

    .venv/bin/python bench/linemap.py

Prints a table, writes bench/results/linemap.json, linemap_sim.png and linemap_aces.png.
"""
from __future__ import annotations

import datetime
import heapq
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

from _png import Canvas, save_png  # noqa: E402
from rki_mobile.core.carmen import load_carmen  # noqa: E402
from rki_mobile.core.geometry2d import Pose2D as MPose  # noqa: E402
from rki_mobile.core.lines import (BuildingDesc, ElevatorDesc, LineMap, MatchConfig, RegionDesc,  # noqa: E402
                                   SkipCounts, SplitMergeConfig, TrackingConfig, compare_doors,
                                   extract_lines_split_merge, extract_lines_tracking, scan_to_points,
                                   topology_from_lines)
from rki_mobile.core.lines.scan import point_segment_distances  # noqa: E402
from rki_sim_bridge.core import MobileSim, Pose2D, SimConfig, cast_rays, load_world  # noqa: E402

OUT = REPO / "bench" / "results"
DATA = Path("/work/shared/data/aces-corrected.log.gz")
FLOOR = 2
TARGETS = {"wall_coverage": 0.95, "spurious_ratio": 0.05, "scans_per_s": 500.0,
           "real_points_within_5cm": 0.90}
TRACK_SIM = TrackingConfig()
# Real scanner (ACES log): 1 degree beams, ranges quantised to 5 cm; measured on its long
# walls: range noise sigma ~ 2 cm (MAD), door niches ~ 11 cm deep. point_max = 3 sigma of
# the range noise (0.1 let niche points join the wall line of the same scan).
TRACK_REAL = TrackingConfig(eps_max=2.5e-3, point_max=0.06, min_points=5, min_length=0.15,
                            gap_abs=0.3, gap_rel=0.15)
# line_map_node's defaults: the lecture's fusion, observation counts from the scans' points (LineMap.add_scan;
# evidence_points 5, about the real tracker's min_points), and pruning by evidence: a line seen once is removed
# if a later scan saw through it. MatchConfig(fusion="moments") is the node's fusion:=moments (see the docstring).
MATCH = MatchConfig()
PRUNE = {"min_count": 2, "max_misses": 0}
LINE_LIKE = {"window": 5, "rms_m": 0.03, "gap_abs_m": 0.3, "gap_rel": 0.05}


# ------------------------------------------------------------------------ tour planning
def free_grid(segments: np.ndarray, bounds, res: float, clearance: float) -> np.ndarray:
    x0, y0, x1, y1 = bounds
    xs = np.arange(x0 + res / 2, x1, res)
    ys = np.arange(y0 + res / 2, y1, res)
    gx, gy = np.meshgrid(xs, ys)
    pts = np.column_stack((gx.ravel(), gy.ravel()))
    d = np.concatenate([point_segment_distances(pts[i:i + 4000], segments).min(1)
                        for i in range(0, len(pts), 4000)])
    return (d > clearance).reshape(gx.shape)


def plan(free: np.ndarray, bounds, res: float, a, b) -> list[tuple[float, float]]:
    """Dijkstra on the 8-connected grid; returns cell centres from a to b."""
    x0, y0 = bounds[0], bounds[1]
    h, w = free.shape

    def cell(p):
        c = (int((p[1] - y0) / res), int((p[0] - x0) / res))
        if free[c]:
            return c
        fy, fx = np.nonzero(free)
        k = np.argmin((fy - c[0]) ** 2 + (fx - c[1]) ** 2)
        return int(fy[k]), int(fx[k])
    s, g = cell(a), cell(b)
    dist = {s: 0.0}
    back = {}
    heap = [(0.0, s)]
    steps = [(dy, dx, math.hypot(dy, dx)) for dy in (-1, 0, 1) for dx in (-1, 0, 1) if dy or dx]
    while heap:
        c, u = heapq.heappop(heap)
        if u == g:
            break
        if c > dist[u]:
            continue
        for dy, dx, cost in steps:
            v = (u[0] + dy, u[1] + dx)
            if 0 <= v[0] < h and 0 <= v[1] < w and free[v] and c + cost < dist.get(v, math.inf):
                dist[v] = c + cost
                back[v] = u
                heapq.heappush(heap, (c + cost, v))
    path = [g]
    while path[-1] != s:
        path.append(back[path[-1]])
    return [(x0 + (c[1] + 0.5) * res, y0 + (c[0] + 0.5) * res) for c in reversed(path)]


def drive_tour(world, sim: MobileSim):
    """Drive the tour; yields (laser sample, ground-truth pose) for every scan."""
    geo = world.geometry(FLOOR)
    regs = world.regions_on(FLOOR)
    allp = np.vstack([np.asarray(r.polygon) for r in regs])
    bounds = (allp[:, 0].min(), allp[:, 1].min(), allp[:, 0].max(), allp[:, 1].max())
    res = 0.1
    free = free_grid(np.asarray(geo.segments), bounds, res, 0.36)
    # goals: region centres ordered along the corridor, with a spin in each room
    goals = []
    for r in sorted(regs, key=lambda r: (r.kind == "corridor", r.centroid[0])):
        if r.kind == "corridor":
            continue
        goals.append((r.centroid, True))
    corridor = [r for r in regs if r.name == "Corridor22"][0]
    cx0, cy0, cx1, cy1 = corridor.bbox
    tour = [((cx0 + 1.0, 0.5 * (cy0 + cy1)), True)]
    for c, spin in goals:
        tour.append((c, spin))
    tour.append(((cx1 - 1.0, 0.5 * (cy0 + cy1)), True))
    tour.append(((cx0 + 1.0, 0.5 * (cy0 + cy1)), False))
    here = (sim.pose.x, sim.pose.y)
    for goal, spin in tour:
        path = plan(free, bounds, res, here, goal)
        yield from follow(sim, path)
        if spin:
            yield from spin_on_spot(sim)
        here = (sim.pose.x, sim.pose.y)


def _advance(sim: MobileSim, v: float, w: float, dt: float = 0.1):
    sim.set_cmd(v, w)
    samples = sim.step(dt)
    truth = {round(g.stamp, 6): g.pose for g in samples if type(g).__name__ == "GroundTruth"}
    for smp in samples:
        if type(smp).__name__ == "LaserScanSample":
            pose = truth.get(round(smp.stamp, 6))
            if pose is None:
                raise RuntimeError(f"no ground truth at the laser stamp {smp.stamp}")
            yield smp, pose


def follow(sim: MobileSim, path, v_max: float = 0.5, look: float = 0.3, timeout: float = 120.0):
    t0 = sim.time
    k = 0
    last, t_last = (sim.pose.x, sim.pose.y), sim.time
    while sim.time - t0 < timeout:
        p = sim.pose
        if math.hypot(p.x - last[0], p.y - last[1]) > 0.05:
            last, t_last = (p.x, p.y), sim.time
        elif sim.time - t_last > 3.0:      # stuck (e.g. touching a door jamb): back off
            for _ in range(10):
                yield from _advance(sim, -0.15, 0.0)
            last, t_last = (sim.pose.x, sim.pose.y), sim.time
            continue
        while k < len(path) - 1 and math.hypot(path[k][0] - p.x, path[k][1] - p.y) < look:
            k += 1
        tx, ty = path[k]
        dist = math.hypot(tx - p.x, ty - p.y)
        if k == len(path) - 1 and dist < 0.1:
            break
        err = math.atan2(math.sin(math.atan2(ty - p.y, tx - p.x) - p.theta),
                         math.cos(math.atan2(ty - p.y, tx - p.x) - p.theta))
        v = v_max * max(0.0, math.cos(err)) ** 2 * min(1.0, dist / 0.3 + 0.2)
        yield from _advance(sim, v, max(-1.5, min(1.5, 2.5 * err)))
    yield from _advance(sim, 0.0, 0.0)


def spin_on_spot(sim: MobileSim, omega: float = 0.8):
    for _ in range(int(2 * math.pi / omega / 0.1) + 1):
        yield from _advance(sim, 0.0, omega)
    yield from _advance(sim, 0.0, 0.0)


# ------------------------------------------------------------------------ metrics
def wall_bins(walls: np.ndarray, step: float = 0.05):
    centres, owner, lengths = [], [], []
    for i, (x1, y1, x2, y2) in enumerate(walls):
        L = math.hypot(x2 - x1, y2 - y1)
        n = max(1, int(math.ceil(L / step)))
        t = (np.arange(n) + 0.5) / n
        centres.append(np.column_stack((x1 + t * (x2 - x1), y1 + t * (y2 - y1))))
        owner.append(np.full(n, i))
        lengths.append(np.full(n, L / n))
    return np.vstack(centres), np.concatenate(owner), np.concatenate(lengths)


def angle_diff(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.abs((a - b + math.pi / 2) % math.pi - math.pi / 2)


def seg_angles(s: np.ndarray) -> np.ndarray:
    return np.arctan2(s[:, 3] - s[:, 1], s[:, 2] - s[:, 0])


def near_lines(points, point_angles, lines, dist_tol, ang_tol, chunk=2000):
    ok = np.zeros(len(points), dtype=bool)
    la = seg_angles(lines)
    for i in range(0, len(points), chunk):
        d = point_segment_distances(points[i:i + chunk], lines)
        if point_angles is not None:
            d = np.where(angle_diff(point_angles[i:i + chunk, None], la[None, :]) <= ang_tol, d, np.inf)
        ok[i:i + chunk] = (d <= dist_tol).any(1)
    return ok


def sample_lines(lines: np.ndarray, step: float = 0.02):
    pts, lens = [], []
    for x1, y1, x2, y2 in lines:
        L = math.hypot(x2 - x1, y2 - y1)
        n = max(1, int(math.ceil(L / step)))
        t = (np.arange(n) + 0.5) / n
        pts.append(np.column_stack((x1 + t * (x2 - x1), y1 + t * (y2 - y1))))
        lens.append(np.full(n, L / n))
    return np.vstack(pts), np.concatenate(lens)


def building_desc(world) -> BuildingDesc:
    regions = tuple(RegionDesc(r.name, r.kind, r.floor, tuple(map(tuple, r.polygon))) for r in world.regions)
    elev = tuple(ElevatorDesc(e.name, tuple(e.regions), e.delay) for e in world.elevators)
    return BuildingDesc(regions, elev)


# ------------------------------------------------------------------------ runs
def run_sim():
    world = load_world("lecture_building")
    corridor = world.region("Corridor22")
    x0, y0, x1, y1 = corridor.bbox
    sim = MobileSim(world, SimConfig(seed=1), start_pose=Pose2D(x0 + 1.0, 0.5 * (y0 + y1), 0.0),
                    start_floor=FLOOR)
    cfg_l = sim.config.laser
    geo = world.geometry(FLOOR)
    walls = np.vstack([w.segments() for w in world.walls if w.floor == FLOOR and not w.glass])
    bins, owner, blen = wall_bins(walls)
    hit = np.zeros(len(bins), dtype=bool)
    nbins = np.bincount(owner, minlength=len(walls))
    first = np.concatenate(([0], np.cumsum(nbins)[:-1]))
    opaque = np.asarray(geo.opaque)
    beam_angles = cfg_l.angle_min + cfg_l.angle_increment * np.arange(cfg_l.num_beams)
    lmap = LineMap(MATCH)
    scans, skipped = [], SkipCounts()
    t_tour = time.perf_counter()
    for smp, pose in drive_tour(world, sim):
        sp = MPose(pose.x, pose.y, pose.theta)
        pts = scan_to_points(smp.ranges, smp.angle_min, smp.angle_increment, sp, smp.range_min, smp.range_max)
        scans.append(pts)
        ex = extract_lines_tracking(pts, TRACK_SIM)
        skipped.add(ex.skipped)
        lmap.add_scan(ex.world, pts)
        # visibility: noise-free ray cast from the true pose, hits within 1 cm of a wall bin
        dirs = pose.theta + beam_angles
        r_true = np.asarray(cast_rays(pose.x, pose.y, np.column_stack((np.cos(dirs), np.sin(dirs))), opaque))
        ok = np.isfinite(r_true) & (r_true <= cfg_l.range_max)
        hp = np.column_stack((pose.x + r_true[ok] * np.cos(dirs[ok]), pose.y + r_true[ok] * np.sin(dirs[ok])))
        if len(hp):
            d = point_segment_distances(hp, walls)
            j = d.argmin(1)
            on = d[np.arange(len(j)), j] < 0.01
            j, hp = j[on], hp[on]
            w = walls[j]
            L = np.hypot(w[:, 2] - w[:, 0], w[:, 3] - w[:, 1])
            t = ((hp[:, 0] - w[:, 0]) * (w[:, 2] - w[:, 0]) + (hp[:, 1] - w[:, 1]) * (w[:, 3] - w[:, 1])) / L ** 2
            k = np.clip((t * nbins[j]).astype(int), 0, nbins[j] - 1)
            hit[first[j] + k] = True
    t_tour = time.perf_counter() - t_tour
    n_lines_before = len(lmap)
    pruned = lmap.prune(**PRUNE)
    lines = lmap.array()
    wall_ang = seg_angles(walls)[owner]
    covered = near_lines(bins, wall_ang, lines, 0.05, math.radians(2.0))
    cov = float(blen[hit & covered].sum() / blen[hit].sum())
    wall_hit = np.zeros(len(walls), dtype=bool)
    wall_hit[np.unique(owner[hit])] = True
    whole = wall_hit[owner]
    cov_whole = float(blen[whole & covered].sum() / blen[whole].sum())
    lp, ll = sample_lines(lines)
    near_any = near_lines(lp, None, opaque, 0.05, math.inf)
    near_walls = near_lines(lp, None, walls, 0.05, math.inf)
    spurious = float(ll[~near_any].sum() / ll.sum())
    spurious_w = float(ll[~near_walls].sum() / ll.sum())
    # topology / doors
    topo, gaps = topology_from_lines(lmap.segments(), building_desc(world), FLOOR)
    true_doors = [d for d in world.doors if d.floor == FLOOR]
    cmp = compare_doors(gaps, true_doors)
    # speed on the tour's scans
    sample = scans[:: max(1, len(scans) // 400)]
    def rate(fn) -> float:  # best of 5 repetitions (the machine is shared)
        best = math.inf
        for _ in range(5):
            t = time.perf_counter()
            for p in sample:
                fn(p)
            best = min(best, time.perf_counter() - t)
        return len(sample) / best
    sps_track = rate(lambda p: extract_lines_tracking(p, TRACK_SIM))
    sm_cfg = SplitMergeConfig(base=TRACK_SIM)
    sps_sm = rate(lambda p: extract_lines_split_merge(p, sm_cfg))
    sm_map = LineMap(MATCH)
    for p in scans:
        sm_map.add_scan(extract_lines_split_merge(p, SplitMergeConfig(base=TRACK_SIM)).world, p)
    sm_map.prune(**PRUNE)
    sm_cov = float(blen[hit & near_lines(bins, wall_ang, sm_map.array(), 0.05, math.radians(2.0))].sum()
                   / blen[hit].sum())
    png_sim(world, walls, lines, OUT / "linemap_sim.png")
    return {
        "sim_scans": len(scans), "sim_tour_sim_time_s": round(sim.time, 1),
        "sim_tour_wall_time_s": round(t_tour, 1), "sim_pose_source": "ground truth (no pose error)",
        "sim_lines_before_prune": n_lines_before, "sim_lines_pruned": pruned, "sim_lines": len(lines),
        "wall_coverage": round(cov, 4), "wall_coverage_whole_walls": round(cov_whole, 4),
        "visible_wall_length_m": round(float(blen[hit].sum()), 2),
        "true_wall_length_m": round(float(blen.sum()), 2),
        "spurious_ratio": round(spurious, 4), "spurious_ratio_walls_only": round(spurious_w, 4),
        "split_merge_wall_coverage": round(sm_cov, 4),
        "doors_true": len(true_doors), "doors_found": len(gaps),
        "door_precision": round(cmp.precision, 3), "door_recall": round(cmp.recall, 3),
        "door_regions_correct": round(cmp.regions_correct, 3), "doors_missed": list(cmp.missed),
        "doors_false_positive_at": [gaps[i].position for i in cmp.false_positives],
        "topo_nodes": len(topo.nodes), "topo_edges": {t: sum(e.type == t for e in topo.edges)
                                                       for t in ("door", "passage", "elevator")},
        "sim_skipped": skipped.as_dict(),
        "scans_per_s": round(sps_track, 1), "split_merge_scans_per_s": round(sps_sm, 1),
        "speed_scans": len(sample), "speed_beams": int(cfg_l.num_beams),
    }


def line_like_points(p, window: int = LINE_LIKE["window"], rms: float = LINE_LIKE["rms_m"],
                     gap_abs: float = LINE_LIKE["gap_abs_m"], gap_rel: float = LINE_LIKE["gap_rel"]):
    """(line_like, isolated) masks of one scan's points (see the module doc), independent of the mapper."""
    n = len(p.local)
    if n == 0:
        return np.zeros(0, dtype=bool), np.zeros(0, dtype=bool)
    x, y = p.local[:, 0], p.local[:, 1]
    d = np.hypot(np.diff(x), np.diff(y))
    brk = (d > gap_abs + gap_rel * np.minimum(p.ranges[:-1], p.ranges[1:])) | (np.diff(p.beam) > 3)
    run = np.concatenate(([0], np.cumsum(brk)))
    isolated = np.bincount(run)[run] < window
    if n < window:
        return np.zeros(n, dtype=bool), isolated
    cs = np.zeros((n + 1, 5))
    np.cumsum(np.column_stack((x, y, x * x, y * y, x * y)), axis=0, out=cs[1:])
    w = cs[window:] - cs[:-window]                      # sums over each window
    mx, my = w[:, 0] / window, w[:, 1] / window
    cxx, cyy, cxy = w[:, 2] / window - mx * mx, w[:, 3] / window - my * my, w[:, 4] / window - mx * my
    lam = 0.5 * (cxx + cyy) - np.sqrt(0.25 * (cxx - cyy) ** 2 + cxy * cxy)   # mean squared TLS residual
    ok = (run[window - 1:] == run[:n - window + 1]) & (lam <= rms * rms)
    hits = np.convolve(ok.astype(int), np.ones(window, dtype=int))          # windows covering each point
    return hits[:n] > 0, isolated


def _alongside(lines: np.ndarray, i: int, j: np.ndarray, max_angle: float, max_sep: float) -> np.ndarray:
    """Length [m] over which each line j runs beside line i (0 where not within max_angle / max_sep)."""
    L = float(np.hypot(lines[i, 2] - lines[i, 0], lines[i, 3] - lines[i, 1]))
    p = lines[i, :2]
    u = (lines[i, 2:] - p) / L
    n = np.array([-u[1], u[0]])
    t1, t2 = (lines[j, :2] - p) @ u, (lines[j, 2:] - p) @ u
    o1, o2 = (lines[j, :2] - p) @ n, (lines[j, 2:] - p) @ n
    lo, hi = np.maximum(0.0, np.minimum(t1, t2)), np.minimum(L, np.maximum(t1, t2))
    tc = 0.5 * (lo + hi)
    with np.errstate(invalid="ignore", divide="ignore"):
        oc = np.where(np.abs(t2 - t1) > 1e-9, o1 + (tc - t1) * (o2 - o1) / (t2 - t1), 0.5 * (o1 + o2))
    parallel = angle_diff(seg_angles(lines[j]), seg_angles(lines[i:i + 1])[0]) <= max_angle
    beside = parallel & (np.abs(oc) < max_sep)
    return np.where(beside, np.clip(hi - lo, 0.0, None), 0.0)


def duplicate_overlap(lines: np.ndarray, max_angle: float = math.radians(3.0),
                      max_sep: float = 0.08) -> float:
    """Length [m] over which pairs of lines run side by side (see the module doc)."""
    L = np.hypot(lines[:, 2] - lines[:, 0], lines[:, 3] - lines[:, 1])
    idx = np.arange(len(L))
    total = 0.0
    for i in range(len(L)):
        j = idx[(L < L[i]) | ((L == L[i]) & (idx > i))]       # each pair once
        total += float(_alongside(lines, i, j, max_angle, max_sep).sum())
    return total


def drop_copies(lines: np.ndarray, max_angle: float = math.radians(3.0), max_sep: float = 0.08) -> np.ndarray:
    """Lines without those running beside a longer kept line over >= half their length (module doc)."""
    L = np.hypot(lines[:, 2] - lines[:, 0], lines[:, 3] - lines[:, 1])
    drop = np.zeros(len(L), dtype=bool)
    for i in np.argsort(-L, kind="stable"):
        if drop[i]:
            continue
        j = np.flatnonzero((L <= L[i]) & (np.arange(len(L)) != i) & ~drop)
        drop[j[_alongside(lines, i, j, max_angle, max_sep) >= 0.5 * L[j]]] = True
    return lines[~drop]


def run_real():
    log = load_carmen(DATA, no_return_range=50.0)
    t = time.perf_counter()
    lmap = LineMap(MATCH)
    pts_all, skipped = [], SkipCounts()
    scans_pts = []
    for s in log.scans:
        p = scan_to_points(s.ranges, s.angle_min, s.angle_increment, s.laser_pose, 0.0, 20.0)
        ex = extract_lines_tracking(p, TRACK_REAL)
        skipped.add(ex.skipped)
        lmap.add_scan(ex.world, p)
        pts_all.append(p.world)
        scans_pts.append(p)
    before = len(lmap)
    all_lines = lmap.array()
    count_pruned = lmap.array(PRUNE["min_count"])
    kept = {id(m) for m in lmap.kept(**PRUNE)}
    pruned_lines = np.array([m.segment.as_array() for m in lmap.lines if id(m) not in kept]).reshape(-1, 4)
    lmap.prune(**PRUNE)
    runtime = time.perf_counter() - t
    lines = lmap.array()
    P = np.vstack(pts_all)
    near = near_lines(P, None, lines, 0.05, math.inf, chunk=5000)
    within = float(near.mean())
    near_all = near_lines(P, None, all_lines, 0.05, math.inf, chunk=5000)
    near_pruned = near_lines(P, None, pruned_lines, 0.05, math.inf, chunk=5000) if len(pruned_lines) else \
        np.zeros(len(P), dtype=bool)
    near_count = near_lines(P, None, count_pruned, 0.05, math.inf, chunk=5000)
    near10 = near_lines(P, None, lines, 0.10, math.inf, chunk=5000)
    near_nocopy = near_lines(P, None, drop_copies(lines), 0.05, math.inf, chunk=5000)
    masks = [line_like_points(p) for p in scans_pts]
    line_like = np.concatenate([m[0] for m in masks])
    isolated = np.concatenate([m[1] for m in masks])
    far = ~near
    rest = far & ~near_pruned
    n = len(P)
    png_aces(lines, P, OUT / "linemap_aces.png")
    return {"real_scans": len(log.scans), "real_lines_before_prune": before, "real_lines": len(lines),
            "real_points": int(n), "real_points_within_5cm": round(within, 4),
            "real_points_within_5cm_unpruned": round(float(near_all.mean()), 4),
            "real_points_within_5cm_count_pruned": round(float(near_count.mean()), 4),
            "real_lines_seen_once_kept": len(once) - len(pruned_lines),
            "real_lines_seen_through": len(pruned_lines),
            "real_line_length_m": round(float(np.hypot(*(lines[:, 2:] - lines[:, :2]).T).sum()), 1),
            "real_duplicate_overlap_m": round(duplicate_overlap(lines), 1),
            "real_points_within_5cm_without_copies": round(float(near_nocopy.mean()), 4),
            "real_points_line_like": round(float(line_like.mean()), 4),
            "real_points_isolated": round(float(isolated.mean()), 4),
            "real_points_within_5cm_line_like": round(float(near[line_like].mean()), 4),
            "real_far_breakdown": {
                "far": round(float(far.mean()), 4),
                "pruned_line": round(float((far & near_pruned).sum() / n), 4),
                "not_line_like": round(float((rest & ~line_like).sum() / n), 4),
                "line_like_5_10cm": round(float((rest & line_like & near10).sum() / n), 4),
                "line_like_beyond_10cm": round(float((rest & line_like & ~near10).sum() / n), 4)},
            "real_runtime_s": round(runtime, 3), "real_skipped": skipped.as_dict(),
            "real_skipped_records": log.skipped}


# ------------------------------------------------------------------------ pictures
def png_sim(world, walls, lines, path):
    c = Canvas((-0.5, -0.5, 36.5, 14.5), width=1100)
    for r in world.regions_on(FLOOR):
        c.polygon(np.asarray(r.polygon), (245, 245, 245))
    for s in walls:
        c.line(s[:2], s[2:], (170, 170, 170), 5)
    for s in lines:
        c.line(s[:2], s[2:], (220, 30, 30), 1)
    save_png(path, c.img)


def png_aces(lines, points, path):
    lo, hi = points.min(0) - 1, points.max(0) + 1
    c = Canvas((lo[0], lo[1], hi[0], hi[1]), width=1000)
    px, py = c._px(points[::3])
    ok = (px >= 0) & (px < c.w) & (py >= 0) & (py < c.h)
    c.img[py[ok].astype(int), px[ok].astype(int)] = (160, 160, 230)
    for s in lines:
        c.line(s[:2], s[2:], (200, 20, 20), 1)
    save_png(path, c.img)


def main() -> None:
    OUT.mkdir(parents=True, exist_ok=True)
    res = run_sim()
    res.update(run_real())
    res["targets"] = TARGETS
    res["meta"] = {
        "date": datetime.datetime.now().isoformat(timespec="seconds"), "python": platform.python_version(),
        "machine": platform.machine(), "numpy": np.__version__, "world": "lecture_building", "floor": FLOOR,
        "tracking_sim": TRACK_SIM.__dict__, "tracking_real": TRACK_REAL.__dict__, "matching": MATCH.__dict__,
        "prune": PRUNE, "real_data": str(DATA),
        "real_range_cut_m": 20.0, "line_like": LINE_LIKE,
        "metric_tolerances": {"distance_m": 0.05, "angle_deg": 2.0, "wall_bin_m": 0.05},
    }
    (OUT / "linemap.json").write_text(json.dumps(res, indent=2, default=float))
    rows = [("wall_coverage", res["wall_coverage"], ">=", TARGETS["wall_coverage"]),
            ("wall_coverage_whole_walls", res["wall_coverage_whole_walls"], "", None),
            ("spurious_ratio", res["spurious_ratio"], "<=", TARGETS["spurious_ratio"]),
            ("spurious_ratio_walls_only", res["spurious_ratio_walls_only"], "", None),
            ("door_precision", res["door_precision"], "", None),
            ("door_recall", res["door_recall"], "", None),
            ("scans_per_s (tracking)", res["scans_per_s"], ">=", TARGETS["scans_per_s"]),
            ("split_merge_scans_per_s", res["split_merge_scans_per_s"], "", None),
            ("real_lines", res["real_lines"], "", None),
            ("real_points_within_5cm", res["real_points_within_5cm"], ">=", TARGETS["real_points_within_5cm"]),
            ("real_points_within_5cm_unpruned", res["real_points_within_5cm_unpruned"], "", None),
            ("real_points_within_5cm_count_pruned", res["real_points_within_5cm_count_pruned"], "", None),
            ("real_points_within_5cm_without_copies", res["real_points_within_5cm_without_copies"], "", None),
            ("real_points_line_like", res["real_points_line_like"], "", None),
            ("real_points_within_5cm_line_like", res["real_points_within_5cm_line_like"], "", None),
            ("real_runtime_s", res["real_runtime_s"], "", None)]
    print(f"{'figure':38s} {'value':>10s}  target   ok")
    for name, v, op, tgt in rows:
        ok = "" if tgt is None else ("yes" if (v >= tgt if op == ">=" else v <= tgt) else "NO")
        ts = "" if tgt is None else f"{op}{tgt}"
        print(f"{name:38s} {v:>10} {ts:>8s} {ok:>4s}")
    print(f"wrote {OUT / 'linemap.json'}")


if __name__ == "__main__":
    main()
