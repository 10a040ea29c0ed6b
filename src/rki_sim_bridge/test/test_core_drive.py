"""Differential drive, collision and bumper of the simulator core against closed forms."""

import math
import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from rki_sim_bridge.core import (BumperConfig, DiffDriveConfig, EncoderConfig,  # noqa: E402
                                 GyroConfig, MobileSim, Pose2D, SimConfig, arc_step,
                                 bearing_to_sector, sanitize_command, time_of_impact,
                                 world_from_dict)
from rki_sim_bridge.core.collision import time_of_impact_list  # noqa: E402
from rki_sim_bridge.core.geometry import point_segment_distances  # noqa: E402


def box_world(extra_walls=(), size=20.0):
    """A square room of side ``size`` [m] on floor 0, plus extra wall polylines."""
    walls = [{"floor": 0, "closed": True,
              "points": [[0, 0], [size, 0], [size, size], [0, size]]}]
    walls += [{"floor": 0, "points": w} for w in extra_walls]
    return world_from_dict({
        "name": "box", "floors": [{"number": 0}], "walls": walls,
        "regions": [{"name": "Room", "type": "room", "floor": 0, "rect": [0, 0, size, size]}],
    })


def free_drive(**kw):
    """Drive config without acceleration limits and with a long timeout."""
    base = dict(max_linear_accel=math.inf, max_angular_accel=math.inf, cmd_timeout=1e9)
    base.update(kw)
    return DiffDriveConfig(**base)


def run(sim, v, w, duration, step=0.05):
    """Hold a command for ``duration`` seconds (re-sent each step like a node would)."""
    n = int(round(duration / step))
    for _ in range(n):
        sim.set_cmd(v, w)
        sim.step(step)


def test_arc_step_matches_circle_geometry():
    """Arc steps of v=1, omega=0.5 (radius 2): a quarter turn ends at (2, 2), a full turn at 0."""
    x, y, th = arc_step(0.0, 0.0, 0.0, 1.0, 0.5, math.pi)
    assert (x, y, th) == pytest.approx((2.0, 2.0, 0.5 * math.pi), abs=1e-12)
    x, y, th = arc_step(0.0, 0.0, 0.0, 1.0, 0.5, 4.0 * math.pi)
    assert (x, y, th) == pytest.approx((0.0, 0.0, 2.0 * math.pi), abs=1e-12)


def test_commanded_circle_ends_where_geometry_says():
    """Constant (v, omega) drives a circle of radius v/omega; the pose after T is closed form."""
    sim = MobileSim(box_world(), SimConfig(drive=free_drive()), Pose2D(10.0, 5.0, 0.0), 0)
    v, w, T = 0.6, 0.3, 7.0
    run(sim, v, w, T)
    R, phi = v / w, w * T
    assert sim.x == pytest.approx(10.0 + R * math.sin(phi), abs=1e-9)
    assert sim.y == pytest.approx(5.0 + R * (1.0 - math.cos(phi)), abs=1e-9)
    assert sim.theta == pytest.approx(phi, abs=1e-9)


def test_acceleration_ramp_keeps_curvature_on_the_circle():
    """With accel limits a_v/a_w = v/w the robot stays on the circle and lags by half the ramp."""
    cfg = SimConfig(drive=DiffDriveConfig(max_linear_accel=0.5, max_angular_accel=0.25,
                                          cmd_timeout=1e9))
    sim = MobileSim(box_world(), cfg, Pose2D(10.0, 5.0, 0.0), 0)
    v, w, T = 0.5, 0.25, 6.0
    run(sim, v, w, T)
    R = v / w
    # Ramp of 1 s (200 steps, piecewise constant): arc length v (T - 0.5) - v h / 2 exactly.
    h = 1.0 / cfg.internal_rate_hz
    phi = w * (T - 0.5 + 0.5 * h)
    assert math.hypot(sim.x - 10.0, sim.y - (5.0 + R)) == pytest.approx(R, abs=1e-9)
    assert sim.theta == pytest.approx(phi, abs=1e-9)


def test_exact_straight_line():
    """v=0.8, omega=0 for 5 s moves exactly 4 m along the heading."""
    sim = MobileSim(box_world(), SimConfig(drive=free_drive()),
                    Pose2D(3.0, 3.0, math.radians(30.0)), 0)
    run(sim, 0.8, 0.0, 5.0)
    assert sim.x == pytest.approx(3.0 + 4.0 * math.cos(math.radians(30.0)), abs=1e-12)
    assert sim.y == pytest.approx(3.0 + 4.0 * math.sin(math.radians(30.0)), abs=1e-12)


def test_command_timeout_stops_robot():
    """A command not renewed within cmd_timeout is replaced by zero and the robot stops."""
    cfg = SimConfig(drive=DiffDriveConfig(cmd_timeout=0.5, max_linear_accel=math.inf))
    sim = MobileSim(box_world(), cfg, Pose2D(2.0, 10.0, 0.0), 0)
    sim.set_cmd(1.0, 0.0)
    sim.step(2.0)
    assert sim.x == pytest.approx(2.5, abs=1e-9)
    assert sim.v == 0.0


