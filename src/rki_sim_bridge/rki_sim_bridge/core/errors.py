"""Exception hierarchy of the simulator core.

Every error says what was wrong and, where it helps, what would be valid, so a
node can log it and answer a service call without crashing.
"""

from __future__ import annotations

__all__ = ["SimError", "InvalidConfig", "WorldFormatError", "InvalidInput"]


class SimError(Exception):
    """Base class of all errors raised by ``rki_sim_bridge.core``."""


class InvalidConfig(SimError, ValueError):
    """A configuration dataclass received a value outside its valid range."""


class InvalidInput(SimError, ValueError):
    """A call received an argument that cannot be used (e.g. a NaN time step)."""


class WorldFormatError(SimError, ValueError):
    """A world file is malformed.

    Attributes:
        source: File name (or ``"<dict>"``) the world was read from.
        entry: Path of the offending entry, e.g. ``"walls[3].points[1]"``.
        problem: Human-readable description of what is wrong.
    """

    def __init__(self, source: str, entry: str, problem: str) -> None:
        self.source = source
        self.entry = entry
        self.problem = problem
        super().__init__(f"{source}: {entry}: {problem}")
