"""Line features and line maps (lecture 2.3, Umweltkarten und Kartenaufbau).

Scan -> points (:mod:`.scan`), points -> lines by line tracking (:mod:`.tracking`,
the lecture's method) or split-and-merge (:mod:`.split_merge`), lines -> the
world model W by line matching (:mod:`.matching`), W + building description ->
topological map (:mod:`.topology_from_lines`), and teach-in of named places
(:mod:`.teach_in`); the per-scan pipeline into W per floor is :mod:`.builder`.
No ROS imports.
"""
from rki_mobile.core.lines.builder import EXTRACTORS, BuilderConfig, LineMapBuilder, ScanOutcome
from rki_mobile.core.lines.matching import LineMap, MapLine, MatchConfig, ScanEvidence, fuse_lecture, fuse_moments
from rki_mobile.core.lines.scan import LineSegment, ScanPoints, SkipCounts, scan_to_points
from rki_mobile.core.lines.split_merge import SplitMergeConfig, extract_lines_split_merge
from rki_mobile.core.lines.teach_in import Place, TeachIn
from rki_mobile.core.lines.topology_from_lines import (BuildingDesc, DoorConfig, ElevatorDesc,
                                                       GapCandidate, RegionDesc, compare_doors,
                                                       find_gaps, topology_from_lines)
from rki_mobile.core.lines.tracking import (LineExtraction, TrackingConfig, extract_lines_tracking,
                                            lecture_fit)

__all__ = [
    "EXTRACTORS", "BuilderConfig", "LineMapBuilder", "ScanOutcome", "BuildingDesc", "DoorConfig", "ElevatorDesc", "GapCandidate", "LineExtraction", "LineMap",
    "LineSegment", "MapLine", "MatchConfig", "Place", "RegionDesc", "ScanEvidence", "ScanPoints", "SkipCounts",
    "SplitMergeConfig", "TeachIn", "TrackingConfig", "compare_doors", "extract_lines_split_merge",
    "extract_lines_tracking", "find_gaps", "fuse_lecture", "fuse_moments", "lecture_fit", "scan_to_points",
    "topology_from_lines",
]
