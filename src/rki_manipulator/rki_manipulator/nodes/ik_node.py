"""ik_node: inverse and forward kinematics as services (lecture 3.2).

Serves rki_msgs/SolveIK (all analytic branches by Paul's method, or the
numeric damped-least-squares solution) and rki_msgs/ComputeFK
(^0T_n = A_1 ... A_n with every link frame and p = f(q)), and publishes the
tool pose of the arm's joint_states.
"""
from __future__ import annotations

import math

import numpy as np
from geometry_msgs.msg import PoseStamped
from rclpy.node import Node
from rclpy.qos import qos_profile_sensor_data
from rki_msgs.msg import IKSolution
from rki_msgs.srv import ComputeFK, SolveIK
from sensor_msgs.msg import JointState

from rki_manipulator.conversions import matrix_to_pose, pose_to_matrix
from rki_manipulator.core import ik
from rki_manipulator.core.errors import IKNotConverged, InvalidInput, SingularConfiguration, Unreachable
from rki_manipulator.core.ik_analytic import supports_analytic_ik
from rki_manipulator.core.kinematics import forward_kinematics, frame_transforms, pose_vector
from rki_manipulator.core.model import load_robot
from rki_manipulator.ros_params import Param, declare_all
from rki_manipulator.spin import run_node

PARAMS = [
    Param("robot", "kr160", "Robot: a shipped DH table (lecture_3dof, stanford, puma560, kr160) or a YAML path.",
          read_only=True),
    Param("base_frame", "base", "Frame of targets and results (the arm's base).", read_only=True),
    Param("default_method", "auto", "IK method when a request leaves it empty: auto, analytic or numeric."),
    Param("position_tolerance", 1e-6, "Default position tolerance of a solution [m].", 1e-12, 0.1),
    Param("orientation_tolerance", 1e-6, "Default orientation tolerance of a solution [rad].", 1e-12, 0.5),
    Param("timeout", 0.05, "Default time budget of the numeric solver [s] (CPU time of the call).", 1e-4, 10.0),
]

_CODES = SolveIK.Response


class IkNode(Node):
    """IK and FK services for one robot model."""

    def __init__(self, **kwargs) -> None:
        super().__init__("ik", **kwargs)
        self.params = declare_all(self, PARAMS)
        if self.params["default_method"] not in ik.METHODS:
            raise ValueError(f"default_method '{self.params['default_method']}' is not one of {ik.METHODS}")
        self.robot = load_robot(self.params["robot"])
        self.add_on_set_parameters_callback(self._on_set_parameters)
        self.create_service(SolveIK, "solve_ik", self._on_solve_ik)
        self.create_service(ComputeFK, "compute_fk", self._on_compute_fk)
        self.tool_pub = self.create_publisher(PoseStamped, "tool_pose", 10)
        self.create_subscription(JointState, "joint_states", self._on_joint_states, qos_profile_sensor_data)
        analytic = supports_analytic_ik(self.robot)
        self.get_logger().info(
            f"robot '{self.robot.name}' ({self.robot.dof} joints); analytic IK: "
            f"{'yes' if analytic is None else 'no (' + analytic + ')'}; serving 'solve_ik' and 'compute_fk'")

    def _on_set_parameters(self, params):
        from rcl_interfaces.msg import SetParametersResult
        for p in params:
            if p.name == "default_method" and p.value not in ik.METHODS:
                return SetParametersResult(successful=False, reason=f"default_method must be one of {ik.METHODS}")
        for p in params:
            self.params[p.name] = p.value
        return SetParametersResult(successful=True)

    def _on_solve_ik(self, req: SolveIK.Request, res: SolveIK.Response) -> SolveIK.Response:
        res.best_index = -1
        method = req.method or self.params["default_method"]
        try:
            target = pose_to_matrix(req.target)
            answer = ik.solve(self.robot, target, list(req.seed) or None, method,
                              req.position_tolerance if req.position_tolerance > 0 else self.params["position_tolerance"],
                              req.orientation_tolerance if req.orientation_tolerance > 0
                              else self.params["orientation_tolerance"],
                              req.timeout if req.timeout > 0 else self.params["timeout"])
        except InvalidInput as exc:
            code = _CODES.ERROR_UNKNOWN_METHOD if method not in ik.METHODS else _CODES.ERROR_INVALID_INPUT
            return self._refuse(res, code, str(exc))
        except SingularConfiguration as exc:
            return self._refuse(res, _CODES.ERROR_SINGULAR, str(exc))
        except Unreachable as exc:
            code = _CODES.ERROR_NOT_CONVERGED if isinstance(exc, IKNotConverged) else _CODES.ERROR_UNREACHABLE
            if exc.q_nearest is not None:
                res.nearest_positions = list(exc.q_nearest)
                res.nearest_pose = matrix_to_pose(forward_kinematics(self.robot, exc.q_nearest))
            res.position_residual = exc.position_error
            res.orientation_residual = exc.orientation_error
            return self._refuse(res, code, str(exc))
        res.error_code = _CODES.ERROR_NONE
        res.solutions = [IKSolution(positions=list(s.q), label=s.label, position_error=s.position_error,
                                    orientation_error=s.orientation_error, within_limits=s.within_limits)
                         for s in answer.solutions]
        res.best_index = answer.best_index
        best = answer.solutions[answer.best_index]
        res.nearest_positions = list(best.q)
        res.nearest_pose = matrix_to_pose(forward_kinematics(self.robot, best.q))
        res.position_residual, res.orientation_residual = best.position_error, best.orientation_error
        if answer.singularities:
            res.error_message = f"target is at a {'/'.join(answer.singularities)} singularity"
        return res

    def _refuse(self, res: SolveIK.Response, code: int, message: str) -> SolveIK.Response:
        res.error_code, res.error_message = code, message
        self.get_logger().warning(f"solve_ik refused: {message}", throttle_duration_sec=1.0)
        return res

    def _on_compute_fk(self, req: ComputeFK.Request, res: ComputeFK.Response) -> ComputeFK.Response:
        q = list(req.positions)
        if len(q) != self.robot.dof or not all(math.isfinite(v) for v in q):
            res.error_code = ComputeFK.Response.ERROR_INVALID_INPUT
            res.error_message = (f"positions must be {self.robot.dof} finite values for robot "
                                 f"'{self.robot.name}', got {q}")
            return res
        frames = frame_transforms(self.robot, q)
        res.error_code = ComputeFK.Response.ERROR_NONE
        res.tool = matrix_to_pose(frames[-1])
        res.frames = [matrix_to_pose(f) for f in frames[1:]]
        res.p = [float(v) for v in pose_vector(self.robot, q)]
        return res

    def _on_joint_states(self, msg: JointState) -> None:
        if len(msg.position) != self.robot.dof:
            self.get_logger().warning(f"joint_states with {len(msg.position)} positions ignored: robot "
                                      f"'{self.robot.name}' has {self.robot.dof} joints", throttle_duration_sec=5.0)
            return
        q = np.asarray(msg.position, dtype=float)
        if not np.all(np.isfinite(q)):
            self.get_logger().warning("joint_states with a non-finite position ignored", throttle_duration_sec=5.0)
            return
        out = PoseStamped()
        out.header.stamp = msg.header.stamp
        out.header.frame_id = self.params["base_frame"]
        out.pose = matrix_to_pose(forward_kinematics(self.robot, q))
        self.tool_pub.publish(out)


NODE_CLASS = IkNode


def main(args: list[str] | None = None) -> int:
    """Entry point of ``ik_node``."""
    return run_node(IkNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
