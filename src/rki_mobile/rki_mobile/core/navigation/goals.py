"""The goal module ("Zielvorgabemodul") of lecture 2.1: from a named goal to driving legs.

Lecture 2.1 lists, next to obstacle avoidance and path control, a
"Zielvorgabemodul" among the modules of an autonomous mobile robot; lecture
2.3/2.4 add the two planning levels it uses: the *topological* route through
rooms, corridors and elevators (e.g. Room23 -> Corridor22 -> Elevator2 ->
Elevator1 -> Corridor1 -> Room12) and the *geometric* path within one floor.
:class:`GoalManager` is that module as a state machine:

    IDLE --set_goal--> DRIVING --leg done--> DRIVING (next leg) ... --> REACHED
                         |  \\--leg ends in a cabin--> SETTLING --call--> RIDING
                         |                                        (floor change)
                         |                                  RIDING --> DRIVING
                         \\--replan / planning / elevator failure--> FAILED

* The goal is a room (a node of the topological map), an object of the
  semantic layer (resolved to its room; the robot drives to the free point
  nearest to the object's pose) or a :class:`GoalPose`.
* The route comes from :meth:`TopologicalMap.route`. It is cut into one *leg*
  per floor at each edge of type "elevator"; a leg's waypoints are the door
  points (``TopoEdge.via``) it crosses and its end (the cabin's node point, or
  the goal). Two elevator models are understood: one elevator-kind node per
  cabin and floor, the ride being an "elevator" edge between two cabins on
  different floors; or one node for the whole elevator (as
  ``topology_from_building`` makes it, the lecture's "Fahrstuhl2"), entered
  and left through "elevator" edges whose ``via`` is the cabin door of each
  floor, the robot standing ``cabin_depth`` beyond the door during the ride.
* Each leg is planned piecewise between its waypoints with a geometric planner
  (default: the visibility graph of lecture 2.4 on the map grown by the robot
  radius plus a safety margin), and driven by the :class:`Navigator`.
* At a cabin the robot stops, waits ``settle_time``, calls the elevator through
  the injected callback, waits for the floor change, and goes on.
* A replan request of the navigator (way blocked) adds the unmapped obstacle
  seen as a temporary box to the floor's map and replans the leg.

Every failure ends in FAILED with a reason; the navigator's path is then
cleared, so the robot stands still.
"""
from __future__ import annotations

import dataclasses
import enum
import math
from dataclasses import dataclass
from typing import Callable, Mapping, Sequence

import numpy as np

from rki_mobile.core.errors import GoalBlocked, InvalidInput, NoPathFound, RkiError, StartBlocked
from rki_mobile.core.navigation.navigator import AvoidanceState, Mode, Navigator
from rki_mobile.core.navigation.zones import MapFilter
from rki_mobile.core.planning import PLANNERS
from rki_mobile.core.planning.polygon_map import PolygonMap
from rki_mobile.core.topology import TopoEdge, TopologicalMap

__all__ = ["GoalPose", "ElevatorCall", "GoalState", "GoalConfig", "Leg", "GoalStatus", "GoalManager"]


@dataclass(frozen=True)
class GoalPose:
    """A goal given as a position.

    Attributes:
        x: Position x in the floor's map frame [m].
        y: Position y [m].
        floor: Floor number [1].
    """

    x: float
    y: float
    floor: int


@dataclass(frozen=True)
class ElevatorCall:
    """Answer of the elevator callback.

    Attributes:
        accepted: Whether the ride starts.
        reason: Why not (empty if accepted).
        arrival_time: Expected arrival [s] (nan if unknown).
    """

    accepted: bool
    reason: str = ""
    arrival_time: float = math.nan


class GoalState(enum.Enum):
    """States of the goal manager."""

    IDLE = "idle"
    DRIVING = "driving"
    SETTLING = "settling"   # stopped in the cabin before calling the elevator
    RIDING = "riding"       # waiting for the floor change
    REACHED = "reached"
    FAILED = "failed"


