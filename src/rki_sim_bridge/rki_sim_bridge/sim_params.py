"""ROS parameters of the mobile simulator, generated from the core's config dataclasses.

Every field of ``SimConfig`` and of its sub-configurations becomes one
parameter (``seed``, ``laser.noise_std``, ``drive.wheel_radius`` ...), with the
dataclass default and, as description, the field's line of the dataclass
docstring (meaning and unit). The dataclasses validate the values, so a wrong
value stops start-up with the dataclass's message, which names the field and
the valid range.
"""
from __future__ import annotations

import dataclasses
import math
import re
from typing import Any

from rcl_interfaces.msg import ParameterDescriptor
from rclpy.node import Node

from rki_sim_bridge.core.errors import InvalidConfig
from rki_sim_bridge.core.sim import SimConfig

#: Where the node's defaults differ from the core's: the core defaults to an
#: ideal drive (for closed-form tests), the node to a robot with the
#: calibration errors of a real one, the source of odometry drift (lecture
#: 2.2, "Odometrie": wheel radii differing by 0.5 %, track width off by 1 %,
#: a little random wheel slip).
NODE_DEFAULTS: dict[str, Any] = {
    "drive.left_radius_scale": 1.003,
    "drive.right_radius_scale": 0.998,
    "drive.track_width_scale": 1.01,
    "drive.slip_std": 0.005,
}


def field_docs(cls: type) -> dict[str, str]:
    """Return {field: description} from the ``Attributes:`` section of a dataclass docstring."""
    doc = cls.__doc__ or ""
    out: dict[str, str] = {}
    section = doc.split("Attributes:", 1)[1] if "Attributes:" in doc else ""
    current = None
    for line in section.splitlines():
        m = re.match(r"^\s{4,8}([a-z_][a-z0-9_]*): (.*)$", line)
        if m:
            current = m.group(1)
            out[current] = m.group(2).strip()
        elif current and line.strip():
            out[current] += " " + line.strip()
    return out


SCALARS = (bool, int, float, str)


def _leaves(cls: type, prefix: str = "", defaults: dict[str, Any] | None = None) -> list[tuple[str, Any, str, type]]:
    """(name, default, description, type) of every scalar field, sub-configs flattened.

    Fields that are neither scalars nor dataclasses (tuples, optional arrays)
    are not exposed and keep the core's default.
    """
    defaults = NODE_DEFAULTS if defaults is None else defaults
    docs = field_docs(cls)
    rows = []
    instance = cls()
    for f in dataclasses.fields(cls):
        value = getattr(instance, f.name)
        if dataclasses.is_dataclass(value):
            rows += _leaves(type(value), f"{prefix}{f.name}.", defaults)
        elif isinstance(value, SCALARS):
            name = prefix + f.name
            rows.append((name, defaults.get(name, value), docs.get(f.name, ""), type(value)))
    return rows


def declare_dataclass(node: Node, cls: type, prefix: str = "", defaults: dict[str, Any] | None = None) -> Any:
    """Declare a parameter per scalar field of dataclass ``cls`` (sub-configs flattened) and build it.

    Args:
        node: The node to declare on.
        cls: The config dataclass.
        prefix: Parameter name prefix, e.g. ``"sim."``.
        defaults: Full parameter names -> defaults that differ from the dataclass's.

    Raises:
        ValueError: A value of the wrong type, or one the dataclass rejects.
    """
    values: dict[str, Any] = {}
    for name, default, description, kind in _leaves(cls, prefix, defaults or {}):
        desc = ParameterDescriptor(description=description, read_only=True, dynamic_typing=True)
        values[name] = _cast(name, node.declare_parameter(name, default, desc).value, kind)
    return _build(cls, values, prefix)


def declare_sim_config(node: Node) -> SimConfig:
    """Declare every simulator parameter on ``node`` and build the validated SimConfig.

    Raises:
        ValueError: A value is of the wrong type or outside what the core accepts.
    """
    return declare_dataclass(node, SimConfig, "", NODE_DEFAULTS)


