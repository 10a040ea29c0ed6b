"""Core tests of doors from the line map, the topological map and teach-in (lecture 2.3, no ROS)."""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pytest

from rki_mobile.core.errors import InvalidInput
from rki_mobile.core.geometry2d import Pose2D
from rki_mobile.core.lines.scan import LineSegment
from rki_mobile.core.lines.teach_in import TeachIn
from rki_mobile.core.lines.topology_from_lines import (BuildingDesc, ElevatorDesc, RegionDesc,
                                                       compare_doors, find_gaps, topology_from_lines)


def rect(name, kind, x0, y0, x1, y1, floor=1):
    return RegionDesc(name, kind, floor, ((x0, y0), (x1, y0), (x1, y1), (x0, y1)))


BUILDING = BuildingDesc(
    (rect("Room1", "room", 0, 0, 10, 4), rect("Hall1", "corridor", 0, 4, 10, 6),
     rect("Lift1", "elevator", 10, 4, 12, 6), rect("Lift2", "elevator", 10, 4, 12, 6, floor=2)),
    (ElevatorDesc("Lift", ("Lift1", "Lift2"), 8.0),))


@dataclass(frozen=True)
class TrueDoor:
    name: str
    position: tuple[float, float]
    regions: tuple[str, str]


def test_gap_of_door_width_between_collinear_walls_is_a_door_between_the_regions():
    """A 0.9 m gap in the wall y = 4 becomes one door edge Room1-Hall1 at its centre."""
    lines = [LineSegment(0.0, 4.0, 4.05, 4.0), LineSegment(4.95, 4.0, 10.0, 4.0)]
    topo, gaps = topology_from_lines(lines, BUILDING, floor=1)
    assert len(gaps) == 1
    assert gaps[0].position == pytest.approx((4.5, 4.0)) and gaps[0].width == pytest.approx(0.9)
    doors = [e for e in topo.edges if e.type == "door"]
    assert len(doors) == 1 and {doors[0].a, doors[0].b} == {"Room1", "Hall1"}
    assert [e.type for e in topo.edges if e.type == "elevator"] == ["elevator"]


def test_gaps_too_wide_or_too_narrow_and_offset_walls_are_not_doors():
    """A 3 m gap, a 0.3 m gap and two parallel walls 0.3 m apart give no door."""
    assert find_gaps([LineSegment(0, 4, 3, 4), LineSegment(6, 4, 9, 4)]) == []
    assert find_gaps([LineSegment(0, 4, 3, 4), LineSegment(3.3, 4, 9, 4)]) == []
    assert find_gaps([LineSegment(0, 4, 3, 4), LineSegment(3.9, 4.3, 9, 4.3)]) == []


def test_wider_gap_is_a_passage_and_gap_within_one_region_is_dropped():
    """A 2 m gap is a passage; a door-wide gap with the same region on both sides is no edge."""
    topo, gaps = topology_from_lines([LineSegment(0, 4, 3, 4), LineSegment(5, 4, 10, 4)], BUILDING, 1)
    assert [g.kind for g in gaps] == ["passage"]
    _, inside = topology_from_lines([LineSegment(1, 2, 3, 2), LineSegment(3.9, 2, 8, 2)], BUILDING, 1)
    assert inside == []


def test_compare_doors_gives_precision_and_recall():
    """One right door and one false one against two true doors: precision 0.5, recall 0.5."""
    lines = [LineSegment(0, 4, 4.05, 4), LineSegment(4.95, 4, 7.0, 4), LineSegment(7.9, 4, 10, 4)]
    _, gaps = topology_from_lines(lines, BUILDING, 1)
    truth = [TrueDoor("d1", (4.5, 4.0), ("Room1", "Hall1")), TrueDoor("d2", (9.0, 6.0), ("Hall1", "X"))]
    cmp = compare_doors(gaps, truth)
    assert (cmp.precision, cmp.recall) == pytest.approx((0.5, 0.5))
    assert cmp.missed == ("d2",) and cmp.regions_correct == 1.0


def test_teach_in_adds_place_nodes_linked_to_their_region():
    """A taught place becomes a 'place' node with a passage edge and an 'in' fact to its region."""
    topo, _ = topology_from_lines([LineSegment(0, 4, 4.05, 4), LineSegment(4.95, 4, 10, 4)], BUILDING, 1)
    t = TeachIn()
    t.record("coffee", Pose2D(2.0, 1.0, 0.0), np.ones(181), -math.pi / 2, math.pi / 180, 5.0, 1, "Room1")
    with pytest.raises(InvalidInput, match="already taught"):
        t.record("coffee", Pose2D(), np.ones(3), 0.0, 0.1)
    out = t.to_topological_map(topo)
    assert out.nodes["coffee"].kind == "place"
    assert out.resolve("coffee") == "coffee"
    assert out.route_shortest("coffee", "Hall1").nodes == ("coffee", "Room1", "Hall1")
    assert "coffee" not in topo.nodes


def test_door_is_found_whatever_the_direction_of_the_wall_lines():
    """The direction in which a map line is stored is arbitrary: walls beside a 0.9 m door pointing
    towards, away from or along each other all give the one door (walls pointing away from each
    other were missed before: the gap was only sought beyond the stored end of a wall)."""
    left, right = (0.0, 4.0, 4.05, 4.0), (4.95, 4.0, 10.0, 4.0)
    for fl in (False, True):
        for fr in (False, True):
            a = LineSegment(*(left[2:] + left[:2] if fl else left))
            b = LineSegment(*(right[2:] + right[:2] if fr else right))
            _, gaps = topology_from_lines([a, b], BUILDING, floor=1)
            assert len(gaps) == 1, (fl, fr)
            assert gaps[0].position == pytest.approx((4.5, 4.0)) and gaps[0].width == pytest.approx(0.9)
            assert len(find_gaps([a, b])) == 1


def test_door_beside_a_slightly_tilted_wall_is_found_from_the_straight_one():
    """Collinearity is judged from the reference wall's line; a wall tilted by 0.55 deg (its far end
    8.7 cm off the other wall's line) is still accepted from the straight wall's side."""
    tilted = LineSegment(0.0, 3.991, 4.05, 4.03)
    straight = LineSegment(4.95, 4.0, 10.0, 4.0)
    for segs in ([tilted, straight], [straight, tilted]):
        gaps = find_gaps(segs)
        assert len(gaps) == 1 and gaps[0].width == pytest.approx(0.9, abs=0.01)
