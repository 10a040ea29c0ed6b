"""Dynamic model of a DH chain (Lecture 3.3, Dynamisches Modell).

Two implementations of the same model ``tau = H(q) q'' + h(q, q')``
(Lecture 3.3, boxed equation ``H(q) q'' = tau - h(q, q')``):

* :class:`LagrangeDynamics` follows the lecture's derivation literally:
  pseudo-inertia matrices ``I_i = integral r_i r_i^T dm`` (Traegheitsmatrix),
  the trace formula of the kinetic energy, the actuator inertias
  ``I_stell,i``, the potential energy and the Lagrange equation
  ``tau_nu = d/dt dL/dq'_nu - dL/dq_nu`` evaluated term by term. It is
  O(n^4) and meant for teaching and as a reference.
* :class:`PinocchioDynamics` is the fast path for controllers and the
  simulator: Pinocchio's CRBA (H), RNEA (tau, h, gravity) and ABA (q'') on the
  model of :func:`~rki_manipulator.core.pinocchio_model.build_pinocchio_model`
  (same table, ``armature = I_stell = G^2 J_m``). A call costs a few us.

The tests check both against each other to 1e-9 relative.

Derivatives of the frames. With ``Q_j`` the derivative generator of joint j
(``Q = [[0,-1,0,0],[1,0,0,0],[0,0,0,0],[0,0,0,0]]`` for a revolute joint,
``Q = e_3 e_4^T`` for a prismatic one) the lecture's ``U_ij = d(^0T_i)/dq_j``
is (Paul 1981) ``U_ij = ^0T_{j-1} Q_j ^{j-1}T_i = Delta_j ^0T_i`` for j <= i
(0 otherwise) with ``Delta_j = ^0T_{j-1} Q_j (^0T_{j-1})^-1``, and the second
derivative ``U_ijk = d^2(^0T_i)/(dq_j dq_k) = Delta_min(j,k) Delta_max(j,k) ^0T_i``
for j, k <= i.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Optional, Sequence

import numpy as np

from rki_manipulator.core.errors import InvalidInput
from rki_manipulator.core.model import Actuator, LinkInertia, RobotModel

__all__ = [
    'pseudo_inertia_matrix',
    'link_from_pseudo_inertia',
    'actuator_inertias',
    'LagrangeDynamics',
    'PinocchioDynamics',
    'with_payload',
    'with_parameter_errors',
]

_Q_REVOLUTE = np.array([[0.0, -1.0, 0.0, 0.0], [1.0, 0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 0.0]])
_Q_PRISMATIC = np.array([[0.0, 0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 1.0], [0.0, 0.0, 0.0, 0.0]])


def _vector(robot: RobotModel, x: Sequence[float], what: str) -> np.ndarray:
    """Validate a length-n finite vector and return it as float array."""
    try:
        v = np.asarray(x, dtype=float).reshape(-1)
    except (TypeError, ValueError) as exc:
        raise InvalidInput(f'{what}: expected {robot.dof} numbers, got {x!r}') from exc
    if v.shape != (robot.dof,):
        raise InvalidInput(f'{what}: expected {robot.dof} values for robot {robot.name!r}, got shape {v.shape}')
    if not np.all(np.isfinite(v)):
        bad = int(np.flatnonzero(~np.isfinite(v))[0])
        raise InvalidInput(f'{what}[{bad}] ({robot.joints[bad].name}) is {v[bad]}; values must be finite')
    return v


# --------------------------------------------------------------------------
# Inertial parameters (Lecture 3.3)
# --------------------------------------------------------------------------


def pseudo_inertia_matrix(link: LinkInertia) -> np.ndarray:
    """Pseudo-inertia matrix I_i = integral r_i r_i^T dm (Lecture 3.3, Traegheitsmatrix I_i).

    The lecture writes it with the moments of inertia I_xx = integral (y^2 + z^2) dm
    etc. and the deviation moments I_xy = integral x y dm about the origin of
    frame i::

        I_i = [[(-Ixx+Iyy+Izz)/2, Ixy, Ixz, m x_bar],
               [Ixy, (Ixx-Iyy+Izz)/2, Iyz, m y_bar],
               [Ixz, Iyz, (Ixx+Iyy-Izz)/2, m z_bar],
               [m x_bar, m y_bar, m z_bar, m]]

    The table gives the inertia tensor about the centre of mass; it is moved
    to the frame origin with Steiner's theorem ``J_O = J_c + m (|c|^2 E - c c^T)``.
    The tensor's off-diagonal entries are ``-integral x y dm``, so the lecture's
    deviation moment is their negative.

    Args:
        link: Mass [kg], centre of mass in frame i [m], inertia about the
            centre of mass in the axes of frame i [kg m^2].

    Returns:
        Symmetric matrix, shape (4, 4) [kg m^2 | kg m | kg].
    """
    m = link.mass
    c = np.asarray(link.com, dtype=float)
    j_o = link.tensor() + m * (float(c @ c) * np.eye(3) - np.outer(c, c))
    ixx, iyy, izz = j_o[0, 0], j_o[1, 1], j_o[2, 2]
    ixy, ixz, iyz = -j_o[0, 1], -j_o[0, 2], -j_o[1, 2]
    p = np.empty((4, 4))
    p[:3, :3] = [
        [0.5 * (-ixx + iyy + izz), ixy, ixz],
        [ixy, 0.5 * (ixx - iyy + izz), iyz],
        [ixz, iyz, 0.5 * (ixx + iyy - izz)],
    ]
    p[:3, 3] = p[3, :3] = m * c
    p[3, 3] = m
    return p


def link_from_pseudo_inertia(p: np.ndarray) -> LinkInertia:
    """Inverse of :func:`pseudo_inertia_matrix` (mass, centre of mass, tensor about it).

    Since I_i is linear in the mass distribution, bodies rigidly attached to
    the same link add up: ``I_link+payload = I_link + I_payload``.

    Args:
        p: Pseudo-inertia matrix, shape (4, 4).

    Returns:
        The link's inertial data (tensor about the centre of mass).

    Raises:
        InvalidInput: Mass <= 0 or wrong shape.
    """
    p = np.asarray(p, dtype=float)
    if p.shape != (4, 4) or not np.all(np.isfinite(p)):
        raise InvalidInput(f'pseudo-inertia matrix: expected a finite (4, 4) array, got shape {p.shape}')
    m = float(p[3, 3])
    if m <= 0.0:
        raise InvalidInput(f'pseudo-inertia matrix: mass {m} must be > 0 [kg]')
    c = p[:3, 3] / m
    sigma = p[:3, :3]                        # integral r r^T dm about the origin
    j_o = float(np.trace(sigma)) * np.eye(3) - sigma
    j_c = j_o - m * (float(c @ c) * np.eye(3) - np.outer(c, c))
    j_c = 0.5 * (j_c + j_c.T)
    return LinkInertia(
        m, (float(c[0]), float(c[1]), float(c[2])),
        (float(j_c[0, 0]), float(j_c[1, 1]), float(j_c[2, 2]),
         float(j_c[0, 1]), float(j_c[0, 2]), float(j_c[1, 2])),
    )


def actuator_inertias(robot: RobotModel) -> np.ndarray:
    """I_stell,i = G_i^2 J_m,i, the rotor inertias seen at the joints (Lecture 3.3, E_kin,stell).

    Args:
        robot: Robot model (joints without actuator data contribute 0).

    Returns:
        Shape (n,) [kg m^2] (revolute) or [kg] (prismatic).
    """
    return np.array([0.0 if j.actuator is None else j.actuator.reflected_inertia for j in robot.joints])


# --------------------------------------------------------------------------
# Model variants for model mismatch (simulator side)
# --------------------------------------------------------------------------


def with_payload(robot: RobotModel, mass: float, com: Sequence[float] = (0.0, 0.0, 0.0),
                 inertia: Sequence[float] = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0)) -> RobotModel:
    """The robot carrying a rigid payload on its last link (I_n + I_payload, Lecture 3.3).

    Args:
        robot: Robot model.
        mass: Payload mass [kg], >= 0.
        com: Payload centre of mass in DH frame n [m].
        inertia: (Ixx, Iyy, Izz, Ixy, Ixz, Iyz) of the payload about its
            centre of mass, axes of frame n [kg m^2].

    Returns:
        A new model with the last link's inertial data replaced.

    Raises:
        InvalidInput: Negative or non-finite mass.
    """
    if not (math.isfinite(mass) and mass >= 0.0):
        raise InvalidInput(f'payload mass {mass!r} must be finite and >= 0 [kg]')
    if mass == 0.0:
        return robot
    last = robot.joints[-1]
    payload = LinkInertia(float(mass), tuple(float(x) for x in com), tuple(float(x) for x in inertia))  # type: ignore[arg-type]
    combined = link_from_pseudo_inertia(pseudo_inertia_matrix(last.link) + pseudo_inertia_matrix(payload))
    joints = robot.joints[:-1] + (replace(last, link=combined),)
    return replace(robot, joints=joints, name=f'{robot.name}+payload')


def with_parameter_errors(robot: RobotModel, rng: np.random.Generator, mass_error: float = 0.05,
                          com_error: float = 0.01, motor_inertia_error: float = 0.05) -> RobotModel:
    """A perturbed copy of the table: the 'real' robot that the nominal model only approximates.

    Each link mass and inertia tensor is scaled by ``1 + mass_error * u``, each
    centre-of-mass coordinate shifted by ``com_error * u`` and each motor
    inertia scaled by ``1 + motor_inertia_error * u`` with u uniform in [-1, 1].

    Args:
        robot: Nominal model.
        rng: Seeded random generator.
        mass_error: Relative mass / inertia error bound [-].
        com_error: Centre-of-mass shift bound [m].
        motor_inertia_error: Relative rotor inertia error bound [-].

    Returns:
        The perturbed model.
    """
    joints = []
    for j in robot.joints:
        s = 1.0 + mass_error * rng.uniform(-1.0, 1.0)
        com = tuple(float(c + com_error * rng.uniform(-1.0, 1.0)) for c in j.link.com)
        link = LinkInertia(j.link.mass * s, com, tuple(x * s for x in j.link.inertia))  # type: ignore[arg-type]
        act = j.actuator
        if act is not None:
            act = Actuator(act.motor_inertia * (1.0 + motor_inertia_error * rng.uniform(-1.0, 1.0)), act.gear_ratio)
        joints.append(replace(j, link=link, actuator=act))
    return replace(robot, joints=tuple(joints), name=f'{robot.name}~perturbed')


# --------------------------------------------------------------------------
# The lecture's Lagrange formulation (reference, O(n^4))
# --------------------------------------------------------------------------


@dataclass(frozen=True)
class _Derivatives:
    """Frames and frame derivatives at one configuration.

    Attributes:
        t: ^0T_i for i = 1..n, shape (n, 4, 4).
        u: U_ij = d(^0T_i)/dq_j, shape (n, n, 4, 4) (zero for j > i).
        u2: U_ijk = d^2(^0T_i)/(dq_j dq_k), shape (n, n, n, 4, 4), or None.
    """

    t: np.ndarray
    u: np.ndarray
    u2: Optional[np.ndarray]


class LagrangeDynamics:
    """The lecture's Lagrange model (Lecture 3.3), evaluated literally.

    Kinetic energy (Lecture 3.3, E_kin,ges)::

        E_kin = 1/2 sum_i sum_{j<=i} sum_{k<=i} tr(U_ij I_i U_ik^T) q'_j q'_k
                + 1/2 sum_i I_stell,i q'_i^2

    potential energy ``E_pot = - sum_i m_i g^T ^0T_i r_bar_i`` and the
    Lagrange equation give (Lecture 3.3, Gl. (1))::

        tau_nu = sum_{j>=nu} sum_{k<=j} tr(U_jk I_j U_jnu^T) q''_k + I_stell,nu q''_nu
               + sum_{j>=nu} sum_{k<=j} sum_{l<=j} tr(U_jkl I_j U_jnu^T) q'_k q'_l
               - sum_{j>=nu} m_j g^T U_jnu r_bar_j

    (the printed lecture has ``U_jk^T`` in the second line's last factor; the
    derivation gives ``U_jnu^T``, which is what is implemented). The terms are
    inertia ``H(q) q''``, Coriolis/centrifugal ``c(q, q') = C(q, q') q'`` and
    gravity ``g(q)``; ``h = c + g``.

    Args:
        robot: Robot model (links' mass, centre of mass and inertia, actuators).
    """

    def __init__(self, robot: RobotModel) -> None:
        self.robot = robot
        self.n = robot.dof
        self.pseudo_inertias = np.array([pseudo_inertia_matrix(j.link) for j in robot.joints])
        self.i_stell = actuator_inertias(robot)
        self.gravity_vector = np.array([*robot.gravity, 0.0])
        self._q_gen = np.array([_Q_PRISMATIC if j.is_prismatic else _Q_REVOLUTE for j in robot.joints])

    def derivatives(self, q: Sequence[float], second: bool = False) -> _Derivatives:
        """Frames ^0T_i and their derivatives U_ij (and U_ijk) (Lecture 3.3, Gl. (1)).

        Args:
            q: Joint configuration, length n [rad or m].
            second: Also compute the second derivatives U_ijk.

        Returns:
            Frames and derivatives (see :class:`_Derivatives`).
        """
        from rki_manipulator.core.kinematics import frame_transforms

        qv = _vector(self.robot, q, 'q')
        n = self.n
        frames = frame_transforms(self.robot, qv)        # ^0T_0 .. ^0T_n
        delta = np.empty((n, 4, 4))                       # Delta_j = ^0T_{j-1} Q_j ^0T_{j-1}^-1
        for j in range(n):
            tj = frames[j]
            inv = np.eye(4)
            inv[:3, :3] = tj[:3, :3].T
            inv[:3, 3] = -tj[:3, :3].T @ tj[:3, 3]
            delta[j] = tj @ self._q_gen[j] @ inv
        t = frames[1:]
        u = np.zeros((n, n, 4, 4))
        for i in range(n):
            for j in range(i + 1):
                u[i, j] = delta[j] @ t[i]
        u2 = None
        if second:
            u2 = np.zeros((n, n, n, 4, 4))
            for i in range(n):
                for j in range(i + 1):
                    for k in range(j, i + 1):
                        u2[i, j, k] = u2[i, k, j] = delta[j] @ delta[k] @ t[i]
        return _Derivatives(t, u, u2)

    def mass_matrix(self, q: Sequence[float]) -> np.ndarray:
        """H(q): H_nu,k = sum_{j>=max(nu,k)} tr(U_jk I_j U_jnu^T) + I_stell,nu delta_nu,k (Lecture 3.3).

        Args:
            q: Joint configuration, length n [rad or m].

        Returns:
            Symmetric positive definite matrix, shape (n, n) [kg m^2 | kg m | kg].
        """
        u = self.derivatives(q).u
        h = np.einsum('jkab,jbc,jvac->vk', u, self.pseudo_inertias, u)
        return h + np.diag(self.i_stell)

    def coriolis_matrix(self, q: Sequence[float], qd: Sequence[float]) -> np.ndarray:
        """C(q, q') with C q' = Coriolis/centrifugal term of Lecture 3.3, Gl. (1).

        ``C_nu,k = sum_j sum_l tr(U_jkl I_j U_jnu^T) q'_l``; with this choice
        ``H' - 2 C`` is skew-symmetric (swap nu and k and use tr(A) = tr(A^T)).

        Args:
            q: Joint configuration, length n [rad or m].
            qd: Joint velocities, length n [rad/s or m/s].

        Returns:
            Shape (n, n) [N m s | N s].
        """
        qdv = _vector(self.robot, qd, 'qd')
        d = self.derivatives(q, second=True)
        return np.einsum('jklab,jbc,jvac,l->vk', d.u2, self.pseudo_inertias, d.u, qdv)

    def coriolis_centrifugal(self, q: Sequence[float], qd: Sequence[float]) -> np.ndarray:
        """Coriolis and centrifugal forces sum_j sum_k sum_l tr(U_jkl I_j U_jnu^T) q'_k q'_l (Lecture 3.3).

        Args:
            q: Joint configuration, length n [rad or m].
            qd: Joint velocities, length n [rad/s or m/s].

        Returns:
            Shape (n,) [N m or N].
        """
        return self.coriolis_matrix(q, qd) @ _vector(self.robot, qd, 'qd')

    def gravity(self, q: Sequence[float]) -> np.ndarray:
        """Gravity term g_nu = - sum_{j>=nu} m_j g^T U_jnu r_bar_j (Lecture 3.3, Gl. (1)).

        ``m_j r_bar_j`` is the last column of the pseudo-inertia matrix I_j.

        Args:
            q: Joint configuration, length n [rad or m].

        Returns:
            Shape (n,) [N m or N].
        """
        u = self.derivatives(q).u
        mr = self.pseudo_inertias[:, :, 3]               # (n, 4): m_j r_bar_j (homogeneous)
        return -np.einsum('a,jvab,jb->v', self.gravity_vector, u, mr)

    def nonlinear_effects(self, q: Sequence[float], qd: Sequence[float]) -> np.ndarray:
        """h(q, q') = Coriolis/centrifugal + gravity (Lecture 3.3, H q'' = tau - h).

        Args:
            q: Joint configuration, length n [rad or m].
            qd: Joint velocities, length n [rad/s or m/s].

        Returns:
            Shape (n,) [N m or N].
        """
        return self.coriolis_centrifugal(q, qd) + self.gravity(q)

    def inverse_dynamics(self, q: Sequence[float], qd: Sequence[float], qdd: Sequence[float]) -> np.ndarray:
        """tau = H(q) q'' + h(q, q') (Lecture 3.4, Gl. (2); Lecture 3.3, Gl. (1)).

        Args:
            q: Joint configuration, length n [rad or m].
            qd: Joint velocities [rad/s or m/s].
            qdd: Joint accelerations [rad/s^2 or m/s^2].

        Returns:
            Joint torques / forces, shape (n,) [N m or N].
        """
        return self.mass_matrix(q) @ _vector(self.robot, qdd, 'qdd') + self.nonlinear_effects(q, qd)

    def forward_dynamics(self, q: Sequence[float], qd: Sequence[float], tau: Sequence[float]) -> np.ndarray:
        """q'' = H(q)^-1 (tau - h(q, q')) (Lecture 3.3, boxed equation).

        Args:
            q: Joint configuration, length n [rad or m].
            qd: Joint velocities [rad/s or m/s].
            tau: Joint torques / forces [N m or N].

        Returns:
            Joint accelerations, shape (n,) [rad/s^2 or m/s^2].
        """
        rhs = _vector(self.robot, tau, 'tau') - self.nonlinear_effects(q, qd)
        return np.linalg.solve(self.mass_matrix(q), rhs)

    def kinetic_energy(self, q: Sequence[float], qd: Sequence[float], include_actuators: bool = True) -> float:
        """E_kin,ges by the trace formula (Lecture 3.3).

        ``1/2 sum_i sum_j sum_k tr(U_ij I_i U_ik^T) q'_j q'_k + 1/2 sum_i I_stell,i q'_i^2``.

        Args:
            q: Joint configuration, length n [rad or m].
            qd: Joint velocities [rad/s or m/s].
            include_actuators: Add the rotor energy E_kin,stell.

        Returns:
            Kinetic energy [J].
        """
        qdv = _vector(self.robot, qd, 'qd')
        u = self.derivatives(q).u
        e = 0.5 * float(np.einsum('ijab,ibc,ikac,j,k->', u, self.pseudo_inertias, u, qdv, qdv))
        if include_actuators:
            e += 0.5 * float(self.i_stell @ (qdv * qdv))
        return e

    def potential_energy(self, q: Sequence[float]) -> float:
        """E_pot = - sum_i m_i g^T ^0T_i(q) r_bar_i (Lecture 3.3, Gl. (1) of E_pot).

        Args:
            q: Joint configuration, length n [rad or m].

        Returns:
            Potential energy [J] (zero level at the base origin).
        """
        t = self.derivatives(q).t
        mr = self.pseudo_inertias[:, :, 3]
        return -float(np.einsum('a,iab,ib->', self.gravity_vector, t, mr))


# --------------------------------------------------------------------------
# Fast path (Pinocchio)
# --------------------------------------------------------------------------


class PinocchioDynamics:
    """Fast evaluation of the same model with Pinocchio (CRBA, RNEA, ABA).

    Inputs are not validated (this is the inner loop of controllers and the
    simulator): pass float arrays of shape (n,). The Pinocchio model is built
    from the table by :func:`~rki_manipulator.core.pinocchio_model.build_pinocchio_model`
    (``armature = I_stell``). Returned arrays are fresh copies.

    Args:
        robot: Robot model.
    """

    def __init__(self, robot: RobotModel) -> None:
        import pinocchio as pin

        from rki_manipulator.core.pinocchio_model import build_pinocchio_model

        self._pin = pin
        self.robot = robot
        self.n = robot.dof
        self.model = build_pinocchio_model(robot)
        self.data = self.model.createData()
        self._zero = np.zeros(self.n)
        self._iu = np.triu_indices(self.n, 1)

    def mass_matrix(self, q: np.ndarray) -> np.ndarray:
        """H(q) by the composite rigid body algorithm, symmetric, shape (n, n)."""
        m = self._pin.crba(self.model, self.data, q)
        iu = self._iu
        m[iu[1], iu[0]] = m[iu]
        return m.copy()

    def inverse_dynamics(self, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray) -> np.ndarray:
        """tau = H q'' + h by recursive Newton-Euler, shape (n,) [N m or N]."""
        return self._pin.rnea(self.model, self.data, q, qd, qdd).copy()

    def nonlinear_effects(self, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
        """h(q, q') = Coriolis/centrifugal + gravity, shape (n,) [N m or N]."""
        return self._pin.nonLinearEffects(self.model, self.data, q, qd).copy()

    def gravity(self, q: np.ndarray) -> np.ndarray:
        """Gravity term g(q), shape (n,) [N m or N]."""
        return self._pin.computeGeneralizedGravity(self.model, self.data, q).copy()

    def coriolis_matrix(self, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
        """C(q, q') with H' - 2C skew-symmetric, shape (n, n) [N m s]."""
        return self._pin.computeCoriolisMatrix(self.model, self.data, q, qd).copy()

    def forward_dynamics(self, q: np.ndarray, qd: np.ndarray, tau: np.ndarray) -> np.ndarray:
        """q'' = H^-1 (tau - h) by the articulated body algorithm, shape (n,) [rad/s^2]."""
        return self._pin.aba(self.model, self.data, q, qd, tau).copy()

    def kinetic_energy(self, q: np.ndarray, qd: np.ndarray) -> float:
        """1/2 q'^T H(q) q' including the actuator inertias [J]."""
        return 0.5 * float(qd @ self.mass_matrix(q) @ qd)

    def potential_energy(self, q: np.ndarray) -> float:
        """Potential energy of the links [J] (zero level at the base origin)."""
        return float(self._pin.computePotentialEnergy(self.model, self.data, q))
