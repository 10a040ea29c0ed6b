"""Robot models as Denavit-Hartenberg tables (Lecture 3.2, Geometrie und Kinematik).

A robot is a chain of joints; joint n moves link n, whose frame n is
described relative to frame n-1 by the four DH parameters
``phi_n, d_n, a_n, alpha_n`` (Lecture 3.2, Denavit-Hartenberg-Parameter).
For a revolute joint ``phi_n = q_n + offset_n``, for a prismatic joint
``d_n = q_n + offset_n``; the other parameters are constant.

The tables live as commented YAML files in ``rki_manipulator/robots``
(package data). :func:`load_robot` reads and validates them; every problem is
reported as :class:`~rki_manipulator.core.errors.InvalidRobotModel` naming the
file, the joint entry and what is wrong.

All angles inside the model are in radians, lengths in metres; the YAML files
use degrees for readability (keys ``*_deg`` and the limits of revolute joints).
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any, Mapping, Optional, Sequence, Union

import numpy as np
import yaml

from rki_manipulator.core.errors import InvalidInput, InvalidRobotModel

__all__ = [
    'JointType',
    'JointLimits',
    'LinkInertia',
    'Actuator',
    'DHJoint',
    'RobotModel',
    'available_robots',
    'load_robot',
    'robot_from_dict',
]

ROBOTS_PACKAGE = 'rki_manipulator'
ROBOTS_DIR = 'robots'
VARIABLE_MARK = 'q'
"""String that marks the joint variable in the ``phi_deg`` or ``d`` column."""

_TOP_KEYS_REQUIRED = ('name', 'description', 'source', 'gravity', 'joints')
_JOINT_KEYS_REQUIRED = ('name', 'type', 'phi_deg', 'd', 'a', 'alpha_deg', 'offset', 'limits', 'link')
_JOINT_KEYS_OPTIONAL = ('home', 'actuator')
_LIMIT_KEYS = ('position', 'velocity', 'effort')
_LINK_KEYS = ('mass', 'com', 'inertia')
_ACTUATOR_KEYS = ('motor_inertia', 'gear_ratio')


class JointType(str, enum.Enum):
    """Joint type of the lecture's list (Lecture 3.1): rotation or translation along z_{n-1}."""

    REVOLUTE = 'revolute'
    PRISMATIC = 'prismatic'


@dataclass(frozen=True)
class JointLimits:
    """Limits of one joint.

    Attributes:
        lower: Lower position limit [rad] (revolute) or [m] (prismatic).
        upper: Upper position limit [rad] or [m]; ``lower <= upper``.
        velocity: Maximum speed |q'| [rad/s] or [m/s].
        effort: Maximum torque [N m] or force [N].
    """

    lower: float
    upper: float
    velocity: float
    effort: float


@dataclass(frozen=True)
class LinkInertia:
    """Inertial parameters of one link (Lecture 3.3, Traegheitsmatrix).

    Attributes:
        mass: Link mass m_i [kg].
        com: Centre of mass (x_i, y_i, z_i) in DH frame i [m].
        inertia: (Ixx, Iyy, Izz, Ixy, Ixz, Iyz) about the centre of mass,
            axes of DH frame i [kg m^2]. Off-diagonal entries are the
            elements of the tensor (i.e. ``-integral x y dm``).
    """

    mass: float
    com: tuple[float, float, float]
    inertia: tuple[float, float, float, float, float, float]

    def tensor(self) -> np.ndarray:
        """Inertia tensor about the COM in frame i.

        Returns:
            Symmetric matrix, shape (3, 3) [kg m^2].
        """
        ixx, iyy, izz, ixy, ixz, iyz = self.inertia
        return np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])


@dataclass(frozen=True)
class Actuator:
    """Drive of one joint (Lecture 3.3, kinetische Energie der Stellantriebe).

    Attributes:
        motor_inertia: Rotor inertia J_m on the motor side [kg m^2].
        gear_ratio: G = motor angle / joint angle [-]; the sign gives the
            motor's direction.
    """

    motor_inertia: float
    gear_ratio: float

    @property
    def reflected_inertia(self) -> float:
        """I_stell = G^2 J_m, the rotor inertia seen at the joint [kg m^2]."""
        return self.gear_ratio * self.gear_ratio * self.motor_inertia


