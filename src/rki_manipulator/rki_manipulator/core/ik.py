"""One entry point to inverse kinematics: analytic, numeric or automatic choice.

Lecture 3.2, "Rückwärtstransformation": the analytic solution (Paul's method,
all branches) where the robot's structure allows it, the numeric one
(damped least squares with restarts) for every robot. This module chooses,
checks every answer through forward kinematics and picks the solution
closest to the seed, so that a node only converts messages.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Optional, Sequence

import numpy as np

from rki_manipulator.core.errors import InvalidInput, Unreachable
from rki_manipulator.core.ik_analytic import solve_ik_analytic, supports_analytic_ik
from rki_manipulator.core.ik_numeric import NumericIKOptions, pose_error, solve_ik_numeric
from rki_manipulator.core.model import RobotModel

METHODS = ("auto", "analytic", "numeric")


@dataclass(frozen=True)
class Solution:
    """One checked IK solution.

    Attributes:
        q: Joint positions [rad or m].
        label: Branch label ("right/up/noflip") or "numeric".
        position_error: |p_target - p(q)| [m].
        orientation_error: Rotation angle between target and reached orientation [rad].
        within_limits: Whether every joint is inside its limits.
    """

    q: tuple[float, ...]
    label: str
    position_error: float
    orientation_error: float
    within_limits: bool


@dataclass(frozen=True)
class IKAnswer:
    """All solutions of one request.

    Attributes:
        solutions: Every solution found (all branches for the analytic method).
        best_index: Index of the within-limits solution closest to the seed, -1 if none.
        method: The method actually used ("analytic" or "numeric").
        singularities: Singularities the analytic solver reported (empty otherwise).
    """

    solutions: tuple[Solution, ...]
    best_index: int
    method: str
    singularities: tuple[str, ...]


def _seed_vector(robot: RobotModel, seed: Optional[Sequence[float]]) -> np.ndarray:
    if seed is None or len(seed) == 0:
        return robot.clip(robot.home)
    q = np.asarray(seed, dtype=float)
    if q.shape != (robot.dof,):
        raise InvalidInput(f"seed has {q.size} entries, robot '{robot.name}' has {robot.dof} joints")
    if not np.all(np.isfinite(q)):
        raise InvalidInput(f"seed contains a non-finite value: {q.tolist()}")
    outside = [i for i in range(robot.dof) if not robot.lower[i] <= q[i] <= robot.upper[i]]
    if outside:
        i = outside[0]
        raise InvalidInput(f"seed joint {i + 1} = {q[i]:.6g} is outside its limits "
                           f"[{robot.lower[i]:.6g}, {robot.upper[i]:.6g}]")
    return q


def solve(robot: RobotModel, target: np.ndarray, seed: Optional[Sequence[float]] = None, method: str = "auto",
          position_tolerance: float = 1e-6, orientation_tolerance: float = 1e-6,
          timeout: float = 0.05) -> IKAnswer:
    """Solve IK for ``target`` (^0T_n, shape (4, 4) [m]) with the chosen method.

    Raises:
        InvalidInput: Unknown method, analytic asked for an unsupported robot,
            malformed target, seed or tolerances.
        Unreachable: No solution; ``q_nearest`` and the residuals tell the nearest result
            (IKNotConverged for the numeric method, SingularConfiguration never: singular
            targets return their solutions with ``singularities`` set).
    """
    if method not in METHODS:
        raise InvalidInput(f"unknown IK method '{method}'; valid: {', '.join(METHODS)}")
    for name, value in (("position_tolerance", position_tolerance),
                        ("orientation_tolerance", orientation_tolerance), ("timeout", timeout)):
        if not (math.isfinite(value) and value > 0.0):
            raise InvalidInput(f"{name} must be a finite number > 0, got {value}")
    q_seed = _seed_vector(robot, seed)
    reason = supports_analytic_ik(robot)
    if method == "analytic" and reason is not None:
        raise InvalidInput(f"robot '{robot.name}' has no analytic IK ({reason}); use method 'numeric'")
    if method == "numeric" or (method == "auto" and reason is not None):
        options = NumericIKOptions(position_tolerance=position_tolerance,
                                   orientation_tolerance=orientation_tolerance, time_budget=timeout)
        res = solve_ik_numeric(robot, target, q_seed, options)
        sol = Solution(tuple(float(v) for v in res.q), "numeric", res.position_error, res.orientation_error,
                       bool(robot.within_limits(res.q)))
        return IKAnswer((sol,), 0, "numeric", ())
    result = solve_ik_analytic(robot, target, q_seed)
    solutions = []
    for s in result.solutions:
        pe, oe = pose_error(robot, s.q, target)
        solutions.append(Solution(tuple(s.q), s.label, pe, oe, bool(s.within_limits)))
    ok = [i for i, s in enumerate(solutions)
          if s.within_limits and s.position_error <= position_tolerance and s.orientation_error <= orientation_tolerance]
    if not ok:
        nearest = min(solutions, key=lambda s: s.position_error, default=None)
        labels = ", ".join(s.label for s in solutions) or "none"
        raise Unreachable(f"no analytic solution within the joint limits and tolerances (branches: {labels})",
                          None if nearest is None else nearest.q,
                          math.inf if nearest is None else nearest.position_error,
                          math.inf if nearest is None else nearest.orientation_error)
    best = min(ok, key=lambda i: float(np.linalg.norm(_wrapped(np.asarray(solutions[i].q) - q_seed))))
    return IKAnswer(tuple(solutions), best, "analytic", tuple(result.singularities))


def _wrapped(dq: np.ndarray) -> np.ndarray:
    return (dq + math.pi) % (2.0 * math.pi) - math.pi
