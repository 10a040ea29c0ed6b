"""A short history of stamped planar poses, interpolated at another message's stamp (no ROS).

A scan is placed with the pose at its own stamp, not with the newest pose: at
1.5 rad/s a pose 20 ms late turns every beam by 0.03 rad, 6 cm at 2 m.
"""
from __future__ import annotations

import bisect
import math

__all__ = ["PoseHistory"]


class PoseHistory:
    """Poses (x, y, yaw, sigma) by stamp, oldest first, at most ``size`` of them.

    Args:
        size: Poses kept [1].
        max_gap: Largest distance in time to a pose used for a stamp [s].
    """

    def __init__(self, size: int = 400, max_gap: float = 0.1) -> None:
        self.size, self.max_gap = int(size), float(max_gap)
        self.times: list[float] = []
        self.poses: list[tuple[float, float, float, float]] = []

    def __len__(self) -> int:
        return len(self.times)

    def clear(self) -> None:
        self.times.clear()
        self.poses.clear()

    def add(self, t: float, x: float, y: float, yaw: float, sigma: float = 0.0) -> bool:
        """Append a pose; False (and nothing kept) for a stamp not after the newest one.

        A stamp more than 1 s before the newest starts a new history (a restarted source).
        """
        if self.times and t <= self.times[-1]:
            if t < self.times[-1] - 1.0:
                self.clear()
            else:
                return False
        self.times.append(t)
        self.poses.append((x, y, yaw, sigma))
        if len(self.times) > self.size:
            del self.times[:len(self.times) - self.size]
            del self.poses[:len(self.poses) - self.size]
        return True

    def at(self, t: float) -> tuple[float, float, float, float] | None:
        """(x, y, yaw, sigma) at time t, linearly interpolated (yaw the short way); None if no pose is near."""
        if not self.times:
            return None
        gap = self.max_gap
        k = bisect.bisect_left(self.times, t)
        if k == 0:
            return self.poses[0] if self.times[0] - t <= gap else None
        if k == len(self.times):
            return self.poses[-1] if t - self.times[-1] <= gap else None
        t0, t1 = self.times[k - 1], self.times[k]
        if t1 - t0 > 2 * gap:
            return None
        w = (t - t0) / (t1 - t0) if t1 > t0 else 0.0
        a, b = self.poses[k - 1], self.poses[k]
        dyaw = (b[2] - a[2] + math.pi) % (2 * math.pi) - math.pi
        return (a[0] + w * (b[0] - a[0]), a[1] + w * (b[1] - a[1]), a[2] + w * dyaw, max(a[3], b[3]))
