"""World loader validation, shipped worlds and their consistency checks."""

import copy
import math
import sys
from collections import deque
from pathlib import Path

import pytest
import yaml

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from rki_sim_bridge.core import (WorldFormatError, available_worlds, check_world,  # noqa: E402
                                 load_world, world_from_dict, world_path)


def minimal():
    """Smallest valid world document: two rooms joined by a door."""
    return {
        "name": "mini", "floors": [{"number": 0}],
        "walls": [{"floor": 0, "closed": True, "points": [[0, 0], [8, 0], [8, 4], [0, 4]]},
                  {"floor": 0, "points": [[4, 0], [4, 1.55]]},
                  {"floor": 0, "points": [[4, 2.45], [4, 4]]}],
        "regions": [{"name": "A", "type": "room", "floor": 0, "rect": [0, 0, 4, 4]},
                    {"name": "B", "type": "room", "floor": 0, "rect": [4, 0, 8, 4]}],
        "doors": [{"name": "d", "regions": ["A", "B"], "position": [4, 2], "width": 0.9}],
    }


def write(tmp_path, doc):
    """Write a document to a temporary YAML file and return its path."""
    p = tmp_path / "bad_world.yaml"
    p.write_text(yaml.safe_dump(doc), encoding="utf-8")
    return p


def test_minimal_world_loads_and_is_consistent():
    """The two-room document loads and passes every consistency check."""
    w = world_from_dict(minimal())
    assert [r.name for r in w.regions] == ["A", "B"]
    assert check_world(w, robot_radius=0.25) == []


@pytest.mark.parametrize("mutate, entry, words", [
    (lambda d: d["walls"][1].pop("points"), "walls[1]", "missing key 'points'"),
    (lambda d: d["walls"][2]["points"][1].__setitem__(0, float("nan")), "walls[2].points[1][0]",
     "non-finite"),
    (lambda d: d["regions"][1].__setitem__("rect", [4, 0, 4, 4]), "regions[1].rect",
     "degenerate"),
    (lambda d: d["regions"][0].__setitem__("polygon", [[0, 0], [4, 4], [4, 0], [0, 3]]) or
     d["regions"][0].pop("rect"), "regions[0].polygon", "self-intersecting"),
    (lambda d: d["doors"][0]["regions"].__setitem__(1, "C"), "doors[0].regions[1]",
     "unknown region 'C'"),
    (lambda d: d["regions"][1].__setitem__("name", "A"), "regions[1].name",
     "duplicate region name 'A'"),
    (lambda d: d["walls"][0].__setitem__("glas", True), "walls[0]", "unknown key 'glas'"),
    (lambda d: d["regions"][0].__setitem__("type", "hall"), "regions[0].type",
     "unknown region type"),
    (lambda d: d["walls"][0].__setitem__("floor", 3), "walls[0].floor", "unknown floor 3"),
    (lambda d: d["doors"][0].__setitem__("width", -1), "doors[0].width", "must be > 0"),
])
def test_loader_error_names_file_entry_and_problem(tmp_path, mutate, entry, words):
    """Each malformed entry raises WorldFormatError naming the file, the entry and the problem."""
    doc = minimal()
    mutate(doc)
    path = write(tmp_path, doc)
    with pytest.raises(WorldFormatError) as exc:
        load_world(path)
    msg = str(exc.value)
    assert str(path) in msg and f": {entry}: " in msg and words in msg, msg
    assert exc.value.entry == entry


def test_loader_rejects_invalid_yaml_with_file_name(tmp_path):
    """A file that is not YAML fails with the file name in the message."""
    p = tmp_path / "broken.yaml"
    p.write_text("name: [unclosed\n", encoding="utf-8")
    with pytest.raises(WorldFormatError, match="broken.yaml"):
        load_world(p)


def test_elevator_must_use_elevator_regions():
    """An elevator listing a room raises an error naming the offending region entry."""
    doc = minimal()
    doc["floors"].append({"number": 1})
    doc["regions"].append({"name": "C", "type": "elevator", "floor": 1, "rect": [0, 0, 2, 2]})
    doc["elevators"] = [{"name": "e", "regions": ["A", "C"], "delay": 3}]
    with pytest.raises(WorldFormatError,
                       match=r"elevators\[0\]\.regions\[0\]: .*expected 'elevator'"):
        world_from_dict(doc)


def test_shipped_worlds_are_listed():
    """Both default worlds ship as package data."""
    assert {"lecture_building", "coverage_world"} <= set(available_worlds())


@pytest.mark.parametrize("name", ["lecture_building", "coverage_world"])
def test_shipped_world_is_consistent(name):
    """Doors sit in wall gaps of their width, regions do not overlap, all are reachable."""
    assert check_world(load_world(name), robot_radius=0.25) == []


def test_consistency_check_detects_door_gap_of_wrong_width():
    """Declaring a door 0.5 m wider than its wall gap is reported with the door's entry."""
    doc = minimal()
    doc["doors"][0]["width"] = 1.4
    issues = check_world(world_from_dict(doc))
    assert len(issues) == 1 and issues[0].startswith("doors[0] (d): wall gap is 0.900 m")


