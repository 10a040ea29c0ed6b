"""Core tests of the localisation EKF (Lecture 2.1, 2.2 Sensorfusion), no ROS."""
from __future__ import annotations

import math

import numpy as np
import pytest

from rki_mobile.core.ekf import (EkfConfig, LocalizationEkf, chi2_cdf, chi2_ppf, nees,
                                 nees_bounds)
from rki_mobile.core.errors import InvalidInput, NotPositiveDefinite, UnknownName
from rki_mobile.core.geometry2d import Pose2D
from rki_mobile.core.odometry import Odometry, OdometryConfig

LANDMARKS = {2: {1: (4.0, 0.0), 2: (0.0, 4.0), 3: (-3.0, -3.0)}}


def make_ekf(**cfg: float) -> LocalizationEkf:
    return LocalizationEkf(EkfConfig(**cfg), LANDMARKS, Pose2D(0.0, 0.0, 0.0),
                           np.diag([0.04, 0.04, 0.01]), 0.0, 2, 0.0, 0.01)


def true_fix(x: float, y: float, th: float, ids=(1, 2, 3)) -> tuple[list, list, list]:
    """Noise-free range/bearing to the given landmarks from pose (x, y, th)."""
    r, b = [], []
    for i in ids:
        lx, ly = LANDMARKS[2][i]
        r.append(math.hypot(lx - x, ly - y))
        b.append(math.remainder(math.atan2(ly - y, lx - x) - th, 2 * math.pi))
    return list(ids), r, b


def script(seed: int = 0, n: int = 150) -> list[tuple]:
    """A reproducible input sequence: predictions, gyro and landmark samples on an arc."""
    rng = np.random.default_rng(seed)
    events: list[tuple] = []
    x = y = th = 0.0
    bias = 0.003
    Q = np.diag([1e-6, 2e-5])
    for k in range(1, n + 1):
        t = 0.02 * k
        dd, dth = 0.01, 0.004
        x += dd * math.cos(th + dth / 2)
        y += dd * math.sin(th + dth / 2)
        th += dth
        events.append(("predict", t, 0.02, dd + 1e-3 * rng.standard_normal(),
                       dth + 4e-3 * rng.standard_normal(), Q))
        events.append(("gyro", t, dth / 0.02 + bias + 0.002 * rng.standard_normal()))
        if k % 10 == 0:
            ids, r, b = true_fix(x, y, th)
            events.append(("lm", t, ids, [v + 0.02 * rng.standard_normal() for v in r],
                           [v + 0.017 * rng.standard_normal() for v in b]))
    return events


def feed(ekf: LocalizationEkf, ev: tuple) -> object:
    if ev[0] == "predict":
        return ekf.predict(*ev[1:])
    if ev[0] == "gyro":
        return ekf.update_gyro(*ev[1:])
    return ekf.update_landmarks(ev[1], 2, *ev[2:])


def test_chi2_quantiles_match_tables():
    """chi2_ppf reproduces table values and inverts chi2_cdf."""
    assert chi2_ppf(0.95, 1) == pytest.approx(3.841459, abs=1e-5)
    assert chi2_ppf(0.99, 2) == pytest.approx(-2.0 * math.log(0.01), rel=1e-9)
    assert chi2_ppf(0.95, 3) == pytest.approx(7.814728, abs=1e-5)
    assert nees_bounds(3) == pytest.approx((0.215795, 9.348404), abs=1e-5)
    assert chi2_cdf(chi2_ppf(0.3, 7), 7) == pytest.approx(0.3, abs=1e-9)


def test_nees_wraps_angles_and_weights_by_covariance():
    """NEES is eᵀP⁻¹e with the heading error wrapped."""
    P = np.diag([4.0, 1.0, 0.25])
    assert nees([1.0, 0.0, 2 * math.pi - 0.1], P, [0.0, 0.0, 0.0]) == pytest.approx(
        0.25 + 0.01 / 0.25)
    with pytest.raises(NotPositiveDefinite):
        nees([0, 0, 0], np.diag([1.0, -1.0, 1.0]), [0, 0, 0])


