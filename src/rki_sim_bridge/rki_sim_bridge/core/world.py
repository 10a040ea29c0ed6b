"""World model of the mobile-robot simulator and its YAML loader.

The world is a polygonal, multi-floor building as the lecture describes its
three levels of world models (Lecture 2.3, Umweltkarten und Kartenaufbau):
the *geometric* model (walls and obstacles as polygons/segments), the
*topological* model (named regions joined by doors and elevators) and the
*semantic* model (objects such as "Paul's table" standing in a room).
Artificial landmarks serve the position fixes of Lecture 2.1,
Positionsbestimmung; obstacles flagged as unmapped are present in the
simulation but not in the map, for the obstacle avoidance of Lecture 2.1,
Hinderniserkennung und -vermeidung.

The file format is documented in ``WORLD_FORMAT.md`` next to the package.
All loaded types are frozen dataclasses; per-floor segment arrays for the
sensors are built once and cached (:meth:`World.geometry`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cached_property
from importlib import resources
from pathlib import Path
from typing import Any, Iterable, Mapping

import numpy as np
import yaml

from .errors import WorldFormatError
from .geometry import (Pose2D, point_in_polygon, polygon_centroid, polygon_edges,
                       polygon_problem, polyline_edges)

__all__ = [
    "REGION_KINDS",
    "Wall",
    "Obstacle",
    "Region",
    "Door",
    "Landmark",
    "SemanticObject",
    "Elevator",
    "Floor",
    "FloorGeometry",
    "World",
    "load_world",
    "world_from_dict",
    "world_path",
    "available_worlds",
]

REGION_KINDS: tuple[str, ...] = ("room", "corridor", "elevator")
"""Admissible values of ``regions[i].type``."""

Point = tuple[float, float]


@dataclass(frozen=True)
class Floor:
    """One storey of the building.

    Attributes:
        number: Floor number (any integer, e.g. 1 and 2).
        name: Human-readable name.
    """

    number: int
    name: str


@dataclass(frozen=True)
class Wall:
    """A wall as an open polyline or a closed polygon of zero thickness.

    Attributes:
        name: Optional name ("" if none).
        floor: Floor number.
        points: Vertices [m].
        closed: Whether the last vertex connects back to the first.
        glass: Glass pane: invisible to the laser, echoes the sonar, stops the robot.
        entry: Position in the file, e.g. ``"walls[3]"`` (for diagnostics).
    """

    name: str
    floor: int
    points: tuple[Point, ...]
    closed: bool = False
    glass: bool = False
    entry: str = ""

    def segments(self) -> np.ndarray:
        """Segments of this wall, shape (S, 4) [m]."""
        v = np.asarray(self.points, dtype=float)
        return polygon_edges(v) if self.closed else polyline_edges(v)


@dataclass(frozen=True)
class Obstacle:
    """A solid polygonal obstacle (furniture, pillar, box).

    Attributes:
        name: Unique name among obstacles.
        floor: Floor number.
        polygon: Vertices [m].
        mapped: False for ``unmapped_obstacles`` (in the simulation, not in the map).
        entry: Position in the file, e.g. ``"unmapped_obstacles[0]"``.
    """

    name: str
    floor: int
    polygon: tuple[Point, ...]
    mapped: bool = True
    entry: str = ""

    def segments(self) -> np.ndarray:
        """Boundary segments, shape (N, 4) [m]."""
        return polygon_edges(np.asarray(self.polygon, dtype=float))


@dataclass(frozen=True)
class Region:
    """A named free-space region: a node of the topological map (Lecture 2.3).

    Attributes:
        name: Unique region name, e.g. ``"Room23"``.
        kind: One of :data:`REGION_KINDS`.
        floor: Floor number.
        polygon: Vertices [m].
    """

    name: str
    kind: str
    floor: int
    polygon: tuple[Point, ...]

    @cached_property
    def bbox(self) -> tuple[float, float, float, float]:
        """Axis-aligned bounding box (xmin, ymin, xmax, ymax) [m]."""
        xs = [p[0] for p in self.polygon]
        ys = [p[1] for p in self.polygon]
        return min(xs), min(ys), max(xs), max(ys)

    def contains(self, x: float, y: float) -> bool:
        """Whether the point (x, y) [m] lies inside the region polygon."""
        x0, y0, x1, y1 = self.bbox
        if x < x0 or x > x1 or y < y0 or y > y1:
            return False
        return point_in_polygon(x, y, self.polygon)

    @property
    def centroid(self) -> Point:
        """Area centroid (x, y) [m]."""
        return polygon_centroid(np.asarray(self.polygon, dtype=float))


@dataclass(frozen=True)
class Door:
    """A doorway: an edge of the topological map between two regions.

    Attributes:
        name: Unique door name.
        regions: The two region names it joins.
        floor: Floor number (that of both regions).
        position: Centre of the opening (x, y) [m].
        width: Clear width of the opening [m].
    """

    name: str
    regions: tuple[str, str]
    floor: int
    position: Point
    width: float


@dataclass(frozen=True)
class Landmark:
    """An artificial landmark (Lecture 2.1, Positionsbestimmung).

    Attributes:
        id: Unique integer id.
        floor: Floor number.
        x: Position x [m].
        y: Position y [m].
    """

    id: int
    floor: int
    x: float
    y: float


@dataclass(frozen=True)
class SemanticObject:
    """A semantically described object ("In Raum 2 steht Paul's Tisch", Lecture 2.3).

    Attributes:
        name: Unique object name, e.g. ``"Paul's table"``.
        kind: Free-form class, e.g. ``"table"``.
        region: Name of the region it stands in.
        floor: Floor number (that of the region).
        pose: Pose of the object [m, rad].
        obstacle: Name of the obstacle that is its geometry, or "" if none.
    """

    name: str
    kind: str
    region: str
    floor: int
    pose: Pose2D
    obstacle: str = ""


@dataclass(frozen=True)
class Elevator:
    """An elevator joining one elevator region per floor.

    Attributes:
        name: Unique elevator name.
        regions: Names of its regions (type ``elevator``), one per floor.
        floors: Floor of each region, same order.
        delay: Travel time from request to arrival [s].
    """

    name: str
    regions: tuple[str, ...]
    floors: tuple[int, ...]
    delay: float

    def region_on(self, floor: int) -> str | None:
        """Name of this elevator's region on ``floor``, or None if it does not serve it."""
        for name, f in zip(self.regions, self.floors):
            if f == floor:
                return name
        return None


