"""Split-and-merge line extraction, the second extractor next to line tracking.

Split: a run of scan points is replaced by the chord between its first and last
point; if the point farthest from the chord is farther than ``split_dist`` the
run is split there and both halves are treated alike (iteratively, with a stack).
Merge: neighbouring pieces of a run are joined again while the lecture's fit
(see :mod:`rki_mobile.core.lines.tracking`) of the joined points has no point
farther than ``split_dist`` from it. The final lines are fitted with the
lecture's sums, so on clean data both extractors give the same lines.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from rki_mobile.core.errors import InvalidInput
from rki_mobile.core.lines.scan import ScanPoints
from rki_mobile.core.lines.tracking import (LineExtraction, TrackingConfig, _emit, lecture_fit,
                                            split_runs)

__all__ = ["SplitMergeConfig", "extract_lines_split_merge", "split_and_merge"]


@dataclass(frozen=True)
class SplitMergeConfig:
    """Parameters of split-and-merge.

    Attributes:
        split_dist: A run is split at its farthest point if that is farther than this
            from the chord, and two pieces are merged only if every point is within
            this of their common fit [m].
        base: Run splitting and the min_points/min_length filters, shared with tracking.
    """

    split_dist: float = 0.05
    base: TrackingConfig = TrackingConfig()

    def __post_init__(self) -> None:
        if not (math.isfinite(self.split_dist) and self.split_dist > 0.0):
            raise InvalidInput(f"SplitMergeConfig.split_dist={self.split_dist!r} is invalid; "
                               "valid: finite and > 0 [m]")


def _max_fit_dist(local: np.ndarray, s: int, e: int) -> float:
    x, y = local[s:e, 0], local[s:e, 1]
    a, b, c, eps = lecture_fit(x, y)
    if not math.isfinite(eps):
        return math.inf
    return float(np.max(np.abs(a * x + b * y - c)) / math.hypot(a, b))


def split_and_merge(local: np.ndarray, start: int, end: int, split_dist: float) -> list[tuple[int, int]]:
    """Split-and-merge over local[start:end]; returns point spans [s, e) in scan order."""
    pieces: list[tuple[int, int]] = []
    stack = [(start, end)]
    while stack:
        s, e = stack.pop()
        if e - s <= 2:
            pieces.append((s, e))
            continue
        p, q = local[s], local[e - 1]
        d = q - p
        norm = math.hypot(d[0], d[1])
        seg = local[s:e]
        if norm < 1e-12:
            dist = np.hypot(seg[:, 0] - p[0], seg[:, 1] - p[1])
        else:
            dist = np.abs(d[0] * (seg[:, 1] - p[1]) - d[1] * (seg[:, 0] - p[0])) / norm
        k = int(np.argmax(dist))
        if dist[k] > split_dist and 0 < k < e - s - 1:
            stack.append((s + k, e))      # the farthest point starts the second half
            stack.append((s, s + k))
        else:
            pieces.append((s, e))
    pieces.sort()
    merged = [pieces[0]] if pieces else []
    for s, e in pieces[1:]:
        ms, _ = merged[-1]
        if _max_fit_dist(local, ms, e) <= split_dist:
            merged[-1] = (ms, e)
        else:
            merged.append((s, e))
    return merged


def extract_lines_split_merge(points: ScanPoints, cfg: SplitMergeConfig | None = None) -> LineExtraction:
    """Extract the lines of one scan by split-and-merge.

    Args:
        points: Scan points.
        cfg: Parameters (defaults if None).

    Returns:
        As :func:`rki_mobile.core.lines.tracking.extract_lines_tracking`.
    """
    cfg = cfg or SplitMergeConfig()
    out = LineExtraction()
    out.skipped.invalid_beams = points.n_invalid
    local = points.local
    for rs, re in split_runs(local, points.ranges, points.beam, cfg.base):
        for s, e in split_and_merge(local, rs, re, cfg.split_dist):
            _emit(out, local, s, e, cfg.base, points.pose)
    return out