def _cast(name: str, raw: Any, kind: type) -> Any:
    try:
        if kind is bool:
            if not isinstance(raw, bool):
                raise TypeError
            return raw
        if kind is int:
            if isinstance(raw, bool) or (isinstance(raw, float) and not raw.is_integer()):
                raise TypeError
            return int(raw)
        if kind is float:
            if isinstance(raw, bool):
                raise TypeError
            return float(raw)
        return raw
    except (TypeError, ValueError):
        raise ValueError(f"parameter '{name}' = {raw!r} must be of type {kind.__name__}") from None


def _build(cls: type, values: dict[str, Any], prefix: str) -> Any:
    kwargs = {}
    instance = cls()
    for f in dataclasses.fields(cls):
        value = getattr(instance, f.name)
        if dataclasses.is_dataclass(value):
            kwargs[f.name] = _build(type(value), values, f"{prefix}{f.name}.")
        elif prefix + f.name in values:
            kwargs[f.name] = values[prefix + f.name]
    try:
        return cls(**kwargs)
    except (InvalidConfig, ValueError) as exc:  # InvalidConfig is a ValueError; so are other cores' errors
        raise ValueError(f"invalid parameter ({prefix or 'top level'}): {exc}") from exc


# ---------------------------------------------------------------- documentation
def _all_params() -> list[tuple[str, Any, str, str]]:
    """(name, default, description, type text) of every mobile_sim_node parameter."""
    from rki_sim_bridge.nodes.mobile_sim_node import PARAMS
    rows = []
    for p in PARAMS:
        rng = f" [{p.low:g}, {p.high:g}]" if p.low is not None else ""
        rows.append((p.name, p.default, p.description,
                     f"{type(p.default).__name__}{rng}{' (read-only)' if p.read_only else ''}"))
    for name, default, desc, kind in _leaves(SimConfig):
        rows.append((name, default, desc, f"{kind.__name__} (read-only)"))
    return rows


def _yaml_value(v: Any) -> str:
    if isinstance(v, bool):
        return str(v).lower()
    if isinstance(v, float):
        return ".inf" if math.isinf(v) else repr(v)
    if isinstance(v, str):
        return f'"{v}"'
    if isinstance(v, list):
        return "[" + ", ".join(_yaml_value(x) for x in v) + "]"
    return str(v)


def config_yaml() -> str:
    """Return config/mobile_sim.yaml: every parameter with its default and a comment."""
    import textwrap
    lines = ["# Parameters of mobile_sim_node (rki_sim_bridge). Every key is shown with its",
             "# default; the comment above it says what it means and its unit. Pass this file",
             "# with --ros-args --params-file config/mobile_sim.yaml, or set single keys with -p.",
             "# The simulator core validates the values: a wrong one stops start-up with a",
             "# message naming the key and the valid range.",
             "# Generated by: python -m rki_sim_bridge.sim_params yaml",
             "mobile_sim:", "  ros__parameters:"]
    for name, default, desc, _ in _all_params():
        lines += [f"    # {t}" for t in textwrap.wrap(desc, 90)]
        lines.append(f"    {name}: {_yaml_value(default)}")
    return "\n".join(lines) + "\n"


def markdown_table() -> str:
    """Return the README's parameter table."""
    def fmt(v: Any) -> str:
        if isinstance(v, float):
            return "inf" if math.isinf(v) else f"{v:.6g}"
        return _yaml_value(v).strip('"')
    rows = ["| parameter | type | default | meaning |", "|---|---|---|---|"]
    rows += [f"| `{n}` | {t} | `{fmt(d)}` | {desc} |" for n, d, desc, t in _all_params()]
    return "\n".join(rows) + "\n"


if __name__ == "__main__":
    import sys
    print(config_yaml() if sys.argv[1:] == ["yaml"] else markdown_table(), end="")