@dataclass(frozen=True)
class FloorGeometry:
    """Segment arrays of one floor, built once for the sensors and the collision check.

    Attributes:
        floor: Floor number.
        segments: All segments (walls, obstacles, unmapped obstacles), shape (S, 4) [m].
        glass: True where the segment is glass, shape (S,).
        mapped: True where the segment belongs to the map (not an unmapped obstacle), shape (S,).
        labels: Source entry of each segment, e.g. ``"walls[3]"``, length S.
        opaque: Segments visible to the laser (non-glass), shape (S_o, 4) [m].
    """

    floor: int
    segments: np.ndarray
    glass: np.ndarray
    mapped: np.ndarray
    labels: tuple[str, ...]
    opaque: np.ndarray = field(repr=False, default_factory=lambda: np.zeros((0, 4)))

    @property
    def map_segments(self) -> np.ndarray:
        """Segments that belong to the map (walls incl. glass, mapped obstacles), (M, 4) [m]."""
        return self.segments[self.mapped]


@dataclass(frozen=True)
class World:
    """A loaded, validated world.

    Attributes:
        name: World name.
        description: Free text.
        source: File the world was read from (``"<dict>"`` if built in memory).
        floors: Floors of the building.
        walls: Walls.
        obstacles: Mapped obstacles.
        unmapped_obstacles: Obstacles absent from the map.
        regions: Regions (rooms, corridors, elevators).
        doors: Doors.
        landmarks: Artificial landmarks.
        objects: Semantic objects.
        elevators: Elevators.
        start_floor: Default start floor of the robot.
        start_pose: Default start pose of the robot [m, rad].
    """

    name: str
    description: str
    source: str
    floors: tuple[Floor, ...]
    walls: tuple[Wall, ...]
    obstacles: tuple[Obstacle, ...]
    unmapped_obstacles: tuple[Obstacle, ...]
    regions: tuple[Region, ...]
    doors: tuple[Door, ...]
    landmarks: tuple[Landmark, ...]
    objects: tuple[SemanticObject, ...]
    elevators: tuple[Elevator, ...]
    start_floor: int
    start_pose: Pose2D
    _cache: dict = field(default_factory=dict, repr=False, compare=False)

    @property
    def floor_numbers(self) -> tuple[int, ...]:
        """Numbers of all floors, in file order."""
        return tuple(f.number for f in self.floors)

    def region(self, name: str) -> Region:
        """Region by name.

        Raises:
            KeyError: If there is no such region (the message lists the valid names).
        """
        for r in self.regions:
            if r.name == name:
                return r
        raise KeyError(f"no region {name!r}; valid: {[r.name for r in self.regions]}")

    def regions_on(self, floor: int) -> tuple[Region, ...]:
        """Regions on ``floor``."""
        return tuple(r for r in self.regions if r.floor == floor)

    def region_at(self, floor: int, x: float, y: float) -> Region | None:
        """The region containing (x, y) [m] on ``floor``, or None (e.g. inside a wall)."""
        for r in self.regions:
            if r.floor == floor and r.contains(x, y):
                return r
        return None

    def elevator_with_region(self, region_name: str) -> Elevator | None:
        """The elevator one of whose regions is ``region_name``, or None."""
        for e in self.elevators:
            if region_name in e.regions:
                return e
        return None

    def geometry(self, floor: int) -> FloorGeometry:
        """Cached segment arrays of ``floor`` (read-only numpy arrays).

        Raises:
            KeyError: If the floor does not exist.
        """
        if floor not in self.floor_numbers:
            raise KeyError(f"no floor {floor}; valid: {list(self.floor_numbers)}")
        geo = self._cache.get(floor)
        if geo is None:
            geo = _build_geometry(self, floor)
            self._cache[floor] = geo
        return geo


