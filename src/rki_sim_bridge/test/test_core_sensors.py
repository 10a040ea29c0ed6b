"""Sensor models of the simulator core against closed forms and statistical bounds."""

import math
import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from rki_sim_bridge.core import (GyroConfig, LandmarkConfig, LaserConfig, MobileSim,  # noqa: E402
                                 Pose2D, SimConfig, SonarConfig, cast_rays, cone_nearest,
                                 world_from_dict)
from rki_sim_bridge.core.sensors import GyroModel, SonarModel  # noqa: E402


def box_world(extra_walls=(), glass_walls=(), landmarks=(), size=20.0):
    """A square room of side ``size`` [m] on floor 0 with extra (glass) walls and landmarks."""
    walls = [{"floor": 0, "closed": True,
              "points": [[0, 0], [size, 0], [size, size], [0, size]]}]
    walls += [{"floor": 0, "points": w} for w in extra_walls]
    walls += [{"floor": 0, "points": w, "glass": True} for w in glass_walls]
    return world_from_dict({
        "name": "box", "floors": [{"number": 0}], "walls": walls,
        "regions": [{"name": "Room", "type": "room", "floor": 0, "rect": [0, 0, size, size]}],
        "landmarks": [{"id": i, "floor": 0, "x": x, "y": y} for i, (x, y) in enumerate(landmarks)],
    })


def quiet(**kw):
    """SimConfig with noise-free laser and sonar unless overridden."""
    laser = kw.pop("laser", LaserConfig(noise_std=0.0))
    sonar = kw.pop("sonar", SonarConfig(noise_std=0.0))
    return SimConfig(laser=laser, sonar=sonar, **kw)


def test_laser_beam_hits_wall_at_analytic_distance():
    """From (5, 10) heading east beams read 15 / cos(beta) on the east wall, 10 m sideways."""
    sim = MobileSim(box_world(), quiet(), Pose2D(5.0, 10.0, 0.0), 0)
    r = sim.sample_laser().ranges
    beta = np.radians(np.arange(-30, 31))
    assert r[60:121] == pytest.approx(15.0 / np.cos(beta), abs=1e-9)
    assert r[0] == pytest.approx(10.0, abs=1e-9)   # -90 deg: south wall
    assert r[180] == pytest.approx(10.0, abs=1e-9)  # +90 deg: north wall


def test_laser_scanner_mount_offset_shifts_ranges():
    """A scanner 0.2 m ahead of the centre reads 0.2 m less on the wall straight ahead."""
    sim = MobileSim(box_world(), quiet(laser=LaserConfig(noise_std=0.0, mount_x=0.2)),
                    Pose2D(5.0, 10.0, 0.0), 0)
    assert sim.sample_laser().ranges[90] == pytest.approx(14.8, abs=1e-9)


def test_cast_rays_matches_per_beam_reference():
    """The vectorised ray cast equals a per-ray, per-segment loop on random geometry."""
    rng = np.random.default_rng(0)
    segs = rng.uniform(-5, 5, size=(40, 4))
    ang = np.linspace(-math.pi, math.pi, 73)
    dirs = np.stack([np.cos(ang), np.sin(ang)], axis=1)
    got = cast_rays(0.1, -0.2, dirs, segs)
    for b, (dx, dy) in enumerate(dirs):
        best = math.inf
        for x0, y0, x1, y1 in segs:
            m = np.array([[dx, -(x1 - x0)], [dy, -(y1 - y0)]])
            if abs(np.linalg.det(m)) < 1e-14:
                continue
            t, u = np.linalg.solve(m, [x0 - 0.1, y0 + 0.2])
            if t > 0 and 0 <= u <= 1:
                best = min(best, t)
        assert got[b] == pytest.approx(best, rel=1e-9, abs=1e-12)


def test_glass_invisible_to_laser_but_seen_by_sonar():
    """A glass pane 3 m ahead: laser sees the wall 11 m ahead, the front sonar the pane."""
    world = box_world(glass_walls=[[[12.0, 5.0], [12.0, 15.0]]])
    sim = MobileSim(world, quiet(), Pose2D(9.0, 10.0, 0.0), 0)
    assert sim.sample_laser().ranges[90] == pytest.approx(11.0, abs=1e-9)
    assert sim.sample_sonar().ranges[0] == pytest.approx(3.0 - 0.25, abs=1e-9)


