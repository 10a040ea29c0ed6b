"""Core tests of the wheel odometry (Lecture 2.2, Odometrie), no ROS."""
from __future__ import annotations

import ast
import math
from pathlib import Path

import numpy as np
import pytest

from rki_mobile.core.errors import InvalidInput, NotPositiveDefinite
from rki_mobile.core.geometry2d import Pose2D
from rki_mobile.core.odometry import (Odometry, OdometryConfig, increment_covariance,
                                      integrate_step, wheel_increments)

CORE = Path(__file__).resolve().parents[1] / "rki_mobile" / "core"
R_WHEEL = 0.08
TRACK = 0.40


def drive(odo: Odometry, d_left: list[float], d_right: list[float], dt: float = 0.02,
          t0: float = 0.0) -> None:
    """Feed per-step wheel travels [m] as cumulative wheel angles [rad]."""
    odo.update(t0, 0.0, 0.0)
    al = ar = 0.0
    for k, (dl, dr) in enumerate(zip(d_left, d_right)):
        al += dl / R_WHEEL
        ar += dr / R_WHEEL
        odo.update(t0 + (k + 1) * dt, al, ar)


def circle_steps(radius: float, n_per_rev: int, n: int) -> tuple[list[float], list[float]]:
    """Wheel travels for n steps on a left circle of the given radius [m]."""
    dth = 2.0 * math.pi / n_per_rev
    return [(radius - TRACK / 2) * dth] * n, [(radius + TRACK / 2) * dth] * n


def test_core_modules_import_no_ros():
    """odometry, ekf and geometry2d import neither rclpy nor message packages."""
    for name in ("odometry.py", "ekf.py", "geometry2d.py"):
        tree = ast.parse((CORE / name).read_text())
        for node in ast.walk(tree):
            mods = [a.name for a in node.names] if isinstance(node, ast.Import) else \
                [node.module or ""] if isinstance(node, ast.ImportFrom) else []
            for m in mods:
                assert not m.startswith("rclpy") and not m.endswith("_msgs"), (name, m)


def test_increments_are_the_lecture_formulas():
    """Δd = (Δd_r + Δd_l)/2 and ΔΘ = (Δd_r − Δd_l)/L."""
    assert wheel_increments(0.1, 0.3, 0.4) == pytest.approx((0.2, 0.5))


def test_straight_line_position_and_covariance():
    """Equal wheel travel gives x = Σ Δd, y = Θ = 0 and var(x) = (k_r + k_l) D / 4."""
    cfg = OdometryConfig(k_left=2e-4, k_right=1e-4)
    odo = Odometry(cfg)
    drive(odo, [0.01] * 300, [0.01] * 300)
    p = odo.pose
    assert (p.x, p.y, p.theta) == pytest.approx((3.0, 0.0, 0.0), abs=1e-12)
    P = odo.covariance
    assert P[0, 0] == pytest.approx((2e-4 + 1e-4) * 3.0 / 4.0, rel=1e-9)
    assert P[2, 2] == pytest.approx((2e-4 + 1e-4) * 3.0 / TRACK ** 2, rel=1e-9)
    assert odo.twist == pytest.approx((0.5, 0.0))


@pytest.mark.parametrize("n_per_rev", [16, 60])
def test_circle_exact_arc_stays_on_the_true_circle(n_per_rev):
    """The exact-arc integration puts every pose on the circle of radius R."""
    radius = 1.5
    dl, dr = circle_steps(radius, n_per_rev, n_per_rev + 5)
    odo = Odometry(OdometryConfig(integration="exact_arc"))
    odo.update(0.0, 0.0, 0.0)
    al = ar = 0.0
    for k in range(len(dl)):
        al += dl[k] / R_WHEEL
        ar += dr[k] / R_WHEEL
        p = odo.update(0.02 * (k + 1), al, ar).pose
        a = (k + 1) * 2.0 * math.pi / n_per_rev
        assert p.x == pytest.approx(radius * math.sin(a), abs=1e-9)
        assert p.y == pytest.approx(radius * (1.0 - math.cos(a)), abs=1e-9)