def _build_geometry(world: World, floor: int) -> FloorGeometry:
    segs: list[np.ndarray] = []
    glass: list[np.ndarray] = []
    mapped: list[np.ndarray] = []
    labels: list[str] = []
    for w in world.walls:
        if w.floor != floor:
            continue
        s = w.segments()
        segs.append(s)
        glass.append(np.full(len(s), w.glass))
        mapped.append(np.ones(len(s), dtype=bool))
        labels += [w.entry] * len(s)
    for o in world.obstacles + world.unmapped_obstacles:
        if o.floor != floor:
            continue
        s = o.segments()
        segs.append(s)
        glass.append(np.zeros(len(s), dtype=bool))
        mapped.append(np.full(len(s), o.mapped))
        labels += [o.entry] * len(s)
    seg = np.vstack(segs) if segs else np.zeros((0, 4))
    gl = np.concatenate(glass) if glass else np.zeros(0, dtype=bool)
    mp = np.concatenate(mapped) if mapped else np.zeros(0, dtype=bool)
    opaque = np.ascontiguousarray(seg[~gl])
    for a in (seg, gl, mp, opaque):
        a.setflags(write=False)
    return FloorGeometry(floor=floor, segments=seg, glass=gl, mapped=mp,
                         labels=tuple(labels), opaque=opaque)


# ----------------------------------------------------------------------------------------
# Loader
# ----------------------------------------------------------------------------------------

_TOP_KEYS = {"format", "version", "name", "description", "floors", "walls", "obstacles",
             "unmapped_obstacles", "regions", "doors", "landmarks", "objects", "elevators",
             "start"}


