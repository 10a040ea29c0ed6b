"""MobileSim facade: determinism, scheduling, elevator, input validation, ROS-free imports."""

import ast
import dataclasses
import math
import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from rki_sim_bridge.core import (InvalidConfig, InvalidInput, LaserConfig, MobileSim,  # noqa: E402
                                 Pose2D, SimConfig, SonarConfig, load_world)
from rki_sim_bridge.core.drive import DiffDriveConfig  # noqa: E402

CORE = Path(__file__).resolve().parents[1] / "rki_sim_bridge" / "core"


def drive_sequence(seed):
    """Run a fixed command sequence in the lecture building and collect every output."""
    cfg = SimConfig(seed=seed, drive=DiffDriveConfig(slip_std=0.02),
                    laser=LaserConfig(dropout_prob=0.05), sonar=SonarConfig(specular=True))
    sim = MobileSim(load_world("lecture_building"), cfg)
    out = []
    for k in range(150):
        sim.set_cmd(0.4, 0.3 * math.sin(0.05 * k))
        for s in sim.step(0.02):
            out.append((type(s).__name__,) + tuple(_exact(getattr(s, f.name))
                                                    for f in dataclasses.fields(s)))
    return out


def _exact(value):
    """Bit-exact representation of a sample field (arrays as bytes, floats as hex)."""
    if isinstance(value, np.ndarray):
        return value.dtype.str, value.tobytes()
    if isinstance(value, float):
        return value.hex()
    if dataclasses.is_dataclass(value):
        return tuple(_exact(getattr(value, f.name)) for f in dataclasses.fields(value))
    return value


def test_same_seed_gives_bitwise_identical_outputs():
    """Two runs with one seed and one command sequence produce identical samples."""
    assert drive_sequence(7) == drive_sequence(7)


def test_different_seed_changes_noise():
    """Another seed changes the noisy outputs."""
    assert drive_sequence(7) != drive_sequence(8)


def test_sensor_noise_streams_are_independent():
    """Sampling the laser extra times does not change the gyro readings."""
    w = load_world("lecture_building")
    a, b = MobileSim(w, SimConfig(seed=1)), MobileSim(w, SimConfig(seed=1))
    for _ in range(5):
        b.sample_laser()
    ga = [s.yaw_rate for s in a.step(1.0) if type(s).__name__ == "GyroSample"]
    gb = [s.yaw_rate for s in b.step(1.0) if type(s).__name__ == "GyroSample"]
    assert ga == gb and len(ga) == 50


def test_step_schedules_samples_at_their_rates_with_exact_stamps():
    """One second gives 50 encoder, 50 gyro, 10 laser, 10 sonar samples stamped at k / rate."""
    sim = MobileSim(load_world("lecture_building"), SimConfig())
    out = []
    for _ in range(7):
        out += sim.step(1.0 / 7.0)   # odd chunking must not matter
    stamps = {}
    for s in out:
        stamps.setdefault(type(s).__name__, []).append(s.stamp)
    assert len(stamps["EncoderSample"]) == len(stamps["GyroSample"]) == 50
    assert len(stamps["LaserScanSample"]) == len(stamps["SonarSample"]) == 10
    assert stamps["LaserScanSample"] == pytest.approx([0.1 * k for k in range(1, 11)], abs=1e-12)
    assert sim.time == pytest.approx(1.0, abs=1e-12)


def test_step_rejects_nan_and_negative_dt():
    """step() raises InvalidInput for NaN or negative dt and leaves the time unchanged."""
    sim = MobileSim(load_world("lecture_building"), SimConfig())
    for bad in (float("nan"), -0.1, float("inf")):
        with pytest.raises(InvalidInput):
            sim.step(bad)
    assert sim.time == 0.0


def test_config_rejects_sensor_rate_above_internal_rate():
    """A laser faster than the internal step is a configuration error naming the field."""
    with pytest.raises(InvalidConfig, match="laser.rate_hz"):
        SimConfig(laser=LaserConfig(rate_hz=500.0))


def elevator_sim(delay_check=True):
    """Robot standing at rest in Elevator2 (floor 2), 0.3 m right of the cabin centroid."""
    w = load_world("lecture_building")
    c = w.region("Elevator2").centroid
    return MobileSim(w, SimConfig(), Pose2D(c[0] + 0.3, c[1], 0.5), 2)


