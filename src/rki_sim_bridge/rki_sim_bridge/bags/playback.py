"""Playback timing and topic selection of the bag player (no rclpy).

Timing: a message received at bag time ``t`` [ns] is due at wall time
``w0 + (t - t_start) / rate``, where ``t_start = bag start + start_offset``
and ``w0`` is the wall time playback began; ``rate = 0`` plays as fast as
possible (everything is due at once). The simulated clock published on
/clock is the inverse map, ``t_start + (w - w0) * rate``.
"""
from __future__ import annotations

import re
from dataclasses import dataclass

__all__ = ["PlaybackSchedule", "parse_remappings", "select_topics"]

_NAME = re.compile(r"^/?[A-Za-z_~][A-Za-z0-9_/~{}]*$")


@dataclass(frozen=True)
class PlaybackSchedule:
    """Mapping between bag time and wall time for one pass over a bag.

    Attributes:
        t_start_ns: Bag time played first [ns] (bag start plus the start offset).
        wall_start_ns: Wall (monotonic) time at which ``t_start_ns`` is played [ns].
        rate: Bag seconds per wall second; 0 = as fast as possible.
    """

    t_start_ns: int
    wall_start_ns: int
    rate: float = 1.0

    def __post_init__(self) -> None:
        if not self.rate >= 0.0:
            raise ValueError(f"rate must be >= 0 (0 = as fast as possible), got {self.rate}")

    def wall_due_ns(self, t_ns: int) -> int:
        """Wall time [ns] at which a message of bag time ``t_ns`` is due (``wall_start_ns`` when rate is 0)."""
        if self.rate == 0.0:
            return self.wall_start_ns
        return self.wall_start_ns + int(round(max(0, t_ns - self.t_start_ns) / self.rate))

    def bag_time_ns(self, wall_ns: int) -> int:
        """Bag time [ns] corresponding to wall time ``wall_ns`` (never before ``t_start_ns``)."""
        if self.rate == 0.0:
            return self.t_start_ns
        return self.t_start_ns + int(round(max(0, wall_ns - self.wall_start_ns) * self.rate))


def parse_remappings(entries: list[str]) -> dict[str, str]:
    """Parse ``["from:=to", ...]`` (empty entries ignored) into ``{from: to}`` with absolute names.

    Raises:
        ValueError: An entry is not ``from:=to`` with two topic names.
    """
    out: dict[str, str] = {}
    for e in entries:
        if not e.strip():
            continue
        src, sep, dst = e.partition(":=")
        src, dst = src.strip(), dst.strip()
        if not sep or not _NAME.match(src) or not _NAME.match(dst):
            raise ValueError(f"remapping '{e}' is not 'from:=to' with two topic names (e.g. '/scan:=/scan_replay')")
        out["/" + src.lstrip("/")] = "/" + dst.lstrip("/")
    return out


def select_topics(available: list[str], wanted: list[str]) -> list[str]:
    """Topics to play: ``wanted`` (absolute or relative names; empty entries ignored) or all when none given.

    Raises:
        ValueError: A wanted topic is not in the bag (the valid ones are listed).
    """
    names = ["/" + w.strip().lstrip("/") for w in wanted if w.strip()]
    if not names:
        return list(available)
    missing = [n for n in names if n not in available]
    if missing:
        raise ValueError(f"topic(s) {missing} not in the bag; it has {sorted(available)}")
    return [t for t in available if t in names]