def test_nan_command_rejected_and_previous_kept():
    """A NaN command is rejected with a reason; the previous command stays in force."""
    sim = MobileSim(box_world(), SimConfig(drive=free_drive()), Pose2D(2.0, 10.0, 0.0), 0)
    assert sim.set_cmd(0.5, 0.0).accepted
    res = sim.set_cmd(float("nan"), 0.0)
    assert not res.accepted and "non-finite" in res.reason
    sim.step(1.0)
    assert sim.x == pytest.approx(2.5, abs=1e-9)


def test_absurd_command_rejected_and_excess_clamped():
    """100 m/s is rejected as absurd; 1.5x the limit is clamped with a reason."""
    cfg = DiffDriveConfig(max_linear_speed=1.0)
    assert not sanitize_command(100.0, 0.0, cfg).accepted
    res = sanitize_command(1.5, 0.0, cfg)
    assert res.accepted and res.v == 1.0 and "clamped" in res.reason


def test_wheel_rate_limit_preserves_curvature():
    """A command beyond the wheel-rate limit is scaled down with its ratio v/omega kept."""
    cfg = DiffDriveConfig(max_wheel_rate=10.0, wheel_radius=0.1, track_width=0.4)
    res = sanitize_command(0.9, 2.0, cfg)
    wr = (res.v + 0.5 * res.omega * 0.4) / 0.1
    assert wr == pytest.approx(10.0)
    assert res.v / res.omega == pytest.approx(0.45)


def test_no_tunnelling_through_thin_wall_at_high_speed():
    """At 2 m/s with a 20 Hz step (10 cm per step) the disc stops at a zero-thickness wall."""
    world = box_world(extra_walls=[[[10.0, 2.0], [10.0, 18.0]]])
    cfg = SimConfig(drive=free_drive(max_linear_speed=2.0), robot_radius=0.2,
                    internal_rate_hz=20.0, encoders=EncoderConfig(rate_hz=20.0),
                    gyro=GyroConfig(rate_hz=20.0), bumper=BumperConfig(rate_hz=20.0),
                    ground_truth_rate_hz=20.0)
    sim = MobileSim(world, cfg, Pose2D(5.0, 10.0, 0.0), 0)
    run(sim, 2.0, 0.0, 5.0)
    assert sim.x == pytest.approx(10.0 - 0.2, abs=1e-5)


def test_no_tunnelling_when_a_single_step_jumps_the_wall():
    """A chord that starts and ends free on opposite sides of a wall is still stopped."""
    segs = np.array([[1.0, -1.0, 1.0, 1.0]])
    tau, k = time_of_impact(np.array([0.0, 0.0]), np.array([3.0, 0.0]), 0.1, segs)
    assert k == 0 and 3.0 * tau == pytest.approx(0.9, abs=1e-5)


def test_python_and_numpy_time_of_impact_agree():
    """The plain-Python narrow phase equals the vectorised one on random chords and segments."""
    rng = np.random.default_rng(1)
    for _ in range(300):
        segs = rng.uniform(-2, 2, size=(6, 4))
        p0 = rng.uniform(-2, 2, size=2)
        d = rng.uniform(-1, 1, size=2)
        a = time_of_impact(p0, d, 0.25, segs)
        b = time_of_impact_list(float(p0[0]), float(p0[1]), float(d[0]), float(d[1]), 0.25,
                                [tuple(r) for r in segs.tolist()])
        assert b[0] == pytest.approx(a[0], abs=1e-9)
        if 0.0 < a[0] < 1.0:
            assert b[1] == a[1]


def test_time_of_impact_matches_dense_sampling():
    """For free starts the first contact equals the first of 20001 sampled chord points."""
    rng = np.random.default_rng(2)
    checked = 0
    for _ in range(200):
        segs = rng.uniform(-2, 2, size=(5, 4))
        p0 = rng.uniform(-2, 2, size=2)
        d = rng.uniform(-1.5, 1.5, size=2)
        if point_segment_distances(p0[0], p0[1], segs).min() <= 0.25:
            continue
        tau, _ = time_of_impact(p0, d, 0.25, segs)
        ts = np.linspace(0.0, 1.0, 20001)
        pts = p0[None, :] + ts[:, None] * d[None, :]               # (T, 2)
        a, e = segs[None, :, :2], segs[None, :, 2:] - segs[None, :, :2]
        w = pts[:, None, :] - a                                     # (T, S, 2)
        u = np.clip((w * e).sum(-1) / (e * e).sum(-1), 0.0, 1.0)
        dist = np.linalg.norm(w - u[..., None] * e, axis=-1).min(axis=1)
        hit = np.flatnonzero(dist < 0.25)
        expected = ts[hit[0]] if hit.size else 1.0
        assert tau == pytest.approx(expected, abs=1e-4)
        checked += 1
    assert checked > 50


