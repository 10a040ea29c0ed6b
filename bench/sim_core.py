"""Benchmark of the ROS-free mobile simulator core on the lecture building.

Measures the real-time factor of :class:`MobileSim` with the sensor rates the
``mobile_sim`` node will use (internal step 200 Hz, laser 10 Hz, sonar 10 Hz,
encoders, gyro, bumper and ground truth 50 Hz, landmarks 5 Hz) while the robot
drives a scripted slalom along Corridor22 (close to walls part of the time),
and the per-call cost of one laser scan and one sonar ring. References in the
same run: the target real-time factor (100x, so that the node reaches 20x with
ROS publishing) and a per-beam Python loop for the laser.

Run from the repository root::

    python bench/sim_core.py [--runs 5] [--sim-seconds 60]

Prints a table and writes ``bench/results/sim_core.json``.
"""

from __future__ import annotations

import argparse
import json
import math
import platform
import statistics
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "src" / "rki_sim_bridge"))

from rki_sim_bridge.core import MobileSim, Pose2D, SimConfig, load_world  # noqa: E402
from rki_sim_bridge.core.sensors import cast_rays  # noqa: E402

TARGET_RTF = 100.0
NODE_PERIOD = 0.02  # [s] the node advances the sim in 20 ms chunks (50 Hz timer)


def slalom_run(sim_seconds: float, seed: int) -> tuple[float, int, float]:
    """Drive a slalom along Corridor22 and return (wall seconds, samples, distance)."""
    world = load_world("lecture_building")
    sim = MobileSim(world, SimConfig(seed=seed), Pose2D(1.5, 7.0, 0.0), 2)
    n = int(round(sim_seconds / NODE_PERIOD))
    samples = 0
    x_start = sim.x
    t0 = time.perf_counter()
    for k in range(n):
        t = k * NODE_PERIOD
        # Turn back at the corridor ends; weave +-0.6 m around the centre line.
        heading_goal = 0.0 if (t // 40.0) % 2 == 0 else math.pi
        err = math.atan2(math.sin(heading_goal - sim.theta), math.cos(heading_goal - sim.theta))
        sim.set_cmd(0.7, 1.5 * err + 0.8 * math.sin(0.6 * t))
        samples += len(sim.step(NODE_PERIOD))
    wall = time.perf_counter() - t0
    return wall, samples, abs(sim.x - x_start)


def per_call_us(fn, repeats: int = 300) -> float:
    """Median wall time of one call [us] over blocks of calls."""
    fn()
    blocks = []
    for _ in range(5):
        t0 = time.perf_counter()
        for _ in range(repeats):
            fn()
        blocks.append((time.perf_counter() - t0) / repeats * 1e6)
    return statistics.median(blocks)


def laser_reference_loop(sim: MobileSim) -> None:
    """Reference: the same scan, one beam at a time (no beam vectorisation)."""
    c = sim.config.laser
    segs = sim.world.geometry(sim.floor).opaque
    for a in sim.laser.beam_angles:
        ang = sim.theta + c.mount_yaw + a
        cast_rays(sim.x, sim.y, np.array([[math.cos(ang), math.sin(ang)]]), segs)


def main() -> int:
    """Run the benchmark, print the table, write the JSON result."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--sim-seconds", type=float, default=60.0)
    args = ap.parse_args()

    runs = []
    for r in range(args.runs):
        wall, samples, dist = slalom_run(args.sim_seconds, seed=r)
        runs.append({"wall_s": wall, "rtf": args.sim_seconds / wall, "samples": samples,
                     "distance_m": dist})
    rtf = statistics.median(r["rtf"] for r in runs)

    world = load_world("lecture_building")
    poses = {"corridor": (Pose2D(10.0, 7.0, 0.0), 2), "room": (Pose2D(9.0, 3.0, 1.2), 2),
             "lobby": (Pose2D(24.0, 3.0, 2.0), 1)}
    laser_us, sonar_us, ref_us, step_us = {}, {}, {}, {}
    for name, (pose, floor) in poses.items():
        sim = MobileSim(world, SimConfig(), pose, floor)
        laser_us[name] = per_call_us(sim.sample_laser)
        sonar_us[name] = per_call_us(sim.sample_sonar)
        ref_us[name] = per_call_us(lambda: laser_reference_loop(sim), repeats=20)
    # Internal step cost in free space and near a wall (narrow phase active).
    # Near the wall: 0.5 mm gap, so every step needs the narrow phase.
    for name, pose in (("free", Pose2D(10.0, 7.0, 0.0)),
                       ("near_wall", Pose2D(10.0, 6.2505, 0.0))):
        sim = MobileSim(world, SimConfig(ground_truth_rate_hz=0.0), pose, 2)

        def one_step(s=sim):
            s.set_cmd(0.3, 0.0)
            s._integrate(s._h)  # noqa: SLF001 - benchmark of the internal step itself
            s.y = pose.y
            s.x = pose.x
        step_us[name] = per_call_us(one_step, repeats=2000)

    laser_med = statistics.median(laser_us.values())
    sonar_med = statistics.median(sonar_us.values())
    ref_med = statistics.median(ref_us.values())
    ok = rtf >= TARGET_RTF
    rows = [
        ("core real-time factor (median of %d x %.0f s)" % (args.runs, args.sim_seconds),
         f"{rtf:8.1f} x", f">= {TARGET_RTF:.0f} x", "PASS" if ok else "FAIL"),
        ("laser scan, 181 beams (median over poses)", f"{laser_med:8.1f} us",
         f"ref per-beam loop {ref_med:.0f} us", f"{ref_med / laser_med:.0f}x faster"),
        ("sonar ring, 16 cones (median over poses)", f"{sonar_med:8.1f} us", "", ""),
        ("internal step, free space", f"{step_us['free']:8.1f} us", "", ""),
        ("internal step, 0.5 mm from a wall (narrow phase)",
         f"{step_us['near_wall']:8.1f} us", "", ""),
    ]
    print(f"{'quantity':52s} {'value':>12s}  {'reference':28s} {'verdict'}")
    for q, v, ref, verdict in rows:
        print(f"{q:52s} {v:>12s}  {ref:28s} {verdict}")
    print("runs: " + ", ".join(f"{r['rtf']:.1f}x" for r in runs))

    out = {
        "benchmark": "sim_core", "world": "lecture_building",
        "rates_hz": {"internal": 200, "laser": 10, "sonar": 10, "encoders": 50, "gyro": 50,
                     "bumper": 50, "ground_truth": 50, "landmarks": 5},
        "sim_seconds_per_run": args.sim_seconds, "node_period_s": NODE_PERIOD,
        "rtf_median": rtf, "rtf_runs": [r["rtf"] for r in runs], "target_rtf": TARGET_RTF,
        "meets_target": ok,
        "laser_scan_us": laser_us, "laser_scan_us_median": laser_med,
        "laser_reference_loop_us": ref_us,
        "sonar_ring_us": sonar_us, "sonar_ring_us_median": sonar_med,
        "internal_step_us": step_us,
        "python": platform.python_version(), "numpy": np.__version__,
        "machine": platform.machine(), "processor": platform.processor(),
    }
    dest = ROOT / "bench" / "results" / "sim_core.json"
    dest.parent.mkdir(parents=True, exist_ok=True)
    dest.write_text(json.dumps(out, indent=2) + "\n", encoding="utf-8")
    print(f"wrote {dest.relative_to(ROOT)}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
