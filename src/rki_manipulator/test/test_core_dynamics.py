"""Lagrange dynamics (Lecture 3.3) against Pinocchio CRBA / RNEA / ABA and physical properties."""

from __future__ import annotations

import numpy as np
import pytest

from rki_manipulator.core.dynamics import (
    LagrangeDynamics,
    PinocchioDynamics,
    actuator_inertias,
    link_from_pseudo_inertia,
    pseudo_inertia_matrix,
    with_parameter_errors,
    with_payload,
)
from rki_manipulator.core.errors import InvalidInput
from rki_manipulator.core.model import LinkInertia, load_robot

ROBOTS = ('lecture_3dof', 'stanford', 'puma560', 'kr160')
REL = 1e-9


def _states(robot, seed: int, count: int = 5):
    rng = np.random.default_rng(seed)
    for q in robot.random_configurations(count, rng):
        yield q, rng.normal(size=robot.dof), rng.normal(size=robot.dof)


def _rel(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.abs(a - b).max() / max(1.0, np.abs(b).max()))


@pytest.mark.parametrize('name', ROBOTS)
def test_lagrange_mass_matrix_equals_crba(name: str) -> None:
    """H(q) from the trace formula equals Pinocchio's CRBA (with armature = I_stell)."""
    robot = load_robot(name)
    lag, fast = LagrangeDynamics(robot), PinocchioDynamics(robot)
    for q, _, _ in _states(robot, 1):
        assert _rel(lag.mass_matrix(q), fast.mass_matrix(q)) < REL


@pytest.mark.parametrize('name', ROBOTS)
def test_lagrange_inverse_dynamics_equals_rnea(name: str) -> None:
    """tau = H q'' + h from the Lagrange equation equals Pinocchio's RNEA."""
    robot = load_robot(name)
    lag, fast = LagrangeDynamics(robot), PinocchioDynamics(robot)
    for q, qd, qdd in _states(robot, 2):
        assert _rel(lag.inverse_dynamics(q, qd, qdd), fast.inverse_dynamics(q, qd, qdd)) < REL


@pytest.mark.parametrize('name', ROBOTS)
def test_lagrange_forward_dynamics_equals_aba(name: str) -> None:
    """q'' = H^-1 (tau - h) from the Lagrange model equals Pinocchio's ABA."""
    robot = load_robot(name)
    lag, fast = LagrangeDynamics(robot), PinocchioDynamics(robot)
    for q, qd, tau in _states(robot, 3):
        tau = tau * 50.0
        assert _rel(lag.forward_dynamics(q, qd, tau), fast.forward_dynamics(q, qd, tau)) < REL


@pytest.mark.parametrize('name', ROBOTS)
def test_gravity_and_coriolis_terms_match_pinocchio(name: str) -> None:
    """The gravity term and C(q, q') separately equal Pinocchio's generalized gravity and Coriolis matrix."""
    robot = load_robot(name)
    lag, fast = LagrangeDynamics(robot), PinocchioDynamics(robot)
    for q, qd, _ in _states(robot, 4, 3):
        assert _rel(lag.gravity(q), fast.gravity(q)) < REL
        assert _rel(lag.coriolis_matrix(q, qd), fast.coriolis_matrix(q, qd)) < REL
        assert _rel(lag.coriolis_centrifugal(q, qd) + lag.gravity(q), fast.nonlinear_effects(q, qd)) < REL


@pytest.mark.parametrize('name', ROBOTS)
def test_energies_match_pinocchio(name: str) -> None:
    """E_kin (trace formula, with I_stell) is 1/2 q'^T H q' and E_pot equals Pinocchio's potential energy."""
    robot = load_robot(name)
    lag, fast = LagrangeDynamics(robot), PinocchioDynamics(robot)
    for q, qd, _ in _states(robot, 5, 3):
        assert lag.kinetic_energy(q, qd) == pytest.approx(0.5 * qd @ fast.mass_matrix(q) @ qd, rel=REL)
        assert lag.potential_energy(q) == pytest.approx(fast.potential_energy(q), rel=REL, abs=1e-9)


@pytest.mark.parametrize('name', ROBOTS)
def test_mass_matrix_symmetric_positive_definite(name: str) -> None:
    """H(q) is symmetric with positive eigenvalues."""
    robot = load_robot(name)
    lag = LagrangeDynamics(robot)
    for q, _, _ in _states(robot, 6):
        h = lag.mass_matrix(q)
        assert np.abs(h - h.T).max() < 1e-9 * np.abs(h).max()
        assert np.linalg.eigvalsh(h).min() > 0.0


