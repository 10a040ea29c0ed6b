"""Teach-in of named places (lecture 2.3, topological map and semantic layer).

On request ("this is the coffee machine") the robot stores the current pose
and scan under a name. Each place becomes a node of kind "place" of the
topological map, joined by a "passage" edge to the region it lies in, and a
semantic fact (place, "in", region) with its pose, so that a goal may name it.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from rki_mobile.core.errors import InvalidInput, UnknownName
from rki_mobile.core.geometry2d import Pose2D
from rki_mobile.core.topology import Fact, TopoEdge, TopologicalMap, TopoNode

__all__ = ["Place", "TeachIn"]


@dataclass(frozen=True)
class Place:
    """A taught place.

    Attributes:
        name: Unique name.
        pose: Robot pose in the map frame [m, rad].
        floor: Floor number.
        stamp: Time of recording [s].
        ranges: The scan's ranges, read-only, shape (B,) [m].
        angle_min: Bearing of beam 0 [rad].
        angle_increment: Bearing step [rad].
        region: Region the place lies in ("" if unknown).
    """

    name: str
    pose: Pose2D
    floor: int
    stamp: float
    ranges: np.ndarray
    angle_min: float
    angle_increment: float
    region: str = ""


class TeachIn:
    """Records named places on request and turns them into topological nodes."""

    def __init__(self) -> None:
        self._places: dict[str, Place] = {}

    @property
    def places(self) -> tuple[Place, ...]:
        """The places in recording order."""
        return tuple(self._places.values())

    def record(self, name: str, pose: Pose2D, ranges, angle_min: float, angle_increment: float,
               stamp: float = 0.0, floor: int = 0, region: str = "", replace: bool = False) -> Place:
        """Store the current pose and scan under ``name``.

        Raises:
            InvalidInput: Empty or duplicate name (unless ``replace``), non-finite pose,
                angles or stamp, or ranges that are not one-dimensional.
        """
        if not name or not name.strip():
            raise InvalidInput("a taught place needs a non-empty name")
        if name in self._places and not replace:
            raise InvalidInput(f"place '{name}' is already taught; pass replace=True to overwrite")
        if not all(math.isfinite(v) for v in (pose.x, pose.y, pose.theta, angle_min, angle_increment, stamp)):
            raise InvalidInput(f"place '{name}': pose {pose}, angles ({angle_min}, {angle_increment}) "
                               f"and stamp {stamp} must be finite")
        r = np.array(ranges, dtype=float)
        if r.ndim != 1:
            raise InvalidInput(f"place '{name}': ranges must have shape (B,), got {r.shape}")
        r.setflags(write=False)
        place = Place(name, pose, int(floor), float(stamp), r, float(angle_min), float(angle_increment), region)
        self._places[name] = place
        return place

    def remove(self, name: str) -> None:
        """Forget a place; raise UnknownName if it was not taught."""
        if name not in self._places:
            raise UnknownName("place", name, list(self._places))
        del self._places[name]

    def to_topological_map(self, base: TopologicalMap | None = None) -> TopologicalMap:
        """Return a copy of ``base`` (or an empty map) with one "place" node per place.

        A place whose region is a node of the map gets a "passage" edge to it (cost 0)
        and a fact (place, "in", region, pose).

        Raises:
            InvalidInput: A place name clashes with an existing node.
        """
        topo = TopologicalMap()
        if base is not None:
            topo.nodes.update(base.nodes)
            topo.edges.extend(base.edges)
            topo.facts.extend(base.facts)
        for p in self._places.values():
            topo.add_node(TopoNode(p.name, "place", p.floor, p.pose.x, p.pose.y))
            if p.region and p.region in topo.nodes:
                topo.add_edge(TopoEdge(p.name, p.region, "passage", 0.0, f"place_{p.name}",
                                       (p.pose.x, p.pose.y)))
                topo.facts.append(Fact(p.name, "in", p.region, (p.pose.x, p.pose.y, p.pose.theta)))
        return topo
