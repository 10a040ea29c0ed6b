"""Core tests of forward kinematics and Jacobians (Lecture 3.2 / 3.4) against
the lecture's closed form, Pinocchio and finite differences; no ROS needed."""

import sys
from pathlib import Path

try:
    import rki_manipulator  # noqa: F401
except ImportError:  # not installed: use the source tree next to this test
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import math

import numpy as np
import pinocchio as pin
import pytest

from rki_manipulator.core.errors import InvalidInput, SingularConfiguration
from rki_manipulator.core.kinematics import (
    analytic_jacobian,
    forward_kinematics,
    forward_kinematics_batch,
    frame_transforms,
    geometric_jacobian,
    link_transforms,
    pose_vector,
    relative_transform,
)
from rki_manipulator.core.model import load_robot
from rki_manipulator.core.pinocchio_model import FLANGE_FRAME, build_pinocchio_model, dh_frame_name, to_urdf
from rki_manipulator.core.transforms import (
    dh_transform,
    matrix_to_rpy,
    rot_x,
    rot_y,
    rot_z,
    rpy_rate_matrix,
    rpy_rate_matrix_inverse,
    rpy_to_matrix,
    trans,
)

ROBOTS = ['lecture_3dof', 'stanford', 'puma560', 'kr160']
N_RANDOM = 50


def _configs(robot, count=N_RANDOM, seed=7):
    return robot.random_configurations(count, np.random.default_rng(seed))


def _lecture_0t3(phi1, phi2, d1, a2, a3):
    """^0T_3 as printed in Lecture 3.2 (three-DOF example, phi_3 = 0)."""
    c1, s1, c2, s2 = math.cos(phi1), math.sin(phi1), math.cos(phi2), math.sin(phi2)
    return np.array([
        [c1 * c2, -c1 * s2, s1, (a3 + a2) * c1 * c2],
        [s1 * c2, -s1 * s2, -c1, (a3 + a2) * s1 * c2],
        [s2, c2, 0.0, (a3 + a2) * s2 + d1],
        [0.0, 0.0, 0.0, 1.0],
    ])


def test_lecture_3dof_matches_printed_0t3():
    """Lecture 3-DOF example: ^0T_3 equals the lecture's printed closed form."""
    robot = load_robot('lecture_3dof')
    d1, a2, a3 = robot.joints[0].d, robot.joints[1].a, robot.joints[2].a
    for phi1, phi2 in np.random.default_rng(3).uniform(-2.5, 2.5, size=(20, 2)):
        t = forward_kinematics(robot, [phi1, phi2, 0.0])
        np.testing.assert_allclose(t, _lecture_0t3(phi1, phi2, d1, a2, a3), atol=1e-12)


def test_lecture_3dof_link_matrices_match_printed_a1_a2_a3():
    """Lecture 3-DOF example: A_1, A_2, A_3 equal the printed matrices."""
    robot = load_robot('lecture_3dof')
    d1, a2, a3 = robot.joints[0].d, robot.joints[1].a, robot.joints[2].a
    phi1, phi2 = 0.7, -0.4
    a_1, a_2, a_3 = link_transforms(robot, [phi1, phi2, 0.0])
    c1, s1, c2, s2 = math.cos(phi1), math.sin(phi1), math.cos(phi2), math.sin(phi2)
    np.testing.assert_allclose(a_1, [[c1, 0, s1, 0], [s1, 0, -c1, 0], [0, 1, 0, d1], [0, 0, 0, 1]], atol=1e-15)
    np.testing.assert_allclose(a_2, [[c2, -s2, 0, a2 * c2], [s2, c2, 0, a2 * s2], [0, 0, 1, 0], [0, 0, 0, 1]],
                               atol=1e-15)
    np.testing.assert_allclose(a_3, trans(a3, 0, 0), atol=1e-15)


def test_dh_transform_is_product_of_basic_transforms():
    """A_n = T_rot(z, phi) T_trans(0,0,d) T_trans(a,0,0) T_rot(x, alpha) (Lecture 3.2)."""
    phi, d, a, alpha = 0.3, 0.2, -0.5, 1.1
    expected = rot_z(phi) @ trans(0, 0, d) @ trans(a, 0, 0) @ rot_x(alpha)
    np.testing.assert_allclose(dh_transform(phi, d, a, alpha), expected, atol=1e-15)