class _Reader:
    """Typed access to YAML values that raises :class:`WorldFormatError` with the entry path."""

    def __init__(self, source: str) -> None:
        self.source = source

    def fail(self, entry: str, problem: str) -> WorldFormatError:
        return WorldFormatError(self.source, entry, problem)

    def mapping(self, value: Any, entry: str, required: Iterable[str],
                optional: Iterable[str]) -> Mapping[str, Any]:
        if not isinstance(value, Mapping):
            raise self.fail(entry, f"expected a mapping, got {type(value).__name__}")
        req, opt = list(required), list(optional)
        for k in value:
            if k not in req and k not in opt:
                raise self.fail(entry, f"unknown key {k!r} (valid keys: {', '.join(req + opt)})")
        for k in req:
            if k not in value:
                raise self.fail(entry, f"missing key {k!r}")
        return value

    def seq(self, value: Any, entry: str) -> list[Any]:
        if value is None:
            return []
        if not isinstance(value, list):
            raise self.fail(entry, f"expected a list, got {type(value).__name__}")
        return value

    def number(self, value: Any, entry: str, positive: bool = False,
               non_negative: bool = False) -> float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise self.fail(entry, f"expected a number, got {value!r}")
        v = float(value)
        if not math.isfinite(v):
            raise self.fail(entry, f"non-finite number {value!r}")
        if positive and v <= 0.0:
            raise self.fail(entry, f"must be > 0, got {v}")
        if non_negative and v < 0.0:
            raise self.fail(entry, f"must be >= 0, got {v}")
        return v

    def integer(self, value: Any, entry: str) -> int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise self.fail(entry, f"expected an integer, got {value!r}")
        return int(value)

    def string(self, value: Any, entry: str) -> str:
        if not isinstance(value, str) or not value.strip():
            raise self.fail(entry, f"expected a non-empty string, got {value!r}")
        return value

    def boolean(self, value: Any, entry: str) -> bool:
        if not isinstance(value, bool):
            raise self.fail(entry, f"expected true or false, got {value!r}")
        return value

    def point(self, value: Any, entry: str) -> Point:
        if not isinstance(value, list) or len(value) != 2:
            raise self.fail(entry, f"expected a point [x, y], got {value!r}")
        return (self.number(value[0], f"{entry}[0]"), self.number(value[1], f"{entry}[1]"))

    def pose(self, value: Any, entry: str) -> Pose2D:
        if not isinstance(value, list) or len(value) != 3:
            raise self.fail(entry, f"expected a pose [x, y, yaw], got {value!r}")
        x, y, th = (self.number(v, f"{entry}[{i}]") for i, v in enumerate(value))
        return Pose2D(x, y, th)

    def points(self, value: Any, entry: str) -> tuple[Point, ...]:
        seq = self.seq(value, entry)
        return tuple(self.point(p, f"{entry}[{i}]") for i, p in enumerate(seq))

    def shape(self, d: Mapping[str, Any], entry: str) -> tuple[Point, ...]:
        """Polygon from exactly one of ``polygon``, ``rect`` or ``box``; validated as simple."""
        given = [k for k in ("polygon", "rect", "box") if k in d]
        if len(given) != 1:
            raise self.fail(entry, "needs exactly one of 'polygon', 'rect', 'box'"
                            + (f" (got {given})" if given else ""))
        key = given[0]
        if key == "polygon":
            poly = self.points(d["polygon"], f"{entry}.polygon")
        elif key == "rect":
            r = d["rect"]
            if not isinstance(r, list) or len(r) != 4:
                raise self.fail(f"{entry}.rect", f"expected [xmin, ymin, xmax, ymax], got {r!r}")
            x0, y0, x1, y1 = (self.number(v, f"{entry}.rect[{i}]") for i, v in enumerate(r))
            if x1 <= x0 or y1 <= y0:
                raise self.fail(f"{entry}.rect", f"degenerate rectangle: need xmin < xmax and "
                                f"ymin < ymax, got {r!r}")
            poly = ((x0, y0), (x1, y0), (x1, y1), (x0, y1))
        else:
            b = self.mapping(d["box"], f"{entry}.box", ["center", "size"], ["yaw"])
            cx, cy = self.point(b["center"], f"{entry}.box.center")
            w, h = self.point(b["size"], f"{entry}.box.size")
            if w <= 0 or h <= 0:
                raise self.fail(f"{entry}.box.size", f"sizes must be > 0, got {[w, h]}")
            yaw = self.number(b.get("yaw", 0.0), f"{entry}.box.yaw")
            c, s = math.cos(yaw), math.sin(yaw)
            poly = tuple((cx + c * px - s * py, cy + s * px + c * py)
                         for px, py in ((-w / 2, -h / 2), (w / 2, -h / 2), (w / 2, h / 2),
                                        (-w / 2, h / 2)))
            key = "box"
        problem = polygon_problem(np.asarray(poly), closed=True)
        if problem:
            raise self.fail(f"{entry}.{key}", problem)
        return poly