@pytest.mark.parametrize("q,r", [(1e-4, 1e-2), (1e-2, 1e-3), (0.5, 0.5)])
def test_gain_converges_to_dare_solution(q, r):
    """A 1-D random walk (x) observed directly reaches the steady-state Riccati gain."""
    # Independent reference: iterate the scalar DARE P = P - P²/(P + r) + q; check the closed form.
    p = 1.0
    for _ in range(10000):
        p = p - p * p / (p + r) + q
    assert p == pytest.approx(0.5 * (q + math.sqrt(q * q + 4 * q * r)), rel=1e-9)
    k_dare = p / (p + r)

    ekf = LocalizationEkf(EkfConfig(gate_probability=1.0, history_s=0.0), {}, Pose2D(),
                          np.diag([1.0, 1.0, 0.1]), 0.0, 0)
    H = np.array([[1.0, 0.0, 0.0, 0.0, 0.0]])
    gains = []
    for k in range(1, 400):
        ekf.predict(float(k), 1.0, 0.0, 0.0, np.diag([q, 0.0]))   # Δd = 0: x += w, var q
        x_before = ekf.state[0]
        z = x_before + 1.0                                        # innovation 1
        ekf.update_custom(float(k), "x_fix", lambda s, z=z: (np.array([z - s[0]]), H),
                          np.array([[r]]))
        gains.append(ekf.state[0] - x_before)
    assert gains[-1] == pytest.approx(k_dare, rel=1e-9)
    assert ekf.covariance[0, 0] == pytest.approx((1 - k_dare) * p, rel=1e-9)


def test_prediction_covariance_matches_odometry_class():
    """Without updates, the EKF's pose covariance equals the odometry's propagation."""
    cfg = OdometryConfig(k_left=2e-4, k_right=1e-4)
    P0 = np.diag([0.01, 0.02, 0.005])
    odo = Odometry(cfg, Pose2D(1.0, 2.0, 0.5), P0)
    ekf = LocalizationEkf(EkfConfig(), {}, Pose2D(1.0, 2.0, 0.5), P0, 0.0, 0)
    odo.update(0.0, 0.0, 0.0)
    rng = np.random.default_rng(1)
    al = ar = 0.0
    for k in range(1, 200):
        al += rng.uniform(0.0, 0.3)
        ar += rng.uniform(-0.1, 0.3)
        assert ekf.predict_odometry(odo.update(0.02 * k, al, ar))
    p = odo.pose
    assert ekf.pose.x == pytest.approx(p.x, abs=1e-12) and ekf.pose.y == pytest.approx(p.y)
    assert np.allclose(ekf.pose_covariance, odo.covariance, rtol=1e-9, atol=1e-15)


def test_landmark_fixes_converge_to_true_pose():
    """Repeated exact fixes to three landmarks pull a wrong prior to the true pose."""
    ekf = make_ekf(gate_probability=1.0)
    true = (0.3, -0.2, 0.1)
    for k in range(1, 30):
        ekf.update_landmarks(0.1 * k, 2, *true_fix(*true))
    p = ekf.pose
    assert (p.x, p.y, p.theta) == pytest.approx(true, abs=1e-3)   # prior error 0.36 m


def test_gating_rejects_outlier_and_counts_it():
    """A 1 m range outlier after convergence is gated; the state is unchanged."""
    ekf = make_ekf()
    for k in range(1, 20):
        ekf.update_landmarks(0.1 * k, 2, *true_fix(0.0, 0.0, 0.0))
    s, P = ekf.state, ekf.covariance
    ids, r, b = true_fix(0.0, 0.0, 0.0, ids=(1,))
    res = ekf.update_landmarks(2.0, 2, ids, [r[0] + 1.0], b)
    assert res[0].status == "gated" and res[0].nis > chi2_ppf(0.999, 2)
    assert np.array_equal(ekf.state, s) and np.array_equal(ekf.covariance, P)
    assert ekf.counters["landmark"].gated == 1
    assert ekf.counters["landmark"].accepted == 19 * 3