@dataclass(frozen=True)
class DHJoint:
    """One row of the DH table plus the data of the link it moves.

    Attributes:
        name: Joint name.
        type: Revolute or prismatic.
        phi: Constant phi_n [rad]; 0 and unused for a revolute joint.
        d: Constant d_n [m]; 0 and unused for a prismatic joint.
        a: a_n [m].
        alpha: alpha_n [rad].
        offset: Constant added to the joint variable [rad or m].
        home: Nominal joint position [rad or m] (clipped into the limits).
        limits: Joint limits.
        link: Inertial data of link n in DH frame n.
        actuator: Motor data, ``None`` if not published.
    """

    name: str
    type: JointType
    phi: float
    d: float
    a: float
    alpha: float
    offset: float
    home: float
    limits: JointLimits
    link: LinkInertia
    actuator: Optional[Actuator]

    @property
    def is_prismatic(self) -> bool:
        """True for a translational joint."""
        return self.type is JointType.PRISMATIC

    def dh_parameters(self, q: float) -> tuple[float, float, float, float]:
        """DH parameters for joint position q.

        Args:
            q: Joint position [rad] (revolute) or [m] (prismatic).

        Returns:
            (phi_n [rad], d_n [m], a_n [m], alpha_n [rad]).
        """
        if self.is_prismatic:
            return self.phi, q + self.offset, self.a, self.alpha
        return q + self.offset, self.d, self.a, self.alpha


@dataclass(frozen=True)
class _Chain:
    """Precomputed constants of a chain for the fast scalar kinematics."""

    prismatic: tuple[bool, ...]
    const: tuple[float, ...]     # phi (prismatic) or d (revolute)
    offset: tuple[float, ...]
    a: tuple[float, ...]
    cos_alpha: tuple[float, ...]
    sin_alpha: tuple[float, ...]
    lower: tuple[float, ...]
    upper: tuple[float, ...]


@dataclass(frozen=True)
class RobotModel:
    """A serial robot as a DH table (Lecture 3.2).

    Attributes:
        name: Robot identifier.
        description: Free text.
        source: Provenance of the numbers.
        gravity: Gravity vector in frame 0 [m/s^2].
        joints: Joints 1..n in chain order.
        origin: File the model was read from (or ``'<dict>'``).
    """

    name: str
    description: str
    source: str
    gravity: tuple[float, float, float]
    joints: tuple[DHJoint, ...]
    origin: str = '<dict>'
    chain: _Chain = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        js = self.joints
        chain = _Chain(
            prismatic=tuple(j.is_prismatic for j in js),
            const=tuple(j.phi if j.is_prismatic else j.d for j in js),
            offset=tuple(j.offset for j in js),
            a=tuple(j.a for j in js),
            cos_alpha=tuple(math.cos(j.alpha) for j in js),
            sin_alpha=tuple(math.sin(j.alpha) for j in js),
            lower=tuple(j.limits.lower for j in js),
            upper=tuple(j.limits.upper for j in js),
        )
        object.__setattr__(self, 'chain', chain)

    @property
    def dof(self) -> int:
        """Number of joints n."""
        return len(self.joints)

    @property
    def joint_names(self) -> tuple[str, ...]:
        """Names of the joints in chain order."""
        return tuple(j.name for j in self.joints)

    @property
    def lower(self) -> np.ndarray:
        """Lower position limits, shape (n,) [rad or m]."""
        return np.array(self.chain.lower)

    @property
    def upper(self) -> np.ndarray:
        """Upper position limits, shape (n,) [rad or m]."""
        return np.array(self.chain.upper)

    @property
    def home(self) -> np.ndarray:
        """Nominal configuration (table ``home``, clipped into the limits), shape (n,)."""
        return np.clip(np.array([j.home for j in self.joints]), self.lower, self.upper)

    def within_limits(self, q: Sequence[float], tol: float = 1e-12) -> bool:
        """Whether every q_i lies in [lower_i - tol, upper_i + tol].

        Args:
            q: Joint configuration, length n [rad or m].
            tol: Allowed excess [rad or m].

        Returns:
            True if inside the limits.
        """
        lo, hi = self.chain.lower, self.chain.upper
        return all(lo[i] - tol <= q[i] <= hi[i] + tol for i in range(len(lo)))

    def clip(self, q: Sequence[float]) -> np.ndarray:
        """Clip a configuration into the position limits.

        Args:
            q: Joint configuration, length n [rad or m].

        Returns:
            Clipped configuration, shape (n,).
        """
        return np.clip(np.asarray(q, dtype=float), self.lower, self.upper)

    def random_configurations(self, count: int, rng: np.random.Generator) -> np.ndarray:
        """Configurations drawn uniformly within the position limits.

        Args:
            count: Number of samples.
            rng: Random generator.

        Returns:
            Array of shape (count, n) [rad or m].
        """
        return rng.uniform(self.lower, self.upper, size=(count, self.dof))


# --------------------------------------------------------------------------
# Loading and validation
# --------------------------------------------------------------------------


