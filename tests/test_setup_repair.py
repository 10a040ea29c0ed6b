"""Tests of the set-up's repair of the ROS wheels' CMake exports (no ROS needed)."""
from __future__ import annotations

import importlib.util
import sysconfig
from pathlib import Path

import numpy

ROOT = Path(__file__).resolve().parents[1]
spec = importlib.util.spec_from_file_location("repair_ros_wheels", ROOT / "scripts" / "repair_ros_wheels.py")
repair_mod = importlib.util.module_from_spec(spec)
spec.loader.exec_module(repair_mod)

BROKEN = ('set_target_properties(geometry_msgs::geometry_msgs__rosidl_generator_py PROPERTIES\n'
          '  INTERFACE_INCLUDE_DIRECTORIES "/opt/python/cp311-cp311/include/python3.11;'
          '/opt/python/cp311-cp311/lib/python3.11/site-packages/numpy/_core/include"\n)\n')


def make_prefix(tmp_path: Path) -> Path:
    folder = tmp_path / "share" / "geometry_msgs" / "cmake"
    folder.mkdir(parents=True)
    (folder / "geometry_msgs__rosidl_generator_pyExport.cmake").write_text(BROKEN)
    return tmp_path


def test_build_machine_paths_are_rewritten_to_this_interpreter(tmp_path):
    """The /opt/python include paths become this interpreter's and numpy's include dirs."""
    prefix = make_prefix(tmp_path)
    assert repair_mod.repair(prefix) == (1, 1)
    text = next(prefix.glob("share/*/cmake/*.cmake")).read_text()
    assert "/opt/python" not in text
    assert sysconfig.get_paths()["include"] in text and numpy.get_include() in text


def test_repair_is_idempotent(tmp_path):
    """A second repair changes nothing."""
    prefix = make_prefix(tmp_path)
    repair_mod.repair(prefix)
    assert repair_mod.repair(prefix) == (1, 0)


def test_installed_exports_are_repaired():
    """The workspace's own venv holds no build-machine paths any more."""
    import sys
    prefix = Path(sys.prefix)
    files = list(prefix.glob("share/*/cmake/*__rosidl_generator_pyExport.cmake"))
    assert files, f"no ROS CMake exports under {prefix}"
    assert not [f for f in files if "/opt/python/" in f.read_text()]