def _unique(reader: _Reader, seen: dict[str, str], name: str, entry: str, what: str) -> None:
    if name in seen:
        raise reader.fail(entry, f"duplicate {what} name {name!r} (first used in {seen[name]})")
    seen[name] = entry


def world_from_dict(data: Any, source: str = "<dict>") -> World:
    """Build and validate a :class:`World` from parsed YAML.

    Args:
        data: The parsed document (a mapping).
        source: Name used in error messages (normally the file path).

    Returns:
        The validated world.

    Raises:
        WorldFormatError: On any structural or referential error; the message names
            ``source``, the entry (e.g. ``doors[2].regions[1]``) and the problem.
    """
    rd = _Reader(source)
    top = rd.mapping(data, "<top>", ["name", "floors", "regions"], _TOP_KEYS - {"name", "floors",
                                                                                 "regions"})
    if "format" in top and top["format"] != "rki_world":
        raise rd.fail("format", f"expected 'rki_world', got {top['format']!r}")
    if "version" in top and top["version"] != 1:
        raise rd.fail("version", f"unsupported version {top['version']!r} (supported: 1)")
    name = rd.string(top["name"], "name")
    description = str(top.get("description", "") or "")

    floors: list[Floor] = []
    floor_nums: set[int] = set()
    for i, f in enumerate(rd.seq(top["floors"], "floors")):
        e = f"floors[{i}]"
        f = rd.mapping(f, e, ["number"], ["name"])
        num = rd.integer(f["number"], f"{e}.number")
        if num in floor_nums:
            raise rd.fail(f"{e}.number", f"duplicate floor number {num}")
        floor_nums.add(num)
        floors.append(Floor(num, str(f.get("name", f"floor {num}"))))
    if not floors:
        raise rd.fail("floors", "at least one floor is required")

    def floor_of(value: Any, entry: str) -> int:
        num = rd.integer(value, entry)
        if num not in floor_nums:
            raise rd.fail(entry, f"unknown floor {num} (declared floors: {sorted(floor_nums)})")
        return num

    walls: list[Wall] = []
    wall_names: dict[str, str] = {}
    for i, w in enumerate(rd.seq(top.get("walls"), "walls")):
        e = f"walls[{i}]"
        w = rd.mapping(w, e, ["floor", "points"], ["name", "closed", "glass"])
        wname = str(w.get("name", "") or "")
        if wname:
            _unique(rd, wall_names, wname, e, "wall")
        closed = rd.boolean(w.get("closed", False), f"{e}.closed")
        pts = rd.points(w["points"], f"{e}.points")
        problem = polygon_problem(np.asarray(pts).reshape(-1, 2), closed=closed)
        if problem:
            raise rd.fail(f"{e}.points", problem)
        walls.append(Wall(wname, floor_of(w["floor"], f"{e}.floor"), pts, closed,
                          rd.boolean(w.get("glass", False), f"{e}.glass"), e))

    obstacle_names: dict[str, str] = {}

    def read_obstacles(key: str, mapped: bool) -> list[Obstacle]:
        out = []
        for i, o in enumerate(rd.seq(top.get(key), key)):
            e = f"{key}[{i}]"
            o = rd.mapping(o, e, ["name", "floor"], ["polygon", "rect", "box"])
            oname = rd.string(o["name"], f"{e}.name")
            _unique(rd, obstacle_names, oname, f"{e}.name", "obstacle")
            out.append(Obstacle(oname, floor_of(o["floor"], f"{e}.floor"), rd.shape(o, e),
                                mapped, e))
        return out

    obstacles = read_obstacles("obstacles", True)
    unmapped = read_obstacles("unmapped_obstacles", False)

    regions: list[Region] = []
    region_names: dict[str, str] = {}
    for i, r in enumerate(rd.seq(top["regions"], "regions")):
        e = f"regions[{i}]"
        r = rd.mapping(r, e, ["name", "type", "floor"], ["polygon", "rect", "box"])
        rname = rd.string(r["name"], f"{e}.name")
        _unique(rd, region_names, rname, f"{e}.name", "region")
        kind = rd.string(r["type"], f"{e}.type")
        if kind not in REGION_KINDS:
            raise rd.fail(f"{e}.type", f"unknown region type {kind!r} (valid: "
                          f"{', '.join(REGION_KINDS)})")
        regions.append(Region(rname, kind, floor_of(r["floor"], f"{e}.floor"), rd.shape(r, e)))
    if not regions:
        raise rd.fail("regions", "at least one region is required")
    by_name = {r.name: r for r in regions}

    def region_ref(value: Any, entry: str) -> Region:
        rname = rd.string(value, entry)
        if rname not in by_name:
            raise rd.fail(entry, f"unknown region {rname!r} (known: {', '.join(by_name)})")
        return by_name[rname]

    doors: list[Door] = []
    door_names: dict[str, str] = {}
    for i, d in enumerate(rd.seq(top.get("doors"), "doors")):
        e = f"doors[{i}]"
        d = rd.mapping(d, e, ["name", "regions", "position", "width"], [])
        dname = rd.string(d["name"], f"{e}.name")
        _unique(rd, door_names, dname, f"{e}.name", "door")
        refs = d["regions"]
        if not isinstance(refs, list) or len(refs) != 2:
            raise rd.fail(f"{e}.regions", f"expected two region names, got {refs!r}")
        ra = region_ref(refs[0], f"{e}.regions[0]")
        rb = region_ref(refs[1], f"{e}.regions[1]")
        if ra.name == rb.name:
            raise rd.fail(f"{e}.regions", f"a door must join two different regions, got "
                          f"{ra.name!r} twice")
        if ra.floor != rb.floor:
            raise rd.fail(f"{e}.regions", f"regions {ra.name!r} (floor {ra.floor}) and "
                          f"{rb.name!r} (floor {rb.floor}) are on different floors; floors "
                          "are joined by elevators, not doors")
        doors.append(Door(dname, (ra.name, rb.name), ra.floor,
                          rd.point(d["position"], f"{e}.position"),
                          rd.number(d["width"], f"{e}.width", positive=True)))

    landmarks: list[Landmark] = []
    lm_ids: dict[int, str] = {}
    for i, lm in enumerate(rd.seq(top.get("landmarks"), "landmarks")):
        e = f"landmarks[{i}]"
        lm = rd.mapping(lm, e, ["id", "floor", "x", "y"], [])
        lid = rd.integer(lm["id"], f"{e}.id")
        if lid in lm_ids:
            raise rd.fail(f"{e}.id", f"duplicate landmark id {lid} (first used in {lm_ids[lid]})")
        lm_ids[lid] = e
        landmarks.append(Landmark(lid, floor_of(lm["floor"], f"{e}.floor"),
                                  rd.number(lm["x"], f"{e}.x"), rd.number(lm["y"], f"{e}.y")))

    objects: list[SemanticObject] = []
    object_names: dict[str, str] = {}
    all_obstacles = {o.name: o for o in obstacles + unmapped}
    for i, ob in enumerate(rd.seq(top.get("objects"), "objects")):
        e = f"objects[{i}]"
        ob = rd.mapping(ob, e, ["name", "kind", "region", "pose"], ["obstacle"])
        oname = rd.string(ob["name"], f"{e}.name")
        _unique(rd, object_names, oname, f"{e}.name", "object")
        reg = region_ref(ob["region"], f"{e}.region")
        obst = ""
        if "obstacle" in ob:
            obst = rd.string(ob["obstacle"], f"{e}.obstacle")
            if obst not in all_obstacles:
                raise rd.fail(f"{e}.obstacle", f"unknown obstacle {obst!r} (known: "
                              f"{', '.join(all_obstacles) or 'none'})")
            if all_obstacles[obst].floor != reg.floor:
                raise rd.fail(f"{e}.obstacle", f"obstacle {obst!r} is on floor "
                              f"{all_obstacles[obst].floor}, region {reg.name!r} on {reg.floor}")
        objects.append(SemanticObject(oname, rd.string(ob["kind"], f"{e}.kind"), reg.name,
                                      reg.floor, rd.pose(ob["pose"], f"{e}.pose"), obst))

    elevators: list[Elevator] = []
    elevator_names: dict[str, str] = {}
    served: dict[str, str] = {}
    for i, el in enumerate(rd.seq(top.get("elevators"), "elevators")):
        e = f"elevators[{i}]"
        el = rd.mapping(el, e, ["name", "regions", "delay"], [])
        ename = rd.string(el["name"], f"{e}.name")
        _unique(rd, elevator_names, ename, f"{e}.name", "elevator")
        refs = rd.seq(el["regions"], f"{e}.regions")
        if len(refs) < 2:
            raise rd.fail(f"{e}.regions", f"an elevator needs regions on at least two floors, "
                          f"got {refs!r}")
        regs = [region_ref(v, f"{e}.regions[{j}]") for j, v in enumerate(refs)]
        for j, reg in enumerate(regs):
            if reg.kind != "elevator":
                raise rd.fail(f"{e}.regions[{j}]", f"region {reg.name!r} has type {reg.kind!r}, "
                              "expected 'elevator'")
            if reg.name in served:
                raise rd.fail(f"{e}.regions[{j}]", f"region {reg.name!r} already belongs to "
                              f"{served[reg.name]}")
            served[reg.name] = e
        fl = [reg.floor for reg in regs]
        if len(set(fl)) != len(fl):
            raise rd.fail(f"{e}.regions", f"two regions on the same floor (floors {fl})")
        elevators.append(Elevator(ename, tuple(r.name for r in regs), tuple(fl),
                                  rd.number(el["delay"], f"{e}.delay", non_negative=True)))

    if "start" in top:
        st = rd.mapping(top["start"], "start", ["region", "pose"], [])
        sreg = region_ref(st["region"], "start.region")
        start_pose = rd.pose(st["pose"], "start.pose")
        if not sreg.contains(start_pose.x, start_pose.y):
            raise rd.fail("start.pose", f"({start_pose.x}, {start_pose.y}) is not inside "
                          f"region {sreg.name!r}")
        start_floor = sreg.floor
    else:
        cx, cy = regions[0].centroid
        start_pose, start_floor = Pose2D(cx, cy, 0.0), regions[0].floor

    return World(name=name, description=description, source=source, floors=tuple(floors),
                 walls=tuple(walls), obstacles=tuple(obstacles),
                 unmapped_obstacles=tuple(unmapped), regions=tuple(regions), doors=tuple(doors),
                 landmarks=tuple(landmarks), objects=tuple(objects),
                 elevators=tuple(elevators), start_floor=start_floor, start_pose=start_pose)