def available_robots() -> tuple[str, ...]:
    """Names of the robot tables shipped with the package.

    Returns:
        Sorted names (file names without ``.yaml``).
    """
    root = resources.files(ROBOTS_PACKAGE).joinpath(ROBOTS_DIR)
    return tuple(sorted(p.name[:-5] for p in root.iterdir() if p.name.endswith('.yaml')))


def load_robot(name_or_path: Union[str, Path]) -> RobotModel:
    """Load and validate a robot table.

    Args:
        name_or_path: Name of a shipped robot (see :func:`available_robots`)
            or a path to a YAML file.

    Returns:
        The validated model.

    Raises:
        InvalidInput: Unknown robot name / missing file.
        InvalidRobotModel: The table is malformed (names file, entry, problem).
    """
    text: str
    origin: str
    candidate = Path(name_or_path)
    if isinstance(name_or_path, str) and name_or_path in available_robots():
        res = resources.files(ROBOTS_PACKAGE).joinpath(ROBOTS_DIR, f'{name_or_path}.yaml')
        text = res.read_text(encoding='utf-8')
        origin = f'{name_or_path}.yaml'
    elif candidate.suffix in ('.yaml', '.yml') and candidate.is_file():
        text = candidate.read_text(encoding='utf-8')
        origin = str(candidate)
    else:
        raise InvalidInput(
            f'unknown robot {str(name_or_path)!r}: not a shipped robot and not a YAML file; '
            f'shipped robots: {", ".join(available_robots())}'
        )
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise InvalidRobotModel(origin, None, f'not valid YAML: {exc}') from exc
    model = robot_from_dict(data, origin)
    stem = Path(origin).stem
    if model.name != stem:
        raise InvalidRobotModel(origin, None, f'name {model.name!r} must equal the file name {stem!r}')
    return model


def robot_from_dict(data: Any, origin: str = '<dict>') -> RobotModel:
    """Validate a parsed robot table and build the model.

    Args:
        data: Parsed YAML (mapping with the keys described in the YAML files).
        origin: Name used in error messages (usually the file).

    Returns:
        The validated model (angles converted to rad).

    Raises:
        InvalidRobotModel: On the first problem found.
    """
    v = _Validator(origin)
    top = v.mapping(data, None, 'robot table', _TOP_KEYS_REQUIRED, ())
    name = v.text(top['name'], None, 'name')
    description = v.text(top['description'], None, 'description')
    source = v.text(top['source'], None, 'source')
    gravity = v.vector(top['gravity'], None, 'gravity', 3)
    raw_joints = top['joints']
    if not isinstance(raw_joints, list) or not raw_joints:
        v.fail(None, f'joints: expected a non-empty list of joint entries, got {type(raw_joints).__name__}')
    joints = tuple(_parse_joint(v, i, entry) for i, entry in enumerate(raw_joints))
    seen: dict[str, int] = {}
    for i, j in enumerate(joints):
        if j.name in seen:
            v.fail(_entry(i, j.name), f'duplicate joint name (also joints[{seen[j.name]}]); names must be unique')
        seen[j.name] = i
    return RobotModel(name, description, source, gravity, joints, origin)


def _entry(index: int, name: Optional[str]) -> str:
    return f'joints[{index}] (name {name!r})' if name is not None else f'joints[{index}]'


class _Validator:
    """Helpers that raise InvalidRobotModel with file, entry and problem."""

    def __init__(self, origin: str) -> None:
        self.origin = origin

    def fail(self, entry: Optional[str], problem: str) -> None:
        raise InvalidRobotModel(self.origin, entry, problem)

    def mapping(
        self,
        value: Any,
        entry: Optional[str],
        what: str,
        required: Sequence[str],
        optional: Sequence[str],
    ) -> Mapping[str, Any]:
        if not isinstance(value, Mapping):
            self.fail(entry, f'{what}: expected a mapping, got {type(value).__name__}')
        missing = [k for k in required if k not in value]
        if missing:
            self.fail(entry, f'{what}: missing field(s) {", ".join(missing)}; required: {", ".join(required)}')
        unknown = [str(k) for k in value if k not in required and k not in optional]
        if unknown:
            allowed = ', '.join(list(required) + list(optional))
            self.fail(entry, f'{what}: unknown field(s) {", ".join(unknown)}; allowed: {allowed}')
        return value

    def number(self, value: Any, entry: Optional[str], key: str) -> float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            self.fail(entry, f'{key}: expected a number, got {value!r}')
        x = float(value)
        if not math.isfinite(x):
            self.fail(entry, f'{key}: value {value!r} is not finite; expected a finite number')
        return x

    def text(self, value: Any, entry: Optional[str], key: str) -> str:
        if not isinstance(value, str) or not value.strip():
            self.fail(entry, f'{key}: expected a non-empty string, got {value!r}')
        return value

    def vector(self, value: Any, entry: Optional[str], key: str, length: int) -> tuple[float, ...]:
        if not isinstance(value, (list, tuple)):
            self.fail(entry, f'{key}: expected a list of {length} numbers, got {value!r}')
        if len(value) != length:
            self.fail(entry, f'{key}: expected {length} numbers, got {len(value)}')
        return tuple(self.number(x, entry, f'{key}[{k}]') for k, x in enumerate(value))


