"""Core tests of the goal module ("Zielvorgabemodul", lecture 2.1) on a two-floor toy building."""
from __future__ import annotations

import numpy as np

from rki_mobile.core.geometry2d import Pose2D
from rki_mobile.core.navigation import ElevatorCall, GoalManager, GoalPose, GoalState, Navigator
from rki_mobile.core.planning import PolygonMap
from rki_mobile.core.topology import Fact, TopoEdge, TopologicalMap, TopoNode


def building() -> tuple[TopologicalMap, dict[int, PolygonMap]]:
    """Per floor: a room (0..5) and a cabin (5..7) joined by a door at x = 5, y = 2; a pillar in the room."""
    topo = TopologicalMap()
    for f in (1, 2):
        topo.add_node(TopoNode(f"Room{f}", "room", f, 2.5, 2.0))
        topo.add_node(TopoNode(f"Cab{f}", "elevator", f, 6.0, 2.0))
        topo.add_edge(TopoEdge(f"Room{f}", f"Cab{f}", "door", 5.0, f"D{f}", (5.0, 2.0), 1.0))
    topo.add_edge(TopoEdge("Cab1", "Cab2", "elevator", 20.0, "lift"))
    topo.facts.append(Fact("table", "in", "Room1", (1.0, 3.0, 0.0)))
    walls = [(5.0, 0.0, 5.0, 1.5), (5.0, 2.5, 5.0, 4.0)]
    pillar = [[(2.0, 0.5), (3.0, 0.5), (3.0, 1.2), (2.0, 1.2)]]
    maps = {f: PolygonMap.create((0, 0, 7, 4), pillar, walls) for f in (1, 2)}
    return topo, maps


def locate(f: int, x: float, y: float) -> str | None:
    return (f"Room{f}" if x < 5.0 else f"Cab{f}") if 0 <= x <= 7 and 0 <= y <= 4 else None


def manager(calls: list[int]) -> tuple[GoalManager, Navigator]:
    topo, maps = building()
    nav = Navigator()
    nav.update_pose(0.0, Pose2D(1.0, 2.0, 0.0))

    def call(floor: int) -> ElevatorCall:
        calls.append(floor)
        return ElevatorCall(True, "", 5.0)
    return GoalManager(topo, maps, nav, call, locate), nav


def test_unknown_room_fails_with_the_valid_names_and_robot_stays_stopped():
    """An unknown goal name ends in FAILED naming the known rooms; the command is zero."""
    gm, nav = manager([])
    st = gm.set_goal("Kitchen", 0.0, 1)
    assert st.state == GoalState.FAILED and "unknown" in st.reason and "Room1" in st.reason
    assert not nav.has_path and st.v == 0.0 and gm.step(0.1, 1).v == 0.0


def test_goal_inside_an_obstacle_is_unreachable():
    """A goal pose inside the pillar fails with "blocked"; no path is sent."""
    gm, nav = manager([])
    st = gm.set_goal(GoalPose(2.5, 0.8, 1), 0.0, 1)
    assert st.state == GoalState.FAILED and "blocked" in st.reason and not nav.has_path


def test_route_across_floors_is_cut_into_legs_through_the_door():
    """Room1 -> Room2 gives two legs; the first ends in the cabin and crosses the door at x = 5."""
    gm, nav = manager([])
    st = gm.set_goal("Room2", 0.0, 1)
    assert st.state == GoalState.DRIVING and st.route == ("Room1", "Cab1", "Cab2", "Room2")
    assert [leg.ride_to for leg in gm.legs] == [2, None]
    path = nav.path
    assert np.allclose(path[-1], (6.0, 2.0))
    assert np.any(np.isclose(path[:, 0], 5.0) & np.isclose(path[:, 1], 2.0))