@pytest.mark.parametrize('name', ROBOTS)
def test_hdot_minus_2c_is_skew_symmetric(name: str) -> None:
    """H' - 2C is skew-symmetric (H' by central differences of H along q')."""
    robot = load_robot(name)
    lag = LagrangeDynamics(robot)
    eps = 1e-6
    for q, qd, _ in _states(robot, 7, 3):
        hdot = (lag.mass_matrix(q + eps * qd) - lag.mass_matrix(q - eps * qd)) / (2.0 * eps)
        n = hdot - 2.0 * lag.coriolis_matrix(q, qd)
        assert np.abs(n + n.T).max() < 1e-6 * max(1.0, np.abs(hdot).max())


def test_gravity_is_gradient_of_potential_energy() -> None:
    """g(q) = dE_pot/dq (central differences)."""
    robot = load_robot('puma560')
    lag = LagrangeDynamics(robot)
    q = robot.random_configurations(1, np.random.default_rng(8))[0]
    eps = 1e-6
    grad = np.array([(lag.potential_energy(q + eps * e) - lag.potential_energy(q - eps * e)) / (2 * eps)
                     for e in np.eye(robot.dof)])
    np.testing.assert_allclose(lag.gravity(q), grad, rtol=1e-6, atol=1e-6)


def test_pseudo_inertia_of_point_mass_is_m_r_rT() -> None:
    """A point mass m at c has I = m (c,1)(c,1)^T (Lecture 3.3, integral r r^T dm)."""
    c = np.array([0.3, -0.2, 0.5])
    p = pseudo_inertia_matrix(LinkInertia(2.0, tuple(c), (0.0,) * 6))
    r = np.append(c, 1.0)
    np.testing.assert_allclose(p, 2.0 * np.outer(r, r), atol=1e-15)


def test_pseudo_inertia_of_rod_about_its_centre() -> None:
    """A thin rod along x (length l) about its centre has integral x^2 dm = m l^2 / 12."""
    m, length = 3.0, 0.8
    izz = m * length ** 2 / 12.0
    p = pseudo_inertia_matrix(LinkInertia(m, (0.0, 0.0, 0.0), (0.0, izz, izz, 0.0, 0.0, 0.0)))
    assert p[0, 0] == pytest.approx(izz)
    assert p[1, 1] == pytest.approx(0.0, abs=1e-15) and p[2, 2] == pytest.approx(0.0, abs=1e-15)


def test_pseudo_inertia_round_trip() -> None:
    """link_from_pseudo_inertia inverts pseudo_inertia_matrix, including products of inertia."""
    link = LinkInertia(4.0, (0.1, 0.2, -0.3), (0.5, 0.6, 0.7, 0.05, -0.02, 0.03))
    back = link_from_pseudo_inertia(pseudo_inertia_matrix(link))
    assert back.mass == pytest.approx(4.0)
    np.testing.assert_allclose(back.com, link.com, atol=1e-12)
    np.testing.assert_allclose(back.inertia, link.inertia, atol=1e-12)


def test_actuator_inertias_are_g_squared_jm() -> None:
    """I_stell,i = G_i^2 J_m,i from the table."""
    robot = load_robot('kr160')
    expect = [j.actuator.gear_ratio ** 2 * j.actuator.motor_inertia for j in robot.joints]
    np.testing.assert_allclose(actuator_inertias(robot), expect)


def test_payload_increases_gravity_load_by_its_weight() -> None:
    """A payload of m at the flange origin adds m g times the lever arm to joint 2 of the KR 160."""
    robot = load_robot('kr160')
    q = np.radians([0.0, 30.0, 10.0, 0.0, 40.0, 0.0])
    heavy = with_payload(robot, 50.0, (0.0, 0.0, 0.0))
    base, loaded = LagrangeDynamics(robot), LagrangeDynamics(heavy)
    from rki_manipulator.core.kinematics import forward_kinematics, frame_transforms
    p = forward_kinematics(robot, q)[:3, 3]
    f1 = frame_transforms(robot, q)[1]
    z1, o1 = f1[:3, 2], f1[:3, 3]
    lever = np.cross(z1, p - o1)                              # d p / d q_2
    expect = -50.0 * np.array(robot.gravity) @ lever
    assert loaded.gravity(q)[1] - base.gravity(q)[1] == pytest.approx(expect, rel=1e-9)


def test_parameter_errors_are_seeded_and_bounded() -> None:
    """with_parameter_errors is reproducible for a seed and keeps masses within the bound."""
    robot = load_robot('puma560')
    a = with_parameter_errors(robot, np.random.default_rng(3), mass_error=0.1)
    b = with_parameter_errors(robot, np.random.default_rng(3), mass_error=0.1)
    assert a == b
    for j0, j1 in zip(robot.joints, a.joints):
        assert abs(j1.link.mass - j0.link.mass) <= 0.1 * j0.link.mass + 1e-12


def test_lagrange_rejects_nan_configuration() -> None:
    """A NaN joint value is refused with InvalidInput naming the joint."""
    robot = load_robot('lecture_3dof')
    with pytest.raises(InvalidInput, match=r'q\[1\]'):
        LagrangeDynamics(robot).mass_matrix([0.0, float('nan'), 0.0])
