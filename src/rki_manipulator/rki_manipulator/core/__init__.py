"""ROS-free core of the manipulator part of the lecture (Lecture 3.2 - 3.4).

Modules:
    errors: error hierarchy (RkiError and subclasses).
    model: DH tables (YAML) -> frozen dataclasses, validation.
    transforms: basic rotations, DH transform, roll/pitch/yaw.
    kinematics: forward kinematics, p = f(q), geometric / analytic Jacobian.
    pinocchio_model: Pinocchio model and URDF export of the same table.
    ik_numeric: damped least-squares IK with limits and restarts.
    ik_analytic: Paul's method for 6R arms with a spherical wrist.

The Pinocchio bridge (``pinocchio_model``) is not imported here, so that
importing the core stays light; import it explicitly.
"""

from rki_manipulator.core.errors import (
    IKNotConverged,
    InvalidInput,
    InvalidRobotModel,
    RkiError,
    SingularConfiguration,
    Unreachable,
)
from rki_manipulator.core.ik_analytic import (
    AnalyticIK,
    AnalyticIKResult,
    IKSolution,
    closest_solution,
    solve_ik_analytic,
    supports_analytic_ik,
)
from rki_manipulator.core.ik_numeric import NumericIKOptions, NumericIKResult, pose_error, solve_ik_numeric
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
from rki_manipulator.core.model import (
    Actuator,
    DHJoint,
    JointLimits,
    JointType,
    LinkInertia,
    RobotModel,
    available_robots,
    load_robot,
    robot_from_dict,
)

__all__ = [
    'Actuator', 'AnalyticIK', 'AnalyticIKResult', 'DHJoint', 'IKNotConverged', 'IKSolution', 'InvalidInput',
    'InvalidRobotModel', 'JointLimits', 'JointType', 'LinkInertia', 'NumericIKOptions', 'NumericIKResult',
    'RkiError', 'RobotModel', 'SingularConfiguration', 'Unreachable', 'analytic_jacobian', 'available_robots',
    'closest_solution', 'forward_kinematics', 'forward_kinematics_batch', 'frame_transforms',
    'geometric_jacobian', 'link_transforms', 'load_robot', 'pose_error', 'pose_vector', 'relative_transform',
    'robot_from_dict', 'solve_ik_analytic', 'solve_ik_numeric', 'supports_analytic_ik',
]
