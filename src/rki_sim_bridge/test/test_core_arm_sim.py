"""Arm simulation core: integration accuracy, drives, sensors, mismatch, refusal of bad commands."""

from __future__ import annotations

import ast
import math
from pathlib import Path

import numpy as np
import pytest

from rki_manipulator.core.control import CommandMode, DriveData, default_drives, make_controller
from rki_manipulator.core.dynamics import PinocchioDynamics
from rki_manipulator.core.errors import InvalidInput
from rki_manipulator.core.model import load_robot
from rki_manipulator.core.trajectory import quintic_joint_move
from rki_sim_bridge.arm_core.arm_sim import ArmSim, ArmSimConfig, run_tracking

Q0 = np.array([0.3, 0.4, 0.2, 0.5, 0.8, 0.1])
NO_FRICTION = dict(viscous_friction=(0.0,) * 6, coulomb_friction=(0.0,) * 6)


@pytest.fixture(scope='module')
def kr160():
    return load_robot('kr160')


def test_unforced_motion_conserves_energy_rk4(kr160) -> None:
    """Without friction and torque the RK4 plant keeps E_kin + E_pot to 1e-9 over 2 s."""
    sim = ArmSim(kr160, ArmSimConfig(ideal_drive=True, **NO_FRICTION), q0=Q0, qd0=np.full(6, 0.5))
    e0 = sim.energy()
    for _ in range(2000):
        sim.step(np.zeros(6))
    assert abs(sim.energy() - e0) < 1e-9 * abs(e0)


def test_semi_implicit_energy_error_stays_bounded(kr160) -> None:
    """The symplectic Euler option keeps the energy error below 1 % over 2 s."""
    cfg = ArmSimConfig(ideal_drive=True, integrator='semi_implicit', **NO_FRICTION)
    sim = ArmSim(kr160, cfg, q0=Q0, qd0=np.full(6, 0.5))
    e0 = sim.energy()
    for _ in range(2000):
        sim.step(np.zeros(6))
    assert abs(sim.energy() - e0) < 1e-2 * abs(e0)


def test_friction_dissipates_energy(kr160) -> None:
    """With friction the unforced energy decreases."""
    sim = ArmSim(kr160, ArmSimConfig(ideal_drive=True), q0=Q0, qd0=np.full(6, 0.5))
    e0 = sim.energy()
    for _ in range(500):
        sim.step(np.zeros(6))
    assert sim.energy() < e0 - 1.0


def test_gravity_compensation_holds_the_exact_model(kr160) -> None:
    """Commanding the model's gravity torque through the drives keeps the arm at rest."""
    sim = ArmSim(kr160, ArmSimConfig(tacho_noise=0.0), q0=Q0)
    g = PinocchioDynamics(kr160).gravity(Q0)
    for _ in range(500):
        assert sim.step(g).accepted
    assert np.abs(sim.q - Q0).max() < 1e-9


def test_payload_makes_the_arm_sag(kr160) -> None:
    """With an unmodelled payload the nominal gravity torque no longer holds the arm."""
    sim = ArmSim(kr160, ArmSimConfig(payload_mass=50.0, **NO_FRICTION), q0=Q0)
    g = PinocchioDynamics(kr160).gravity(Q0)
    for _ in range(200):
        sim.step(g)
    assert np.abs(sim.q - Q0).max() > 1e-3


def test_current_loop_follows_setpoint_with_its_time_constant(kr160) -> None:
    """A current step reaches ~63 % after T_i and settles; torque = G K_t i."""
    drives = default_drives(kr160)
    cfg = ArmSimConfig(electrical_substeps=20, tacho_noise=0.0, **NO_FRICTION)
    sim = ArmSim(kr160, cfg, drives=drives, q0=Q0)
    i_hold = sim.current.copy()
    step = np.zeros(6)
    step[5] = 2.0
    sim.step(i_hold + step, CommandMode.CURRENT)     # after 1 ms = T_i
    frac = (sim.current[5] - i_hold[5]) / 2.0
    assert 0.5 < frac < 0.75
    for _ in range(10):
        sim.step(i_hold + step, CommandMode.CURRENT)
    assert sim.current[5] - i_hold[5] == pytest.approx(2.0, rel=0.02)
    assert sim.tau_motor[5] == pytest.approx(drives.torque_per_ampere[5] * sim.current[5], rel=0.05)


def test_torque_is_limited(kr160) -> None:
    """A huge effort command produces at most the table's torque limit."""
    sim = ArmSim(kr160, ArmSimConfig(), q0=Q0)
    sim.step(np.full(6, 1e7))
    eff = np.array([j.limits.effort for j in kr160.joints])
    assert np.all(np.abs(sim.tau_motor) <= eff + 1e-9)