def test_elevator_is_called_in_the_cabin_and_the_next_leg_starts_after_the_floor_change():
    """At the cabin the manager stops, calls the elevator for floor 2, waits and plans the floor-2 leg."""
    calls: list[int] = []
    gm, nav = manager(calls)
    gm.set_goal("Room2", 0.0, 1)
    # teleport the robot to the leg's end: the navigator reports GOAL_REACHED
    for t in np.arange(0.0, 0.2, 0.05):
        nav.update_pose(t, Pose2D(6.0, 2.0, 0.0))
        nav.update_bumper(t, np.zeros(8, dtype=bool))
        from rki_mobile.core.navigation import laser_readings, sonar_readings
        nav.update_readings(sonar_readings(t, np.zeros(1), np.array([np.inf]), 0.25, 0.4, 0.05, 5.0))
        nav.update_readings(laser_readings(t, 0.0, 0.01, np.array([np.inf]), 0.05, 20.0))
        gm.step(t, 1)
    assert gm.state == GoalState.SETTLING
    gm.step(1.0, 1)
    assert calls == [2] and gm.state == GoalState.RIDING
    gm.step(3.0, 1, in_elevator_ride=True)
    assert gm.state == GoalState.RIDING
    nav.update_pose(6.0, Pose2D(6.0, 2.0, 0.0))
    gm.step(6.0, 2)
    assert gm.state == GoalState.DRIVING and gm.leg == 1 and nav.has_path


def test_object_goal_drives_to_a_free_point_near_the_object():
    """The object "table" resolves to Room1 and a goal point near its pose that is free."""
    gm, nav = manager([])
    st = gm.set_goal("table", 0.0, 1)
    assert st.route[-1] == "Room1" and st.state == GoalState.DRIVING
    end = nav.path[-1]
    assert np.hypot(*(end - (1.0, 3.0))) < 0.6
    assert gm.floor_maps[1].clearance(end)[0] >= gm.plan_radius - 1e-6


def test_one_node_elevator_of_the_building_description_gives_two_legs():
    """With the whole elevator as one node (topology_from_building), the route rides it between the cabin doors."""
    from rki_mobile.core.topology import topology_from_building
    desc = {
        "regions": [{"name": f"Room{f}", "type": "room", "floor": f, "rect": [0, 0, 5, 4]} for f in (1, 2)]
        + [{"name": f"Cab{f}", "type": "elevator", "floor": f, "rect": [5, 1, 7, 3]} for f in (1, 2)],
        "doors": [{"name": f"D{f}", "regions": [f"Cab{f}", f"Room{f}"], "position": [5.0, 2.0], "width": 1.0}
                  for f in (1, 2)],
        "elevators": [{"name": "Lift", "regions": ["Cab1", "Cab2"], "delay": 5.0}],
    }
    topo = topology_from_building(desc, "toy.yaml")
    _, maps = building()
    nav = Navigator()
    nav.update_pose(0.0, Pose2D(1.0, 2.0, 0.0))
    calls: list[int] = []
    gm = GoalManager(topo, maps, nav, lambda f: calls.append(f) or ElevatorCall(True, "", 5.0),
                     lambda f, x, y: (f"Room{f}" if x < 5.0 else "Lift") if 0 <= x <= 7 and 0 <= y <= 4 else None)
    st = gm.set_goal("Room2", 0.0, 1)
    assert st.state == GoalState.DRIVING, st.reason
    assert st.route == ("Room1", "Lift", "Room2")
    assert [(leg.floor, leg.ride_to) for leg in gm.legs] == [(1, 2), (2, None)]
    assert np.allclose(gm.legs[0].waypoints[-1], (6.0, 2.0))  # 1 m beyond the cabin door at x = 5
    assert np.any(np.isclose(nav.path[:, 0], 5.0) & np.isclose(nav.path[:, 1], 2.0))


def test_passed_waypoints_are_those_behind_the_progress():
    """A replan after the first door drops it: only waypoints behind the path progress count as passed."""
    import numpy as np

    from rki_mobile.core.navigation import GoalManager, Navigator, NavigatorConfig
    from rki_mobile.core.navigation.goals import Leg
    from rki_mobile.core.topology import TopologicalMap

    nav = Navigator(NavigatorConfig())
    gm = GoalManager(TopologicalMap(), {}, nav, lambda floor: None)
    path = np.array([[0.0, 0.0], [2.0, 0.0], [4.0, 0.0], [4.0, 3.0], [6.0, 3.0]])
    nav.set_path(path)
    leg = Leg(1, ("A", "B", "C"), np.array([[2.0, 0.0], [4.0, 3.0], [6.0, 3.0]]), None)
    assert gm._passed_waypoints(leg, 1.0) == 0
    assert gm._passed_waypoints(leg, 2.5) == 1
    assert gm._passed_waypoints(leg, 7.5) == 2       # never the last: it is the goal
    assert gm._passed_waypoints(leg, float("nan")) == 0