def test_swept_disc_time_of_impact_closed_form():
    """A unit-speed disc of radius 0.5 aimed at a wall 2 m ahead hits after 1.5 m of a 2 m step."""
    tau, k = time_of_impact(np.array([0.0, 0.0]), np.array([2.0, 0.0]), 0.5,
                            np.array([[2.0, -1.0, 2.0, 1.0], [5.0, -1.0, 5.0, 1.0]]))
    assert k == 0
    assert tau * 2.0 == pytest.approx(1.5, abs=1e-5)


def test_time_of_impact_against_segment_end():
    """Passing a segment end at lateral offset 0.3 with radius 0.5 hits 0.4 m before it."""
    tau, k = time_of_impact(np.array([-2.0, 0.3]), np.array([4.0, 0.0]), 0.5,
                            np.array([[0.0, 0.0, 0.0, -3.0]]))
    assert k == 0
    assert -2.0 + 4.0 * tau == pytest.approx(-0.4, abs=1e-5)


@pytest.mark.parametrize("heading_deg, expected_sector", [(0.0, 0), (90.0, 6), (-90.0, 2),
                                                          (180.0, 4), (45.0, 7)])
def test_bumper_contact_reported_in_right_sector(heading_deg, expected_sector):
    """A wall due east is reported in the sector that points east for the given heading."""
    world = box_world(extra_walls=[[[12.0, 2.0], [12.0, 18.0]]])
    th = math.radians(heading_deg)
    # Robot 1 mm west of the wall x = 12 (within the 2 mm contact tolerance).
    sim = MobileSim(world, SimConfig(drive=free_drive()), Pose2D(12.0 - 0.251, 10.0, th), 0)
    sample = sim.sample_bumper()
    assert np.flatnonzero(sample.touching).tolist() == [expected_sector]


def test_bumper_latches_hit_in_front_sector_when_driving_into_wall():
    """Driving straight into a wall stops the robot and latches the front sector."""
    sim = MobileSim(box_world(), SimConfig(drive=free_drive()), Pose2D(18.0, 10.0, 0.0), 0)
    run(sim, 0.5, 0.0, 6.0)
    assert sim.x == pytest.approx(20.0 - 0.25, abs=1e-5)
    b = sim.sample_bumper()
    assert b.contacts[0] and not b.contacts[1:].any()


def test_bearing_to_sector_boundaries():
    """Sector 0 spans -22.5..22.5 deg for 8 sectors; 23 deg is sector 1, -23 deg sector 7."""
    assert bearing_to_sector(math.radians(22.0), 8) == 0
    assert bearing_to_sector(math.radians(23.0), 8) == 1
    assert bearing_to_sector(math.radians(-23.0), 8) == 7


def test_encoder_quantisation_to_ticks():
    """Encoder angles are whole ticks: 1 m at r=0.1 m is 1/(0.2 pi) rev = floor(ticks) counts."""
    cfg = SimConfig(drive=free_drive(wheel_radius=0.1), encoders=EncoderConfig(ticks_per_rev=100))
    sim = MobileSim(box_world(), cfg, Pose2D(2.0, 10.0, 0.0), 0)
    run(sim, 0.5, 0.0, 2.0)
    e = sim.sample_encoders()
    expected_ticks = math.floor(100.0 / (0.2 * math.pi))
    assert e.ticks_left == e.ticks_right == expected_ticks
    assert e.angle_left == pytest.approx(expected_ticks * 2.0 * math.pi / 100.0)
    assert abs(e.angle_left - sim.wheel_left) < 2.0 * math.pi / 100.0


def test_wheel_radius_mismatch_changes_true_motion_not_encoders():
    """A 2 % larger true radius moves the body 2 % farther for the same encoder angle."""
    cfg = SimConfig(drive=free_drive(left_radius_scale=1.02, right_radius_scale=1.02))
    sim = MobileSim(box_world(), cfg, Pose2D(2.0, 10.0, 0.0), 0)
    run(sim, 0.5, 0.0, 10.0)
    assert sim.x - 2.0 == pytest.approx(5.0 * 1.02, abs=1e-9)
    assert sim.wheel_left * 0.08 == pytest.approx(5.0, abs=1e-9)


def test_unequal_radii_turn_a_straight_command():
    """A 1 % larger right wheel turns a straight command left at omega = (v_r - v_l) / L."""
    cfg = SimConfig(drive=free_drive(right_radius_scale=1.01))
    sim = MobileSim(box_world(), cfg, Pose2D(2.0, 10.0, 0.0), 0)
    run(sim, 0.5, 0.0, 4.0)
    # rates 0.5/r each; v_r - v_l = 0.005 m/s -> omega = 0.005 / 0.4
    assert sim.theta == pytest.approx(0.005 / 0.4 * 4.0, abs=1e-12)


def test_slip_makes_body_lag_the_encoders_deterministically():
    """With slip the encoder distance differs from the true distance, identically for one seed."""
    def once():
        cfg = SimConfig(seed=3, drive=free_drive(slip_std=0.05))
        sim = MobileSim(box_world(), cfg, Pose2D(2.0, 10.0, 0.0), 0)
        run(sim, 0.5, 0.0, 4.0)
        return sim.x, sim.y, sim.wheel_left
    a, b = once(), once()
    assert a == b
    assert abs((a[0] - 2.0) - a[2] * 0.08) > 1e-4
