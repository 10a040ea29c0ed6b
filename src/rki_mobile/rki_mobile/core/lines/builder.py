"""Line-map building from placed scans, one map W per floor (lecture 2.3, Kartenaufbau).

The per-scan pipeline of line_map_node without ROS, so that the node and the
golden-bag replay run the same code: the laser pose from the robot pose and
the mount, the scan's points in the map frame (:func:`.scan.scan_to_points`),
its lines by line tracking (the lecture's method) or split-and-merge, and,
while the pose is certain enough, the lines and the scan's evidence into the
floor's world model W = {m_1 .. m_n} (:meth:`.matching.LineMap.add_scan`).
Finding the robot pose at the scan's stamp is the caller's job
(``rki_mobile.pose_history.PoseHistory``).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from rki_mobile.core.errors import InvalidInput, RkiError
from rki_mobile.core.geometry2d import Pose2D
from rki_mobile.core.lines.matching import LineMap, MapLine, MatchConfig, ScanEvidence
from rki_mobile.core.lines.scan import LineSegment, ScanPoints, scan_to_points
from rki_mobile.core.lines.split_merge import SplitMergeConfig, extract_lines_split_merge
from rki_mobile.core.lines.tracking import TrackingConfig, extract_lines_tracking

__all__ = ["EXTRACTORS", "BuilderConfig", "ScanOutcome", "LineMapBuilder"]

EXTRACTORS = ("line_tracking", "split_and_merge")


@dataclass(frozen=True)
class BuilderConfig:
    """Parameters of :class:`LineMapBuilder` (the defaults are line_map_node's).

    Attributes:
        extractor: ``line_tracking`` (the lecture's) or ``split_and_merge``.
        tracking: Line tracking (and the run splitting and filters split-and-merge shares).
        split_dist: Split-and-merge: largest point distance from a line before it is split [m].
        match: Line matching and fusion into W.
        laser_mount: Laser position and yaw in the robot frame (x [m], y [m], yaw [rad]).
        max_pose_sigma: Scans are fused into W only while the pose's position std is at most this [m].
        scan_stride: Fuse every n-th scan [1] (counted over all scans, placed or not).
        min_observations: Lines seen fewer times are withheld when a scan saw through them
            more than ``max_misses`` times [1].
        max_misses: See ``min_observations``; None: withhold every line seen fewer times.
    """

    extractor: str = "line_tracking"
    tracking: TrackingConfig = TrackingConfig()
    split_dist: float = 0.05
    match: MatchConfig = MatchConfig()
    laser_mount: tuple[float, float, float] = (0.0, 0.0, 0.0)
    max_pose_sigma: float = 0.1
    scan_stride: int = 1
    min_observations: int = 2
    max_misses: int | None = 0

    def __post_init__(self) -> None:
        if self.extractor not in EXTRACTORS:
            raise InvalidInput(f"extractor '{self.extractor}' unknown; valid: {', '.join(EXTRACTORS)}")
        m = tuple(self.laser_mount)
        if len(m) != 3 or not all(isinstance(v, (int, float)) and math.isfinite(v) for v in m):
            raise InvalidInput(f"laser_mount needs three finite values x, y, yaw, got {list(m)!r}")
        if not (isinstance(self.max_pose_sigma, (int, float)) and self.max_pose_sigma > 0.0):
            raise InvalidInput(f"max_pose_sigma must be > 0 [m], got {self.max_pose_sigma!r}")
        if not (isinstance(self.scan_stride, int) and self.scan_stride >= 1):
            raise InvalidInput(f"scan_stride must be an integer >= 1, got {self.scan_stride!r}")
        if not (isinstance(self.min_observations, int) and self.min_observations >= 1):
            raise InvalidInput(f"min_observations must be an integer >= 1, got {self.min_observations!r}")
        if self.max_misses is not None and not (isinstance(self.max_misses, int) and self.max_misses >= 0):
            raise InvalidInput(f"max_misses must be None or an integer >= 0, got {self.max_misses!r}")
        SplitMergeConfig(split_dist=self.split_dist, base=self.tracking)   # validates split_dist


@dataclass(frozen=True)
class ScanOutcome:
    """What :meth:`LineMapBuilder.integrate` did with one scan.

    Attributes:
        status: ``integrated`` (fused into W), ``uncertain`` (pose std above the limit: lines
            extracted, W unchanged), ``stride`` (left out by ``scan_stride``), ``no_pose`` or
            ``refused`` (a malformed scan; see ``error``).
        lines: The scan's lines in the map frame (empty for ``no_pose`` and ``refused``).
        points: The scan's points in the map frame (None for ``no_pose`` and ``refused``).
        evidence: What the scan did to W (None unless ``integrated``).
        error: Why the scan was refused ("" otherwise).
    """

    status: str
    lines: list[LineSegment] = field(default_factory=list)
    points: ScanPoints | None = None
    evidence: ScanEvidence | None = None
    error: str = ""


class LineMapBuilder:
    """Builds the line map W of each floor from scans placed with the robot pose at their stamps.

    Args:
        config: Parameters.

    Attributes:
        maps: W per floor.
        scans: Scans fused into W per floor [1].
        floor: The floor whose W new scans go into.
        counts: Scans handled by status, and the lines of the fused scans [1].
    """

    def __init__(self, config: BuilderConfig = BuilderConfig()) -> None:
        self.config = config
        self._split = SplitMergeConfig(split_dist=config.split_dist, base=config.tracking)
        self.maps: dict[int, LineMap] = {}
        self.scans: dict[int, int] = {}
        self.floor = 0
        self.counts = {"scans": 0, "integrated": 0, "no_pose": 0, "uncertain": 0, "stride": 0, "refused": 0,
                       "lines": 0}

    def set_floor(self, floor: int) -> bool:
        """Continue on ``floor`` (its W is kept while on other floors); True if it changed."""
        changed = int(floor) != self.floor
        self.floor = int(floor)
        return changed

    def integrate(self, robot: Pose2D | None, sigma: float, ranges, angle_min: float, angle_increment: float,
                  range_min: float, range_max: float) -> ScanOutcome:
        """Place one scan with the robot pose at its stamp, extract its lines and fuse them into W.

        Args:
            robot: Robot pose in the map frame at the scan's stamp; None if none is known.
            sigma: Position std of that pose [m].
            ranges: The scan's ranges [m] (sensor_msgs/LaserScan layout; invalid readings are skipped).
            angle_min: Bearing of the first beam in the laser frame [rad].
            angle_increment: Bearing step [rad].
            range_min: Shortest valid range [m].
            range_max: Longest valid range [m].

        Returns:
            What happened; a malformed scan is ``refused`` with the reason, W unchanged.
        """
        c = self.config
        self.counts["scans"] += 1
        n = self.counts["scans"]
        if robot is None:
            self.counts["no_pose"] += 1
            return ScanOutcome("no_pose")
        mx, my, myaw = c.laser_mount
        cs, sn = math.cos(robot.theta), math.sin(robot.theta)
        sensor = Pose2D(robot.x + cs * mx - sn * my, robot.y + sn * mx + cs * my, robot.theta + myaw)
        try:
            pts = scan_to_points(np.asarray(ranges, dtype=float), angle_min, angle_increment, sensor,
                                 range_min, range_max)
            if c.extractor == "line_tracking":
                lines = extract_lines_tracking(pts, c.tracking)
            else:
                lines = extract_lines_split_merge(pts, self._split)
        except RkiError as exc:
            self.counts["refused"] += 1
            return ScanOutcome("refused", error=str(exc))
        world = list(lines.world)
        if not sigma <= c.max_pose_sigma:          # also NaN
            self.counts["uncertain"] += 1
            return ScanOutcome("uncertain", world, pts)
        if n % c.scan_stride:
            self.counts["stride"] += 1
            return ScanOutcome("stride", world, pts)
        lmap = self.maps.setdefault(self.floor, LineMap(c.match))
        # fuse the scan's lines, then count its points as evidence for (or against) the other lines of W
        ev = lmap.add_scan(world, pts)
        self.counts["integrated"] += 1
        self.counts["lines"] += len(world)
        self.scans[self.floor] = self.scans.get(self.floor, 0) + 1
        return ScanOutcome("integrated", world, pts, ev)

    def map(self, floor: int | None = None) -> LineMap | None:
        """W of ``floor`` (default: the current floor); None before its first fused scan."""
        return self.maps.get(self.floor if floor is None else int(floor))

    def kept(self, floor: int | None = None) -> list[MapLine]:
        """The lines of W that are published (``min_observations``, ``max_misses``)."""
        lmap = self.map(floor)
        return [] if lmap is None else lmap.kept(self.config.min_observations, self.config.max_misses)

    def segments(self, floor: int | None = None) -> list[LineSegment]:
        """The segments of :meth:`kept`."""
        return [m.segment for m in self.kept(floor)]
