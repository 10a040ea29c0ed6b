"""Benchmark of the five robot control structures of Lecture 3.4 on the KR 160 (core only, no ROS).

Run from the repository root: ``.venv/bin/python bench/control.py``.

The KR-160-class arm follows the lecture-style test path (horizontal
rectangle with rounded corners, tool pointing down and turning by 20 deg,
1.5 m/s cruise, 8 m/s^2 peak path acceleration) on a simulator whose model
differs from the controllers' table (unmodelled 20 kg payload, +-5 % link
masses and inertias, +-1 cm centres of mass, +-5 % rotor inertias, +-3 %
torque constants, unmodelled viscous and Coulomb friction, quantised encoder,
noisy tachometer). Figures: Cartesian deviation of the flange from p_soll(t),
controller step time (p99), simulator real-time factor at 1 kHz. Writes
``bench/results/control.json`` and ``bench/results/control.png``.
"""

from __future__ import annotations

import json
import math
import platform
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np
import pinocchio as pin

from rki_manipulator.core.control import (STRUCTURES, LinearStateController, StateGains, make_controller,
                                          small_time_constant)
from rki_manipulator.core.dynamics import PinocchioDynamics
from rki_manipulator.core.kinematics import forward_kinematics_batch
from rki_manipulator.core.model import load_robot
from rki_manipulator.core.trajectory import cartesian_to_joint, lecture_test_path, smooth_timing
from rki_sim_bridge.arm_core.arm_sim import ArmSim, ArmSimConfig, run_tracking
from rki_sim_bridge.arm_core.png import line_plot, write_png

RESULTS = Path(__file__).resolve().parent / 'results'
SPEED = 1.5            # [m/s]
ACCELERATION = 8.0     # [m/s^2]
SEED_Q_DEG = (0.0, 20.0, 10.0, 0.0, 60.0, 0.0)
TIMING_REPEATS = 3
SWEEP_SEEDS = (2, 3, 4, 5, 6)   # further mismatched plants for the robustness of the ordering
RTF_RUNS = 5
RTF_SECONDS = 2.0
TARGETS = {
    'loop_us_p99_max': 100.0,
    'sim_rtf_min': 5.0,
    'ordering': ('axis_feedforward max < 0.2 x axis max; decoupled has the smallest rms and max; '
                 'linear_state max between 1 mm and 25 mm (of the order of the lecture\'s 5 mm)'),
}
COLORS = {
    'feedforward': (200, 0, 0), 'axis': (230, 140, 0), 'axis_feedforward': (0, 120, 220),
    'decoupled': (0, 160, 0), 'linear_state': (140, 0, 170),
}
SIM_CONFIG = ArmSimConfig(payload_mass=20.0, payload_com=(0.0, 0.0, 0.1), mass_error=0.05, com_error=0.01,
                          motor_inertia_error=0.05, torque_constant_error=0.03, seed=1)


def tool_deviation(robot, traj, run) -> np.ndarray:
    """|p(q_true(t)) - p_soll(t)| per step over the trajectory [m]."""
    m = traj.t.shape[0] - 1
    p = forward_kinematics_batch(robot, run.q[:m])[:, :3, 3]
    return np.linalg.norm(p - traj.position[1:m + 1], axis=1)


def measure_rtf(robot, q0: np.ndarray) -> list[float]:
    """Simulated seconds per wall second of sensors + step at 1 kHz, holding with constant torque."""
    g = PinocchioDynamics(robot).gravity(q0)
    out = []
    for _ in range(RTF_RUNS):
        sim = ArmSim(robot, SIM_CONFIG, q0=q0)
        steps = int(round(RTF_SECONDS / sim.config.dt))
        t0 = time.perf_counter()
        for _ in range(steps):
            sim.read_sensors()
            sim.step(g)
        out.append(sim.t / (time.perf_counter() - t0))
    return out


def ordering_of(s: dict) -> dict:
    """The lecture's ordering on one set of results (keys of ``structures``)."""
    out = {
        'axis_feedforward_far_better_than_axis': s['axis_feedforward']['max_mm'] < 0.2 * s['axis']['max_mm'],
        'decoupled_best': all(s['decoupled'][m] <= s[k][m] for k in STRUCTURES for m in ('max_mm', 'rms_mm')),
        'linear_state_order_5mm': 1.0 <= s['linear_state']['max_mm'] <= 25.0,
    }
    out['all'] = all(out.values())
    return out


