"""Per-topic statistics of a recording or a bag (counts, rates, losses) and their text table."""
from __future__ import annotations

from dataclasses import dataclass, field

__all__ = ["TopicStats", "BagSummary"]


@dataclass
class TopicStats:
    """Statistics of one topic.

    Attributes:
        count: Messages stored.
        first_ns: Receive time of the first message [ns], or None.
        last_ns: Receive time of the last message [ns].
        bytes: Bytes stored (message records) [B].
        lost: Messages known to be lost before storing (DDS "message lost" events); -1 = not detectable.
    """

    count: int = 0
    first_ns: int | None = None
    last_ns: int = 0
    bytes: int = 0
    lost: int = 0

    def add(self, t_ns: int, size: int) -> None:
        """Count one message received at ``t_ns`` [ns] of ``size`` [B]."""
        self.count += 1
        self.bytes += size
        if self.first_ns is None or t_ns < self.first_ns:
            self.first_ns = t_ns
        if t_ns > self.last_ns:
            self.last_ns = t_ns

    @property
    def span_s(self) -> float:
        """Time from the first to the last message [s]."""
        return 0.0 if self.first_ns is None else (self.last_ns - self.first_ns) * 1e-9

    @property
    def rate_hz(self) -> float:
        """Mean message rate [Hz]: (count - 1) / span; 0 with fewer than two messages."""
        return (self.count - 1) / self.span_s if self.count > 1 and self.span_s > 0 else 0.0


@dataclass
class BagSummary:
    """Summary of a bag: per-topic statistics, types and number of storage files."""

    path: str
    topics: dict[str, TopicStats] = field(default_factory=dict)
    types: dict[str, str] = field(default_factory=dict)
    files: int = 1

    @property
    def message_count(self) -> int:
        """Messages in the bag."""
        return sum(s.count for s in self.topics.values())

    @property
    def lost(self) -> int:
        """Messages known to be lost (sum over topics where detectable)."""
        return sum(s.lost for s in self.topics.values() if s.lost > 0)

    @property
    def duration_s(self) -> float:
        """Time from the first to the last message over all topics [s]."""
        firsts = [s.first_ns for s in self.topics.values() if s.first_ns is not None]
        if not firsts:
            return 0.0
        return (max(s.last_ns for s in self.topics.values() if s.first_ns is not None) - min(firsts)) * 1e-9

    def table(self) -> str:
        """A fixed-width text table: topic, type, count, rate [Hz], size [kB], lost."""
        rows = [("topic", "type", "count", "rate_hz", "kB", "lost")]
        for name in sorted(self.topics):
            s = self.topics[name]
            rows.append((name, self.types.get(name, "?"), str(s.count), f"{s.rate_hz:.1f}", f"{s.bytes / 1e3:.1f}",
                         str(s.lost) if s.lost >= 0 else "n/a"))
        widths = [max(len(r[i]) for r in rows) for i in range(len(rows[0]))]
        lines = ["  ".join(c.ljust(w) if i < 2 else c.rjust(w) for i, (c, w) in enumerate(zip(r, widths)))
                 for r in rows]
        head = (f"bag {self.path}: {self.message_count} messages on {len(self.topics)} topics in {self.files} "
                f"file(s), {self.duration_s:.2f} s, {self.lost} lost")
        return "\n".join([head, *lines])