def test_consistency_check_detects_overlap_and_unreachable_region():
    """An extra region overlapping A and joined by no door gives two issues."""
    doc = minimal()
    doc["regions"].append({"name": "X", "type": "room", "floor": 0, "rect": [1, 1, 3, 3]})
    issues = check_world(world_from_dict(doc))
    assert any("overlaps" in s and "(X)" in s for s in issues)
    assert any("(X): not reachable" in s for s in issues)


def test_consistency_check_detects_door_without_gap():
    """A door drawn on a continuous wall is reported as blocked."""
    doc = minimal()
    doc["walls"][1]["points"] = [[4, 0], [4, 4]]
    doc["walls"].pop(2)
    issues = check_world(world_from_dict(doc))
    assert issues and "blocked by wall walls[1]" in issues[0]


def lecture():
    """The lecture building."""
    return load_world("lecture_building")


def test_lecture_building_has_the_route_regions():
    """Room23, Corridor22, Elevator2 (floor 2) and Corridor1, Room12 (floor 1) exist."""
    w = lecture()
    floors = {r.name: r.floor for r in w.regions}
    assert {k: floors[k] for k in ("Room23", "Corridor22", "Elevator2")} == \
        {"Room23": 2, "Corridor22": 2, "Elevator2": 2}
    assert floors["Corridor1"] == floors["Room12"] == floors["Elevator1"] == 1
    assert w.elevator_with_region("Elevator2").region_on(1) == "Elevator1"


def test_lecture_route_room23_to_room12_is_a_shortest_region_path():
    """Breadth-first search over doors and elevators gives the lecture's route (Lecture 2.3)."""
    w = lecture()
    adj = {r.name: set() for r in w.regions}
    for d in w.doors:
        adj[d.regions[0]].add(d.regions[1])
        adj[d.regions[1]].add(d.regions[0])
    for e in w.elevators:
        for a in e.regions:
            adj[a] |= set(e.regions) - {a}
    prev = {"Room23": None}
    q = deque(["Room23"])
    while q:
        n = q.popleft()
        for m in sorted(adj[n]):
            if m not in prev:
                prev[m] = n
                q.append(m)
    path, n = [], "Room12"
    while n:
        path.append(n)
        n = prev[n]
    assert path[::-1] == ["Room23", "Corridor22", "Elevator2", "Elevator1", "Corridor1", "Room12"]


def test_lecture_building_has_required_features():
    """Glass, narrow doors, unmapped obstacles, Paul's table and landmarks every few metres."""
    w = lecture()
    assert any(wall.glass for wall in w.walls)
    assert any(0.8 <= d.width <= 0.9 for d in w.doors)
    assert len(w.unmapped_obstacles) >= 2
    table = next(o for o in w.objects if o.name == "Paul's table")
    assert w.region(table.region).contains(table.pose.x, table.pose.y)
    xs = sorted(lm.x for lm in w.landmarks if lm.floor == 2 and 6.0 <= lm.y <= 8.0)
    assert max(b - a for a, b in zip(xs, xs[1:])) <= 5.0
    xmin = min(p[0] for wall in w.walls for p in wall.points)
    xmax = max(p[0] for wall in w.walls for p in wall.points)
    assert 30.0 <= xmax - xmin <= 40.0


def test_floor_geometry_separates_glass_and_unmapped():
    """The laser set omits glass; the map set omits unmapped obstacles; both are read-only."""
    w = lecture()
    g = w.geometry(2)
    assert g.glass.any() and (~g.mapped).any()
    assert len(g.opaque) == int((~g.glass).sum())
    assert len(g.map_segments) == int(g.mapped.sum())
    with pytest.raises(ValueError):
        g.segments[0, 0] = 1.0


def test_world_path_lists_available_worlds_on_error():
    """Asking for a world that does not ship names the ones that do."""
    with pytest.raises(FileNotFoundError, match="lecture_building"):
        world_path("no_such_world")


def test_start_pose_outside_start_region_rejected():
    """A start pose outside its region is an error naming 'start.pose'."""
    doc = copy.deepcopy(minimal())
    doc["start"] = {"region": "A", "pose": [6.0, 2.0, 0.0]}
    with pytest.raises(WorldFormatError, match=r"start\.pose"):
        world_from_dict(doc)
    doc["start"]["pose"] = [2.0, 2.0, math.pi]
    assert world_from_dict(doc).start_pose.theta == math.pi


def test_missing_world_file_is_a_format_error_naming_the_file(tmp_path):
    """Loading a path that does not exist raises WorldFormatError naming it and the shipped worlds."""
    from rki_sim_bridge.core.errors import WorldFormatError
    missing = tmp_path / "nope.yaml"
    with pytest.raises(WorldFormatError, match="nope.yaml.*shipped worlds: .*lecture_building"):
        load_world(missing)
