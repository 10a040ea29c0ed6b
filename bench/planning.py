#!/usr/bin/env python3
"""Benchmark of the geometric path planners of lecture 2.4 (rki_mobile.core.planning).

Every planner of ``PLANNERS`` runs on a fixed set of maps with fixed start/goal
pairs: the two floors of the simulator's ``lecture_building`` (converted from
rki_sim_bridge's world model here, in the bench only), a maze, and random
polygon fields of growing size. Per planner: success rate, median call time
(each call builds its own graph/grid: nothing is reused), median path length
relative to the visibility-graph optimum of the same query, median clearance.

Reference figures in the same run:

* visgraph_build_s_800 / visgraph_naive_s_800: the sweep and the naive
  construction of the visibility graph of a random field with about 800
  obstacle corners (the edge sets are compared);
* optimal_rel_err: visibility-graph path length against the closed-form
  shortest path around a single (rotated) square;
* voronoi_clearance_ratio: clearance of the Voronoi path over the best
  achievable, min(clearance(A), clearance(B), maximum-bottleneck clearance on a
  fine grid (union-find over cells in falling clearance));
* quadtree_cell_ratio: quadtree leaves / uniform grid cells at the same finest
  resolution on building floor 1;
* pf_local_minimum_detected: fraction of known local-minimum cases (U-shaped
  traps) that the potential method reports as LocalMinimum.

Usage (from the repository root)::

    .venv/bin/python bench/planning.py

Prints a table, writes bench/results/planning.json and a PNG per map.
"""
from __future__ import annotations

import datetime
import json
import math
import platform
import statistics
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
from rki_mobile.core.errors import LocalMinimum, RkiError  # noqa: E402
from rki_mobile.core.planning import PLANNERS, cells_grid, potential, visibility  # noqa: E402
from rki_mobile.core.planning.polygon_map import PolygonMap, random_polygon_field  # noqa: E402
from rki_mobile.core.planning.visibility import build_visibility_graph  # noqa: E402
from rki_sim_bridge.core.world import load_world  # noqa: E402

OUT = REPO / "bench" / "results"
TARGETS = {
    "visgraph_build_s_800": 1.0,
    "optimal_rel_err": 1e-6,
    "voronoi_clearance_ratio": 0.95,
    "quadtree_cell_ratio": 0.2,
    "pf_local_minimum_detected": 1.0,
}
COLORS = {"visibility": (220, 30, 30), "visibility_dfs": (240, 140, 0), "voronoi": (30, 150, 30),
          "cells_exact": (120, 40, 200), "grid": (30, 90, 220), "quadtree": (0, 170, 190),
          "potential": (200, 30, 160)}


# ---------------------------------------------------------------------------------- maps
def building_floor(floor: int) -> PolygonMap:
    """Floor of lecture_building as a PolygonMap: walls (incl. glass) and mapped obstacles."""
    w = load_world("lecture_building")
    seg = np.asarray(w.geometry(floor).map_segments)
    lo = np.minimum(seg[:, :2], seg[:, 2:]).min(axis=0)
    hi = np.maximum(seg[:, :2], seg[:, 2:]).max(axis=0)
    walls = [s for wall in w.walls if wall.floor == floor for s in wall.segments()]
    obst = [o.polygon for o in w.obstacles if o.floor == floor and o.mapped]
    return PolygonMap.create((lo[0], lo[1], hi[0], hi[1]), obst, walls)


