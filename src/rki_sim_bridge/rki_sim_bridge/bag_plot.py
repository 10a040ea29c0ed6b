"""rki_bag_plot: turn a bag into PNG figures (no matplotlib needed).

    rki_bag_plot bags/mobile_tour --out /tmp/plots

Draws what the bag holds: the trajectories of ``/ground_truth``, ``/odom``
and ``/pose`` in the plane (``trajectories.png``; ground truth black, odometry
orange, fused pose blue; the odometry starts at the odom frame's origin and is
drawn from the ground truth's first pose), for a mobile run with ``/world_map``
the summary per floor (``mobile_summary.png``: map, unmapped obstacles, line
map, planned paths, trajectories, where the navigator avoided; colours in
:mod:`rki_sim_bridge.mobile_plot`), the covered share of the reachable cells
of ``/coverage_progress`` over time (``coverage.png``, 0 to 1, grid lines at
0.25 steps; one curve per region, colours in turn), and the tool deviation of
``/axis_control_state`` over time (``tool_deviation.png``, in mm). A progress
line is printed while reading long bags. The figures have no text: the colour
key is this docstring and the printed summary.
"""
from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import numpy as np

from rki_sim_bridge.arm_core.png import line_plot, write_png
from rki_sim_bridge.bags import Bag, BagError
from rki_sim_bridge.mobile_plot import mobile_summary_image

COLORS = {"/ground_truth": (0, 0, 0), "/odom": (230, 140, 0), "/pose": (0, 110, 220)}


def _yaw(q) -> float:
    return math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))


def read_series(bag: Bag, progress=None) -> dict[str, list[tuple[float, ...]]]:
    """From the bag: (t [s], x, y, yaw) per pose topic, (t, deviation [m]) for the arm and
    (t, region, cells covered, cells reachable) for a coverage run."""
    wanted = [t for t in (*COLORS, "/axis_control_state", "/coverage_progress") if t in bag.topics]
    total = sum(bag.topics[t].message_count for t in wanted) or 1
    out: dict[str, list[tuple[float, ...]]] = {t: [] for t in wanted}
    for k, raw in enumerate(bag.messages(wanted)):
        m = bag.decode(raw)
        t = m.header.stamp.sec + m.header.stamp.nanosec * 1e-9
        if raw.topic == "/axis_control_state":
            out[raw.topic].append((t, float(m.tool_deviation)))
        elif raw.topic == "/coverage_progress":
            out[raw.topic].append((t, m.region, int(m.cells_covered), int(m.cells_reachable)))
        else:
            p = m.pose.pose
            out[raw.topic].append((t, p.position.x, p.position.y, _yaw(p.orientation)))
        if progress is not None and k % max(1, total // 10) == 0:
            progress(k / total)
    return out


def trajectories_png(series: dict, path: Path) -> bool:
    """Plot the planar trajectories; False if the bag has none."""
    curves = {}
    for topic in COLORS:
        pts = np.array([s[1:3] for s in series.get(topic, [])])
        if len(pts) < 2:
            continue
        curves[topic] = pts
    if not curves:
        return False
    if "/odom" in curves and "/ground_truth" in curves:  # odom frame -> map frame at the first ground truth
        x0, y0, th0 = series["/ground_truth"][0][1:4]
        c, s = math.cos(th0), math.sin(th0)
        o = curves["/odom"]
        curves["/odom"] = np.column_stack([x0 + c * o[:, 0] - s * o[:, 1], y0 + s * o[:, 0] + c * o[:, 1]])
    allpts = np.vstack(list(curves.values()))
    lo, hi = allpts.min(axis=0) - 0.5, allpts.max(axis=0) + 0.5
    img = line_plot([p[:, 0] for p in curves.values()], [p[:, 1] for p in curves.values()],
                    [COLORS[t] for t in curves], (float(lo[1]), float(hi[1])), size=(900, 700))
    write_png(path, img)
    return True


def deviation_png(series: dict, path: Path) -> bool:
    """Plot the arm's tool deviation over time [mm]; False if the bag has none."""
    data = np.array(series.get("/axis_control_state", []))
    if len(data) < 2:
        return False
    dev = data[:, 1] * 1e3
    top = max(1e-3, float(np.nanmax(dev)) * 1.1)
    write_png(path, line_plot([data[:, 0]], [dev], [(0, 120, 220)], (0.0, top), (top / 2,)))
    return True


REGION_COLORS = [(0, 150, 60), (200, 0, 120), (0, 110, 220), (230, 140, 0)]


def coverage_png(series: dict, path: Path) -> dict | None:
    """Plot the covered share of the reachable cells over time per region; None if the bag has none.

    Returns the last (covered, reachable) per region.
    """
    by_region: dict[str, list[tuple[float, float]]] = {}
    last: dict[str, tuple[int, int]] = {}
    for t, region, covered, reachable in series.get("/coverage_progress", []):
        if reachable > 0:
            by_region.setdefault(region, []).append((t, covered / reachable))
            last[region] = (covered, reachable)
    curves = {r: np.array(v) for r, v in by_region.items() if len(v) >= 2}
    if not curves:
        return None
    write_png(path, line_plot([c[:, 0] for c in curves.values()], [c[:, 1] for c in curves.values()],
                              [REGION_COLORS[k % len(REGION_COLORS)] for k in range(len(curves))], (0.0, 1.05),
                              (0.25, 0.5, 0.75, 1.0)))
    return {r: last[r] for r in curves}


def main(argv: list[str] | None = None) -> int:
    """Entry point of ``rki_bag_plot``."""
    parser = argparse.ArgumentParser(prog="rki_bag_plot", description=__doc__.split("\n\n")[0])
    parser.add_argument("bag", help="bag directory or .mcap file")
    parser.add_argument("--out", required=True, help="directory for the PNG files (created)")
    args = parser.parse_args(argv)
    try:
        bag = Bag(args.bag)
        series = read_series(bag, lambda f: print(f"\rreading {args.bag}: {f:4.0%}", end="", file=sys.stderr))
    except BagError as exc:
        print(f"rki_bag_plot: {exc}", file=sys.stderr)
        return 1
    print(file=sys.stderr)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    written = []
    if trajectories_png(series, out / "trajectories.png"):
        written.append("trajectories.png (ground truth black, odometry orange, fused blue)")
    summary = mobile_summary_image(bag)
    if summary is not None:
        write_png(out / "mobile_summary.png", summary[0])
        info = summary[1]
        written.append(f"mobile_summary.png (floors {info['floors']}, lines per floor {info['lines']}; walls grey, "
                       "unmapped obstacles red, line map blue, plans green, ground truth black, pose light blue, "
                       "avoidance orange)")
    covered = coverage_png(series, out / "coverage.png")
    if covered:
        written.append("coverage.png (covered share over time; " + ", ".join(
            f"{r or 'region'}: {c} of {n} cells" for r, (c, n) in covered.items()) + ")")
    if deviation_png(series, out / "tool_deviation.png"):
        dev = np.array(series["/axis_control_state"])[:, 1]
        written.append(f"tool_deviation.png (max {np.nanmax(dev) * 1e3:.3f} mm)")
    if not written:
        print(f"rki_bag_plot: {args.bag} has none of "
              f"{list(COLORS) + ['/world_map', '/axis_control_state', '/coverage_progress']}", file=sys.stderr)
        return 1
    for w in written:
        print(f"wrote {out / w}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