def test_out_of_order_equals_in_order():
    """Late landmark samples and a late prediction give the in-order state exactly."""
    events = script()
    a, b = make_ekf(), make_ekf()
    for ev in events:
        feed(a, ev)
    late = [i for i, ev in enumerate(events) if ev[0] == "lm"][2:5]
    order = [i for i in range(len(events)) if i not in late]
    for j, i in enumerate(late):            # each arrives 7 events after its turn
        order.insert(order.index(i + 7) + 1 + j, i) if i + 7 in order else order.append(i)
    # a prediction arrives after the gyro of its stamp; a gyro after the landmarks of its stamp
    for first in (("predict", 0.8), ("gyro", 1.2)):
        k = order.index(next(i for i, ev in enumerate(events) if ev[:2] == first))
        order[k], order[k + 1] = order[k + 1], order[k]
    assert sorted(order) == list(range(len(events))) and order != sorted(order)
    replays = 0
    for i in order:
        res = feed(b, events[i])
        if events[i][0] == "lm":
            replays += res[0].replayed
    assert replays > 0
    assert np.allclose(b.state, a.state, rtol=0, atol=1e-12)
    assert np.allclose(b.covariance, a.covariance, rtol=0, atol=1e-14)
    assert b.counters == a.counters and b.predictions == a.predictions == 150


def test_measurement_older_than_history_is_too_old():
    """A fix older than history_s is refused as too old and counted; the state is unchanged."""
    ekf = make_ekf(history_s=0.5)
    for ev in script():
        feed(ekf, ev)
    s = ekf.state
    res = ekf.update_landmarks(0.5, 2, *true_fix(0.0, 0.0, 0.0))
    assert [r.status for r in res] == ["too_old"] * 3
    assert np.array_equal(ekf.state, s) and ekf.counters["landmark"].too_old == 3


def test_bias_converges_at_standstill():
    """With the wheels at rest the gyro bias converges to the true bias."""
    rng = np.random.default_rng(7)
    ekf = make_ekf()
    b_true = 0.0042
    for k in range(1, 1001):
        t = 0.02 * k
        ekf.predict(t, 0.02, 0.0, 0.0, np.zeros((2, 2)))
        ekf.update_gyro(t, b_true + 0.002 * rng.standard_normal())
    b, sd = ekf.gyro_bias
    assert abs(b - b_true) < 3 * sd and sd < 2e-4
    assert ekf.pose.theta == 0.0


def test_bias_converges_while_driving_with_fixes():
    """On an arc with noisy wheel heading, gyro and landmarks, the bias estimate finds the truth."""
    ekf = make_ekf()
    for ev in script(seed=3, n=3000):
        feed(ekf, ev)
    b, sd = ekf.gyro_bias
    assert abs(b - 0.003) < 3 * sd and sd < 5e-4


def test_gyro_dominates_heading_when_wheels_are_poor():
    """A biased-free gyro corrects a wrong wheel heading increment."""
    ekf = make_ekf()
    ekf.reset(Pose2D(), np.diag([0.01, 0.01, 1e-6]), 0.0, 2, 0.0, 1e-6)
    for k in range(1, 51):
        t = 0.02 * k
        ekf.predict(t, 0.02, 0.0, 0.002, np.diag([0.0, 1e-4]))   # wheels claim 0.1 rad/s
        ekf.update_gyro(t, 0.0)                                  # gyro: no rotation
    assert abs(ekf.pose.theta) < 0.005                          # wheels alone: 0.1 rad


