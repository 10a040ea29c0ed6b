"""Core tests of the inverse kinematics (Lecture 3.2, Rueckwaertstransformation):
analytic (Paul's method) and numeric (damped Newton); no ROS needed."""

import sys
from pathlib import Path

try:
    import rki_manipulator  # noqa: F401
except ImportError:  # not installed: use the source tree next to this test
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import math

import numpy as np
import pytest

from rki_manipulator.core.errors import (
    IKNotConverged,
    InvalidInput,
    RkiError,
    SingularConfiguration,
    Unreachable,
)
from rki_manipulator.core.ik_analytic import AnalyticIK, closest_solution, solve_ik_analytic, supports_analytic_ik
from rki_manipulator.core.ik_numeric import NumericIKOptions, pose_error, solve_ik_numeric
from rki_manipulator.core.kinematics import forward_kinematics
from rki_manipulator.core.model import load_robot

ANALYTIC = ['puma560', 'kr160']
ALL = ['lecture_3dof', 'stanford', 'puma560', 'kr160']
ROUND_TRIP_TOL = 1e-9


def _configs(robot, count, seed=5):
    return robot.random_configurations(count, np.random.default_rng(seed))


def _wrapped_close(a, b, tol=1e-7):
    d = (np.asarray(a) - np.asarray(b) + np.pi) % (2 * np.pi) - np.pi
    return bool(np.all(np.abs(d) < tol))


# ---------------------------------------------------------------- analytic


@pytest.mark.parametrize('name', ANALYTIC)
def test_analytic_every_solution_reaches_target(name):
    """Every analytic solution goes through FK back to the target within 1e-9."""
    robot = load_robot(name)
    for q in _configs(robot, 200):
        target = forward_kinematics(robot, q)
        result = solve_ik_analytic(robot, target)
        assert result.solutions
        for sol in result.solutions:
            err = np.abs(forward_kinematics(robot, sol.q) - target).max()
            assert err < ROUND_TRIP_TOL, (sol.label, err)


@pytest.mark.parametrize('name', ANALYTIC)
def test_analytic_contains_the_generating_configuration(name):
    """The solution set contains the configuration the target was made from."""
    robot = load_robot(name)
    for q in _configs(robot, 200, seed=9):
        result = solve_ik_analytic(robot, forward_kinematics(robot, q))
        assert any(_wrapped_close(s.q, q) for s in result.solutions)


def test_analytic_puma_has_eight_distinctly_labelled_solutions():
    """A generic PUMA pose has 8 solutions with 8 different labels."""
    robot = load_robot('puma560')
    q = np.radians([20.0, 40.0, -60.0, 30.0, 50.0, -20.0])
    result = solve_ik_analytic(robot, forward_kinematics(robot, q))
    assert len(result.solutions) == 8
    assert len({s.label for s in result.solutions}) == 8
    assert not result.is_singular


def test_analytic_flip_solution_is_wrist_flip_of_noflip():
    """flip = (q4 + pi, -q5, q6 + pi) of the noflip solution with the same arm branch."""
    robot = load_robot('puma560')
    q = np.radians([20.0, 40.0, -60.0, 30.0, 50.0, -20.0])
    sols = {s.label: s.q for s in solve_ik_analytic(robot, forward_kinematics(robot, q)).solutions}
    a, b = np.array(sols['right/up/noflip']), np.array(sols['right/up/flip'])
    expected = a.copy()
    expected[3] += np.pi
    expected[4] = -a[4]
    expected[5] += np.pi
    assert _wrapped_close(b, expected)


def test_analytic_reports_wrist_singularity():
    """q5 = 0 is reported as a wrist singularity and the solutions still reach the target."""
    robot = load_robot('puma560')
    q = np.radians([10.0, 30.0, -50.0, 40.0, 0.0, 25.0])
    target = forward_kinematics(robot, q)
    result = solve_ik_analytic(robot, target)
    assert 'wrist' in result.singularities
    for sol in result.solutions:
        assert np.abs(forward_kinematics(robot, sol.q) - target).max() < ROUND_TRIP_TOL