def deviation_figures(robot, traj, sim, ctrl) -> dict:
    """max and rms tool deviation [mm] of one closed-loop run."""
    dev = tool_deviation(robot, traj, run_tracking(sim, ctrl, traj))
    return {'max_mm': float(dev.max() * 1e3), 'rms_mm': float(math.sqrt(np.mean(dev ** 2)) * 1e3)}


def seed_sweep(robot, traj) -> dict:
    """The five structures on further mismatched plants (other seeds of the same errors): figures and ordering."""
    out = {}
    for seed in SWEEP_SEEDS:
        sim = ArmSim(robot, replace(SIM_CONFIG, seed=seed))
        s = {name: deviation_figures(robot, traj, sim, make_controller(name, robot, design_q=traj.q[0]))
             for name in STRUCTURES}
        out[str(seed)] = {'structures': s, 'ordering_holds': ordering_of(s)}
    return out


def main() -> int:
    robot = load_robot('kr160')
    path = lecture_test_path(width=0.8, depth=0.6, corner_radius=0.25)
    timing = smooth_timing(path.length, SPEED, ACCELERATION, dwell=0.1)
    t0 = time.perf_counter()
    traj = cartesian_to_joint(robot, path, timing, np.radians(SEED_Q_DEG))
    build_s = time.perf_counter() - t0
    sim = ArmSim(robot, SIM_CONFIG)
    structures = {}
    loop = {}
    curves = {}
    for name in STRUCTURES:
        p99s = []
        for rep in range(TIMING_REPEATS):
            ctrl = make_controller(name, robot, design_q=traj.q[0])
            run = run_tracking(sim, ctrl, traj)
            p99s.append(float(np.percentile(run.step_time, 99)) * 1e6)
        dev = tool_deviation(robot, traj, run)
        structures[name] = {'max_mm': float(dev.max() * 1e3), 'rms_mm': float(math.sqrt(np.mean(dev ** 2)) * 1e3),
                            'saturated_steps': int(run.saturated_steps), 'refused_steps': int(run.refused),
                            'fault': run.fault}
        loop[name] = float(np.median(p99s))
        curves[name] = dev
    loop['max'] = max(loop.values())
    rtfs = measure_rtf(robot, traj.q[0])
    sim_rtf = float(np.median(rtfs))

    s = structures
    ordering = ordering_of(s)
    velocity_reference = deviation_figures(robot, traj, sim,
                                           LinearStateController(robot, traj.q[0], velocity_reference=True))
    sweep = seed_sweep(robot, traj)

    t_sigma = small_time_constant(make_controller('axis', robot).drives, 1e-3)
    gains = StateGains.cascade_equivalent(t_sigma)
    result = {
        'structures': structures,
        'loop_us_p99': loop,
        'sim_rtf': sim_rtf,
        'ordering_holds': ordering,
        'linear_state_velocity_reference': velocity_reference,
        'seed_sweep': sweep,
        'targets': TARGETS,
        'targets_met': {
            'loop_us_p99': loop['max'] <= TARGETS['loop_us_p99_max'],
            'sim_rtf': sim_rtf >= TARGETS['sim_rtf_min'],
            'ordering': ordering['all'],
        },
        'meta': {
            'command': '.venv/bin/python bench/control.py',
            'robot': 'kr160',
            'path': (f'lecture_test_path(width=0.8, depth=0.6, corner_radius=0.25), length {path.length:.3f} m, '
                     f'tool down, yaw change 20 deg, centre (1.75, 0, 0.9) m'),
            'speed_m_s': SPEED, 'acceleration_m_s2': ACCELERATION, 'duration_s': traj.duration,
            'trajectory_build_s': build_s,
            'sim': {k: getattr(SIM_CONFIG, k) for k in SIM_CONFIG.__dataclass_fields__},
            'friction': 'simulator: viscous 2 % of the torque limit at the velocity limit, Coulomb 1.5 % '
                        'of the torque limit; not in the controllers\' model',
            'tuning': {'t_sigma_s': t_sigma, 'k_v_1_s': 1.0 / (8.0 * t_sigma), 'velocity_pi_t_n_s': 4.0 * t_sigma,
                       'state_kd': gains.kd, 'state_kp': gains.kp, 'state_ki': gains.ki,
                       'rule': 'symmetric optimum velocity PI, K_v = 1/(8 T_sigma); state controllers use the '
                               'cascade-equivalent gains; design/linearisation at the path start',
                       'linear_state': 'pole placement on the model linearised at rest at the path start '
                                       '(tau = g_0 + G_0 dq + H_0 (K_P e - K_D q\' + K_I integral e)), the '
                                       'decoupled controller\'s poles; reference = set point q_soll through '
                                       'the prefilter; no q\'_soll or q\'\'_soll feedforward, no H(q), no '
                                       'Coriolis terms. linear_state_velocity_reference: the same with '
                                       'K_D (q\'_soll - q\') (velocity_reference=True)'},
            'deviation': '|p_flange(q_true(t)) - p_soll(t)| over the trajectory (no settle time)',
            'loop_us_p99': f'p99 of the controller step wall time per run, median over {TIMING_REPEATS} runs',
            'sim_rtf': f'simulated s / wall s of read_sensors + step at 1 kHz, {RTF_SECONDS} s, median of '
                       f'{RTF_RUNS} runs: {[round(x, 2) for x in rtfs]}',
            'png': 'bench/results/control.png: log10 deviation [mm] from -3 (1 um) to 4 (10 m) over time; '
                   'grid lines per decade; key squares left to right = ' + ', '.join(STRUCTURES),
            'python': sys.version.split()[0], 'pinocchio': pin.__version__, 'numpy': np.__version__,
            'platform': platform.platform(),
        },
    }
    RESULTS.mkdir(parents=True, exist_ok=True)
    (RESULTS / 'control.json').write_text(json.dumps(result, indent=2) + '\n')
    t = traj.t[1:]
    img = line_plot([t] * len(STRUCTURES), [np.log10(np.maximum(curves[k] * 1e3, 1e-3)) for k in STRUCTURES],
                    [COLORS[k] for k in STRUCTURES], (-3.0, 4.0), y_grid=range(-3, 5))
    write_png(RESULTS / 'control.png', img)

    print(f'kr160, lecture-style path {path.length:.2f} m at {SPEED} m/s, mismatched plant (seed {SIM_CONFIG.seed})')
    print(f'{"structure":18s} {"max [mm]":>10s} {"rms [mm]":>10s} {"p99 [us]":>9s} {"sat":>5s}')
    for k in STRUCTURES:
        print(f'{k:18s} {s[k]["max_mm"]:10.3f} {s[k]["rms_mm"]:10.3f} {loop[k]:9.1f} {s[k]["saturated_steps"]:5d}')
    print(f'loop p99 max {loop["max"]:.1f} us (target <= {TARGETS["loop_us_p99_max"]:.0f})')
    print(f'sim rtf {sim_rtf:.2f} (target >= {TARGETS["sim_rtf_min"]:.0f}), runs {[round(x, 2) for x in rtfs]}')
    v = velocity_reference
    print(f'{"linear_state+qd_s":18s} {v["max_mm"]:10.3f} {v["rms_mm"]:10.3f}   (velocity_reference=True)')
    for k, v in ordering.items():
        print(f'ordering {k}: {v}')
    held = [seed for seed, r in sweep.items() if r['ordering_holds']['all']]
    print(f'ordering on further plants (seeds {", ".join(sweep)}): holds for {len(held)} of {len(sweep)}')
    for seed, r in sweep.items():
        failed = [k for k, ok in r['ordering_holds'].items() if not ok and k != 'all']
        figures = ' '.join(f'{k}={r["structures"][k]["max_mm"]:.3f}' for k in STRUCTURES[1:])
        print(f'  seed {seed}: max [mm] {figures}' + (f'  fails: {", ".join(failed)}' if failed else ''))
    print(f'wrote {RESULTS / "control.json"} and control.png')
    return 0


if __name__ == '__main__':
    sys.exit(main())
