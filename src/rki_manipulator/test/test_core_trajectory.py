"""Trajectories of Lecture 3.4: Cartesian paths to joint references, quintic moves, refusals."""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest

from rki_manipulator.core.errors import InvalidInput, SingularConfiguration, Unreachable
from rki_manipulator.core.kinematics import forward_kinematics, geometric_jacobian
from rki_manipulator.core.model import load_robot
from rki_manipulator.core.pinocchio_model import build_pinocchio_model, dh_frame_name
from rki_manipulator.core.trajectory import (
    CartesianPath,
    LineSegment,
    cartesian_to_joint,
    circle_path,
    jacobian_dot_qd,
    lecture_test_path,
    quintic_joint_move,
    smooth_timing,
    tool_down_rotation,
)

SEED = np.radians([0.0, 20.0, 10.0, 0.0, 60.0, 0.0])


@pytest.fixture(scope='module')
def kr160():
    return load_robot('kr160')


@pytest.fixture(scope='module')
def circle_traj(kr160):
    path = circle_path((1.7, 0.0, 0.9), 0.2, tool_down_rotation())
    return cartesian_to_joint(kr160, path, smooth_timing(path.length, 1.0, 6.0), SEED)


@pytest.mark.parametrize('name', ['kr160', 'puma560', 'stanford'])
def test_jacobian_dot_qd_matches_finite_differences(name: str) -> None:
    """J'(q, q') q' equals (J(q + h q') - J(q - h q')) / (2h) q'."""
    robot = load_robot(name)
    rng = np.random.default_rng(1)
    q = robot.random_configurations(1, rng)[0]
    qd = rng.normal(size=robot.dof)
    h = 1e-6
    fd = (geometric_jacobian(robot, q + h * qd) - geometric_jacobian(robot, q - h * qd)) / (2 * h) @ qd
    np.testing.assert_allclose(jacobian_dot_qd(robot, q, qd), fd, atol=1e-6)


def test_jacobian_dot_qd_matches_pinocchio_classical_acceleration(kr160) -> None:
    """J' q' equals Pinocchio's classical flange acceleration at q'' = 0."""
    model = build_pinocchio_model(kr160)
    data = model.createData()
    rng = np.random.default_rng(2)
    q = kr160.random_configurations(1, rng)[0]
    qd = rng.normal(size=6)
    pin.forwardKinematics(model, data, q, qd, np.zeros(6))
    pin.updateFramePlacements(model, data)
    fid = model.getFrameId(dh_frame_name(6))
    acc = pin.getFrameClassicalAcceleration(model, data, fid, pin.LOCAL_WORLD_ALIGNED)
    np.testing.assert_allclose(jacobian_dot_qd(kr160, q, qd), np.concatenate([acc.linear, acc.angular]),
                               atol=1e-10)


def test_cartesian_trajectory_round_trips_through_fk(circle_traj, kr160) -> None:
    """FK of every q_soll reproduces p_soll and R_soll."""
    for k in range(0, circle_traj.t.shape[0], 50):
        t = forward_kinematics(kr160, circle_traj.q[k])
        assert np.abs(t[:3, 3] - circle_traj.position[k]).max() < 1e-9
        assert np.abs(t[:3, :3] - circle_traj.rotation[k]).max() < 1e-9


def test_joint_velocity_and_acceleration_match_finite_differences(circle_traj) -> None:
    """q'_soll and q''_soll agree with central differences of q_soll and q'_soll on a smooth circle."""
    dt = circle_traj.dt
    fd_v = (circle_traj.q[2:] - circle_traj.q[:-2]) / (2 * dt)
    fd_a = (circle_traj.qd[2:] - circle_traj.qd[:-2]) / (2 * dt)
    assert np.abs(fd_v - circle_traj.qd[1:-1]).max() < 1e-4
    assert np.abs(fd_a - circle_traj.qdd[1:-1]).max() < 0.05


def test_cartesian_velocity_is_path_speed(circle_traj, kr160) -> None:
    """J q'_soll gives the commanded flange speed, peaking at the cruise speed."""
    speeds = [np.linalg.norm(geometric_jacobian(kr160, circle_traj.q[k])[:3] @ circle_traj.qd[k])
              for k in range(0, circle_traj.t.shape[0], 20)]
    assert max(speeds) == pytest.approx(1.0, rel=1e-6)


