"""Topological world model from the line map (lecture 2.3, "Topologische Weltmodellierung").

The lecture identifies objects and structures by comparing the geometry of a
local neighbourhood with stored line models ("a four metre long straight line
can only be a wall"). Here the patterns are:

* wall: a map line at least ``min_wall_length`` long;
* door: a gap of door width between two collinear wall lines (same direction
  within ``max_angle``, lateral offset within ``max_offset``, nothing between
  their facing ends); a wider gap up to ``passage_width[1]`` is a passage.

The known building description (named regions with their polygons, and the
elevators joining regions of different floors) gives the rooms and corridors:
a gap becomes an edge between the regions found a little to either side of its
centre; a gap whose two sides lie in the same region (or outside every region)
is an occlusion artefact, not a doorway, and is dropped. Elevators become
``elevator`` edges from the description. :func:`compare_doors` measures the
doors found against the true doors (precision and recall).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from rki_mobile.core.errors import InvalidInput
from rki_mobile.core.lines.scan import LineSegment, segments_array
from rki_mobile.core.topology import TopoEdge, TopologicalMap, TopoNode

__all__ = ["RegionDesc", "ElevatorDesc", "BuildingDesc", "DoorConfig", "GapCandidate",
           "find_walls", "find_gaps", "topology_from_lines", "DoorComparison", "compare_doors"]


@dataclass(frozen=True)
class RegionDesc:
    """A region of the building description: name, kind (room/corridor/elevator), floor, polygon [m]."""

    name: str
    kind: str
    floor: int
    polygon: tuple[tuple[float, float], ...]

    def contains(self, x: float, y: float) -> bool:
        """Even-odd point-in-polygon test."""
        inside = False
        pts = self.polygon
        for (x1, y1), (x2, y2) in zip(pts, pts[1:] + pts[:1]):
            if (y1 > y) != (y2 > y) and x < x1 + (y - y1) * (x2 - x1) / (y2 - y1):
                inside = not inside
        return inside

    @property
    def centre(self) -> tuple[float, float]:
        """Vertex mean (x, y) [m]."""
        xs, ys = zip(*self.polygon)
        return sum(xs) / len(xs), sum(ys) / len(ys)


@dataclass(frozen=True)
class ElevatorDesc:
    """An elevator: name, its regions (one per floor) and the travel delay [s]."""

    name: str
    regions: tuple[str, ...]
    delay: float = 0.0


@dataclass(frozen=True)
class BuildingDesc:
    """The known building description: regions and elevators."""

    regions: tuple[RegionDesc, ...]
    elevators: tuple[ElevatorDesc, ...] = ()

    def region_at(self, floor: int, x: float, y: float) -> RegionDesc | None:
        """The region on ``floor`` containing (x, y), or None."""
        for r in self.regions:
            if r.floor == floor and r.contains(x, y):
                return r
        return None


@dataclass(frozen=True)
class DoorConfig:
    """Patterns of walls, doors and passages.

    Attributes:
        min_wall_length: Shortest map line taken as a wall [m].
        door_width: (min, max) clear width of a door [m].
        passage_width: (min, max) width of an open passage [m] (min should be door max).
        max_angle: Largest direction difference of two collinear wall lines [rad].
        max_offset: Largest lateral offset between them [m].
        probe: Distance from the gap centre, on either side, at which the regions are looked up [m].
        speed: Travel speed for edge costs [m/s].
    """

    min_wall_length: float = 0.3
    door_width: tuple[float, float] = (0.6, 1.3)
    passage_width: tuple[float, float] = (1.3, 2.5)
    max_angle: float = math.radians(3.0)
    max_offset: float = 0.08
    probe: float = 0.4
    speed: float = 0.5

    def __post_init__(self) -> None:
        for name in ("min_wall_length", "max_angle", "max_offset", "probe", "speed"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v > 0.0):
                raise InvalidInput(f"DoorConfig.{name}={v!r} is invalid; valid: finite and > 0")
        for name in ("door_width", "passage_width"):
            lo, hi = getattr(self, name)
            if not (0.0 < lo < hi and math.isfinite(hi)):
                raise InvalidInput(f"DoorConfig.{name}={(lo, hi)!r} is invalid; valid: 0 < min < max [m]")


@dataclass(frozen=True)
class GapCandidate:
    """A gap between two collinear wall lines.

    Attributes:
        position: Gap centre (x, y) [m].
        width: Gap width [m].
        angle: Direction of the wall [rad].
        kind: "door" or "passage".
        lines: Indices of the two wall lines in the input.
        regions: Names of the regions on either side ("" if none found).
    """

    position: tuple[float, float]
    width: float
    angle: float
    kind: str
    lines: tuple[int, int]
    regions: tuple[str, str] = ("", "")


def find_walls(lines, cfg: DoorConfig | None = None) -> np.ndarray:
    """Indices of the lines that are walls (length >= min_wall_length)."""
    cfg = cfg or DoorConfig()
    a = segments_array(lines)
    return np.flatnonzero(np.hypot(a[:, 2] - a[:, 0], a[:, 3] - a[:, 1]) >= cfg.min_wall_length)


def find_gaps(lines, cfg: DoorConfig | None = None) -> list[GapCandidate]:
    """Gaps of door or passage width between collinear wall lines.

    For each wall i and each of its two ends, the nearest collinear wall j beyond
    that end (along i's direction) is sought; the gap runs from that end of i to
    the facing end of j and counts only if no other collinear wall covers any part
    of it. Both ends are searched because the direction in which a map line is
    stored is arbitrary (two walls beside a door may point away from each other);
    each pair of walls gives at most one gap.

    Args:
        lines: LineSegments or an (S, 4) array [m].
        cfg: Patterns.

    Returns:
        Candidates (regions still empty), sorted by position.
    """
    cfg = cfg or DoorConfig()
    a = segments_array(lines)
    walls = find_walls(a, cfg)
    out: list[GapCandidate] = []
    pairs: set[frozenset] = set()
    lo, hi = cfg.door_width[0], cfg.passage_width[1]
    others = a[walls]
    d = others[:, 2:] - others[:, :2]
    others_ang = np.arctan2(d[:, 1], d[:, 0])
    # first beyond the stored end of every wall, then beyond its start
    for backwards in (False, True):
        for ii, i in enumerate(walls):
            p, q = (a[i, 2:], a[i, :2]) if backwards else (a[i, :2], a[i, 2:])
            L = float(np.hypot(*(q - p)))
            u = (q - p) / L
            n = np.array([-u[1], u[0]])
            t1 = (others[:, :2] - p) @ u
            t2 = (others[:, 2:] - p) @ u
            o1 = (others[:, :2] - p) @ n
            o2 = (others[:, 2:] - p) @ n
            ang = np.abs((others_ang - math.atan2(u[1], u[0]) + math.pi / 2) % math.pi - math.pi / 2)
            col = (ang <= cfg.max_angle) & (np.maximum(np.abs(o1), np.abs(o2)) <= cfg.max_offset)
            tmin, tmax = np.minimum(t1, t2), np.maximum(t1, t2)
            # walls j that start after the end of i (t = L)
            cand = np.flatnonzero(col & (tmin > L))
            if cand.size == 0:
                continue
            k = cand[np.argmin(tmin[cand])]
            pair = frozenset((int(i), int(walls[k])))
            if pair in pairs:
                continue
            start = tmin[k]
            # no collinear wall may cover any part of (L, start)
            blocked = col & (tmax > L + 1e-6) & (tmin < start - 1e-6)
            blocked[ii] = False
            blocked[k] = False
            if blocked.any():
                continue
            width = float(start - L)
            if not lo <= width <= hi:
                continue
            pairs.add(pair)
            centre = p + u * (L + 0.5 * width)
            kind = "door" if width <= cfg.door_width[1] else "passage"
            out.append(GapCandidate((float(centre[0]), float(centre[1])), width,
                                    float(math.atan2(u[1], u[0])), kind, (int(i), int(walls[k]))))
    return sorted(out, key=lambda g: g.position)


def topology_from_lines(lines, building: BuildingDesc, floor: int,
                        cfg: DoorConfig | None = None) -> tuple[TopologicalMap, list[GapCandidate]]:
    """Build the topological map of one floor from the line map and the building description.

    Nodes: the regions of ``floor`` (rooms, corridors, elevators) and, for each
    elevator serving the floor, its regions on the other floors. Edges: one per
    region pair joined by a door or passage gap (type "door" or "passage", cost
    centre-to-gap-to-centre distance / speed [s]); "elevator" edges between the
    regions of each elevator (cost its delay [s]).

    Returns:
        (map, gaps): the map and the accepted gaps (with their regions).
    """
    cfg = cfg or DoorConfig()
    topo = TopologicalMap()
    regions = {r.name: r for r in building.regions}
    on_floor = [r for r in building.regions if r.floor == floor]
    if not on_floor:
        raise InvalidInput(f"the building description has no region on floor {floor}; floors: "
                           f"{sorted({r.floor for r in building.regions})}")

    def add_node(r: RegionDesc) -> None:
        if r.name not in topo.nodes:
            x, y = r.centre
            topo.add_node(TopoNode(r.name, r.kind, r.floor, x, y))

    for r in on_floor:
        add_node(r)
    accepted: list[GapCandidate] = []
    seen: dict[tuple[str, str], GapCandidate] = {}
    for g in find_gaps(lines, cfg):
        nx, ny = -math.sin(g.angle), math.cos(g.angle)
        x, y = g.position
        ra = building.region_at(floor, x + cfg.probe * nx, y + cfg.probe * ny)
        rb = building.region_at(floor, x - cfg.probe * nx, y - cfg.probe * ny)
        if ra is None or rb is None or ra.name == rb.name:
            continue
        pair = tuple(sorted((ra.name, rb.name)))
        if any(math.hypot(x - o.position[0], y - o.position[1]) < 0.3 for o in accepted):
            continue  # the same opening found from another pair of wall lines
        gap = GapCandidate(g.position, g.width, g.angle, g.kind, g.lines, pair)
        accepted.append(gap)
        if pair in seen:
            continue
        seen[pair] = gap
        ca, cb = regions[pair[0]].centre, regions[pair[1]].centre
        dist = math.hypot(x - ca[0], y - ca[1]) + math.hypot(x - cb[0], y - cb[1])
        name = f"{g.kind}_{pair[0]}_{pair[1]}"
        topo.add_edge(TopoEdge(pair[0], pair[1], g.kind, dist / cfg.speed, name, (x, y), g.width))
    for e in building.elevators:
        here = [n for n in e.regions if n in topo.nodes]
        if not here:
            continue
        for n in e.regions:
            if n in regions:
                add_node(regions[n])
        members = [n for n in e.regions if n in regions]
        for i, a_ in enumerate(members):
            for b_ in members[i + 1:]:
                topo.add_edge(TopoEdge(a_, b_, "elevator", float(e.delay), e.name))
    return topo, accepted


@dataclass(frozen=True)
class DoorComparison:
    """Doors found against true doors.

    Attributes:
        precision: Matched found doors / found doors [1] (1 if none found).
        recall: Matched true doors / true doors [1] (1 if there are none).
        matched: (found index, true name, distance [m]) per match.
        false_positives: Indices of unmatched found doors.
        missed: Names of unmatched true doors.
        regions_correct: Fraction of matches whose region pair is also right [1].
    """

    precision: float
    recall: float
    matched: tuple[tuple[int, str, float], ...] = ()
    false_positives: tuple[int, ...] = ()
    missed: tuple[str, ...] = ()
    regions_correct: float = 1.0


def compare_doors(found: list[GapCandidate], true_doors, tolerance: float = 0.5) -> DoorComparison:
    """Precision and recall of doors found (greedy matching by centre distance).

    Args:
        found: Accepted gaps (doors and passages).
        true_doors: Items with ``name``, ``position`` (x, y) [m] and ``regions`` (a, b).
        tolerance: Largest centre distance of a match [m].
    """
    pairs = []
    for i, g in enumerate(found):
        for t in true_doors:
            d = math.hypot(g.position[0] - t.position[0], g.position[1] - t.position[1])
            if d <= tolerance:
                pairs.append((d, i, t))
    pairs.sort(key=lambda p: p[0])
    used_f, used_t, matched, right = set(), set(), [], 0
    for d, i, t in pairs:
        if i in used_f or t.name in used_t:
            continue
        used_f.add(i)
        used_t.add(t.name)
        matched.append((i, t.name, d))
        right += tuple(sorted(found[i].regions)) == tuple(sorted(t.regions))
    n_true = len(list(true_doors))
    prec = len(matched) / len(found) if found else 1.0
    rec = len(matched) / n_true if n_true else 1.0
    return DoorComparison(prec, rec, tuple(matched),
                          tuple(i for i in range(len(found)) if i not in used_f),
                          tuple(t.name for t in true_doors if t.name not in used_t),
                          right / len(matched) if matched else 1.0)