@pytest.mark.parametrize("call,field,exc", [
    (lambda e: e.update_gyro(1.0, math.nan), "yaw_rate", InvalidInput),
    (lambda e: e.update_gyro(math.inf, 0.0), "stamp", InvalidInput),
    (lambda e: e.predict(1.0, 0.0, 0.1, 0.0, np.zeros((2, 2))), "dt", InvalidInput),
    (lambda e: e.predict(1.0, 0.02, math.nan, 0.0, np.zeros((2, 2))), "delta_d", InvalidInput),
    (lambda e: e.predict(1.0, 0.02, 0.1, 0.0, np.diag([1e-4, -1e-4])), "cov_u",
     NotPositiveDefinite),
    (lambda e: e.update_pose_fix(1.0, Pose2D(0, 0, 0), np.diag([1.0, 1.0, 0.0])),
     "covariance", NotPositiveDefinite),
    (lambda e: e.update_pose_fix(1.0, Pose2D(0, 0, 0), [[1, 2, 0], [0, 1, 0], [0, 0, 1]]),
     "symmetric", NotPositiveDefinite),
    (lambda e: e.update_landmarks(1.0, 2, [99], [1.0], [0.0]), "99", UnknownName),
    (lambda e: e.update_landmarks(1.0, 1, [1], [1.0], [0.0]), "floor", InvalidInput),
    (lambda e: e.update_landmarks(1.0, 2, [1], [-1.0], [0.0]), "ranges", InvalidInput),
])
def test_bad_inputs_rejected_state_unchanged(call, field, exc):
    """Non-finite values, dt <= 0, non-PD covariances, unknown ids raise naming the problem."""
    ekf = make_ekf()
    for ev in script()[:50]:
        feed(ekf, ev)
    s, P, n = ekf.state, ekf.covariance, len(ekf._events)
    with pytest.raises(exc, match=field):
        call(ekf)
    assert np.array_equal(ekf.state, s) and np.array_equal(ekf.covariance, P)
    assert len(ekf._events) == n


def test_unknown_landmark_error_lists_valid_ids():
    """The UnknownName error carries the floor's valid landmark ids."""
    with pytest.raises(UnknownName) as info:
        make_ekf().update_landmarks(1.0, 2, [42], [1.0], [0.0])
    assert info.value.valid == ["1", "2", "3"]


def test_silent_sensor_reported():
    """An input that stops is not live after its timeout; one never seen is not live."""
    ekf = make_ekf(gyro_timeout=0.3)
    for ev in script():
        if ev[0] != "gyro" or ev[1] <= 1.0:
            feed(ekf, ev)
    st = ekf.input_status(3.0, ("odometry", "gyro", "landmarks", "pose_fix"))
    assert st["odometry"].live and st["landmarks"].live
    assert not st["gyro"].live and st["gyro"].last_stamp == pytest.approx(1.0)
    assert not st["pose_fix"].live and st["pose_fix"].age == math.inf
    assert ekf.silent_inputs(3.0) == ["gyro"]


def test_pose_fix_update_moves_towards_fix():
    """A precise pose fix replaces a vague estimate (weights by covariance)."""
    ekf = make_ekf()
    res = ekf.update_pose_fix(0.1, Pose2D(0.2, -0.1, 0.05), np.diag([1e-6, 1e-6, 1e-6]))
    assert res.accepted
    assert (ekf.pose.x, ekf.pose.y, ekf.pose.theta) == pytest.approx((0.2, -0.1, 0.05),
                                                                     abs=1e-4)


@pytest.mark.parametrize("x_true,map_rho,map_alpha", [(1.0, 5.0, 0.0), (1.0, 3.0, math.pi),
                                                       (6.0, 5.0, 0.0)])
def test_line_update_corrects_distance_to_wall(x_true, map_rho, map_alpha):
    """A wall line seen in the robot frame corrects x (incl. a line behind the robot), not y."""
    th = 0.3
    ekf = LocalizationEkf(EkfConfig(), {}, Pose2D(x_true + 0.1, 2.0, th),
                          np.diag([0.01, 0.01, 1e-8]), 0.0, 0)
    # Measured line from the true pose (x_true, 2, th), flipped to rho >= 0.
    rho = map_rho - x_true * math.cos(map_alpha)
    alpha = map_alpha - th
    if rho < 0:
        rho, alpha = -rho, alpha + math.pi
    res = ekf.update_line(0.1, rho, alpha, map_rho, map_alpha, np.diag([1e-6, 1e-6]))
    assert res.accepted
    assert ekf.pose.x == pytest.approx(x_true, abs=2e-3)
    assert ekf.pose.y == pytest.approx(2.0, abs=1e-9)