@pytest.mark.parametrize('name', ROBOTS)
def test_fk_equals_pinocchio(name):
    """DH forward kinematics equals Pinocchio's frame placement to 1e-12."""
    robot = load_robot(name)
    model = build_pinocchio_model(robot)
    data = model.createData()
    fid = model.getFrameId(dh_frame_name(robot.dof))
    for q in _configs(robot):
        pin.framesForwardKinematics(model, data, q)
        np.testing.assert_allclose(forward_kinematics(robot, q), data.oMf[fid].homogeneous, atol=1e-12, rtol=0)


@pytest.mark.parametrize('name', ROBOTS)
def test_every_intermediate_frame_equals_pinocchio(name):
    """Each ^0T_i (i = 0..n) equals Pinocchio's DH frame i to 1e-12."""
    robot = load_robot(name)
    model = build_pinocchio_model(robot)
    data = model.createData()
    for q in _configs(robot, 10):
        frames = frame_transforms(robot, q)
        pin.framesForwardKinematics(model, data, q)
        for i in range(robot.dof + 1):
            np.testing.assert_allclose(frames[i], data.oMf[model.getFrameId(dh_frame_name(i))].homogeneous,
                                       atol=1e-12, rtol=0)


def test_relative_transform_is_product_of_link_matrices():
    """^mT_n = A_{m+1} ... A_n, consistent with ^0T_m^-1 ^0T_n."""
    robot = load_robot('puma560')
    q = _configs(robot, 1)[0]
    frames = frame_transforms(robot, q)
    np.testing.assert_allclose(relative_transform(robot, q, 2, 5), np.linalg.inv(frames[2]) @ frames[5], atol=1e-12)


@pytest.mark.parametrize('name', ROBOTS)
def test_geometric_jacobian_equals_pinocchio(name):
    """Geometric Jacobian equals Pinocchio's LOCAL_WORLD_ALIGNED frame Jacobian to 1e-12."""
    robot = load_robot(name)
    model = build_pinocchio_model(robot)
    data = model.createData()
    fid = model.getFrameId(dh_frame_name(robot.dof))
    for q in _configs(robot):
        jp = pin.computeFrameJacobian(model, data, q, fid, pin.LOCAL_WORLD_ALIGNED)
        np.testing.assert_allclose(geometric_jacobian(robot, q), jp, atol=1e-12, rtol=0)


@pytest.mark.parametrize('name', ROBOTS)
def test_urdf_loads_in_pinocchio_with_same_fk(name):
    """The exported URDF loads in Pinocchio and gives the same flange pose."""
    robot = load_robot(name)
    model = pin.buildModelFromXML(to_urdf(robot))
    data = model.createData()
    assert model.nq == robot.dof
    fid = model.getFrameId(FLANGE_FRAME)
    np.testing.assert_allclose(model.lowerPositionLimit, robot.lower)
    for q in _configs(robot):
        pin.framesForwardKinematics(model, data, q)
        np.testing.assert_allclose(forward_kinematics(robot, q), data.oMf[fid].homogeneous, atol=1e-12, rtol=0)


@pytest.mark.parametrize('name', ROBOTS)
def test_urdf_and_built_model_have_same_mass_matrix(name):
    """URDF inertias equal the directly built model's: same CRBA mass matrix (without armature)."""
    robot = load_robot(name)
    built = build_pinocchio_model(robot)
    built.armature = np.zeros(robot.dof)
    urdf = pin.buildModelFromXML(to_urdf(robot))
    for q in _configs(robot, 5):
        m1 = pin.crba(built, built.createData(), q)
        m2 = pin.crba(urdf, urdf.createData(), q)
        np.testing.assert_allclose(m1, m2, atol=1e-10)


def test_pinocchio_model_armature_is_reflected_rotor_inertia():
    """model.armature holds G^2 J_m of each joint."""
    robot = load_robot('puma560')
    model = build_pinocchio_model(robot)
    np.testing.assert_allclose(model.armature, [j.actuator.reflected_inertia for j in robot.joints])


@pytest.mark.parametrize('name', ROBOTS)
def test_geometric_jacobian_matches_finite_differences(name):
    """Geometric Jacobian columns equal central differences of position and rotation."""
    robot = load_robot(name)
    h = 1e-6
    for q in _configs(robot, 10):
        jac = geometric_jacobian(robot, q)
        t0 = forward_kinematics(robot, q)
        for i in range(robot.dof):
            dq = np.zeros(robot.dof)
            dq[i] = h
            tp, tm = forward_kinematics(robot, q + dq), forward_kinematics(robot, q - dq)
            v = (tp[:3, 3] - tm[:3, 3]) / (2 * h)
            w_hat = (tp[:3, :3] - tm[:3, :3]) / (2 * h) @ t0[:3, :3].T
            w = np.array([w_hat[2, 1], w_hat[0, 2], w_hat[1, 0]])
            np.testing.assert_allclose(jac[:3, i], v, atol=1e-7)
            np.testing.assert_allclose(jac[3:, i], w, atol=1e-7)


