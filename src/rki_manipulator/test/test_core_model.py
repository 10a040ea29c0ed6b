"""Core tests of the DH table loader (Lecture 3.2 models); no ROS needed."""

import sys
from pathlib import Path

try:
    import rki_manipulator  # noqa: F401
except ImportError:  # not installed: use the source tree next to this test
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import copy
import dataclasses
import math

import pytest
import yaml

from rki_manipulator.core.errors import InvalidInput, InvalidRobotModel
from rki_manipulator.core.model import JointType, available_robots, load_robot, robot_from_dict

ROBOTS_DIR = Path(__file__).resolve().parents[1] / 'rki_manipulator' / 'robots'
EXPECTED = {'lecture_3dof': 3, 'stanford': 6, 'puma560': 6, 'kr160': 6}


def _puma_dict() -> dict:
    return yaml.safe_load((ROBOTS_DIR / 'puma560.yaml').read_text())


def test_shipped_robots_are_listed():
    """available_robots() lists the four shipped tables."""
    assert set(EXPECTED) <= set(available_robots())


@pytest.mark.parametrize('name', sorted(EXPECTED))
def test_shipped_robot_loads_with_expected_dof(name):
    """Every shipped table loads and has the expected number of joints."""
    robot = load_robot(name)
    assert robot.name == name
    assert robot.dof == EXPECTED[name]
    assert all(j.limits.lower <= j.limits.upper for j in robot.joints)


def test_stanford_joint_three_is_prismatic():
    """The Stanford arm's third joint is translational (Lecture 3.2 example)."""
    robot = load_robot('stanford')
    assert [j.type for j in robot.joints].count(JointType.PRISMATIC) == 1
    assert robot.joints[2].is_prismatic


def test_angles_are_converted_to_radians():
    """alpha_deg and revolute limits in the YAML become radians in the model."""
    robot = load_robot('puma560')
    assert robot.joints[0].alpha == pytest.approx(math.pi / 2)
    assert robot.joints[1].limits.upper == pytest.approx(math.radians(225.0))


def test_model_is_frozen():
    """The model dataclasses cannot be modified after loading."""
    robot = load_robot('puma560')
    with pytest.raises(dataclasses.FrozenInstanceError):
        robot.joints[0].a = 1.0  # type: ignore[misc]


def test_reflected_inertia_is_gear_ratio_squared_times_motor_inertia():
    """Actuator.reflected_inertia is G^2 J_m (Lecture 3.3, I_stell)."""
    act = load_robot('puma560').joints[1].actuator
    assert act is not None
    assert act.reflected_inertia == pytest.approx(107.815 ** 2 * 200e-6)


def test_load_from_path_equals_load_by_name():
    """Loading the YAML by path gives the same model as by name."""
    by_path = load_robot(ROBOTS_DIR / 'kr160.yaml')
    assert by_path.joints == load_robot('kr160').joints


def test_unknown_robot_name_lists_valid_ones():
    """An unknown robot name raises InvalidInput listing the shipped robots."""
    with pytest.raises(InvalidInput, match='puma560'):
        load_robot('no_such_robot')


def _mutate(path, value):
    data = _puma_dict()
    node = data
    for key in path[:-1]:
        node = node[key]
    if value is KeyError:
        del node[path[-1]]
    else:
        node[path[-1]] = value
    return data


BAD_TABLES = [
    ('missing field', ('joints', 2, 'alpha_deg'), KeyError, r"joints\[2\] \(name 'j3'\).*missing field.*alpha_deg"),
    ('bad joint type', ('joints', 1, 'type'), 'spherical', r"joints\[1\] \(name 'j2'\).*type.*'spherical'.*revolute"),
    ('non-finite', ('joints', 3, 'a'), float('nan'), r"joints\[3\] \(name 'j4'\).*a:.*not finite"),
    ('inconsistent length', ('joints', 4, 'link', 'com'), [0.0, 0.0], r"joints\[4\] \(name 'j5'\).*link.com.*3 numbers"),
    ('lower > upper', ('joints', 0, 'limits', 'position'), [10.0, -10.0], r"joints\[0\] \(name 'j1'\).*lower 10.0 > upper -10.0"),
    ('variable in wrong column', ('joints', 0, 'd'), 'q', r"joints\[0\] \(name 'j1'\).*d:.*constant"),
    ('negative mass', ('joints', 1, 'link', 'mass'), -1.0, r"joints\[1\] \(name 'j2'\).*link.mass"),
    ('zero velocity', ('joints', 5, 'limits', 'velocity'), 0.0, r"joints\[5\] \(name 'j6'\).*limits.velocity.*> 0"),
    ('string as number', ('joints', 2, 'a'), 'long', r"joints\[2\] \(name 'j3'\).*a: expected a number"),
]


@pytest.mark.parametrize('label, path, value, pattern', BAD_TABLES, ids=[b[0] for b in BAD_TABLES])
def test_bad_table_is_rejected_naming_entry(label, path, value, pattern):
    """A malformed joint entry raises InvalidRobotModel naming file, entry and problem."""
    data = _mutate(path, value)
    with pytest.raises(InvalidRobotModel, match=pattern) as info:
        robot_from_dict(data, 'puma560_bad.yaml')
    assert str(info.value).startswith('puma560_bad.yaml: ')


def test_bad_table_file_names_the_file(tmp_path):
    """Loading a bad YAML file puts the file path into the error."""
    data = _mutate(('joints', 1, 'type'), 'hinge')
    path = tmp_path / 'puma560.yaml'
    path.write_text(yaml.safe_dump(data))
    with pytest.raises(InvalidRobotModel) as info:
        load_robot(path)
    assert info.value.source == str(path)
    assert info.value.entry == "joints[1] (name 'j2')"


def test_unknown_top_level_key_is_rejected():
    """A misspelt top-level key is reported with the allowed keys."""
    data = _puma_dict()
    data['gravitty'] = [0, 0, -9.81]
    with pytest.raises(InvalidRobotModel, match='unknown field.*gravitty'):
        robot_from_dict(data)


def test_duplicate_joint_names_are_rejected():
    """Two joints with the same name are rejected."""
    data = _puma_dict()
    data['joints'][3]['name'] = 'j1'
    with pytest.raises(InvalidRobotModel, match='duplicate joint name'):
        robot_from_dict(data)


def test_non_psd_inertia_is_rejected():
    """An inertia tensor with a negative eigenvalue is rejected."""
    data = _puma_dict()
    data['joints'][1]['link']['inertia'] = [1.0, 1.0, -1.0, 0.0, 0.0, 0.0]
    with pytest.raises(InvalidRobotModel, match='positive semi-definite'):
        robot_from_dict(data)


def test_file_name_must_match_robot_name(tmp_path):
    """A table whose name differs from its file name is rejected."""
    path = tmp_path / 'other.yaml'
    path.write_text(yaml.safe_dump(copy.deepcopy(_puma_dict())))
    with pytest.raises(InvalidRobotModel, match="must equal the file name 'other'"):
        load_robot(path)


def test_home_is_clipped_into_limits():
    """RobotModel.home clips the table's home into the joint limits (Stanford stroke)."""
    robot = load_robot('stanford')
    assert robot.home[2] == pytest.approx(robot.joints[2].limits.lower)
    assert robot.within_limits(robot.home)