def test_elevator_moves_robot_between_floors_after_delay():
    """After the 8 s delay the robot is on floor 1 in Elevator1 at the same relative pose."""
    sim = elevator_sim()
    res = sim.request_elevator(1)
    assert res.accepted and res.target_region == "Elevator1"
    assert res.arrival_time == pytest.approx(8.0)
    sim.step(7.9)
    assert sim.floor == 2 and sim.in_elevator_ride
    assert not sim.set_cmd(0.5, 0.0).accepted
    standstill = sim.set_cmd(0.0, 0.0)
    assert standstill.accepted and not standstill.reason
    sim.step(0.2)
    gt = sim.sample_ground_truth()
    c1 = sim.world.region("Elevator1").centroid
    assert gt.floor == 1 and gt.region == "Elevator1" and not gt.in_elevator_ride
    assert (gt.pose.x, gt.pose.y, gt.pose.theta) == pytest.approx((c1[0] + 0.3, c1[1], 0.5))


def test_elevator_refused_outside_elevator_with_reason():
    """Requesting a ride in Room23 is refused with a reason naming the region."""
    sim = MobileSim(load_world("lecture_building"), SimConfig())
    res = sim.request_elevator(1)
    assert not res.accepted and "not inside an elevator" in res.reason and "Room23" in res.reason


def test_elevator_refused_while_moving():
    """A robot driving inside the cabin may not call the elevator."""
    sim = elevator_sim()
    sim.set_cmd(0.1, 0.0)
    sim.step(0.1)
    res = sim.request_elevator(1)
    assert not res.accepted and "stand still" in res.reason


def test_elevator_refused_for_same_or_unknown_floor():
    """Asking for the current floor or a floor that does not exist is refused."""
    sim = elevator_sim()
    assert "already on floor 2" in sim.request_elevator(2).reason
    assert "does not exist" in sim.request_elevator(7).reason


def test_laser_sees_unmapped_obstacle():
    """The unmapped box in Corridor22 is in the scan although it is not in the map."""
    w = load_world("lecture_building")
    cfg = SimConfig(laser=LaserConfig(noise_std=0.0))
    sim = MobileSim(w, cfg, Pose2D(18.0, 6.35, 0.0), 2)  # box spans x 20..20.6, y 6.05..6.65
    assert sim.sample_laser().ranges[90] == pytest.approx(2.0, abs=1e-9)
    assert not w.geometry(2).mapped[[i for i, lab in enumerate(w.geometry(2).labels)
                                     if lab.startswith("unmapped")]].any()


def test_corridor_drive_stops_at_unmapped_trolley_with_front_left_contact():
    """Driving Corridor22's centre line, the disc stops where it first touches the trolley edge."""
    sim = MobileSim(load_world("lecture_building"), SimConfig(), Pose2D(2.0, 7.0, 0.0), 2)
    first_contact = None
    sectors = set()
    for _ in range(300):
        sim.set_cmd(1.0, 0.0)
        for s in sim.step(0.1):
            if type(s).__name__ == "BumperSample" and s.contacts.any():
                first_contact = first_contact or s.stamp
                sectors |= set(np.flatnonzero(s.contacts).tolist())
    # Trolley: x 27.55..28.45, y 7.2..7.7; disc radius 0.25 at y = 7 touches y = 7.2 at dx 0.15.
    assert sim.x == pytest.approx(27.55 - math.sqrt(0.25 ** 2 - 0.2 ** 2), abs=1e-5)
    assert sectors == {1}  # contact bearing atan2(0.2, 0.15) = 53 deg -> front-left sector
    assert first_contact > 25.0


def _imports(path):
    tree = ast.parse(path.read_text(encoding="utf-8"))
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            yield from (a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            yield node.module


def test_core_imports_no_rclpy_and_no_message_packages():
    """No core module imports rclpy, a *_msgs package or anything beyond numpy/yaml/stdlib."""
    files = sorted(CORE.glob("*.py"))
    assert len(files) >= 8
    for f in files:
        for mod in _imports(f):
            top = mod.split(".")[0]
            assert top != "rclpy" and not top.endswith("_msgs"), f"{f.name} imports {mod}"
            assert top in {"numpy", "yaml"} or top in sys.stdlib_module_names, \
                f"{f.name} imports non-stdlib {mod}"
