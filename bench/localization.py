"""Localization benchmark: odometry vs. odometry+gyro vs. EKF fusion (Lecture 2.1, 2.2).

The simulated robot (core :class:`MobileSim`, seed fixed) drives a fixed route of
three loops through Corridor22 and seven rooms of floor 2 of the lecture
building, through their doors and around the unmapped corridor boxes. The drive
has the ``mobile_sim`` node's "default noise" (wheel radii x1.003 / x0.998,
track width x1.01, slip std 0.005); the sensors have the core's default
configurations. A waypoint follower steers with the ground truth (only the
driver; the estimators see sensor data only). Three estimators run on the same
samples:

* ``odometry``: wheel odometry, the lecture's arc approximation (2.2, Odometrie);
* ``odometry+gyro``: the wheels' Δd with the heading integrated from the gyro
  (bias from a 2 s standstill at the start), no landmarks;
* ``fused``: :class:`LocalizationEkf` with odometry prediction, gyro and
  landmark range/bearing updates (2.1 Positionsbestimmung, 2.2 Sensorfusion).

NEES: the 3-DOF pose NEES ``eᵀ P⁻¹ e`` (e = [x, y, θ] error, θ wrapped) of the
fused estimate at every ground-truth sample (50 Hz); ``nees_in_bounds`` is the
fraction of samples inside the two-sided 95 % interval of one chi2(3) value,
[0.216, 9.348]. ``fusion_hz`` is the number of predict+update cycles (one
odometry prediction with all the gyro and landmark updates that follow it) per
second of CPU time spent in the filter during the run; ``fusion_hz_micro`` the
same for a bare predict + gyro-update loop.

Noise parameters, from the sensor and drive models (no fitting to the result):

* gyro: white noise 0.002 rad/s and bias walk 1e-4 rad/s/√s from ``GyroConfig``;
  initial bias std 0.001 rad/s (``GyroConfig.bias_std``). The gyro samples the
  rate at its stamp, the state carries the odometry interval's mean rate; with
  the drive's angular-acceleration limit a_max = 5 rad/s² the difference is
  uniform in ±a_max dt/2, i.e. std a_max dt / (2√3) = 0.029 rad/s, added as
  ``gyro_timing_std``.
* landmarks: 0.02 m and 1° from ``LandmarkConfig``.
* wheels: var(Δd_i) = k |Δd_i| with k = ε² D_ref + s² h v: the random-walk model
  covers a systematic per-wheel scale tolerance ε = 1 % (the largest calibration
  error, the track width's) over D_ref = 1 m of travel, plus the slip (std s =
  0.005 per internal step of h v = 5 ms x 0.5 m/s).

Run from the repository root::

    .venv/bin/python bench/localization.py [--loops 3] [--seed 1]

Prints a table and writes ``bench/results/localization.json``.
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
sys.path.insert(0, str(ROOT / "src" / "rki_mobile"))

from rki_mobile.core.ekf import EkfConfig, LocalizationEkf, nees, nees_bounds  # noqa: E402
from rki_mobile.core.geometry2d import Pose2D as MPose, wrap_angle  # noqa: E402
from rki_mobile.core.odometry import Odometry, OdometryConfig  # noqa: E402
from rki_sim_bridge.core import (BumperSample, DiffDriveConfig, EncoderSample,  # noqa: E402
                                 GroundTruth, GyroSample, LandmarkSample, MobileSim, Pose2D,
                                 SimConfig, load_world)

# "default noise" of the mobile_sim node (sim_params.NODE_DEFAULTS)
DRIVE = DiffDriveConfig(left_radius_scale=1.003, right_radius_scale=0.998,
                        track_width_scale=1.01, slip_std=0.005)
FLOOR = 2
START = Pose2D(9.0, 3.0, math.pi / 2)     # centre of Room23, facing its door
PERIOD = 0.02                             # driver / stepping period [s]
SPEED = 0.5                               # cruise speed [m/s]
STANDSTILL = 2.0                          # standstill at the start [s]

# One loop (floor 2). Door crossings are entered and left along the door normal;
# the westward corridor leg runs at y = 7.1 (box at x 20..20.6 reaches y = 6.65), and
# the route never passes the trolley at x = 28 (it reaches down to y = 7.2).
LOOP: list[tuple[float, float]] = [
    (10.5, 4.8), (10.5, 7.0),                    # Room23 -> Corridor22
    (13.5, 7.0), (13.5, 4.8),                    # -> Room25
    (15.0, 3.0), (16.8, 3.0), (19.2, 3.0),       # Room25 -> Room27 (door at x = 18)
    (22.5, 4.8), (22.5, 7.0),                    # Room27 -> Corridor22
    (24.0, 7.0), (24.0, 9.2), (26.5, 11.0),      # -> Room28 and back
    (24.0, 9.2), (24.0, 7.1),
    (15.5, 7.1), (15.5, 12.0),                   # corridor west, Corridor24
    (17.7, 12.0), (19.5, 11.0), (17.7, 12.0),    # Room26 and back
    (15.5, 12.0), (15.5, 11.0), (13.3, 11.0),    # -> Room24 (door at x = 14.5)
    (10.0, 9.3), (10.0, 7.0),                    # Room24 -> Corridor22
    (4.5, 7.0), (4.5, 9.2), (3.0, 11.0),         # Room22 and back
    (4.5, 9.2), (4.5, 7.0), (4.5, 4.8),          # -> Room21
    (3.0, 3.0), (4.8, 3.0), (7.2, 3.0),          # Room21 -> Room23 (door at x = 6)
    (9.0, 3.0),
]

TARGETS = {"fused_rms_m": 0.10, "odom_rms_m_min": 1.0, "nees_in_bounds": 0.90,
           "fusion_hz": 1000.0, "node_cpu_fraction_max": 0.10}


def noise_parameters(sim_cfg: SimConfig) -> tuple[OdometryConfig, EkfConfig, float]:
    """Odometry and EKF noise parameters derived from the sensor/drive models (see doc)."""
    d, g, lm = sim_cfg.drive, sim_cfg.gyro, sim_cfg.landmarks
    eps = max(abs(d.left_radius_scale - 1.0), abs(d.right_radius_scale - 1.0),
              abs(d.track_width_scale - 1.0))
    d_ref = 1.0
    k = eps * eps * d_ref + d.slip_std ** 2 * SPEED / sim_cfg.internal_rate_hz
    odo_cfg = OdometryConfig(wheel_radius=d.wheel_radius, track_width=d.track_width,
                             integration="arc_approx", k_left=k, k_right=k)
    timing = d.max_angular_accel * (1.0 / sim_cfg.encoders.rate_hz) / (2.0 * math.sqrt(3.0))
    ekf_cfg = EkfConfig(gyro_noise_std=g.noise_std, gyro_timing_std=timing,
                        gyro_bias_walk=g.bias_walk, landmark_range_std=lm.range_std,
                        landmark_bearing_std=lm.bearing_std, gate_probability=0.999,
                        history_s=0.5)
    return odo_cfg, ekf_cfg, max(g.bias_std, 1e-4)


def command(x: float, y: float, th: float, goal: tuple[float, float]) -> tuple[float, float]:
    """Waypoint follower (ground truth): turn on the spot if far off, else drive and steer."""
    err = wrap_angle(math.atan2(goal[1] - y, goal[0] - x) - th)
    omega = max(-1.2, min(1.2, 3.0 * err))
    if abs(err) > 0.3:
        return 0.0, omega
    dist = math.hypot(goal[0] - x, goal[1] - y)
    return min(SPEED, 0.3 + dist), omega


class GyroOdometry:
    """Wheels' Δd with the heading integrated from the bias-corrected gyro (no landmarks)."""

    def __init__(self, pose: Pose2D) -> None:
        self.x, self.y, self.theta = pose.x, pose.y, pose.theta
        self.bias = 0.0
        self._dd = 0.0
        self._t_gyro: float | None = None

    def encoder(self, delta_d: float) -> None:
        self._dd += delta_d

    def gyro(self, stamp: float, rate: float) -> None:
        if self._t_gyro is not None:
            dth = (rate - self.bias) * (stamp - self._t_gyro)
            phi = self.theta + 0.5 * dth          # the lecture's arc approximation
            self.x += self._dd * math.cos(phi)
            self.y += self._dd * math.sin(phi)
            self.theta += dth
        self._dd = 0.0
        self._t_gyro = stamp


