#!/usr/bin/env python3
"""One table of every benchmark's headline figures against the issues' targets.

    .venv/bin/python bench/_summary.py        (./run.sh bench runs it after all benchmarks)

Reads bench/results/NAME.json as the benchmarks last wrote them; a missing
file or key is shown as "-" (not run). The targets are the issues' own.
"""
from __future__ import annotations

import json
import math
from pathlib import Path

RESULTS = Path(__file__).resolve().parent / "results"

#: (benchmark, figure, path of keys in its JSON, comparison, target)
ROWS = [
    ("sim", "node real-time factor, all topics", ("real_time_factor",), ">=", 20.0),
    ("localization", "fused rms error [m]", ("fused_rms_m",), "<=", 0.10),
    ("localization", "odometry-only rms error [m]", ("odom_rms_m",), ">=", 1.0),
    ("localization", "NEES in 95 % bounds", ("nees_in_bounds",), ">=", 0.90),
    ("localization", "filter cycles per second", ("fusion_hz",), ">=", 1000.0),
    ("localization", "fusion_node CPU at 100 Hz", ("node_cpu_fraction",), "<", 0.10),
    ("ik", "numeric IK success (kr160)", ("kr160", "numeric_success"), ">=", 0.995),
    ("ik", "numeric IK median [ms] (kr160)", ("kr160", "numeric_median_ms"), "<=", 1.0),
    ("ik", "analytic IK success (kr160)", ("kr160", "analytic_success"), ">=", 1.0),
    ("ik", "analytic IK median [us] (kr160)", ("kr160", "analytic_median_us"), "<=", 50.0),
    ("ik", "FK -> IK -> FK round trip (kr160)", ("kr160", "roundtrip_max_err"), "<=", 1e-9),
    ("planning", "visibility graph build, 800 corners [s]", ("visgraph_build_s_800",), "<=", 1.0),
    ("planning", "path length rel. error", ("optimal_rel_err",), "<=", 1e-6),
    ("planning", "Voronoi clearance ratio", ("voronoi_clearance_ratio",), ">=", 0.95),
    ("planning", "quadtree / grid cells", ("quadtree_cell_ratio",), "<=", 0.2),
    ("planning", "potential local minima detected", ("pf_local_minimum_detected",), ">=", 1.0),
    ("linemap", "wall coverage", ("wall_coverage",), ">=", 0.95),
    ("linemap", "spurious ratio", ("spurious_ratio",), "<=", 0.05),
    ("linemap", "line tracking scans/s", ("scans_per_s",), ">=", 500.0),
    ("linemap", "ACES points within 5 cm", ("real_points_within_5cm",), ">=", 0.90),
    ("coverage", "coverage, known map", ("coverage_known",), ">=", 1.0),
    ("coverage", "coverage, unknown map", ("coverage_unknown",), ">=", 0.99),
    ("coverage", "length ratio", ("length_ratio",), "<=", 1.15),
    ("coverage", "driven coverage", ("driven_coverage",), ">=", 0.98),
    ("navigation", "goal rate", ("goal_rate",), ">=", 0.95),
    ("navigation", "collisions", ("collisions",), "<=", 0),
    ("navigation", "reaction [ms]", ("reaction_ms",), "<=", 110.0),
    ("control", "controller step p99 [us]", ("loop_us_p99", "max"), "<=", 100.0),
    ("control", "arm simulator real-time factor", ("sim_rtf",), ">=", 5.0),
    ("control", "lecture ordering of the five structures", ("ordering_holds", "all"), "==", True),
    ("safety", "violations", ("violations",), "<=", 0),
    ("safety", "stop latency [ms]", ("stop_latency_ms",), "<=", 10.0),
    ("safety", "false stops", ("false_stops",), "<=", 0),
    ("bags", "recorded msg/s without drop", ("record_msgs_per_s",), ">=", 20000.0),
    ("bags", "read msg/s", ("read_msgs_per_s",), ">=", 50000.0),
]
OPS = {">=": lambda v, t: v >= t, "<=": lambda v, t: v <= t, "<": lambda v, t: v < t, "==": lambda v, t: v == t}


def lookup(data: dict, path: tuple[str, ...]):
    for key in path:
        if not isinstance(data, dict) or key not in data:
            return None
        data = data[key]
    return data


def fmt(v) -> str:
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, (int, float)) and not isinstance(v, bool):
        if v != 0 and (abs(v) < 1e-3 or abs(v) >= 1e5):
            return f"{v:.2e}"
        return f"{v:,.4g}" if isinstance(v, float) else f"{v:,}"
    return "-" if v is None else str(v)


def main() -> int:
    cache: dict[str, dict | None] = {}
    print(f"{'benchmark':<13}{'figure':<42}{'measured':>12}  {'target':<12}{'met':<4}")
    met = failed = missing = 0
    for bench, label, path, op, target in ROWS:
        if bench not in cache:
            try:
                cache[bench] = json.loads((RESULTS / f"{bench}.json").read_text())
            except (OSError, ValueError):
                cache[bench] = None
        value = lookup(cache[bench], path) if cache[bench] is not None else None
        if value is None or (isinstance(value, float) and math.isnan(value)):
            ok, missing = "-", missing + 1
        elif OPS[op](value, target):
            ok, met = "yes", met + 1
        else:
            ok, failed = "NO", failed + 1
        print(f"{bench:<13}{label:<42}{fmt(value):>12}  {op + ' ' + fmt(target):<12}{ok:<4}")
    print(f"{met} met, {failed} not met, {missing} not measured (bench/results/*.json)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