@pytest.mark.parametrize('bad', [float('nan'), float('inf')])
def test_non_finite_command_is_refused_without_integrating(kr160, bad: float) -> None:
    """A NaN/inf command is refused with a reason; state and time stay unchanged."""
    sim = ArmSim(kr160, ArmSimConfig(), q0=Q0)
    sim.step(np.zeros(6))
    q, t = sim.q.copy(), sim.t
    cmd = np.zeros(6)
    cmd[2] = bad
    res = sim.step(cmd)
    assert not res.accepted and 'command[2]' in res.reason and res.t == t
    assert np.array_equal(sim.q, q) and np.isfinite(sim.qd).all()


def test_wrong_mode_and_shape_are_refused(kr160) -> None:
    """An unknown command mode or a wrong shape is refused with a reason."""
    sim = ArmSim(kr160, ArmSimConfig(), q0=Q0)
    assert 'mode' in sim.step(np.zeros(6), 'voltage').reason
    assert 'shape' in sim.step(np.zeros(5)).reason


def test_encoder_is_quantised_to_its_resolution(kr160) -> None:
    """Encoder readings are integer multiples of 2 pi / (counts |G|) and within half a count."""
    sim = ArmSim(kr160, ArmSimConfig(encoder_counts=1000), q0=Q0 + 1e-4)
    res = 2.0 * math.pi / (1000 * np.abs(default_drives(kr160).gear_ratio))
    reading = sim.read_sensors()
    ratio = reading.q / res
    assert np.abs(ratio - np.round(ratio)).max() < 1e-6
    assert np.all(np.abs(reading.q - sim.q) <= 0.5 * res + 1e-15)


def test_tachometer_noise_has_configured_std(kr160) -> None:
    """Tachometer noise at the joint has std tacho_noise / |G|."""
    sim = ArmSim(kr160, ArmSimConfig(tacho_noise=0.5), q0=Q0)
    samples = np.array([sim.read_sensors().qd for _ in range(4000)])
    expect = 0.5 / np.abs(default_drives(kr160).gear_ratio)
    np.testing.assert_allclose(samples.std(axis=0), expect, rtol=0.06)


def test_runs_are_bitwise_reproducible(kr160) -> None:
    """Two simulators with the same seed produce identical states and readings."""
    cfg = ArmSimConfig(payload_mass=10.0, mass_error=0.05, com_error=0.01, torque_constant_error=0.03, seed=7)
    out = []
    for _ in range(2):
        sim = ArmSim(kr160, cfg, q0=Q0)
        ctrl = make_controller('decoupled', kr160)
        ref = (Q0, np.zeros(6), np.zeros(6))
        readings = []
        for k in range(300):
            r = sim.read_sensors()
            sim.step(ctrl.step(r.t, r.q, r.qd, ref).command)
            readings.append(r.qd)
        out.append((sim.q.copy(), np.array(readings)))
    assert np.array_equal(out[0][0], out[1][0]) and np.array_equal(out[0][1], out[1][1])


def test_different_seeds_give_different_plants(kr160) -> None:
    """Parameter errors depend on the seed (the controller never sees its own model)."""
    cfg = ArmSimConfig(mass_error=0.05, seed=1)
    a = ArmSim(kr160, cfg).true_robot
    b = ArmSim(kr160, ArmSimConfig(mass_error=0.05, seed=2)).true_robot
    assert a != b and a != kr160


def test_time_is_step_count_times_dt(kr160) -> None:
    """Simulated time advances exactly by dt per accepted step."""
    sim = ArmSim(kr160, ArmSimConfig(dt=1e-3), q0=Q0)
    for _ in range(1234):
        sim.step(np.zeros(6))
    assert sim.t == 1.234


def test_invalid_config_is_rejected() -> None:
    """Bad settings raise InvalidInput naming the field."""
    with pytest.raises(InvalidInput, match='integrator'):
        ArmSimConfig(integrator='euler')
    with pytest.raises(InvalidInput, match='dt'):
        ArmSimConfig(dt=0.0)


def test_closed_loop_tracking_of_a_joint_move(kr160) -> None:
    """The axis cascade with feedforward follows a quintic move to within 1 mrad on the mismatched plant."""
    traj = quintic_joint_move(kr160, Q0, Q0 + np.radians([20, 10, -10, 30, 20, 40]), 1.5)
    sim = ArmSim(kr160, ArmSimConfig(payload_mass=20.0, mass_error=0.05, seed=3))
    run = run_tracking(sim, make_controller('axis_feedforward', kr160, design_q=Q0), traj, settle=0.3)
    m = traj.t.shape[0]
    err = np.abs(run.q[: m - 1] - traj.q[1:]).max()
    assert err < 1e-3 and run.refused == 0 and run.fault == ''


def test_arm_core_imports_no_ros() -> None:
    """arm_core modules import neither rclpy nor message packages."""
    root = Path(__file__).resolve().parents[1] / 'rki_sim_bridge' / 'arm_core'
    for path in root.glob('*.py'):
        for node in ast.walk(ast.parse(path.read_text())):
            names = ([a.name for a in node.names] if isinstance(node, ast.Import)
                     else [node.module or ''] if isinstance(node, ast.ImportFrom) else [])
            for name in names:
                assert not name.startswith('rclpy') and not name.split('.')[0].endswith('_msgs'), (path, name)