def test_analytic_reports_elbow_singularity():
    """The stretched elbow (theta3 = psi) is reported as an elbow singularity."""
    robot = load_robot('puma560')
    psi = math.atan2(-robot.joints[3].d, robot.joints[2].a)  # alpha_3 = -90 deg
    q = np.array([0.3, 0.5, psi, 0.2, 0.6, 0.1])
    result = solve_ik_analytic(robot, forward_kinematics(robot, q))
    assert 'elbow' in result.singularities


def test_analytic_reports_shoulder_singularity():
    """A wrist centre on axis 1 (kr160 arm folded over the base) is a shoulder singularity."""
    robot = load_robot('kr160')
    solver = AnalyticIK(robot)
    # flange pointing up along z_0 with the wrist centre on axis 1 (x = y = 0)
    target = np.eye(4)
    target[:3, 3] = (0.0, 0.0, 1.8 + robot.joints[5].d)
    result = solver.solve(target)
    assert 'shoulder' in result.singularities
    for sol in result.solutions:
        assert np.abs(forward_kinematics(robot, sol.q) - target).max() < ROUND_TRIP_TOL


def test_closest_solution_returns_seed_configuration():
    """closest_solution picks the branch the seed is on (seed = generating q)."""
    robot = load_robot('kr160')
    for q in _configs(robot, 50, seed=13):
        sol = closest_solution(robot, forward_kinematics(robot, q), q)
        np.testing.assert_allclose(sol.q, q, atol=1e-7)
        assert sol.within_limits


def test_closest_solution_can_refuse_singular_target():
    """With allow_singular=False a wrist-singular target raises SingularConfiguration."""
    robot = load_robot('puma560')
    q = np.radians([10.0, 30.0, -50.0, 40.0, 0.0, 25.0])
    with pytest.raises(SingularConfiguration) as info:
        closest_solution(robot, forward_kinematics(robot, q), q, allow_singular=False)
    assert 'wrist' in info.value.kinds


def test_analytic_unreachable_target_raises_with_residual():
    """A target 10 m away raises Unreachable with the nearest configuration and its residual."""
    robot = load_robot('puma560')
    target = np.eye(4)
    target[:3, 3] = (10.0, 0.0, 0.0)
    with pytest.raises(Unreachable) as info:
        solve_ik_analytic(robot, target)
    assert info.value.q_nearest is not None and len(info.value.q_nearest) == 6
    assert info.value.position_error > 9.0


def test_analytic_rejects_unsupported_robot():
    """The Stanford arm (prismatic joint) has no analytic solver: InvalidInput says why."""
    robot = load_robot('stanford')
    assert 'prismatic' in supports_analytic_ik(robot)
    with pytest.raises(InvalidInput, match='prismatic'):
        solve_ik_analytic(robot, np.eye(4))


# ---------------------------------------------------------------- numeric


@pytest.mark.parametrize('name', ALL)
def test_numeric_converges_within_limits(name):
    """Numeric IK from the home seed reaches 1e-6 m / 1e-6 rad and stays inside the limits."""
    robot = load_robot(name)
    for q in _configs(robot, 40, seed=17):
        target = forward_kinematics(robot, q)
        result = solve_ik_numeric(robot, target)
        assert robot.within_limits(result.q)
        pos, rot = pose_error(robot, result.q, target)
        assert pos <= 1e-6 and rot <= 1e-6
        assert result.position_error == pytest.approx(pos, abs=1e-12)


def test_numeric_respects_limits_with_limit_hugging_target():
    """A target whose only nearby solution lies on a limit yields q within the limits."""
    robot = load_robot('puma560')
    q = robot.lower + 1e-3
    result = solve_ik_numeric(robot, forward_kinematics(robot, q))
    assert robot.within_limits(result.q)


