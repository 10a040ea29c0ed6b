"""The manipulator core must stay ROS-free (project habit 1)."""

import sys
from pathlib import Path

try:
    import rki_manipulator  # noqa: F401
except ImportError:  # not installed: use the source tree next to this test
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import ast

import pytest

CORE_DIR = Path(__file__).resolve().parents[1] / 'rki_manipulator' / 'core'
CORE_FILES = sorted(CORE_DIR.glob('*.py'))
ALLOWED_TOP = {'numpy', 'yaml', 'pinocchio', 'rki_manipulator', '__future__'}


def _imported_modules(path: Path) -> list[str]:
    tree = ast.parse(path.read_text(encoding='utf-8'), filename=str(path))
    names = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names += [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names.append(node.module)
    return names


def test_core_directory_has_files():
    """The scan below actually sees the core modules."""
    assert {'model.py', 'kinematics.py', 'ik_numeric.py', 'ik_analytic.py'} <= {p.name for p in CORE_FILES}


@pytest.mark.parametrize('path', CORE_FILES, ids=[p.name for p in CORE_FILES])
def test_core_file_imports_no_ros(path):
    """A core file imports neither rclpy nor any *_msgs package."""
    for name in _imported_modules(path):
        top = name.split('.')[0]
        assert top != 'rclpy', f'{path.name} imports {name}'
        assert not top.endswith('_msgs'), f'{path.name} imports {name}'


@pytest.mark.parametrize('path', CORE_FILES, ids=[p.name for p in CORE_FILES])
def test_core_file_imports_only_numpy_yaml_pinocchio_stdlib(path):
    """A core file imports only numpy, yaml, pinocchio, the standard library and itself."""
    for name in _imported_modules(path):
        top = name.split('.')[0]
        assert top in ALLOWED_TOP or top in sys.stdlib_module_names, f'{path.name} imports {name}'