def test_lecture_path_is_closed_and_continuous() -> None:
    """The lecture-style path ends where it starts and has the expected length."""
    path = lecture_test_path(width=0.8, depth=0.6, corner_radius=0.25)
    p_start = path.evaluate(0.0)[0]
    p_end = path.evaluate(path.length)[0]
    assert np.linalg.norm(p_start - p_end) < 1e-12
    assert path.length == pytest.approx(2 * (0.8 - 0.5) + 2 * (0.6 - 0.5) + 2 * math.pi * 0.25)


def test_lecture_path_is_feasible_at_industrial_speed(kr160) -> None:
    """At 1.5 m/s the lecture-style path gives a trajectory inside the joint limits."""
    path = lecture_test_path(width=0.8, depth=0.6, corner_radius=0.25)
    traj = cartesian_to_joint(kr160, path, smooth_timing(path.length, 1.5, 8.0), SEED)
    traj.validate(kr160)
    assert traj.duration > path.length / 1.5


def test_smooth_timing_reaches_length_with_continuous_acceleration() -> None:
    """s(t) ends at L, s' peaks at the cruise speed and s'' is continuous and bounded by a_max."""
    tm = smooth_timing(2.0, 1.5, 8.0, dt=1e-3)
    assert tm.s[-1] == pytest.approx(2.0) and tm.sd.max() == pytest.approx(1.5)
    assert np.abs(tm.sdd).max() <= 8.0 + 1e-9
    assert np.abs(np.diff(tm.sdd)).max() < 8.0 * 0.05


def test_unreachable_segment_is_refused_before_motion(kr160) -> None:
    """A line leaving the workspace raises Unreachable naming the time."""
    path = CartesianPath((LineSegment((1.7, 0.0, 0.9), (4.0, 0.0, 0.9)),), tool_down_rotation())
    with pytest.raises(Unreachable, match='t = '):
        cartesian_to_joint(kr160, path, smooth_timing(path.length, 1.0, 5.0), SEED)


def test_singular_segment_is_refused(kr160) -> None:
    """A path through the wrist singularity (q_5 = 0) raises SingularConfiguration."""
    q = np.radians([0.0, 20.0, 10.0, 0.0, 0.0, 0.0])
    t = forward_kinematics(kr160, q)
    p = t[:3, 3]
    path = CartesianPath((LineSegment(tuple(p - [0, 0.1, 0]), tuple(p + [0, 0.1, 0])),), t[:3, :3])
    with pytest.raises(SingularConfiguration):
        cartesian_to_joint(kr160, path, smooth_timing(path.length, 0.5, 3.0), q)


def test_too_fast_path_is_refused(kr160) -> None:
    """A path demanding joint speeds beyond the limits raises Unreachable naming the joint."""
    path = circle_path((1.7, 0.0, 0.9), 0.2, tool_down_rotation())
    with pytest.raises(Unreachable, match='limit'):
        cartesian_to_joint(kr160, path, smooth_timing(path.length, 8.0, 200.0), SEED)


def test_jumping_path_is_rejected() -> None:
    """Segments that do not connect are rejected as a jump."""
    with pytest.raises(InvalidInput, match='jump'):
        CartesianPath((LineSegment((0, 0, 0), (1, 0, 0)), LineSegment((1, 0.1, 0), (2, 0, 0))), np.eye(3))


def test_quintic_move_is_rest_to_rest(kr160) -> None:
    """The quintic move starts and ends at rest at the given configurations."""
    q0, q1 = kr160.home, kr160.home + 0.3
    traj = quintic_joint_move(kr160, q0, q1, 1.0)
    np.testing.assert_allclose(traj.q[0], q0)
    np.testing.assert_allclose(traj.q[-1], q1)
    assert np.abs(traj.qd[[0, -1]]).max() < 1e-12 and np.abs(traj.qdd[[0, -1]]).max() < 1e-9
    fd = np.gradient(traj.q, traj.dt, axis=0)
    assert np.abs(fd[2:-2] - traj.qd[2:-2]).max() < 1e-4


def test_quintic_move_too_fast_names_the_shortest_duration(kr160) -> None:
    """A move faster than the velocity limits allow is refused with the feasible duration."""
    with pytest.raises(InvalidInput, match='at least'):
        quintic_joint_move(kr160, kr160.home, kr160.home + 1.0, 0.1)