def test_numeric_unreachable_raises_with_nearest_configuration():
    """An unreachable target raises IKNotConverged keeping q_nearest and its residual."""
    robot = load_robot('puma560')
    target = np.eye(4)
    target[:3, 3] = (3.0, 0.0, 0.0)
    options = NumericIKOptions(time_budget=0.02, max_restarts=3)
    with pytest.raises(IKNotConverged) as info:
        solve_ik_numeric(robot, target, options=options)
    err = info.value
    assert isinstance(err, Unreachable) and isinstance(err, RkiError)
    assert robot.within_limits(err.q_nearest)
    assert err.position_error == pytest.approx(pose_error(robot, err.q_nearest, target)[0], abs=1e-9)
    assert 2.0 < err.position_error < 3.0
    assert err.restarts == 3


def test_numeric_lecture_3dof_reaches_reachable_pose():
    """The 3-DOF arm (n < 6) converges on poses it can reach exactly."""
    robot = load_robot('lecture_3dof')
    q = np.array([0.4, -0.3, 0.9])
    result = solve_ik_numeric(robot, forward_kinematics(robot, q))
    assert pose_error(robot, result.q, forward_kinematics(robot, q))[0] < 1e-6


# ---------------------------------------------------------------- bad inputs


def _good_target():
    robot = load_robot('puma560')
    return robot, forward_kinematics(robot, np.radians([10, 20, -30, 40, 50, 60]))


@pytest.mark.parametrize('solver', ['numeric', 'analytic'])
def test_nan_target_is_invalid_input(solver):
    """A target containing NaN raises InvalidInput naming the non-finite entry."""
    robot, target = _good_target()
    target[1, 3] = np.nan
    fn = solve_ik_numeric if solver == 'numeric' else solve_ik_analytic
    with pytest.raises(InvalidInput, match='non-finite'):
        fn(robot, target)


@pytest.mark.parametrize('solver', ['numeric', 'analytic'])
def test_non_orthonormal_rotation_is_invalid_input(solver):
    """A scaled rotation raises InvalidInput saying it is not orthonormal."""
    robot, target = _good_target()
    target[:3, :3] *= 1.01
    fn = solve_ik_numeric if solver == 'numeric' else solve_ik_analytic
    with pytest.raises(InvalidInput, match='not orthonormal'):
        fn(robot, target)


def test_reflection_is_invalid_input():
    """A rotation with det -1 raises InvalidInput."""
    robot, target = _good_target()
    target[:3, 0] *= -1.0
    with pytest.raises(InvalidInput, match='det'):
        solve_ik_numeric(robot, target)


def test_wrong_shape_target_is_invalid_input():
    """A 3x3 target raises InvalidInput stating the expected shape."""
    robot, _ = _good_target()
    with pytest.raises(InvalidInput, match=r'\(4, 4\)'):
        solve_ik_numeric(robot, np.eye(3))


def test_seed_outside_limits_is_invalid_input_with_valid_range():
    """A seed outside the limits names the joint, its value and the valid range."""
    robot, target = _good_target()
    seed = robot.home.copy()
    seed[1] = math.radians(-90.0)
    with pytest.raises(InvalidInput, match=r"seed\[1\] \(j2\) = -1.5708 rad is outside the joint limits "
                                           r"\[-0.785398, 3.92699\] rad"):
        solve_ik_numeric(robot, target, seed)


def test_seed_of_wrong_length_is_invalid_input():
    """A seed with the wrong number of joints raises InvalidInput."""
    robot, target = _good_target()
    with pytest.raises(InvalidInput, match='expected 6 values'):
        solve_ik_numeric(robot, target, [0.0, 0.0])


def test_nan_seed_is_invalid_input():
    """A seed with NaN raises InvalidInput."""
    robot, target = _good_target()
    with pytest.raises(InvalidInput, match='finite'):
        closest_solution(robot, target, [0.0, math.nan, 0.0, 0.0, 0.0, 0.0])


def test_bad_options_are_invalid_input():
    """Non-positive tolerances in NumericIKOptions raise InvalidInput."""
    with pytest.raises(InvalidInput, match='position_tolerance'):
        NumericIKOptions(position_tolerance=0.0)
