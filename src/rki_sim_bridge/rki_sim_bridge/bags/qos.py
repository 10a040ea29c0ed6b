"""QoS profiles as stored in rosbag2 bags (``offered_qos_profiles``), without rclpy.

A bag stores, per topic, the QoS profiles its publishers offered. rosbag2
metadata version 9 (Jazzy) writes them in ``metadata.yaml`` as a YAML list of
mappings with lower-case policy names, and in the MCAP channel metadata key
``offered_qos_profiles`` as the same list serialised to one YAML string.
Durations are ``{sec, nsec}``; "infinite" is ``{sec: 9223372036, nsec: 854775807}``
(RMW_DURATION_INFINITE, i.e. INT64_MAX nanoseconds).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import yaml

from .errors import BagFormatError

__all__ = ["OfferedQos", "INFINITE_NS", "qos_list_to_yaml", "qos_list_from_yaml", "adapt_playback_qos"]

INFINITE_NS = 2 ** 63 - 1
"""RMW_DURATION_INFINITE in nanoseconds."""

_HISTORY = ("system_default", "keep_last", "keep_all", "unknown")
_RELIABILITY = ("system_default", "reliable", "best_effort", "unknown", "best_available")
_DURABILITY = ("system_default", "transient_local", "volatile", "unknown", "best_available")
_LIVELINESS = ("system_default", "automatic", "manual_by_node", "manual_by_topic", "unknown", "best_available")


@dataclass(frozen=True)
class OfferedQos:
    """One offered QoS profile (policy names lower case as in rosbag2 v9; durations [ns]).

    Attributes:
        history: keep_last, keep_all, system_default or unknown (DDS discovery does not carry it).
        depth: History depth [messages]; 0 when unknown.
        reliability: reliable, best_effort, system_default, unknown, best_available.
        durability: volatile, transient_local, system_default, unknown, best_available.
        deadline_ns: Deadline period [ns]; 0 = default, INFINITE_NS = none.
        lifespan_ns: Lifespan [ns].
        liveliness: automatic, manual_by_topic, system_default, unknown, best_available.
        liveliness_lease_duration_ns: Lease duration [ns].
        avoid_ros_namespace_conventions: rmw flag, normally False.
    """

    history: str = "unknown"
    depth: int = 0
    reliability: str = "reliable"
    durability: str = "volatile"
    deadline_ns: int = INFINITE_NS
    lifespan_ns: int = INFINITE_NS
    liveliness: str = "automatic"
    liveliness_lease_duration_ns: int = INFINITE_NS
    avoid_ros_namespace_conventions: bool = False

    def __post_init__(self) -> None:
        for name, valid in (("history", _HISTORY), ("reliability", _RELIABILITY), ("durability", _DURABILITY),
                            ("liveliness", _LIVELINESS)):
            if getattr(self, name) not in valid:
                raise ValueError(f"QoS {name} '{getattr(self, name)}' is not one of {list(valid)}")
        if self.depth < 0:
            raise ValueError(f"QoS depth must be >= 0, got {self.depth}")

    def to_dict(self) -> dict[str, Any]:
        """Return the rosbag2 v9 mapping of this profile (the layout rosbags' dump_qos_v9 writes)."""
        def dur(ns: int) -> dict[str, int]:
            return {"sec": int(ns // 1_000_000_000), "nsec": int(ns % 1_000_000_000)}
        return {"history": self.history, "depth": int(self.depth), "reliability": self.reliability,
                "durability": self.durability, "deadline": dur(self.deadline_ns), "lifespan": dur(self.lifespan_ns),
                "liveliness": self.liveliness, "liveliness_lease_duration": dur(self.liveliness_lease_duration_ns),
                "avoid_ros_namespace_conventions": bool(self.avoid_ros_namespace_conventions)}

    @classmethod
    def from_dict(cls, data: Any, source: str = "") -> "OfferedQos":
        """Parse one profile mapping; accepts v9 names and the integer enums of versions <= 8.

        Raises:
            BagFormatError: The mapping is not a QoS profile (``source`` names the file).
        """
        if not isinstance(data, dict):
            raise BagFormatError(source, f"offered QoS profile must be a mapping, got {data!r}")

        def enum(key: str, valid: tuple[str, ...], default: str) -> str:
            v = data.get(key, default)
            if isinstance(v, int):  # rmw enum value (metadata version <= 8)
                return valid[v] if 0 <= v < len(valid) else "unknown"
            return str(v).lower()

        def dur(key: str) -> int:
            v = data.get(key, {"sec": 9223372036, "nsec": 854775807})
            if not isinstance(v, dict):
                raise BagFormatError(source, f"QoS '{key}' must be a mapping {{sec, nsec}}, got {v!r}")
            return int(v.get("sec", 0)) * 1_000_000_000 + int(v.get("nsec", 0))
        try:
            return cls(history=enum("history", _HISTORY, "unknown"), depth=int(data.get("depth", 0)),
                       reliability=enum("reliability", _RELIABILITY, "reliable"),
                       durability=enum("durability", _DURABILITY, "volatile"), deadline_ns=dur("deadline"),
                       lifespan_ns=dur("lifespan"), liveliness=enum("liveliness", _LIVELINESS, "automatic"),
                       liveliness_lease_duration_ns=dur("liveliness_lease_duration"),
                       avoid_ros_namespace_conventions=bool(data.get("avoid_ros_namespace_conventions", False)))
        except (TypeError, ValueError) as exc:
            raise BagFormatError(source, f"bad offered QoS profile {data!r}: {exc}") from exc


def qos_list_to_yaml(profiles: list[OfferedQos]) -> str:
    """Serialise profiles to the YAML string stored in the MCAP channel metadata."""
    if not profiles:
        return ""
    return yaml.safe_dump([p.to_dict() for p in profiles], default_flow_style=False, sort_keys=False).strip()


def qos_list_from_yaml(data: Any, source: str = "") -> list[OfferedQos]:
    """Parse ``offered_qos_profiles``: a YAML list (v9 metadata.yaml) or a YAML string (MCAP, v <= 8).

    Raises:
        BagFormatError: Not a list of profiles.
    """
    if data is None or data == "":
        return []
    if isinstance(data, str):
        try:
            data = yaml.safe_load(data)
        except yaml.YAMLError as exc:
            raise BagFormatError(source, f"offered_qos_profiles is not valid YAML: {exc}") from exc
        if data is None:
            return []
    if not isinstance(data, list):
        raise BagFormatError(source, f"offered_qos_profiles must be a list, got {type(data).__name__}")
    return [OfferedQos.from_dict(d, source) for d in data]


def adapt_playback_qos(profiles: list[OfferedQos], default_depth: int = 10) -> tuple[OfferedQos, str]:
    """Choose the QoS a player publishes a topic with, from the profiles recorded for it.

    Follows rosbag2's player: when every recorded publisher offered the same
    reliability and durability, those are used; otherwise reliable + volatile
    (compatible with every subscriber that is not transient-local). History is
    keep_last with the recorded depth, or ``default_depth`` when it was not
    known (DDS discovery does not carry the depth).

    Returns:
        The profile and a warning text ("" when the choice was unambiguous).
    """
    warning = ""
    if not profiles:
        reliability, durability = "reliable", "volatile"
        warning = "no offered QoS recorded; publishing reliable, volatile"
    else:
        rel = {p.reliability for p in profiles}
        dur = {p.durability for p in profiles}
        if len(rel) == 1 and len(dur) == 1:
            reliability, durability = rel.pop(), dur.pop()
        else:
            reliability, durability = "reliable", "volatile"
            warning = (f"recorded publishers offered different QoS (reliability {sorted(rel)}, durability "
                       f"{sorted(dur)}); publishing reliable, volatile")
        if reliability not in ("reliable", "best_effort"):
            reliability = "reliable"
        if durability not in ("volatile", "transient_local"):
            durability = "volatile"
    depth = max((p.depth for p in profiles if p.history == "keep_last"), default=0) or default_depth
    return OfferedQos(history="keep_last", depth=depth, reliability=reliability, durability=durability), warning