def world_path(name: str) -> Path:
    """Path of a world file shipped with the package.

    Args:
        name: World name without extension, e.g. ``"lecture_building"``.

    Returns:
        Path to ``rki_sim_bridge/worlds/<name>.yaml``.

    Raises:
        FileNotFoundError: If no such world ships (the message lists the available ones).
    """
    base = Path(str(resources.files("rki_sim_bridge") / "worlds"))
    p = base / f"{name}.yaml"
    if not p.is_file():
        raise FileNotFoundError(f"no shipped world {name!r}; available: {available_worlds()}")
    return p


def available_worlds() -> list[str]:
    """Names of the world files shipped with the package."""
    base = Path(str(resources.files("rki_sim_bridge") / "worlds"))
    return sorted(p.stem for p in base.glob("*.yaml"))


def load_world(path: str | Path) -> World:
    """Load and validate a world YAML file.

    Args:
        path: A file path, or the name of a shipped world (e.g. ``"lecture_building"``).

    Returns:
        The validated world.

    Raises:
        WorldFormatError: If the file is missing, unreadable, not valid YAML or violates
            the format.
    """
    p = Path(path)
    if not p.suffix and not p.exists():
        p = world_path(str(path))
    try:
        text = p.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise WorldFormatError(str(p), "<file>", f"cannot be read ({exc.__class__.__name__}: {exc}); "
                               f"shipped worlds: {', '.join(available_worlds())}") from exc
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise WorldFormatError(str(p), "<yaml>", f"not valid YAML: {exc}") from exc
    return world_from_dict(data, str(p))
