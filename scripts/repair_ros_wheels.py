"""Rewrite build-machine include paths in the ROS wheels' CMake exports.

The ``*__rosidl_generator_pyExport.cmake`` files shipped in the ROS 2 Jazzy
wheels name the Python and numpy include directories of the machine the wheels
were built on (``/opt/python/cp311-cp311/...``). CMake then refuses to
configure any interface package that depends on them ("Imported target ...
includes non-existent path"). This script rewrites those paths to the running
interpreter's own. It is idempotent and must run again after any pip install
that replaces the files.

Usage: ``python repair_ros_wheels.py PREFIX`` (the virtual environment).
"""
from __future__ import annotations

import re
import sys
import sysconfig
from pathlib import Path

import numpy

_PY_INCLUDE = re.compile(r"/opt/python/cp\d+-cp\d+/include/python\d+\.\d+")
_NP_INCLUDE = re.compile(r"/opt/python/cp\d+-cp\d+/lib/python\d+\.\d+/site-packages/numpy/(?:_core|core)/include")


def repair(prefix: Path) -> tuple[int, int]:
    """Rewrite the include paths under ``prefix``; return (files seen, files changed)."""
    py_include = sysconfig.get_paths()["include"]
    np_include = numpy.get_include()
    seen = changed = 0
    for path in sorted(prefix.glob("share/*/cmake/*__rosidl_generator_pyExport.cmake")):
        seen += 1
        text = path.read_text()
        new = _NP_INCLUDE.sub(np_include, _PY_INCLUDE.sub(py_include, text))
        if new != text:
            path.write_text(new)
            changed += 1
    return seen, changed


def main() -> int:
    if len(sys.argv) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    prefix = Path(sys.argv[1])
    seen, changed = repair(prefix)
    if seen == 0:
        print(f"repair: no *__rosidl_generator_pyExport.cmake under {prefix}/share: "
              "are the ROS wheels installed?", file=sys.stderr)
        return 1
    leftover = [str(p) for p in prefix.glob("share/*/cmake/*__rosidl_generator_pyExport.cmake")
                if "/opt/python/" in p.read_text()]
    if leftover:
        print("repair: build-machine paths remain in: " + ", ".join(leftover), file=sys.stderr)
        return 1
    print(f"repair: {seen} CMake exports checked, {changed} rewritten")
    return 0


if __name__ == "__main__":
    sys.exit(main())
