#!/usr/bin/env python3
"""Benchmark of the manipulator inverse kinematics (rki_manipulator.core).

For each shipped robot: draw N configurations uniformly within the joint
limits, compute ^0T_n by forward kinematics, then

* numeric IK (damped Newton with restarts) from the nominal seed
  (``robot.home``, clipped into the limits), and
* for robots with a spherical wrist, the analytic IK (Paul's method, all
  branches per call).

Success means the returned configuration lies within the limits and reaches
the target to 1e-5 m and 1e-5 rad. Analytic success is counted outside
singularities (the number skipped as singular is reported); its round-trip
error is the largest FK(IK(T)) error over every returned solution. Each call
is timed with time.perf_counter_ns; medians are reported. As a reference in
the same run, the scalar DH forward kinematics is timed against Pinocchio's
``framesForwardKinematics`` on the same configurations.

Usage (from the repository root)::

    python bench/ik.py [--samples N] [--seed S] [--robots puma560 kr160 ...]

Prints a table and writes bench/results/ik.json.
"""

from __future__ import annotations

import argparse
import datetime
import json
import platform
import statistics
import sys
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
try:
    import rki_manipulator  # noqa: F401
except ImportError:
    sys.path.insert(0, str(REPO / 'src' / 'rki_manipulator'))

import pinocchio as pin  # noqa: E402

from rki_manipulator.core.errors import IKNotConverged, RkiError  # noqa: E402
from rki_manipulator.core.ik_analytic import AnalyticIK, supports_analytic_ik  # noqa: E402
from rki_manipulator.core.ik_numeric import NumericIKOptions, solve_ik_numeric  # noqa: E402
from rki_manipulator.core.kinematics import fk_flat, forward_kinematics, forward_kinematics_batch  # noqa: E402
from rki_manipulator.core.model import available_robots, load_robot  # noqa: E402
from rki_manipulator.core.pinocchio_model import build_pinocchio_model, dh_frame_name  # noqa: E402
from rki_manipulator.core.transforms import rotation_error  # noqa: E402

SUCCESS_POS = 1e-5   # [m]
SUCCESS_ROT = 1e-5   # [rad]
TARGETS = {
    'numeric_success': 0.995,
    'numeric_median_ms': 1.0,
    'analytic_success': 1.0,
    'analytic_median_us': 50.0,
    'roundtrip_max_err': 1e-9,
}


def _errors(robot, q, target: np.ndarray) -> tuple[float, float]:
    t = forward_kinematics(robot, q)
    return float(np.linalg.norm(t[:3, 3] - target[:3, 3])), rotation_error(t, target)


def bench_robot(name: str, samples: int, seed: int, options: NumericIKOptions) -> dict:
    robot = load_robot(name)
    rng = np.random.default_rng(seed)
    qs = robot.random_configurations(samples, rng)
    targets = forward_kinematics_batch(robot, qs)
    out: dict = {'samples': samples}

    # numeric IK from the nominal seed
    seed_q = robot.home
    times = []
    ok = 0
    restarts = 0
    for target in targets:
        t0 = time.perf_counter_ns()
        try:
            res = solve_ik_numeric(robot, target, seed_q, options)
        except IKNotConverged:
            times.append(time.perf_counter_ns() - t0)
            continue
        times.append(time.perf_counter_ns() - t0)
        restarts += res.restarts > 0
        pos, rot = _errors(robot, res.q, target)
        ok += pos <= SUCCESS_POS and rot <= SUCCESS_ROT and robot.within_limits(res.q)
    out['numeric_success'] = ok / samples
    out['numeric_median_ms'] = statistics.median(times) / 1e6
    out['numeric_p90_ms'] = float(np.percentile(times, 90)) / 1e6
    out['numeric_restarted_fraction'] = restarts / samples

    # analytic IK (all branches)
    if supports_analytic_ik(robot) is None:
        solver = AnalyticIK(robot)
        times = []
        ok = 0
        singular = 0
        worst = 0.0
        n_solutions = 0
        for target in targets:
            t0 = time.perf_counter_ns()
            try:
                res = solver.solve(target)
            except RkiError:
                times.append(time.perf_counter_ns() - t0)
                continue
            times.append(time.perf_counter_ns() - t0)
            n_solutions += len(res.solutions)
            good = False
            for sol in res.solutions:
                pos, rot = _errors(robot, sol.q, target)
                worst = max(worst, pos, rot)
                good = good or (sol.within_limits and pos <= SUCCESS_POS and rot <= SUCCESS_ROT)
            if res.is_singular:
                singular += 1
            else:
                ok += good
        out['analytic_success'] = ok / max(1, samples - singular)
        out['analytic_median_us'] = statistics.median(times) / 1e3
        out['roundtrip_max_err'] = worst
        out['solutions_found_mean'] = n_solutions / samples
        out['singular_skipped'] = singular

    # reference in the same run: scalar DH FK vs Pinocchio FK
    model = build_pinocchio_model(robot)
    data = model.createData()
    fid = model.getFrameId(dh_frame_name(robot.dof))
    n_ref = min(samples, 2000)
    ours, ref = [], []
    for q in qs[:n_ref]:
        ql = q.tolist()
        t0 = time.perf_counter_ns()
        fk_flat(robot.chain, ql)
        ours.append(time.perf_counter_ns() - t0)
        t0 = time.perf_counter_ns()
        pin.framesForwardKinematics(model, data, q)
        data.oMf[fid]
        ref.append(time.perf_counter_ns() - t0)
    out['fk_median_us'] = statistics.median(ours) / 1e3
    out['pinocchio_fk_median_us'] = statistics.median(ref) / 1e3
    return out