def run(loops: int, seed: int) -> dict:
    """Drive the route once, feeding all three estimators; return the figures."""
    world = load_world("lecture_building")
    sim_cfg = SimConfig(seed=seed, drive=DRIVE)
    sim = MobileSim(world, sim_cfg, START, FLOOR)
    odo_cfg, ekf_cfg, bias_std = noise_parameters(sim_cfg)
    lm_map = {f: {lm.id: (lm.x, lm.y) for lm in world.landmarks if lm.floor == f}
              for f in world.floor_numbers}
    odo = Odometry(odo_cfg, MPose(START.x, START.y, START.theta))
    gyo = GyroOdometry(START)
    p0 = np.diag([0.05 ** 2, 0.05 ** 2, math.radians(2.0) ** 2])
    start_est = MPose(START.x, START.y, START.theta)
    ekf = LocalizationEkf(ekf_cfg, lm_map, start_est, p0, 0.0, FLOOR, 0.0, bias_std)
    lo, hi = nees_bounds(3, 0.95)

    route = [wp for _ in range(loops) for wp in LOOP]
    wp_i = 0
    standstill_rates: list[float] = []
    err = {"odometry": [], "odometry+gyro": [], "fused": []}
    head_err: list[float] = []
    nees_vals: list[float] = []
    ekf_time = 0.0
    cycles = 0
    path = 0.0
    last_xy = (sim.x, sim.y)
    contacts = 0
    t_limit = 3600.0
    while wp_i < len(route) and sim.time < t_limit:
        if sim.time < STANDSTILL:
            v, w = 0.0, 0.0
        else:
            goal = route[wp_i]
            if math.hypot(goal[0] - sim.x, goal[1] - sim.y) < 0.12:
                wp_i += 1
                continue
            v, w = command(sim.x, sim.y, sim.theta, goal)
        sim.set_cmd(v, w)
        for s in sim.step(PERIOD):
            if isinstance(s, EncoderSample):
                step = odo.update(s.stamp, s.angle_left, s.angle_right)
                gyo.encoder(step.delta_d)
                t0 = time.perf_counter()
                if ekf.predict_odometry(step):
                    cycles += 1
                ekf_time += time.perf_counter() - t0
            elif isinstance(s, GyroSample):
                if s.stamp <= STANDSTILL:
                    standstill_rates.append(s.yaw_rate)
                    gyo.bias = statistics.fmean(standstill_rates)
                gyo.gyro(s.stamp, s.yaw_rate)
                t0 = time.perf_counter()
                ekf.update_gyro(s.stamp, s.yaw_rate)
                ekf_time += time.perf_counter() - t0
            elif isinstance(s, LandmarkSample):
                t0 = time.perf_counter()
                ekf.update_landmarks(s.stamp, s.floor, s.ids, s.ranges, s.bearings)
                ekf_time += time.perf_counter() - t0
            elif isinstance(s, BumperSample):
                contacts += int(np.any(s.contacts))
            elif isinstance(s, GroundTruth):
                gt = s.pose
                path += math.hypot(gt.x - last_xy[0], gt.y - last_xy[1])
                last_xy = (gt.x, gt.y)
                po = odo.pose
                err["odometry"].append(math.hypot(po.x - gt.x, po.y - gt.y))
                err["odometry+gyro"].append(math.hypot(gyo.x - gt.x, gyo.y - gt.y))
                pf = ekf.pose
                err["fused"].append(math.hypot(pf.x - gt.x, pf.y - gt.y))
                head_err.append(wrap_angle(pf.theta - gt.theta))
                nees_vals.append(nees([pf.x, pf.y, pf.theta], ekf.pose_covariance,
                                      [gt.x, gt.y, gt.theta]))
    rms = {k: math.sqrt(statistics.fmean(e * e for e in v)) for k, v in err.items()}
    final = {k: v[-1] for k, v in err.items()}
    inb = sum(lo <= n <= hi for n in nees_vals) / len(nees_vals)
    counters = {k: vars(c) for k, c in ekf.counters.items()}
    return {
        "path_length_m": path, "sim_time_s": sim.time, "route_completed": wp_i >= len(route),
        "waypoints": len(route), "bumper_contact_samples": contacts,
        "odom_rms_m": rms["odometry"], "odom_final_m": final["odometry"],
        "odom_max_m": max(err["odometry"]),
        "odom_gyro_rms_m": rms["odometry+gyro"], "odom_gyro_final_m": final["odometry+gyro"],
        "odom_gyro_max_m": max(err["odometry+gyro"]),
        "fused_rms_m": rms["fused"], "fused_final_m": final["fused"],
        "fused_max_m": max(err["fused"]),
        "fused_heading_rms_deg": math.degrees(math.sqrt(statistics.fmean(h * h for h in head_err))),
        "nees_in_bounds": inb, "nees_mean": statistics.fmean(nees_vals),
        "nees_bounds": [lo, hi], "nees_samples": len(nees_vals),
        "nees_fraction_below": sum(n < lo for n in nees_vals) / len(nees_vals),
        "nees_fraction_above": sum(n > hi for n in nees_vals) / len(nees_vals),
        "fusion_hz": cycles / ekf_time, "fusion_cycles": cycles,
        "gyro_bias_true_final": sim.gyro.bias, "gyro_bias_est_final": ekf.gyro_bias[0],
        "gyro_bias_est_std_final": ekf.gyro_bias[1], "gyro_bias_standstill": gyo.bias,
        "ekf_counters": counters, "odometry_gaps": odo.counters.gaps,
        "params": {"odometry_k_m": odo_cfg.k_left, "gyro_noise_std": ekf_cfg.gyro_noise_std,
                   "gyro_timing_std": ekf_cfg.gyro_timing_std,
                   "gyro_bias_walk": ekf_cfg.gyro_bias_walk, "gyro_bias_std0": bias_std,
                   "landmark_range_std": ekf_cfg.landmark_range_std,
                   "landmark_bearing_std": ekf_cfg.landmark_bearing_std,
                   "gate_probability": ekf_cfg.gate_probability,
                   "history_s": ekf_cfg.history_s},
    }


