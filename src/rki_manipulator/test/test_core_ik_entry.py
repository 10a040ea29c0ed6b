"""Core tests of rki_manipulator.core.ik, the single IK entry point the node uses (no ROS)."""
from __future__ import annotations

import math

import numpy as np
import pytest

from rki_manipulator.core import ik
from rki_manipulator.core.errors import IKNotConverged, InvalidInput, Unreachable
from rki_manipulator.core.kinematics import forward_kinematics
from rki_manipulator.core.model import load_robot

Q = [0.3, -0.6, 0.4, 0.5, -0.7, 0.9]


def test_auto_uses_analytic_where_the_robot_has_it():
    """kr160 gets all analytic branches, stanford (prismatic joint) the numeric solution."""
    kr = load_robot("kr160")
    answer = ik.solve(kr, forward_kinematics(kr, Q), Q)
    assert answer.method == "analytic" and len(answer.solutions) >= 2
    assert np.allclose(answer.solutions[answer.best_index].q, Q, atol=1e-9)
    st = load_robot("stanford")
    q = st.clip(np.array(Q))
    answer = ik.solve(st, forward_kinematics(st, q))
    assert answer.method == "numeric" and answer.solutions[0].position_error <= 1e-6


def test_every_returned_solution_reaches_the_target():
    """Each analytic solution's recorded residual is below 1e-9 and matches a fresh FK check."""
    robot = load_robot("puma560")
    target = forward_kinematics(robot, [0.1, 0.5, -0.4, 1.0, 0.6, -0.2])
    for s in ik.solve(robot, target, method="analytic").solutions:
        assert s.position_error < 1e-9 and s.orientation_error < 1e-9
        assert np.allclose(forward_kinematics(robot, s.q), target, atol=1e-9)


def test_analytic_refused_for_a_robot_without_it():
    """Asking analytic IK of the Stanford arm names the reason and suggests numeric."""
    st = load_robot("stanford")
    with pytest.raises(InvalidInput, match="use method 'numeric'"):
        ik.solve(st, forward_kinematics(st, st.home), method="analytic")


def test_unreachable_target_keeps_the_nearest_result():
    """A target 20 m away raises Unreachable with a nearest configuration and its residual (both methods)."""
    kr = load_robot("kr160")
    target = forward_kinematics(kr, Q)
    target[0, 3] = 20.0
    with pytest.raises(Unreachable) as err:
        ik.solve(kr, target, method="analytic")
    assert err.value.position_error > 10.0
    with pytest.raises(IKNotConverged) as err:
        ik.solve(kr, target, method="numeric", timeout=0.005)
    assert err.value.q_nearest is not None and len(err.value.q_nearest) == 6


@pytest.mark.parametrize("kwargs, message", [
    ({"method": "magic"}, "valid: auto, analytic, numeric"),
    ({"seed": [0.0] * 5}, "seed has 5 entries"),
    ({"seed": [math.nan] * 6}, "non-finite"),
    ({"seed": [4.0, 0, 0, 0, 0, 0]}, "seed joint 1"),
    ({"position_tolerance": -1.0}, "position_tolerance"),
])
def test_bad_arguments_raise_invalid_input(kwargs, message):
    """Bad methods, seeds and tolerances raise InvalidInput saying what is wrong."""
    kr = load_robot("kr160")
    with pytest.raises(InvalidInput, match=message):
        ik.solve(kr, forward_kinematics(kr, Q), **kwargs)


def test_non_orthonormal_rotation_is_rejected():
    """A target whose rotation is scaled is refused as InvalidInput."""
    kr = load_robot("kr160")
    target = forward_kinematics(kr, Q)
    target[:3, :3] *= 1.1
    with pytest.raises(InvalidInput, match="orthonormal"):
        ik.solve(kr, target)