def _fmt(v, spec: str) -> str:
    return '-' if v is None else format(v, spec)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--samples', type=int, default=10000, help='configurations per robot (default 10000)')
    parser.add_argument('--seed', type=int, default=0, help='random seed (default 0)')
    parser.add_argument('--robots', nargs='*', default=None, help='robots to run (default: all shipped)')
    parser.add_argument('--output', type=Path, default=REPO / 'bench' / 'results' / 'ik.json')
    args = parser.parse_args(argv)
    if args.samples < 1:
        parser.error('--samples must be >= 1')
    robots = args.robots or list(available_robots())
    options = NumericIKOptions()

    results: dict = {}
    for i, name in enumerate(robots):
        results[name] = bench_robot(name, args.samples, args.seed + i, options)

    header = (f'{"robot":13s} {"num succ":>9s} {"num med ms":>10s} {"num p90 ms":>10s} {"ana succ":>9s} '
              f'{"ana med us":>10s} {"roundtrip":>10s} {"sols":>5s} {"sing":>5s} {"fk us":>6s} {"pin fk us":>9s}')
    print(header)
    print('-' * len(header))
    for name, r in results.items():
        print(f'{name:13s} {r["numeric_success"]:9.4f} {r["numeric_median_ms"]:10.3f} {r["numeric_p90_ms"]:10.3f} '
              f'{_fmt(r.get("analytic_success"), "9.4f"):>9s} {_fmt(r.get("analytic_median_us"), "10.1f"):>10s} '
              f'{_fmt(r.get("roundtrip_max_err"), "10.2e"):>10s} {_fmt(r.get("solutions_found_mean"), "5.2f"):>5s} '
              f'{_fmt(r.get("singular_skipped"), "5d"):>5s} {r["fk_median_us"]:6.1f} {r["pinocchio_fk_median_us"]:9.1f}')
    print(f'targets: {TARGETS}')

    doc = dict(results)
    doc['targets'] = TARGETS
    doc['meta'] = {
        'python': sys.version.split()[0],
        'numpy': np.__version__,
        'pinocchio': pin.__version__,
        'platform': platform.platform(),
        'date': datetime.datetime.now(datetime.timezone.utc).isoformat(timespec='seconds'),
        'command': 'python bench/ik.py ' + ' '.join(sys.argv[1:] if argv is None else argv),
        'samples': args.samples,
        'seed': args.seed,
        'success_criterion': f'within joint limits and |dp| <= {SUCCESS_POS:g} m and rotation <= {SUCCESS_ROT:g} rad',
        'numeric_options': {k: getattr(options, k) for k in options.__dataclass_fields__},
        'compared': ('numeric IK (damped Newton, pure Python) from robot.home vs analytic IK (Paul, all branches) '
                     'on the same targets; reference: scalar DH FK vs pinocchio.framesForwardKinematics'),
        'timing': 'time.perf_counter_ns per call, median; machine shared (2 cores), expect noise',
    }
    args.output.parent.mkdir(parents=True, exist_ok=True)
    args.output.write_text(json.dumps(doc, indent=2, default=float) + '\n')
    print(f'wrote {args.output}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