def _parse_joint(v: _Validator, index: int, raw: Any) -> DHJoint:
    """Validate one joint entry of the table."""
    name_guess = raw.get('name') if isinstance(raw, Mapping) else None
    entry = _entry(index, name_guess if isinstance(name_guess, str) else None)
    m = v.mapping(raw, entry, 'joint', _JOINT_KEYS_REQUIRED, _JOINT_KEYS_OPTIONAL)
    name = v.text(m['name'], entry, 'name')
    kind = m['type']
    valid_types = [t.value for t in JointType]
    if kind not in valid_types:
        v.fail(entry, f'type: {kind!r} is not a joint type; valid: {", ".join(valid_types)}')
    jtype = JointType(kind)
    prismatic = jtype is JointType.PRISMATIC
    var_key, const_key = ('d', 'phi_deg') if prismatic else ('phi_deg', 'd')
    if m[var_key] != VARIABLE_MARK:
        v.fail(entry, f'{var_key}: a {kind} joint needs {var_key}: {VARIABLE_MARK} (its joint variable), '
                      f'got {m[var_key]!r}')
    if m[const_key] == VARIABLE_MARK:
        v.fail(entry, f'{const_key}: a {kind} joint has a constant {const_key}; only {var_key} may be {VARIABLE_MARK}')
    const = v.number(m[const_key], entry, const_key)
    phi = math.radians(const) if prismatic else 0.0
    d = 0.0 if prismatic else const
    a = v.number(m['a'], entry, 'a')
    alpha = math.radians(v.number(m['alpha_deg'], entry, 'alpha_deg'))
    to_si = (lambda x: x) if prismatic else math.radians
    offset = to_si(v.number(m['offset'], entry, 'offset'))
    home = to_si(v.number(m.get('home', 0.0), entry, 'home'))

    lim = v.mapping(m['limits'], entry, 'limits', _LIMIT_KEYS, ())
    lower, upper = (to_si(x) for x in v.vector(lim['position'], entry, 'limits.position', 2))
    if lower > upper:
        v.fail(entry, f'limits.position: lower {lim["position"][0]} > upper {lim["position"][1]}; '
                      'need lower <= upper')
    velocity = to_si(v.number(lim['velocity'], entry, 'limits.velocity'))
    effort = v.number(lim['effort'], entry, 'limits.effort')
    if velocity <= 0.0:
        v.fail(entry, f'limits.velocity: {lim["velocity"]} must be > 0')
    if effort <= 0.0:
        v.fail(entry, f'limits.effort: {lim["effort"]} must be > 0')

    link_raw = v.mapping(m['link'], entry, 'link', _LINK_KEYS, ())
    mass = v.number(link_raw['mass'], entry, 'link.mass')
    if mass < 0.0:
        v.fail(entry, f'link.mass: {mass} must be >= 0 [kg]')
    com = v.vector(link_raw['com'], entry, 'link.com', 3)
    inertia = v.vector(link_raw['inertia'], entry, 'link.inertia', 6)
    tensor = LinkInertia(mass, com, inertia).tensor()  # type: ignore[arg-type]
    eig_min = float(np.linalg.eigvalsh(tensor).min())
    if eig_min < -1e-12:
        v.fail(entry, f'link.inertia: tensor is not positive semi-definite (smallest eigenvalue {eig_min:.3g})')

    actuator = None
    act_raw = m.get('actuator')
    if act_raw is not None:
        act = v.mapping(act_raw, entry, 'actuator', _ACTUATOR_KEYS, ())
        jm = v.number(act['motor_inertia'], entry, 'actuator.motor_inertia')
        g = v.number(act['gear_ratio'], entry, 'actuator.gear_ratio')
        if jm < 0.0:
            v.fail(entry, f'actuator.motor_inertia: {jm} must be >= 0 [kg m^2]')
        if g == 0.0:
            v.fail(entry, 'actuator.gear_ratio: must be non-zero')
        actuator = Actuator(jm, g)

    return DHJoint(
        name=name,
        type=jtype,
        phi=phi,
        d=d,
        a=a,
        alpha=alpha,
        offset=offset,
        home=home,
        limits=JointLimits(lower, upper, velocity, effort),
        link=LinkInertia(mass, com, inertia),  # type: ignore[arg-type]
        actuator=actuator,
    )
