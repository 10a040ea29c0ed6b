"""Declaring a node's parameters from one table, with descriptors and ranges.

A table row is a ``Param``: name, default, description (meaning, unit, what a
wrong value does), an optional numeric range and whether it is read-only.
``declare_all`` declares every row and returns the values as a dict; the
ranges are enforced by rclpy itself for later ``set_parameters`` calls.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor
from rclpy.exceptions import InvalidParameterValueException
from rclpy.node import Node


@dataclass(frozen=True)
class Param:
    """One parameter of a node: name, default, description, range, read-only flag."""

    name: str
    default: Any
    description: str
    low: float | None = None
    high: float | None = None
    read_only: bool = False


def declare_all(node: Node, table: list[Param]) -> dict[str, Any]:
    """Declare every parameter of ``table`` on ``node`` and return their values.

    Raises:
        ValueError: A value (from a YAML file or an override) lies outside its range.
    """
    values: dict[str, Any] = {}
    for p in table:
        desc = ParameterDescriptor(description=p.description, read_only=p.read_only)
        if p.low is not None and p.high is not None:
            if isinstance(p.default, bool):
                pass
            elif isinstance(p.default, int):
                desc.integer_range = [IntegerRange(from_value=int(p.low), to_value=int(p.high), step=0)]
            elif isinstance(p.default, float):
                desc.floating_point_range = [FloatingPointRange(from_value=float(p.low),
                                                                to_value=float(p.high), step=0.0)]
        try:
            value = node.declare_parameter(p.name, p.default, desc).value
        except InvalidParameterValueException as exc:
            raise ValueError(f"parameter '{p.name}': {exc}; {p.description}") from exc
        if p.low is not None and isinstance(value, (int, float)) and not isinstance(value, bool):
            if not (p.low <= value <= p.high):
                raise ValueError(f"parameter '{p.name}' = {value} is outside [{p.low}, {p.high}]: {p.description}")
        values[p.name] = value
    return values