def micro_fusion_hz(repeats: int = 5, n: int = 4000) -> float:
    """Median rate of bare predict + gyro-update cycles [1/s]."""
    rates = []
    Q = np.diag([1e-6, 1e-5])
    for _ in range(repeats):
        ekf = LocalizationEkf(EkfConfig(), {}, MPose(), None, 0.0, 0)
        t0 = time.perf_counter()
        for k in range(1, n + 1):
            t = 0.02 * k
            ekf.predict(t, 0.02, 0.01, 0.001, Q)
            ekf.update_gyro(t, 0.05)
        rates.append(n / (time.perf_counter() - t0))
    return statistics.median(rates)


def node_load(seconds: float = 10.0, rate_hz: float = 100.0, domain: int = 71) -> dict:
    """CPU share of fusion_node (own process, pinned to core 0) fed odom and imu at ``rate_hz``.

    This process (on core 1) publishes synthetic odom and imu messages at ``rate_hz`` and
    landmark fixes at 5 Hz of a robot driving a circle, counts the fused poses that come
    back, and reads the node's CPU time from /proc/PID/stat.
    """
    import os
    import subprocess

    import rclpy
    from geometry_msgs.msg import PoseWithCovarianceStamped
    from nav_msgs.msg import Odometry as OdometryMsg
    from rclpy.experimental import EventsExecutor
    from rclpy.node import Node
    from rclpy.qos import qos_profile_sensor_data
    from rki_msgs.msg import Landmark, LandmarkArray
    from sensor_msgs.msg import Imu

    from rki_mobile.conversions import pose_xy_yaw

    world = ROOT / "src" / "rki_sim_bridge" / "rki_sim_bridge" / "worlds" / "lecture_building.yaml"
    env = dict(os.environ, ROS_DOMAIN_ID=str(domain), ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")
    exe = Path(sys.prefix) / "lib" / "rki_mobile" / "fusion_node"
    proc = subprocess.Popen(["taskset", "-c", "0", str(exe), "--ros-args", "-p", f"landmark_file:={world}",
                             "-p", "initial_pose:=[9.0,3.0,0.0]", "-p", "initial_floor:=2", "--log-level", "error"],
                            env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    os.sched_setaffinity(0, {1})
    rclpy.init(domain_id=domain)
    node = Node("fusion_load")
    fused = []
    node.create_subscription(PoseWithCovarianceStamped, "pose", lambda m: fused.append(1), 1000)
    odom_pub = node.create_publisher(OdometryMsg, "odom", 50)
    imu_pub = node.create_publisher(Imu, "imu", qos_profile_sensor_data)
    lm_pub = node.create_publisher(LandmarkArray, "landmarks", qos_profile_sensor_data)
    ex = EventsExecutor()
    ex.add_node(node)

    def stamp(msg, t):
        msg.header.stamp.sec, msg.header.stamp.nanosec = int(t), int(round((t % 1.0) * 1e9))
        return msg

    def cpu_s() -> float:
        fields = Path(f"/proc/{proc.pid}/stat").read_text().rsplit(")", 1)[1].split()
        return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")
    try:
        t_end = time.monotonic() + 20.0
        while odom_pub.get_subscription_count() == 0 and time.monotonic() < t_end:
            ex.spin_once(timeout_sec=0.05)
        time.sleep(1.0)
        n = int(seconds * rate_hz)
        period = 1.0 / rate_hz
        cpu0, wall0, fused0 = cpu_s(), time.monotonic(), len(fused)
        for k in range(n):
            t = 1.0 + k * period
            th = 0.5 * t
            odom = OdometryMsg()
            odom.pose.pose = pose_xy_yaw(math.cos(th), math.sin(th), th + math.pi / 2)
            odom_pub.publish(stamp(odom, t))
            imu = Imu()
            imu.angular_velocity.z = 0.5
            imu_pub.publish(stamp(imu, t))
            if k % int(rate_hz / 5) == 0:
                lm_pub.publish(stamp(LandmarkArray(landmarks=[Landmark(id=213, range=3.0, bearing=0.1,
                                                                        range_variance=4e-4,
                                                                        bearing_variance=3e-4)]), t))
            deadline = wall0 + (k + 1) * period
            while time.monotonic() < deadline:
                ex.spin_once(timeout_sec=max(0.0, deadline - time.monotonic()))
        time.sleep(0.5)
        for _ in range(20):
            ex.spin_once(timeout_sec=0.01)
        cpu, wall = cpu_s() - cpu0, time.monotonic() - wall0
    finally:
        proc.send_signal(2)
        try:
            proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            proc.kill()
        ex.shutdown()
        node.destroy_node()
        rclpy.try_shutdown()
    return {"node_cpu_fraction": cpu / wall, "node_input_hz": rate_hz,
            "node_outputs_per_input": (len(fused) - fused0) / n}


def main() -> int:
    """Run the benchmark, print the table, write the JSON result."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--loops", type=int, default=3)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--no-node", action="store_true", help="skip the fusion_node load measurement")
    args = ap.parse_args()

    wall0 = time.perf_counter()
    res = run(args.loops, args.seed)
    res["fusion_hz_micro"] = micro_fusion_hz()
    if not args.no_node:
        res.update(node_load())
    wall = time.perf_counter() - wall0

    checks = {
        "fused_rms_m": res["fused_rms_m"] <= TARGETS["fused_rms_m"],
        "odom_rms_m": res["odom_rms_m"] > TARGETS["odom_rms_m_min"],
        "nees_in_bounds": res["nees_in_bounds"] >= TARGETS["nees_in_bounds"],
        "fusion_hz": res["fusion_hz"] >= TARGETS["fusion_hz"],
    }
    if "node_cpu_fraction" in res:
        checks["node_cpu_fraction"] = (res["node_cpu_fraction"] < TARGETS["node_cpu_fraction_max"]
                                       and res["node_outputs_per_input"] >= 0.99)
    print(f"route: {res['path_length_m']:.1f} m in {res['sim_time_s']:.0f} s sim "
          f"({args.loops} loops, floor {FLOOR}, seed {args.seed}), completed: "
          f"{res['route_completed']}, bumper contacts: {res['bumper_contact_samples']}")
    print(f"{'estimator':16s} {'rms [m]':>9s} {'final [m]':>10s} {'max [m]':>9s}")
    for name, key in (("odometry", "odom"), ("odometry+gyro", "odom_gyro"), ("fused", "fused")):
        print(f"{name:16s} {res[key + '_rms_m']:9.3f} {res[key + '_final_m']:10.3f} "
              f"{res[key + '_max_m']:9.3f}")
    rows = [
        ("fused_rms_m", f"{res['fused_rms_m']:.3f}", f"<= {TARGETS['fused_rms_m']}"),
        ("odom_rms_m (same run)", f"{res['odom_rms_m']:.3f}", f"> {TARGETS['odom_rms_m_min']}"),
        ("nees_in_bounds (pose 3-DOF, chi2(3) 95%)", f"{res['nees_in_bounds']:.3f}",
         f">= {TARGETS['nees_in_bounds']}"),
        ("fusion_hz (in run)", f"{res['fusion_hz']:.0f}", f">= {TARGETS['fusion_hz']:.0f}"),
    ]
    if "node_cpu_fraction" in res:
        rows.append((f"fusion_node CPU at {res['node_input_hz']:.0f} Hz input", f"{res['node_cpu_fraction']:.3f}",
                     f"< {TARGETS['node_cpu_fraction_max']} (keeps up: {res['node_outputs_per_input']:.3f})"))
    print(f"\n{'quantity':42s} {'value':>10s}  {'target':10s} verdict")
    for (q, v, t), ok in zip(rows, checks.values()):
        print(f"{q:42s} {v:>10s}  {t:10s} {'PASS' if ok else 'FAIL'}")
    print(f"fused heading rms {res['fused_heading_rms_deg']:.2f} deg, NEES mean "
          f"{res['nees_mean']:.2f} (below {res['nees_fraction_below']:.3f}, above "
          f"{res['nees_fraction_above']:.3f}), fusion_hz_micro {res['fusion_hz_micro']:.0f}, "
          f"gyro bias true {res['gyro_bias_true_final']:.5f} est "
          f"{res['gyro_bias_est_final']:.5f} +- {res['gyro_bias_est_std_final']:.5f} rad/s")

    out = {
        "benchmark": "localization", "world": "lecture_building", "floor": FLOOR,
        **res,
        "targets": TARGETS, "meets_targets": checks, "all_targets_met": all(checks.values()),
        "meta": {
            "seed": args.seed, "loops": args.loops, "drive": "default noise of mobile_sim: "
            "left_radius_scale 1.003, right_radius_scale 0.998, track_width_scale 1.01, "
            "slip_std 0.005; core default sensor configs",
            "driver": "waypoint follower on ground truth (driver only)",
            "nees": "pose 3-DOF NEES at every ground-truth sample (50 Hz); in bounds = inside "
                    "the two-sided 95% interval of one chi2(3) value",
            "fusion_hz": "odometry predictions (each followed by its gyro and landmark "
                         "updates) per second of CPU time in the EKF during the run; "
                         "fusion_hz_micro: bare predict + gyro update loop, median of 5",
            "odometry_gyro": "wheel delta_d with gyro heading, bias = mean gyro over the "
                             f"first {STANDSTILL} s standstill; no landmarks",
            "node_load": "fusion_node in its own process pinned to one core (taskset), fed synthetic "
                         "odom and imu at node_input_hz and landmarks at 5 Hz from another process on the "
                         "other core; node_cpu_fraction = its CPU time (utime + stime) / wall time; "
                         "node_outputs_per_input = fused poses published per odom message",
            "wall_s": wall, "python": platform.python_version(), "numpy": np.__version__,
            "machine": platform.machine(),
        },
    }
    dest = ROOT / "bench" / "results" / "localization.json"
    dest.parent.mkdir(parents=True, exist_ok=True)
    dest.write_text(json.dumps(out, indent=2) + "\n", encoding="utf-8")
    print(f"wrote {dest.relative_to(ROOT)}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