@dataclass(frozen=True)
class GoalConfig:
    """Parameters of the goal manager.

    Attributes:
        robot_radius: Footprint radius R [m].
        plan_margin: Extra clearance of the planned path beyond R [m]; it must
            fit through the narrowest door (door width / 2 >= R + margin).
        planner: Name in :data:`PLANNERS`.
        route_method: "shortest" or "dfs" (lecture 2.4).
        free_search_radius: How far a blocked start or goal point may be moved to free space [m].
        settle_time: Standstill in the cabin before the call [s].
        cabin_depth: With one node per elevator: how far beyond its door the robot stops in
            the cabin [m] (about half the cabin's depth).
        elevator_retry: Time between refused calls [s].
        elevator_attempts: Calls before giving up [1].
        elevator_timeout: Time allowed beyond the announced arrival [s].
        arrival_settle: Wait after the floor change before planning (pose settles) [s].
        max_replans: Replans per leg before the goal fails [1].
        obstacle_pad: Padding of the temporary obstacle box around the blocking points [m].
        door_approach: Distance of the points before and after a door on its normal [m].
    """

    robot_radius: float = 0.25
    plan_margin: float = 0.15
    planner: str = "visibility"
    route_method: str = "shortest"
    free_search_radius: float = 1.0
    settle_time: float = 0.5
    cabin_depth: float = 1.0
    elevator_retry: float = 1.0
    elevator_attempts: int = 5
    elevator_timeout: float = 60.0
    arrival_settle: float = 0.5
    max_replans: int = 3
    obstacle_pad: float = 0.05
    door_approach: float = 0.5

    def __post_init__(self) -> None:
        if self.planner not in PLANNERS:
            raise InvalidInput(f"GoalConfig.planner '{self.planner}' unknown; valid: {', '.join(PLANNERS)}")
        if self.route_method not in ("shortest", "dfs"):
            raise InvalidInput(f"GoalConfig.route_method must be 'shortest' or 'dfs', got {self.route_method!r}")
        for name in ("robot_radius", "settle_time", "elevator_retry", "elevator_timeout"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v > 0):
                raise InvalidInput(f"GoalConfig.{name} must be finite and > 0, got {v!r}")


@dataclass(frozen=True)
class Leg:
    """One floor's part of the route.

    Attributes:
        floor: Floor number.
        nodes: The route's nodes on this floor.
        waypoints: Door points and the end point, shape (K, 2) [m].
        ride_to: Floor the elevator goes to at the end (None: the goal is on this floor).
    """

    floor: int
    nodes: tuple[str, ...]
    waypoints: np.ndarray
    ride_to: int | None


@dataclass(frozen=True)
class GoalStatus:
    """Progress report of one step.

    Attributes:
        stamp: Time [s].
        state: State after the step.
        goal: The goal as given (text).
        route: Node names of the topological route.
        leg: Index of the current leg (0-based).
        legs: Number of legs.
        floor: Current floor.
        remaining: Path length left on the current leg [m] (nan if not driving).
        message: Human-readable progress.
        outcome: "", "reached" or "failed".
        reason: Why it failed ("" otherwise).
        v: Command to send [m/s].
        omega: Command to send [rad/s].
        nav: The navigator's state of this step (None if it was not stepped).
    """

    stamp: float
    state: GoalState
    goal: str
    route: tuple[str, ...]
    leg: int
    legs: int
    floor: int
    remaining: float
    message: str
    outcome: str
    reason: str
    v: float
    omega: float
    nav: AvoidanceState | None