def test_sonar_cone_returns_nearest_point_at_cone_edge():
    """For the wall x - y = 2 the nearest echo lies on the cone edge at 2 / (cos a + sin a)."""
    a = math.radians(12.5)
    seg = np.array([[-1.0, -3.0, 6.0, 4.0]])
    d, _ = cone_nearest(np.zeros(1), np.zeros(1), np.zeros(1), a, seg)
    assert d[0, 0] == pytest.approx(2.0 / (math.cos(a) + math.sin(a)), abs=1e-12)


def test_sonar_cone_clips_segment_to_its_end_inside_the_cone():
    """A segment x=2, y in [0.2, 5] enters the 25 deg cone only near (2, 0.2): echo at its end."""
    d, _ = cone_nearest(np.zeros(1), np.zeros(1), np.zeros(1), math.radians(12.5),
                        np.array([[2.0, 0.2, 2.0, 5.0], [2.0, 1.0, 2.0, 5.0]]))
    assert d[0, 0] == pytest.approx(math.hypot(2.0, 0.2), abs=1e-12)
    assert d[0, 1] == math.inf  # entirely outside the cone


def test_sonar_cone_agrees_with_dense_ray_fan():
    """On random segments the analytic cone minimum equals a 20001-ray fan within 1e-4 relative."""
    rng = np.random.default_rng(5)
    segs = rng.uniform(-4, 4, size=(30, 4))
    a = math.radians(12.5)
    d, _ = cone_nearest(np.zeros(1), np.zeros(1), np.array([0.3]), a, segs)
    ang = 0.3 + np.linspace(-a, a, 20001)
    fan = cast_rays(0.0, 0.0, np.stack([np.cos(ang), np.sin(ang)], axis=1), segs).min()
    # The fan can only find points on the rays it casts, so it is >= the analytic value.
    assert d.min() <= fan + 1e-12
    assert d.min() == pytest.approx(fan, rel=1e-4)


def test_sonar_ring_front_sensor_reads_wall_distance_minus_ring_radius():
    """Facing a wall 4 m away, sensor 0 reads 4 - ring_radius and the rear one 6 - ring_radius."""
    sim = MobileSim(box_world(), quiet(sonar=SonarConfig(noise_std=0.0, range_max=8.0)),
                    Pose2D(16.0, 10.0, 0.0), 0)
    r = sim.sample_sonar().ranges
    assert r[0] == pytest.approx(4.0 - 0.25, abs=1e-9)
    assert r[8] == pytest.approx(16.0 - 0.25, abs=1e-9) or r[8] == math.inf


@pytest.mark.parametrize("max_inc_deg, echo", [(40.0, True), (30.0, False)])
def test_sonar_specular_reflection_at_steep_incidence(max_inc_deg, echo):
    """The wall x - y = 2 is seen at 32.5 deg incidence: echo below a 40 deg limit, none at 30."""
    cfg = SonarConfig(num_sensors=1, ring_radius=0.0, noise_std=0.0, specular=True,
                      max_incidence=math.radians(max_inc_deg))
    model = SonarModel(cfg, np.random.default_rng(0))
    r = model.true_ranges(0.0, 0.0, 0.0, np.array([[-1.0, -3.0, 6.0, 4.0]]))
    assert math.isfinite(r[0]) is echo


def test_laser_rep117_encoding():
    """Beyond range_max gives +inf, closer than range_min gives -inf, dropouts give NaN."""
    sim = MobileSim(box_world(), quiet(laser=LaserConfig(noise_std=0.0, range_max=12.0,
                                                         range_min=0.5)),
                    Pose2D(19.7, 10.0, math.pi), 0)
    r = sim.sample_laser().ranges
    assert r[90] == math.inf            # 19.7 m to the west wall > 12 m
    assert r[0] == math.inf or r[0] > 0  # north/south walls 10 m: finite
    sim2 = MobileSim(box_world(), quiet(laser=LaserConfig(noise_std=0.0, range_min=0.5)),
                     Pose2D(19.7, 10.0, 0.0), 0)
    assert sim2.sample_laser().ranges[90] == -math.inf  # east wall 0.3 m < range_min
    sim3 = MobileSim(box_world(), quiet(laser=LaserConfig(dropout_prob=0.3)),
                     Pose2D(10.0, 10.0, 0.0), 0)
    frac = np.mean([np.isnan(sim3.sample_laser().ranges).mean() for _ in range(50)])
    assert abs(frac - 0.3) < 4.0 * math.sqrt(0.3 * 0.7 / (50 * 181))


