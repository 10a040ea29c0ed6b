"""Error hierarchy of the manipulator core.

Every error says what was wrong and, where it can, what would have been
valid. The numeric and analytic inverse kinematics keep their best
configuration and its residual on the exception, so that a caller (e.g. a
ROS node) can log it or still move towards it.

Hierarchy::

    RkiError
    +-- InvalidInput            bad argument: NaN, wrong shape, bad rotation,
    |   |                       seed outside limits, ...
    |   +-- InvalidRobotModel   a DH table (YAML) that fails validation
    +-- Unreachable             target outside the workspace / joint limits
    |   +-- IKNotConverged      numeric IK ran out of iterations or time
    +-- SingularConfiguration   a kinematic singularity prevents the result
"""

from __future__ import annotations

from typing import Optional, Sequence

__all__ = [
    'RkiError',
    'InvalidInput',
    'InvalidRobotModel',
    'Unreachable',
    'IKNotConverged',
    'SingularConfiguration',
]


class RkiError(Exception):
    """Base class of all errors raised by the rki manipulator core."""


class InvalidInput(RkiError, ValueError):
    """An argument is malformed (NaN, wrong shape, non-orthonormal rotation, out of limits)."""


class InvalidRobotModel(InvalidInput):
    """A robot description (DH table) failed validation.

    Attributes:
        source: File (or other origin) of the table.
        entry: Joint entry that is wrong, e.g. ``"joints[2] (name 'j3')"``,
            or ``None`` for a top-level problem.
        problem: What is wrong and what would be valid.
    """

    def __init__(self, source: str, entry: Optional[str], problem: str) -> None:
        self.source = source
        self.entry = entry
        self.problem = problem
        where = f'{source}: {entry}' if entry else source
        super().__init__(f'{where}: {problem}')


class Unreachable(RkiError):
    """The target pose cannot be reached.

    Attributes:
        q_nearest: Joint configuration closest to the target that was found
            [rad or m per joint], or ``None`` if none could be formed.
        position_error: Remaining position error of ``q_nearest`` [m].
        orientation_error: Remaining orientation error (rotation angle) of
            ``q_nearest`` [rad].
    """

    def __init__(
        self,
        message: str,
        q_nearest: Optional[Sequence[float]] = None,
        position_error: float = float('inf'),
        orientation_error: float = float('inf'),
    ) -> None:
        self.q_nearest = None if q_nearest is None else tuple(float(v) for v in q_nearest)
        self.position_error = float(position_error)
        self.orientation_error = float(orientation_error)
        super().__init__(
            f'{message} (nearest configuration: position error {self.position_error:.3g} m, '
            f'orientation error {self.orientation_error:.3g} rad)'
        )


class IKNotConverged(Unreachable):
    """Numeric IK did not reach the tolerances within its iteration/time budget.

    Attributes:
        iterations: Total number of iterations over all restarts.
        restarts: Number of restarts from random seeds that were tried.
    """

    def __init__(
        self,
        message: str,
        q_nearest: Optional[Sequence[float]] = None,
        position_error: float = float('inf'),
        orientation_error: float = float('inf'),
        iterations: int = 0,
        restarts: int = 0,
    ) -> None:
        self.iterations = int(iterations)
        self.restarts = int(restarts)
        super().__init__(message, q_nearest, position_error, orientation_error)


class SingularConfiguration(RkiError):
    """A kinematic singularity prevents a unique or finite result.

    Attributes:
        kinds: Names of the singularities, e.g. ``('wrist',)``; one of
            ``'wrist'``, ``'shoulder'``, ``'elbow'``, ``'rpy'``, ``'jacobian'``.
    """

    def __init__(self, message: str, kinds: Sequence[str] = ()) -> None:
        self.kinds = tuple(kinds)
        super().__init__(message)