@pytest.mark.parametrize('name', ROBOTS)
def test_analytic_jacobian_matches_finite_differences_of_f(name):
    """Analytic Jacobian equals central differences of p = f(q) (RPY angles)."""
    robot = load_robot(name)
    h = 1e-6
    for q in _configs(robot, 10):
        if abs(math.cos(pose_vector(robot, q)[4])) < 0.05:
            continue  # too close to the RPY gimbal lock for finite differences
        jac = analytic_jacobian(robot, q)
        for i in range(robot.dof):
            dq = np.zeros(robot.dof)
            dq[i] = h
            diff = pose_vector(robot, q + dq) - pose_vector(robot, q - dq)
            diff[3:] = (diff[3:] + np.pi) % (2 * np.pi) - np.pi
            np.testing.assert_allclose(jac[:, i], diff / (2 * h), atol=1e-6)


def test_analytic_jacobian_raises_at_gimbal_lock():
    """At pitch = 90 deg the RPY rates are undefined: SingularConfiguration."""
    with pytest.raises(SingularConfiguration, match='gimbal'):
        rpy_rate_matrix_inverse(0.1, math.pi / 2, 0.2)


def test_rpy_matrix_is_lecture_product():
    """rpy_to_matrix equals T_rot(z, yaw) T_rot(y, pitch) T_rot(x, roll) (Lecture 3.2)."""
    roll, pitch, yaw = 0.3, -0.7, 2.1
    expected = (rot_z(yaw) @ rot_y(pitch) @ rot_x(roll))[:3, :3]
    np.testing.assert_allclose(rpy_to_matrix(roll, pitch, yaw), expected, atol=1e-15)


def test_rpy_round_trip():
    """matrix_to_rpy(rpy_to_matrix(r, p, y)) returns the angles (pitch in (-pi/2, pi/2))."""
    rng = np.random.default_rng(11)
    for roll, pitch, yaw in zip(rng.uniform(-np.pi, np.pi, 200), rng.uniform(-1.55, 1.55, 200),
                                rng.uniform(-np.pi, np.pi, 200)):
        np.testing.assert_allclose(matrix_to_rpy(rpy_to_matrix(roll, pitch, yaw)), (roll, pitch, yaw), atol=1e-12)


def test_rpy_round_trip_at_gimbal_lock_keeps_rotation():
    """At pitch = +-90 deg the recovered angles still give the same rotation."""
    for pitch in (math.pi / 2, -math.pi / 2):
        r = rpy_to_matrix(0.4, pitch, -0.9)
        np.testing.assert_allclose(rpy_to_matrix(*matrix_to_rpy(r)), r, atol=1e-12)


def test_rpy_rate_matrix_inverse_is_inverse():
    """E^-1 E = identity away from gimbal lock."""
    e = rpy_rate_matrix(0.2, 0.5, -1.0)
    np.testing.assert_allclose(rpy_rate_matrix_inverse(0.2, 0.5, -1.0) @ e, np.eye(3), atol=1e-14)


@pytest.mark.parametrize('name', ROBOTS)
def test_batch_fk_equals_single_fk(name):
    """forward_kinematics_batch equals forward_kinematics row by row."""
    robot = load_robot(name)
    qs = _configs(robot, 20)
    batch = forward_kinematics_batch(robot, qs)
    for q, t in zip(qs, batch):
        np.testing.assert_allclose(t, forward_kinematics(robot, q), atol=1e-14)


def test_pose_vector_position_and_angles_match_fk():
    """p = f(q) holds the FK position and the RPY angles of its rotation."""
    robot = load_robot('kr160')
    q = _configs(robot, 1)[0]
    t = forward_kinematics(robot, q)
    p = pose_vector(robot, q)
    np.testing.assert_allclose(p[:3], t[:3, 3], atol=1e-15)
    np.testing.assert_allclose(rpy_to_matrix(*p[3:]), t[:3, :3], atol=1e-12)


@pytest.mark.parametrize('bad', [[0.0, 0.0], [0.0, float('nan'), 0.0], 'abc'])
def test_fk_rejects_bad_q(bad):
    """FK raises InvalidInput for a q of wrong length or with NaN."""
    with pytest.raises(InvalidInput, match='q'):
        forward_kinematics(load_robot('lecture_3dof'), bad)