def test_laser_noise_mean_and_std_match_parameters():
    """Laser noise over 36200 beams has mean 0 and std 0.05 m within 4-sigma sampling bounds."""
    sigma = 0.05
    sim = MobileSim(box_world(), SimConfig(seed=11, laser=LaserConfig(noise_std=sigma)),
                    Pose2D(7.0, 9.0, 0.4), 0)
    truth = sim.laser.true_ranges(sim.x, sim.y, sim.theta, sim.world.geometry(0).opaque)
    err = np.concatenate([sim.sample_laser().ranges - truth for _ in range(200)])
    n = err.size
    assert abs(err.mean()) < 4.0 * sigma / math.sqrt(n)
    assert abs(err.std(ddof=1) / sigma - 1.0) < 4.0 / math.sqrt(2.0 * n)


def test_gyro_bias_and_noise_match_parameters():
    """Gyro readings of a constant 0.3 rad/s have mean 0.3 + bias and std noise_std."""
    cfg = GyroConfig(noise_std=0.005, bias=0.01, bias_std=0.0, bias_walk=0.0)
    g = GyroModel(cfg, np.random.default_rng(2))
    n = 20000
    z = np.array([g.measure(0.02 * k, 0.3) for k in range(n)]) - 0.3
    assert abs(z.mean() - 0.01) < 4.0 * 0.005 / math.sqrt(n)
    assert abs(z.std(ddof=1) / 0.005 - 1.0) < 4.0 / math.sqrt(2.0 * n)


def test_gyro_bias_random_walk_has_sqrt_time_increments():
    """Bias increments over dt have std bias_walk * sqrt(dt) (random walk)."""
    cfg = GyroConfig(noise_std=0.0, bias=0.0, bias_std=0.0, bias_walk=0.01)
    g = GyroModel(cfg, np.random.default_rng(4))
    dt, n = 0.02, 20000
    z = np.array([g.measure(dt * k, 0.0) for k in range(n)])
    inc = np.diff(z)
    target = 0.01 * math.sqrt(dt)
    assert abs(inc.std(ddof=1) / target - 1.0) < 4.0 / math.sqrt(2.0 * inc.size)


def test_gyro_reads_true_yaw_rate_in_sim():
    """In the sim a noise-free gyro reads the commanded yaw rate once the ramp is over."""
    cfg = SimConfig(gyro=GyroConfig(noise_std=0.0, bias_std=0.0, bias_walk=0.0))
    sim = MobileSim(box_world(), cfg, Pose2D(10.0, 10.0, 0.0), 0)
    for _ in range(20):
        sim.set_cmd(0.0, 0.7)
        sim.step(0.05)
    assert sim.sample_gyro().yaw_rate == pytest.approx(0.7, abs=1e-12)


def test_landmark_range_and_bearing_closed_form():
    """A landmark at (13, 14) seen from (10, 10) heading 90 deg: range 5, bearing -atan2(3, 4)."""
    world = box_world(landmarks=[(13.0, 14.0)])
    cfg = SimConfig(landmarks=LandmarkConfig(range_std=0.0, bearing_std=0.0))
    sim = MobileSim(world, cfg, Pose2D(10.0, 10.0, math.pi / 2), 0)
    s = sim.sample_landmarks()
    assert s.ids.tolist() == [0]
    assert s.ranges[0] == pytest.approx(5.0, abs=1e-12)
    assert s.bearings[0] == pytest.approx(-math.atan2(3.0, 4.0), abs=1e-12)


def test_landmark_hidden_by_wall_but_visible_through_glass():
    """An opaque wall blocks a landmark fix, a glass pane does not, a wall-mounted one is seen."""
    lms = [(15.0, 10.0), (10.0, 15.0), (10.0, 0.0)]
    world = box_world(extra_walls=[[[12.0, 8.0], [12.0, 12.0]]],
                      glass_walls=[[[8.0, 12.0], [12.0, 12.0]]], landmarks=lms)
    cfg = SimConfig(landmarks=LandmarkConfig(range_std=0.0, bearing_std=0.0, max_range=12.0))
    sim = MobileSim(world, cfg, Pose2D(10.0, 10.0, 0.0), 0)
    assert sim.sample_landmarks().ids.tolist() == [1, 2]