def building_pairs(floor: int, pmap: PolygonMap, r: float) -> list[tuple[tuple[float, float], tuple[float, float]]]:
    """Fixed pairs of region centroids (rooms, corridors) that are free for radius r."""
    w = load_world("lecture_building")
    pts = [r_.centroid for r_ in sorted(w.regions_on(floor), key=lambda x: x.name) if r_.kind != "elevator"]
    pts = [p for p in pts if pmap.clearance(np.array(p))[0] >= r + 0.05]
    n = len(pts)
    return [(pts[i], pts[(i + n // 2) % n]) for i in range(0, n, 2)]


def maze(cols: int = 8, rows: int = 5, cell: float = 2.0, seed: int = 3) -> PolygonMap:
    """A perfect maze (randomised depth-first carving) with walls as segments."""
    rng = np.random.default_rng(seed)
    seen = np.zeros((rows, cols), dtype=bool)
    open_e: set[tuple[int, int, int, int]] = set()
    stack = [(0, 0)]
    seen[0, 0] = True
    while stack:
        y, x = stack[-1]
        nb = [(y + dy, x + dx) for dy, dx in ((0, 1), (1, 0), (0, -1), (-1, 0))
              if 0 <= y + dy < rows and 0 <= x + dx < cols and not seen[y + dy, x + dx]]
        if not nb:
            stack.pop()
            continue
        ny, nx = nb[int(rng.integers(len(nb)))]
        open_e.add((min(y, ny), min(x, nx), max(y, ny), max(x, nx)))
        seen[ny, nx] = True
        stack.append((ny, nx))
    walls = []
    for y in range(rows):
        for x in range(cols):
            if x + 1 < cols and (y, x, y, x + 1) not in open_e:
                walls.append(((x + 1) * cell, y * cell, (x + 1) * cell, (y + 1) * cell))
            if y + 1 < rows and (y, x, y + 1, x) not in open_e:
                walls.append((x * cell, (y + 1) * cell, (x + 1) * cell, (y + 1) * cell))
    return PolygonMap.create((0, 0, cols * cell, rows * cell), [], walls)


def maps() -> list[dict]:
    """The benchmark's maps with radius, pairs and grid resolution."""
    out = []
    for f in (1, 2):
        m = building_floor(f)
        out.append({"name": f"building_f{f}", "map": m, "r": 0.25, "res": 0.05, "pairs": building_pairs(f, m, 0.25)})
    mz = maze()
    out.append({"name": "maze", "map": mz, "r": 0.25, "res": 0.05,
                "pairs": [((1.0, 1.0), (15.0, 9.0)), ((1.0, 9.0), (15.0, 1.0)), ((7.0, 5.0), (1.0, 1.0))]})
    for n in (10, 30, 60):
        m = random_polygon_field(n, 100 + n, (0, 0, 30, 30), corners=6, radius_range=(0.6, 1.8), gap=1.0)
        out.append({"name": f"random_{n}", "map": m, "r": 0.3, "res": 0.1,
                    "pairs": [((0.5, 0.5), (29.5, 29.5)), ((0.5, 29.5), (29.5, 0.5)),
                              ((15.0, 0.5), (15.0, 29.5)), ((0.5, 15.0), (29.5, 15.0))]})
    return out


# ---------------------------------------------------------------------------- references
def square_closed_form(a: np.ndarray, b: np.ndarray, corners: np.ndarray) -> float:
    """Shortest A -> B around one square whose interior the segment AB crosses.

    The optimum passes the two corners of one side: min over the two sides facing
    neither A nor B of |A c1| + |c1 c2| + |c2 B| (both orders checked).
    """
    best = math.inf
    k = len(corners)
    for i in range(k):
        for j in range(k):
            if i == j:
                continue
            c1, c2 = corners[i], corners[j]
            if abs(i - j) % k not in (1, k - 1):
                continue
            best = min(best, np.hypot(*(a - c1)) + np.hypot(*(c1 - c2)) + np.hypot(*(c2 - b)))
    return float(best)


def optimal_rel_err(n_cases: int = 20, seed: int = 5) -> float:
    """Largest relative error of the visibility path against the closed form (single square)."""
    rng = np.random.default_rng(seed)
    worst = 0.0
    for _ in range(n_cases):
        th = rng.uniform(0, math.pi / 2)
        rot = np.array([[math.cos(th), -math.sin(th)], [math.sin(th), math.cos(th)]])
        sq = (np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]]) @ rot.T) + 5.0
        a = np.array([-4.0, rng.uniform(-0.8, 0.8)]) @ rot.T + 5.0
        b = np.array([4.0, rng.uniform(-0.8, 0.8)]) @ rot.T + 5.0
        m = PolygonMap.create((0, 0, 10, 10), [sq])
        res = visibility.plan(m, a, b, 0.0)
        # the valid closed form uses the two corners of the top or bottom side in the rotated frame
        top = square_closed_form(a, b, sq[[2, 3]][::-1])
        bot = square_closed_form(a, b, sq[[0, 1]])
        exact = min(top, bot)
        worst = max(worst, abs(res.length - exact) / exact)
    return worst


def bottleneck_reference(pmap: PolygonMap, pairs: list, res: float) -> list[float]:
    """Maximum-bottleneck clearance A -> B on a fine 8-connected grid (union-find)."""
    x0, y0, x1, y1 = pmap.bounds
    nx, ny = math.ceil((x1 - x0) / res), math.ceil((y1 - y0) / res)
    gx, gy = np.meshgrid(x0 + (np.arange(nx) + 0.5) * res, y0 + (np.arange(ny) + 0.5) * res)
    clr = pmap.clearance(np.column_stack((gx.ravel(), gy.ravel())))
    order = np.argsort(-clr, kind="stable")
    parent = list(range(nx * ny))
    added = np.zeros(nx * ny, dtype=bool)

    def find(i: int) -> int:
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    cells = [(int((a[1] - y0) // res) * nx + int((a[0] - x0) // res),
              int((b[1] - y0) // res) * nx + int((b[0] - x0) // res)) for a, b in pairs]
    result = [math.nan] * len(pairs)
    todo = set(range(len(pairs)))
    clr_l = clr.tolist()
    for c in order.tolist():
        added[c] = True
        cy, cx = divmod(c, nx)
        for dy in (-1, 0, 1):
            for dx in (-1, 0, 1):
                if dy == 0 and dx == 0:
                    continue
                yy, xx = cy + dy, cx + dx
                if 0 <= yy < ny and 0 <= xx < nx:
                    n = yy * nx + xx
                    if added[n]:
                        ra, rb = find(c), find(n)
                        if ra != rb:
                            parent[ra] = rb
        for k in list(todo):
            ca, cb = cells[k]
            if added[ca] and added[cb] and find(ca) == find(cb):
                result[k] = clr_l[c]
                todo.discard(k)
        if not todo:
            break
    return result


def local_minimum_cases() -> list[tuple[PolygonMap, tuple[float, float], tuple[float, float]]]:
    """U-shaped traps (opening away from the goal) in four orientations and two sizes."""
    cases = []
    for size in (1.0, 1.6):
        u = np.array([(0, -2), (1, -2), (1, 2), (0, 2), (0, 1.5), (0.5, 1.5), (0.5, -1.5), (0, -1.5)]) * [1, size]
        for k in range(4):
            th = k * math.pi / 2
            rot = np.array([[math.cos(th), -math.sin(th)], [math.sin(th), math.cos(th)]])
            poly = u @ rot.T + 6.0
            start = np.array([-0.6, 0.0]) @ rot.T + 6.0
            goal = np.array([4.0, 0.0]) @ rot.T + 6.0
            cases.append((PolygonMap.create((0, 0, 12, 12), [poly]), tuple(start), tuple(goal)))
    return cases


# ---------------------------------------------------------------------------------- main
def draw(entry: dict, paths: dict[str, list[np.ndarray]]) -> np.ndarray:
    """One panel per planner with the map and all its paths on this map."""
    m = entry["map"]
    panels = []
    for name in PLANNERS:
        cv = Canvas(m.bounds, 300 if (m.bounds[2] - m.bounds[0]) > 20 else 220)
        for p in m.obstacles:
            cv.polygon(p, (120, 120, 120))
        for s in m.segments:
            cv.line(s[:2], s[2:], (0, 0, 0), 1)
        for p in paths.get(name, []):
            cv.polyline(p, COLORS[name], 2)
        for a, b in entry["pairs"]:
            cv.line(np.array(a) - 0.1, np.array(a) + 0.1, (0, 0, 0), 3)
            cv.line(np.array(b) - 0.1, np.array(b) + 0.1, (0, 0, 0), 3)
        # colour key: a bar in the planner's colour at the top
        cv.img[:6, :] = COLORS[name]
        panels.append(cv.img)
    return hstack(panels)


def main() -> int:
    OUT.mkdir(parents=True, exist_ok=True)
    t_start = time.perf_counter()
    per: dict[str, dict[str, list]] = {n: {"ok": [], "ms": [], "ratio": [], "clr": [], "errors": []} for n in PLANNERS}
    vor_ratios: list[float] = []
    for entry in maps():
        m, r = entry["map"], entry["r"]
        opts = {"resolution": entry["res"], "finest": entry["res"]}
        paths: dict[str, list[np.ndarray]] = {}
        opt_len = {}
        for k, (a, b) in enumerate(entry["pairs"]):
            try:
                opt_len[k] = visibility.plan(m, a, b, r).length
            except RkiError:
                opt_len[k] = math.nan
        ref = bottleneck_reference(m, entry["pairs"], 0.025 if entry["name"].startswith("building") else 0.05)
        for name, fn in PLANNERS.items():
            for k, (a, b) in enumerate(entry["pairs"]):
                t0 = time.perf_counter()
                try:
                    res = fn(m, a, b, r, **opts)
                except RkiError as e:
                    per[name]["ok"].append(False)
                    per[name]["errors"].append(f"{entry['name']}#{k}: {type(e).__name__}: {str(e)[:120]}")
                    continue
                dt = time.perf_counter() - t0
                per[name]["ok"].append(True)
                per[name]["ms"].append(dt * 1e3)
                per[name]["clr"].append(res.min_clearance)
                if math.isfinite(opt_len[k]):
                    per[name]["ratio"].append(res.length / opt_len[k])
                paths.setdefault(name, []).append(res.path)
                if name == "voronoi" and math.isfinite(ref[k]):
                    best = min(ref[k], float(m.clearance(np.array(a))[0]), float(m.clearance(np.array(b))[0]))
                    vor_ratios.append(res.min_clearance / best)
        save_png(OUT / f"planning_{entry['name']}.png", draw(entry, paths))
        print(f"  {entry['name']}: {len(entry['pairs'])} pairs done ({time.perf_counter() - t_start:.1f} s)")

    # visibility graph with about 800 corners: sweep vs naive in the same run
    field = random_polygon_field(134, 1, (0, 0, 60, 60), corners=6, radius_range=(0.5, 1.5), gap=0.8)
    grown = field.grow(0.0)
    sweep_s = []
    for _ in range(3):
        g_fast = build_visibility_graph(grown, method="sweep")
        sweep_s.append(g_fast.build_s)
    g_naive = build_visibility_graph(grown, method="naive")
    same = g_fast.edge_set() == g_naive.edge_set()

    q = cells_grid.build_quadtree(building_floor(1), 0.25, 0.05)
    g = cells_grid.build_grid(building_floor(1), 0.25, 0.05)
    lm = 0
    cases = local_minimum_cases()
    for pm, a, b in cases:
        try:
            potential.plan(pm, a, b, 0.3)
        except LocalMinimum:
            lm += 1

    planners = {}
    for name, d in per.items():
        planners[name] = {
            "success_rate": sum(d["ok"]) / len(d["ok"]),
            "median_ms": statistics.median(d["ms"]) if d["ms"] else None,
            "median_length_ratio": statistics.median(d["ratio"]) if d["ratio"] else None,
            "median_clearance_m": statistics.median(d["clr"]) if d["clr"] else None,
            "min_clearance_m": min(d["clr"]) if d["clr"] else None,
            "queries": len(d["ok"]),
            "failures": d["errors"][:12],
        }
    result = {
        "planners": planners,
        "visgraph_build_s_800": statistics.median(sweep_s),
        "visgraph_naive_s_800": g_naive.build_s,
        "visgraph_corners_800": grown.n_corners,
        "visgraph_edges_800": len(g_fast.edges),
        "visgraph_sweep_equals_naive": same,
        "optimal_rel_err": optimal_rel_err(),
        "voronoi_clearance_ratio": statistics.median(vor_ratios) if vor_ratios else None,
        "voronoi_clearance_ratio_min": min(vor_ratios) if vor_ratios else None,
        "quadtree_cell_ratio": q.n_leaves / g.n_cells,
        "quadtree_leaves": q.n_leaves,
        "grid_cells": g.n_cells,
        "pf_local_minimum_detected": lm / len(cases),
        "targets": TARGETS,
        "meta": {
            "date": datetime.datetime.now().isoformat(timespec="seconds"),
            "python": platform.python_version(), "numpy": np.__version__, "machine": platform.machine(),
            "maps": [e["name"] for e in maps()],
            "robot_radius_m": {"building/maze": 0.25, "random": 0.3},
            "grid_resolution_m": {"building/maze": 0.05, "random": 0.1},
            "timing": "wall time of each full plan() call incl. its graph/grid construction, median",
            "length_ratio": "path length / visibility-graph shortest path of the same query (arcs: 12 vertices)",
            "visgraph_800": "random field of 134 hexagons in 60x60 m, radius 0; sweep median of 3 builds, naive 1",
            "optimal_rel_err": "max over 20 rotated single-square cases vs the closed form",
            "voronoi_clearance_ratio": "median over queries of Voronoi path clearance / min(clr(A), clr(B), "
                                       "max-bottleneck clearance on a 0.025 m (building) / 0.05 m grid)",
            "quadtree_cell_ratio": "building floor 1, robot radius 0.25 m, finest 0.05 m",
            "pf_local_minimum": f"{len(cases)} U-shaped traps, opening away from the goal",
            "total_s": time.perf_counter() - t_start,
        },
    }
    (OUT / "planning.json").write_text(json.dumps(result, indent=2))

    print(f"\n{'planner':<16}{'success':>9}{'median ms':>11}{'len ratio':>11}{'clearance m':>13}")
    for name, p in planners.items():
        f = lambda v, fmt: (fmt % v) if v is not None else "-"  # noqa: E731
        print(f"{name:<16}{p['success_rate']:>9.2f}{f(p['median_ms'], '%.1f'):>11}"
              f"{f(p['median_length_ratio'], '%.3f'):>11}{f(p['median_clearance_m'], '%.3f'):>13}")
    print()
    rows = [("visgraph_build_s_800", result["visgraph_build_s_800"], "<=", 1.0),
            ("visgraph_naive_s_800", result["visgraph_naive_s_800"], "ref", None),
            ("optimal_rel_err", result["optimal_rel_err"], "<=", 1e-6),
            ("voronoi_clearance_ratio", result["voronoi_clearance_ratio"], ">=", 0.95),
            ("quadtree_cell_ratio", result["quadtree_cell_ratio"], "<=", 0.2),
            ("pf_local_minimum_detected", result["pf_local_minimum_detected"], ">=", 1.0)]
    for key, val, op, tgt in rows:
        ok = "" if tgt is None else ("ok" if (val <= tgt if op == "<=" else val >= tgt) else "MISSED")
        print(f"{key:<28}{val:>12.4g}  {op} {tgt if tgt is not None else '':<8} {ok}")
    print(f"sweep == naive edge set: {same} ({grown.n_corners} corners, {len(g_fast.edges)} edges)")
    print(f"wrote {OUT / 'planning.json'} and planning_<map>.png ({time.perf_counter() - t_start:.0f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