@pytest.mark.parametrize("n_per_rev", [16, 60])
def test_circle_arc_approximation_error_matches_geometry(n_per_rev):
    """Arc approx. lies on R' = Δd/(2 sin(ΔΘ/2)); one step errs by Δd(1 − sinc(ΔΘ/2))."""
    radius = 1.5
    dth = 2.0 * math.pi / n_per_rev
    dd = radius * dth
    r_approx = dd / (2.0 * math.sin(0.5 * dth))
    dl, dr = circle_steps(radius, n_per_rev, n_per_rev)
    odo = Odometry(OdometryConfig(integration="arc_approx"))
    drive(odo, dl[:1], dr[:1])
    x1, y1, _ = integrate_step(0.0, 0.0, 0.0, dd, dth, "exact_arc")
    chord_err = dd * (1.0 - math.sin(0.5 * dth) / (0.5 * dth))
    assert math.hypot(odo.pose.x - x1, odo.pose.y - y1) == pytest.approx(chord_err, rel=1e-9)
    assert chord_err == pytest.approx(dd * dth ** 2 / 24.0, rel=0.01)
    odo = Odometry(OdometryConfig(integration="arc_approx"))
    drive(odo, dl[: n_per_rev // 4], dr[: n_per_rev // 4])
    a = (n_per_rev // 4) * dth
    assert odo.pose.x == pytest.approx(r_approx * math.sin(a), abs=1e-9)
    assert odo.pose.y == pytest.approx(r_approx * (1.0 - math.cos(a)), abs=1e-9)
    assert r_approx > radius


@pytest.mark.parametrize("integration", ["arc_approx", "exact_arc"])
def test_pure_rotation_keeps_position(integration):
    """Opposite wheel travel turns by 2 Δd_r / L and leaves x, y exactly fixed."""
    odo = Odometry(OdometryConfig(integration=integration), Pose2D(1.0, -2.0, 0.3))
    drive(odo, [-0.004] * 100, [0.004] * 100)
    p = odo.pose
    assert (p.x, p.y) == (1.0, -2.0)
    assert p.theta == pytest.approx(math.remainder(0.3 + 100 * 0.008 / TRACK, 2 * math.pi))
    P = odo.covariance
    # Δd = 0 but var(Δd) = (σ_r² + σ_l²)/4 > 0 per step, spread over directions φ_k.
    chord = 1.0 if integration == "arc_approx" else math.sin(0.01) / 0.01  # sinc(ΔΘ/2)
    assert P[0, 0] + P[1, 1] == pytest.approx(100 * 2 * 1e-4 * 0.004 / 4.0 * chord ** 2)
    assert P[2, 2] == pytest.approx(2 * 1e-4 * 0.4 / TRACK ** 2)


def test_encoder_wrap_around_matches_unbounded_angles():
    """Angles reported modulo 2π give the same pose as the unbounded angles."""
    rng = np.random.default_rng(3)
    steps = rng.uniform(0.5, 2.5, size=(400, 2))  # [rad] per step, < π
    a = np.cumsum(steps, axis=0)
    plain = Odometry(OdometryConfig())
    wrapped = Odometry(OdometryConfig(angle_period=2 * math.pi))
    for k in range(a.shape[0]):
        plain.update(0.02 * k, a[k, 0], a[k, 1])
        wrapped.update(0.02 * k, math.fmod(a[k, 0], 2 * math.pi), math.fmod(a[k, 1], 2 * math.pi))
    assert wrapped.pose.x == pytest.approx(plain.pose.x, abs=1e-9)
    assert wrapped.pose.y == pytest.approx(plain.pose.y, abs=1e-9)
    assert wrapped.pose.theta == pytest.approx(plain.pose.theta, abs=1e-9)
    assert np.allclose(wrapped.covariance, plain.covariance, atol=1e-12)


def test_first_message_initialises_without_jump():
    """Large initial wheel angles do not move the pose."""
    odo = Odometry(OdometryConfig(), Pose2D(2.0, 3.0, 1.0))
    step = odo.update(10.0, 1234.5, -987.0)
    assert step.status == "init"
    assert odo.pose == Pose2D(2.0, 3.0, 1.0)
    step = odo.update(10.02, 1234.5 + 0.1, -987.0 + 0.1)
    assert step.delta_d == pytest.approx(0.1 * R_WHEEL)


def test_source_reset_reinitialises_without_jump():
    """A restart (stamp and wheel angles back to 0) keeps the pose, then integrates on."""
    odo = Odometry(OdometryConfig())
    drive(odo, [0.01] * 50, [0.01] * 50, t0=100.0)
    before = odo.pose
    step = odo.update(0.0, 0.0, 0.0)
    assert step.status == "reset" and odo.counters.resets == 1
    assert odo.pose == before
    odo.update(0.02, 0.01 / R_WHEEL, 0.01 / R_WHEEL)
    assert odo.pose.x == pytest.approx(before.x + 0.01)


@pytest.mark.parametrize("field,args", [
    ("angle_left", (1.0, math.nan, 0.0)), ("angle_right", (1.0, 0.0, math.inf)),
    ("stamp", (math.nan, 0.0, 0.0)), ("stamp", (0.5, 0.3, 0.3)), ("stamp", (0.4, 0.3, 0.3))])
def test_bad_reading_rejected_state_unchanged(field, args):
    """NaN/inf, duplicate and slightly older stamps raise naming the field; nothing changes."""
    odo = Odometry(OdometryConfig())
    drive(odo, [0.01] * 25, [0.012] * 25)  # last stamp 0.5 s
    pose, P, tw = odo.pose, odo.covariance, odo.twist
    with pytest.raises(InvalidInput, match=field):
        odo.update(*args)
    assert odo.pose == pose and np.array_equal(odo.covariance, P) and odo.twist == tw
    assert odo.stamp == pytest.approx(0.5) and odo.counters.rejected == 1


def test_gap_is_flagged_and_still_integrated():
    """A step longer than max_gap is integrated and flagged as a gap."""
    odo = Odometry(OdometryConfig(max_gap=0.25))
    odo.update(0.0, 0.0, 0.0)
    step = odo.update(2.0, 1.0, 1.0)
    assert step.gap and odo.counters.gaps == 1
    assert odo.pose.x == pytest.approx(R_WHEEL)
    assert step.v == pytest.approx(R_WHEEL / 2.0)


def test_covariance_step_matches_numerical_jacobians():
    """One exact-arc step propagates P with the finite-difference Jacobians of the step."""
    cfg = OdometryConfig(integration="exact_arc", k_left=3e-4, k_right=1e-4)
    P0 = np.diag([0.01, 0.02, 0.03])
    P0[0, 2] = P0[2, 0] = 0.005
    odo = Odometry(cfg, Pose2D(0.5, 0.2, 0.7), P0)
    odo.update(0.0, 0.0, 0.0)
    dl, dr = 0.05, 0.12
    step = odo.update(0.1, dl / R_WHEEL, dr / R_WHEEL)
    dd, dth = wheel_increments(dl, dr, TRACK)

    def f(v: np.ndarray) -> np.ndarray:
        return np.array(integrate_step(v[0], v[1], v[2], v[3], v[4], "exact_arc"))

    v0 = np.array([0.5, 0.2, 0.7, dd, dth])
    J = np.zeros((3, 5))
    for i in range(5):
        e = np.zeros(5)
        e[i] = 1e-6
        J[:, i] = (f(v0 + e) - f(v0 - e)) / 2e-6
    Q = increment_covariance(dl, dr, TRACK, 3e-4, 1e-4)
    expected = J[:, :3] @ P0 @ J[:, :3].T + J[:, 3:] @ Q @ J[:, 3:].T
    assert np.allclose(odo.covariance, expected, atol=1e-10)
    assert np.allclose(step.cov_u, Q)


def test_invalid_config_and_covariance_rejected():
    """An unknown integration name and a negative-definite initial covariance are refused."""
    with pytest.raises(InvalidInput, match="integration"):
        OdometryConfig(integration="euler")
    with pytest.raises(NotPositiveDefinite, match="covariance"):
        Odometry(OdometryConfig(), Pose2D(), -np.eye(3))


def test_replay_of_a_recorded_drive_gives_the_same_output_twice():
    """A drive recorded from the simulator core, fed twice through odometry and EKF, gives identical estimates."""
    import numpy as np

    from rki_mobile.core.ekf import LocalizationEkf
    from rki_sim_bridge.core import EncoderSample, GyroSample, MobileSim, SimConfig, load_world
    sim = MobileSim(load_world("lecture_building"), SimConfig(seed=3))
    recorded = []
    for k in range(500):
        sim.set_cmd(0.4, 0.3 * np.sin(0.01 * k), sim.time)
        recorded += [s for s in sim.step(0.02) if isinstance(s, (EncoderSample, GyroSample))]

    def replay():
        odo, ekf, out = Odometry(), LocalizationEkf(), []
        for s in recorded:
            if isinstance(s, EncoderSample):
                step = odo.update(s.stamp, s.angle_left, s.angle_right)
                ekf.predict_odometry(step)
                out.append((step.pose.x, step.pose.y, step.pose.theta, *ekf.state))
            else:
                ekf.update_gyro(s.stamp, s.yaw_rate)
        return np.array(out)
    first, second = replay(), replay()
    assert first.shape[0] > 400 and np.array_equal(first, second)