class GoalManager:
    """The "Zielvorgabemodul": route, per-floor paths, elevator rides (lecture 2.1, 2.3, 2.4).

    Args:
        topology: Topological map (nodes with positions, doors with ``via`` points).
        floor_maps: Per floor, the mapped geometry (walls and mapped obstacles).
        navigator: The navigator that drives the legs.
        call_elevator: Called with the target floor when the robot stands in a cabin.
        locate: Maps (floor, x, y) to the node containing the point (None: none);
            default: the nearest node of that floor.
        config: Parameters.
    """

    def __init__(self, topology: TopologicalMap, floor_maps: Mapping[int, PolygonMap], navigator: Navigator,
                 call_elevator: Callable[[int], ElevatorCall],
                 locate: Callable[[int, float, float], str | None] | None = None,
                 config: GoalConfig | None = None) -> None:
        self.topology = topology
        self.floor_maps = dict(floor_maps)
        self.navigator = navigator
        self.call_elevator = call_elevator
        self.locate = locate or self._nearest_node
        self.config = config or GoalConfig()
        self.state = GoalState.IDLE
        self.goal_text = ""
        self.route: tuple[str, ...] = ()
        self.legs: list[Leg] = []
        self.leg = 0
        self.reason = ""
        self.events: list[tuple[float, str]] = []
        self.planned: list[tuple[int, np.ndarray]] = []   # (floor, path) of every path sent
        self.temporary: dict[int, list[np.ndarray]] = {}
        self._replans = 0
        self._t_state = 0.0
        self._attempts = 0
        self._arrival = math.nan
        self._floor = 0

    # ------------------------------------------------------------------ helpers
    @property
    def plan_radius(self) -> float:
        """Radius used by the planner: R + margin [m]."""
        return self.config.robot_radius + self.config.plan_margin

    def _nearest_node(self, floor: int, x: float, y: float) -> str | None:
        best, name = math.inf, None
        for n in self.topology.nodes.values():
            if n.floor == floor:
                d = math.hypot(n.x - x, n.y - y)
                if d < best:
                    best, name = d, n.name
        return name

    def _map(self, floor: int) -> PolygonMap:
        if floor not in self.floor_maps:
            raise InvalidInput(f"no map of floor {floor}; maps exist for {sorted(self.floor_maps)}")
        base = self.floor_maps[floor]
        extra = self.temporary.get(floor, [])
        if not extra:
            return base
        return PolygonMap.create(base.bounds, list(base.obstacles) + extra, base.walls)

    def free_point(self, pmap: PolygonMap, p: np.ndarray, radius: float, search: float) -> np.ndarray | None:
        """The nearest point to p (2,) [m] with clearance >= radius [m] within ``search`` [m], or None.

        Candidates lie on rings of 0.05 m spacing; one is taken only if the straight
        segment from p to it keeps min(R, clearance(p)) from the obstacles.
        """
        if pmap.in_bounds(p)[0] and pmap.clearance(p)[0] >= radius:
            return p
        for rr in np.arange(0.05, search + 1e-9, 0.05):
            ang = np.linspace(0.0, 2 * math.pi, max(8, int(2 * math.pi * rr / 0.05)), endpoint=False)
            cand = p + rr * np.column_stack((np.cos(ang), np.sin(ang)))
            ok = pmap.in_bounds(cand) & (pmap.clearance(cand) >= radius + 1e-6)
            if np.any(ok):
                # the first one reachable on a straight segment that crosses no wall
                need = min(self.config.robot_radius, float(pmap.clearance(p)[0])) - 1e-6
                for q in cand[ok]:
                    if pmap.path_clearance(np.vstack((p, q))) >= need:
                        return q
        return None

    def _into_cabin(self, edge: TopoEdge, outside: TopoNode, pmap: PolygonMap | None = None) -> np.ndarray:
        """Offset from a cabin door into the cabin [m], ``cabin_depth`` long.

        Along the door's normal (from its two jambs in ``pmap``), on the side away
        from the outside node; without jambs, away from the outside node's point
        (which is only right when that node lies in front of the door, not for a
        long corridor).
        """
        via = np.array(edge.via, dtype=float)
        away = via - np.array([outside.x, outside.y], dtype=float)
        n = self._door_normal(pmap, via, edge.width) if pmap is not None else None
        if n is not None:
            return (n if float(np.dot(n, away)) >= 0.0 else -n) * self.config.cabin_depth
        norm = float(np.hypot(*away))
        return away / norm * self.config.cabin_depth if norm > 1e-9 else np.zeros(2)

    @staticmethod
    def _door_normal(pmap: PolygonMap, via: np.ndarray, width: float) -> np.ndarray | None:
        """Unit normal of the door line through the two wall ends (jambs) nearest to ``via``, or None."""
        ends = np.vstack((pmap.walls[:, :2], pmap.walls[:, 2:])) if len(pmap.walls) else np.zeros((0, 2))
        reach = (width / 2.0 if width > 0 else 0.6) + 0.1
        d = np.hypot(*(ends - via).T) if len(ends) else np.zeros(0)
        near = ends[d < reach]
        if len(near) < 2:
            return None
        j = near[np.argsort(np.hypot(*(near - via).T))[:2]]
        t = j[1] - j[0]
        if float(np.hypot(*t)) < 1e-9:
            return None
        return np.array([-t[1], t[0]]) / float(np.hypot(*t))

    def _door_points(self, pmap: PolygonMap, via: np.ndarray, pa: np.ndarray, pb: np.ndarray,
                     width: float) -> list[np.ndarray]:
        """Points ``door_approach`` before, at and after a door, along the door's normal.

        The door line runs between the two wall ends (jambs) nearest to ``via``; the
        robot then crosses the door straight instead of cutting past a jamb.
        Without two jambs nearby, or if an approach point is not free, only ``via``.
        """
        n = self._door_normal(pmap, via, width)
        if n is None:
            return [via]
        if float(np.dot(pb - pa, n)) < 0.0:
            n = -n
        out = [via - self.config.door_approach * n, via, via + self.config.door_approach * n]
        free = pmap.clearance(np.array([out[0], out[2]])) >= self.plan_radius
        if not np.all(free):
            return [via]
        return out

    def _event(self, now: float, text: str) -> None:
        self.events.append((float(now), text))

    def _fail(self, now: float, reason: str) -> None:
        self.state = GoalState.FAILED
        self.reason = reason
        self.navigator.clear_path()
        self._event(now, f"failed: {reason}")

    def _status(self, now: float, nav: AvoidanceState | None, message: str = "") -> GoalStatus:
        outcome = {GoalState.REACHED: "reached", GoalState.FAILED: "failed"}.get(self.state, "")
        v = nav.v if nav is not None and self.state == GoalState.DRIVING else 0.0
        w = nav.omega if nav is not None and self.state == GoalState.DRIVING else 0.0
        remaining = math.nan
        if self.state == GoalState.DRIVING and self.navigator.has_path and nav is not None:
            path = self.navigator.path
            assert path is not None
            remaining = float(np.sum(np.hypot(*np.diff(path, axis=0).T))) - nav.progress
        if not message:
            if self.state == GoalState.DRIVING:
                message = f"leg {self.leg + 1}/{len(self.legs)} on floor {self._floor}: {remaining:.1f} m to go"
            elif self.state == GoalState.FAILED:
                message = f"failed: {self.reason}"
            else:
                message = self.state.value
        return GoalStatus(float(now), self.state, self.goal_text, self.route, self.leg, len(self.legs),
                          self._floor, remaining, message, outcome, self.reason, v, w, nav)

    # ------------------------------------------------------------------ goal
    def set_goal(self, target: str | GoalPose, now: float, floor: int) -> GoalStatus:
        """Accept a goal: resolve it, plan the route and the first leg, start driving.

        Bad goals (unknown name, pose off the maps or inside an obstacle,
        unreachable) end in FAILED with the reason; the robot stays stopped.

        Args:
            target: Room/node name, object name, or a :class:`GoalPose`.
            now: Time [s].
            floor: The robot's current floor.
        """
        self.navigator.clear_path()
        self.goal_text = str(target)
        self.route, self.legs, self.leg, self.reason = (), [], 0, ""
        self.temporary = {}
        self._floor = int(floor)
        self._replans = 0
        self.state = GoalState.IDLE
        pose = self.navigator.pose
        try:
            if pose is None:
                raise InvalidInput("no robot pose yet")
            start = self.locate(floor, pose.x, pose.y)
            if start is None:
                raise InvalidInput(f"the robot's position ({pose.x:.2f}, {pose.y:.2f}) on floor {floor} "
                                   "lies in no node of the topological map")
            goal_node, goal_pt, strict = self._resolve(target)
            route = self.topology.route(start, goal_node, self.config.route_method)
            self.route = route.nodes
            self.legs = self._legs(route.nodes, route.edges, goal_pt, goal_node, strict)
            self._event(now, f"goal {self.goal_text}: route {' -> '.join(route.nodes)}")
            self._start_leg(now)
        except RkiError as exc:
            self._fail(now, str(exc))
        return self._status(now, None)

    def plan_preview(self, target: str | GoalPose, floor: int, x: float, y: float) -> list[tuple[int, np.ndarray]]:
        """Plan every leg of a goal from (x, y) on ``floor`` without driving (a dry run).

        Legs after an elevator ride start at the arrival cabin's node point.

        Returns:
            Per leg, (floor, path (N, 2) [m]).

        Raises:
            RkiError: As :meth:`set_goal` would report it (unknown name, blocked, no path).
        """
        start = self.locate(floor, x, y)
        if start is None:
            raise InvalidInput(f"({x:.2f}, {y:.2f}) on floor {floor} lies in no node of the topological map")
        goal_node, goal_pt, strict = self._resolve(target)
        route = self.topology.route(start, goal_node, self.config.route_method)
        out = []
        here = np.array([x, y], dtype=float)
        for leg in self._legs(route.nodes, route.edges, goal_pt, goal_node, strict):
            if out:
                n = self.topology.nodes[leg.nodes[0]]
                here = np.array([n.x, n.y], dtype=float)
            out.append((leg.floor, self._plan_leg(leg, here)))
        return out

    def _resolve(self, target: str | GoalPose) -> tuple[str, np.ndarray, bool]:
        """(goal node, goal point, strict): strict goals are not moved to free space."""
        if isinstance(target, GoalPose):
            vals = (target.x, target.y)
            if not all(isinstance(v, (int, float)) and math.isfinite(v) for v in vals):
                raise InvalidInput(f"goal pose must be finite, got {target}")
            pmap = self._map(int(target.floor))
            if not pmap.in_bounds(np.array(vals))[0]:
                raise InvalidInput(f"goal ({target.x}, {target.y}) lies outside floor {target.floor}'s "
                                   f"bounds {list(pmap.bounds)}")
            node = self.locate(int(target.floor), float(target.x), float(target.y))
            if node is None:
                raise InvalidInput(f"goal ({target.x}, {target.y}) on floor {target.floor} lies in no "
                                   "node of the topological map")
            return node, np.array(vals, dtype=float), True
        if not isinstance(target, str) or not target:
            raise InvalidInput(f"goal must be a node or object name or a GoalPose, got {target!r}")
        node = self.topology.resolve(target)   # raises UnknownName with the valid names
        n = self.topology.nodes[node]
        pt = np.array([n.x, n.y], dtype=float)
        if target != node:
            for fct in self.topology.facts:
                if fct.subject == target and fct.relation == "in" and fct.pose is not None:
                    pt = np.array(fct.pose[:2], dtype=float)
        return node, pt, False

    def _legs(self, nodes: Sequence[str], edges: Sequence[TopoEdge], goal_pt: np.ndarray,
              goal_node: str, strict: bool) -> list[Leg]:
        legs: list[Leg] = []
        cur_nodes = [nodes[0]]
        pts: list[np.ndarray] = []
        for i, (a, b, e) in enumerate(zip(nodes[:-1], nodes[1:], edges)):
            na, nb = self.topology.nodes[a], self.topology.nodes[b]
            if e.type == "elevator" and na.kind == "elevator" and nb.kind == "elevator":
                if na.floor == nb.floor:
                    raise InvalidInput(f"elevator edge {a}|{b}: the two cabins are both on floor {na.floor}")
                pts.append(np.array([na.x, na.y], dtype=float))
                legs.append(Leg(na.floor, tuple(cur_nodes), np.array(pts), nb.floor))
                cur_nodes, pts = [b], []
                continue
            if e.type == "elevator" and nb.kind == "elevator":
                # One node for the whole elevator (the lecture's "Fahrstuhl2", as topology_from_building
                # makes it): enter its cabin on this floor through the door ``via``, ride to the floor of
                # the node after it, and leave there through the next edge's door.
                if i + 2 >= len(nodes):
                    raise InvalidInput(f"route ends inside the elevator {b}; goals are rooms or corridors")
                after = self.topology.nodes[nodes[i + 2]]
                if after.floor == na.floor:
                    raise InvalidInput(f"elevator {b} entered and left on the same floor {na.floor}")
                cabin = np.array(e.via, dtype=float) + self._into_cabin(e, na, self._map(na.floor))
                if e.via != (0.0, 0.0):
                    pts.extend(self._door_points(self._map(na.floor), np.array(e.via, dtype=float),
                                                 np.array([na.x, na.y]), cabin, e.width))
                pts.append(cabin)
                legs.append(Leg(na.floor, tuple(cur_nodes), np.array(pts), after.floor))
                cur_nodes, pts = [b], []
                continue
            if e.type == "elevator" and na.kind == "elevator":
                # leaving the elevator node: out through this floor's door ``via`` towards b
                if e.via != (0.0, 0.0):
                    start = np.array(e.via, dtype=float) + self._into_cabin(e, nb, self._map(nb.floor))
                    pts.extend(self._door_points(self._map(nb.floor), np.array(e.via, dtype=float), start,
                                                 np.array([nb.x, nb.y]), e.width))
                cur_nodes.append(b)
                continue
            if na.floor != nb.floor:
                raise InvalidInput(f"edge {a}|{b} of type {e.type} joins floors {na.floor} and {nb.floor}")
            if e.via != (0.0, 0.0):
                pts.extend(self._door_points(self._map(na.floor), np.array(e.via, dtype=float),
                                             np.array([na.x, na.y]), np.array([nb.x, nb.y]), e.width))
            cur_nodes.append(b)
        floor = self.topology.nodes[goal_node].floor
        pmap = self._map(floor)
        if strict:
            c = float(pmap.clearance(goal_pt)[0])
            if c < self.plan_radius:
                raise GoalBlocked(f"goal ({goal_pt[0]:.2f}, {goal_pt[1]:.2f}) is blocked: only {c:.3f} m "
                                   f"from an obstacle, needs {self.plan_radius:.3f} m", tuple(goal_pt), c,
                                   self.plan_radius)
            end = goal_pt
        else:
            end = self.free_point(pmap, goal_pt, self.plan_radius, self.config.free_search_radius + 0.5)
            if end is None:
                raise NoPathFound(f"no free point within {self.config.free_search_radius + 0.5} m of the "
                                  f"goal point ({goal_pt[0]:.2f}, {goal_pt[1]:.2f}) on floor {floor}")
        pts.append(end)
        legs.append(Leg(floor, tuple(cur_nodes), np.array(pts), None))
        return legs

    def _plan_leg(self, leg: Leg, start: np.ndarray) -> np.ndarray:
        pmap = self._map(leg.floor)
        plan = PLANNERS[self.config.planner]
        r = self.plan_radius
        s = self.free_point(pmap, start, r, self.config.free_search_radius)
        if s is None:
            raise StartBlocked(f"start ({start[0]:.2f}, {start[1]:.2f}) on floor {leg.floor} has no free point "
                               f"within {self.config.free_search_radius} m for radius {r:.2f} m",
                               (float(start[0]), float(start[1])), float(pmap.clearance(start)[0]), r)
        pieces = [start[None, :]]
        if np.hypot(*(s - start)) > 1e-9:
            pieces.append(s[None, :])
        here = s
        for wp in leg.waypoints:
            if np.hypot(*(wp - here)) < 1e-6:
                continue
            pieces.append(plan(pmap, here, wp, r).path[1:])
            here = wp
        path = np.vstack(pieces)
        if len(path) < 2:
            path = np.vstack((path, leg.waypoints[-1]))
        return path

    def _start_leg(self, now: float) -> None:
        leg = self.legs[self.leg]
        pose = self.navigator.pose
        assert pose is not None
        path = self._plan_leg(leg, np.array([pose.x, pose.y]))
        base = self.floor_maps[leg.floor]
        self.navigator.set_map_filter(MapFilter(base.clearance, self.navigator.config.map_tolerance))
        # the first piece may leave a blocked start with the bare robot radius
        self.navigator.set_path(path, known_map=self._map(leg.floor),
                                required_clearance=min(self.config.robot_radius,
                                                       float(self._map(leg.floor).clearance(path[:1])[0])),
                                stamp=now)
        self.planned.append((leg.floor, np.array(path)))
        self.state = GoalState.DRIVING
        self._t_state = now
        self._event(now, f"leg {self.leg + 1}/{len(self.legs)} on floor {leg.floor}: "
                         f"{' -> '.join(leg.nodes)}, {len(path)} vertices")

    def _passed_waypoints(self, leg: Leg, progress: float) -> int:
        """How many of the leg's waypoints (not the last) lie behind ``progress`` [m] on the current path."""
        path = self.navigator.path
        if path is None or not math.isfinite(progress) or len(leg.waypoints) < 2:
            return 0
        s = np.concatenate(([0.0], np.cumsum(np.hypot(*np.diff(path, axis=0).T))))
        k, passed = 0, 0
        for wp in leg.waypoints[:-1]:
            d = np.hypot(*(path[k:] - wp).T)
            j = int(np.argmin(d)) + k
            if d[j - k] > 1e-6 or s[j] > progress:
                break
            passed, k = passed + 1, j
        return passed

    def _replan(self, now: float, progress: float = math.nan) -> None:
        leg = self.legs[self.leg]
        pts = self.navigator.blocking_points()
        if self._replans >= self.config.max_replans:
            self._fail(now, f"way blocked after {self._replans} replans on floor {leg.floor}")
            return
        self._replans += 1
        passed = self._passed_waypoints(leg, progress)
        if passed:   # the new path starts here: doors already passed are not driven through again
            leg = dataclasses.replace(leg, waypoints=leg.waypoints[passed:])
            self.legs[self.leg] = leg
        if len(pts):
            # points near a waypoint still to come (a door, its approach points, the goal) stay out of the
            # box: the obstacle is beside the way there, and a box over the waypoint would block the goal
            keep = self.plan_radius + self.config.obstacle_pad + 0.05
            d = np.min(np.hypot(pts[:, None, 0] - leg.waypoints[None, :, 0],
                                pts[:, None, 1] - leg.waypoints[None, :, 1]), axis=1)
            pts = pts[d > keep]
        if len(pts):
            pad = self.config.obstacle_pad
            lo, hi = pts.min(axis=0) - pad, pts.max(axis=0) + pad
            b = self.floor_maps[leg.floor].bounds
            lo = np.maximum(lo, (b[0], b[1]))
            hi = np.minimum(hi, (b[2], b[3]))
            hi = np.maximum(hi, lo + 0.1)
            box = np.array([[lo[0], lo[1]], [hi[0], lo[1]], [hi[0], hi[1]], [lo[0], hi[1]]])
            self.temporary.setdefault(leg.floor, []).append(box)
        self._event(now, f"replan {self._replans} around the blocking obstacle "
                         f"({len(pts)} points) on floor {leg.floor}")
        try:
            self._start_leg(now)
        except RkiError as exc:
            self._fail(now, f"way blocked and no other path: {exc}")

    # ------------------------------------------------------------------ step
    def step(self, now: float, floor: int, in_elevator_ride: bool = False) -> GoalStatus:
        """Advance the state machine and the navigator by one cycle.

        Args:
            now: Time [s].
            floor: The robot's current floor (as reported by the building/elevator).
            in_elevator_ride: True while the elevator carries the robot.

        Returns:
            The progress report with the (v, ω) command to send.
        """
        self._floor = int(floor)
        if self.state == GoalState.DRIVING:
            nav = self.navigator.step(now)
            if nav.announcement:
                self._event(now, f"announcement: {nav.announcement}")
            if nav.mode == Mode.GOAL_REACHED:
                leg = self.legs[self.leg]
                self.navigator.clear_path()
                if leg.ride_to is not None:
                    self.state, self._t_state, self._attempts = GoalState.SETTLING, now, 0
                    self._event(now, f"in the cabin on floor {leg.floor}; elevator to floor {leg.ride_to}")
                elif self.leg + 1 < len(self.legs):
                    self.leg += 1
                    self._safe_start(now)
                else:
                    self.state = GoalState.REACHED
                    self._event(now, f"goal {self.goal_text} reached")
            elif nav.replan_requested:
                self._replan(now, nav.progress)
            return self._status(now, nav)
        nav = self.navigator.step(now)
        if self.state == GoalState.SETTLING and now - self._t_state >= self.config.settle_time:
            leg = self.legs[self.leg]
            assert leg.ride_to is not None
            call = self.call_elevator(leg.ride_to)
            self._attempts += 1
            if call.accepted:
                self.state, self._t_state = GoalState.RIDING, now
                self._arrival = call.arrival_time if math.isfinite(call.arrival_time) else now
                self._event(now, f"elevator called to floor {leg.ride_to}")
            elif self._attempts >= self.config.elevator_attempts:
                self._fail(now, f"elevator refused {self._attempts} times: {call.reason}")
            else:
                self._t_state = now + self.config.elevator_retry - self.config.settle_time
                self._event(now, f"elevator refused ({call.reason}); retrying")
        elif self.state == GoalState.RIDING:
            leg = self.legs[self.leg]
            if floor == leg.ride_to and not in_elevator_ride:
                if now - max(self._t_state, self._arrival) >= self.config.arrival_settle or \
                        now >= self._arrival + self.config.arrival_settle:
                    self._event(now, f"arrived on floor {floor}")
                    self.leg += 1
                    self._safe_start(now)
            elif now > self._arrival + self.config.elevator_timeout:
                self._fail(now, f"elevator did not arrive on floor {leg.ride_to} within "
                                f"{self.config.elevator_timeout} s of the announced time")
        return self._status(now, nav)

    def _safe_start(self, now: float) -> None:
        self._replans = 0
        try:
            self._start_leg(now)
        except RkiError as exc:
            self._fail(now, f"leg {self.leg + 1}: {exc}")
