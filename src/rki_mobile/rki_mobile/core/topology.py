"""Topological world model and global route planning (lecture 2.3, 2.4).

Lecture 2.3, "Topologische Weltmodellierung": rooms, corridors and elevators
are the nodes of a graph whose edges are the connections between them (doors,
passages, elevator rides); global route planning reads routes such as
Room23 -> Corridor22 -> Elevator2 -> Corridor1 -> Room12 off this graph.
Lecture 2.4 gives depth-first search as the simple search method (mark every
node visited, go on to an unmarked neighbour, back-track when none is left);
a shortest route over the edge costs is found with Dijkstra's algorithm.
The semantic layer (lecture 2.3: "Raum 1 ist mit Raum 2 verbunden", "In Raum 2
steht Paul's Tisch") is kept as subject/relation/object facts, so that a goal
may name an object instead of a room.
"""
from __future__ import annotations

import heapq
import math
from dataclasses import dataclass, field
from typing import Any, Iterable, Mapping

from rki_mobile.core.errors import InvalidInput, NoPathFound, UnknownName

NODE_KINDS = ("room", "corridor", "elevator", "door", "place")
EDGE_TYPES = ("door", "passage", "elevator")


@dataclass(frozen=True)
class TopoNode:
    """A node of the topological map.

    Attributes:
        name: Unique name, e.g. "Room23".
        kind: One of NODE_KINDS.
        floor: Floor number [1].
        x: Representative position (e.g. the region's centre), map frame [m].
        y: Representative position, map frame [m].
    """

    name: str
    kind: str
    floor: int
    x: float = 0.0
    y: float = 0.0


@dataclass(frozen=True)
class TopoEdge:
    """An undirected connection between two nodes.

    Attributes:
        a: Name of one node.
        b: Name of the other node.
        type: One of EDGE_TYPES.
        cost: Traversal cost [s], e.g. travel time plus an elevator's waiting time.
        name: Name of the door or passage ("" if none).
        via: Where the connection is crossed, map frame [m] (door centre).
        width: Clear width [m]; 0 if not applicable.
        open: False if the edge cannot be traversed.
    """

    a: str
    b: str
    type: str
    cost: float
    name: str = ""
    via: tuple[float, float] = (0.0, 0.0)
    width: float = 0.0
    open: bool = True

    def key(self) -> str:
        """Return the edge's "a|b" key (as accepted in closed-edge lists)."""
        return f"{self.a}|{self.b}"

    def other(self, name: str) -> str:
        """Return the node at the other end from ``name``."""
        return self.b if name == self.a else self.a


@dataclass(frozen=True)
class Fact:
    """A semantic fact (subject, relation, object), with an optional pose [m, m, rad]."""

    subject: str
    relation: str
    object: str
    pose: tuple[float, float, float] | None = None


@dataclass(frozen=True)
class Route:
    """A route through the topological map.

    Attributes:
        nodes: Node names from start to goal.
        edges: The edges between consecutive nodes (len(nodes) - 1).
        cost: Sum of the edge costs [s].
        expanded: Nodes visited by the search [1] (for comparing methods).
    """

    nodes: tuple[str, ...]
    edges: tuple[TopoEdge, ...]
    cost: float
    expanded: int


@dataclass
class TopologicalMap:
    """Nodes, typed weighted edges and semantic facts (lecture 2.3)."""

    nodes: dict[str, TopoNode] = field(default_factory=dict)
    edges: list[TopoEdge] = field(default_factory=list)
    facts: list[Fact] = field(default_factory=list)

    # ------------------------------------------------------------ building
    def add_node(self, node: TopoNode) -> None:
        """Add a node; raise InvalidInput for a duplicate name or a bad kind."""
        if not node.name:
            raise InvalidInput("a topological node needs a non-empty name")
        if node.name in self.nodes:
            raise InvalidInput(f"duplicate topological node '{node.name}'")
        if node.kind not in NODE_KINDS:
            raise InvalidInput(f"node '{node.name}': kind '{node.kind}' is not one of {', '.join(NODE_KINDS)}")
        if not (math.isfinite(node.x) and math.isfinite(node.y)):
            raise InvalidInput(f"node '{node.name}': position ({node.x}, {node.y}) is not finite")
        self.nodes[node.name] = node

    def add_edge(self, edge: TopoEdge) -> None:
        """Add an edge between known nodes; raise InvalidInput otherwise."""
        for end in (edge.a, edge.b):
            if end not in self.nodes:
                raise UnknownName("node", end, list(self.nodes))
        if edge.a == edge.b:
            raise InvalidInput(f"edge '{edge.key()}' joins a node to itself")
        if edge.type not in EDGE_TYPES:
            raise InvalidInput(f"edge '{edge.key()}': type '{edge.type}' is not one of {', '.join(EDGE_TYPES)}")
        if not (math.isfinite(edge.cost) and edge.cost >= 0.0):
            raise InvalidInput(f"edge '{edge.key()}': cost {edge.cost} must be finite and >= 0 [s]")
        self.edges.append(edge)

    def neighbours(self, name: str, closed: frozenset[str] = frozenset()) -> list[tuple[str, TopoEdge]]:
        """Return (neighbour, edge) pairs of ``name`` over open edges, in edge order."""
        out = []
        for e in self.edges:
            if name not in (e.a, e.b) or not e.open or _is_closed(e, closed):
                continue
            out.append((e.other(name), e))
        return out

    def resolve(self, target: str) -> str:
        """Return the node a goal names: a node itself, or the room an object is in.

        Raises:
            UnknownName: Neither a node nor an object with an "in" fact.
        """
        if target in self.nodes:
            return target
        for f in self.facts:
            if f.subject == target and f.relation == "in" and f.object in self.nodes:
                return f.object
        objects = [f.subject for f in self.facts if f.relation == "in"]
        raise UnknownName("room or object", target, list(self.nodes) + objects)

    # ------------------------------------------------------------ search
    def route_dfs(self, start: str, goal: str, closed: Iterable[str] = ()) -> Route:
        """Depth-first search as the lecture describes it (lecture 2.4, "Tiefensuche").

        From the start, go to a connected neighbour, then to one of its
        neighbours and so on; every node passed is marked at once and a marked
        node is never entered again. On reaching the goal the path so far is
        the route (not necessarily the shortest); at a node with no unmarked
        neighbour that is not the goal, go back along the path until a node
        with an unmarked neighbour is reached.

        Raises:
            UnknownName: start or goal is not a node.
            NoPathFound: the goal cannot be reached over open edges.
        """
        closed_set = self._check_request(start, goal, closed)
        marked = {start}
        path: list[str] = [start]
        via: list[TopoEdge] = []
        expanded = 1
        while path:
            here = path[-1]
            if here == goal:
                return Route(tuple(path), tuple(via), sum(e.cost for e in via), expanded)
            step = next(((n, e) for n, e in self.neighbours(here, closed_set) if n not in marked), None)
            if step is None:  # dead end: back-track
                path.pop()
                if via:
                    via.pop()
                continue
            marked.add(step[0])
            expanded += 1
            path.append(step[0])
            via.append(step[1])
        raise NoPathFound(self._unreachable_message(start, goal, closed_set))

    def route_shortest(self, start: str, goal: str, closed: Iterable[str] = ()) -> Route:
        """Return the route of least total edge cost (Dijkstra).

        Raises:
            UnknownName: start or goal is not a node.
            NoPathFound: the goal cannot be reached over open edges.
        """
        closed_set = self._check_request(start, goal, closed)
        best = {start: 0.0}
        back: dict[str, tuple[str, TopoEdge]] = {}
        heap: list[tuple[float, int, str]] = [(0.0, 0, start)]
        counter = 1
        done: set[str] = set()
        while heap:
            cost, _, here = heapq.heappop(heap)
            if here in done:
                continue
            done.add(here)
            if here == goal:
                nodes, edges = [goal], []
                while nodes[-1] != start:
                    prev, edge = back[nodes[-1]]
                    nodes.append(prev)
                    edges.append(edge)
                return Route(tuple(reversed(nodes)), tuple(reversed(edges)), cost, len(done))
            for n, e in self.neighbours(here, closed_set):
                c = cost + e.cost
                if n not in done and c < best.get(n, math.inf):
                    best[n] = c
                    back[n] = (here, e)
                    heapq.heappush(heap, (c, counter, n))
                    counter += 1
        raise NoPathFound(self._unreachable_message(start, goal, closed_set))

    def route(self, start: str, goal: str, method: str = "shortest", closed: Iterable[str] = ()) -> Route:
        """Plan a route with ``method`` "dfs" or "shortest"; goal may name an object."""
        goal_node = self.resolve(goal) if goal not in self.nodes else goal
        if method == "dfs":
            return self.route_dfs(start, goal_node, closed)
        if method == "shortest":
            return self.route_shortest(start, goal_node, closed)
        raise InvalidInput(f"unknown route method '{method}'; valid: dfs, shortest")

    # ------------------------------------------------------------ helpers
    def _check_request(self, start: str, goal: str, closed: Iterable[str]) -> frozenset[str]:
        for end in (start, goal):
            if end not in self.nodes:
                raise UnknownName("node", end, list(self.nodes))
        closed_set = frozenset(closed)
        keys = {e.key() for e in self.edges} | {e.name for e in self.edges if e.name}
        unknown = [c for c in closed_set if c not in keys and _flip(c) not in keys]
        if unknown:
            raise UnknownName("edge", unknown[0], sorted(keys))
        return closed_set

    def _unreachable_message(self, start: str, goal: str, closed: frozenset[str]) -> str:
        reach = {start}
        todo = [start]
        while todo:
            for n, _ in self.neighbours(todo.pop(), closed):
                if n not in reach:
                    reach.add(n)
                    todo.append(n)
        shut = [e.key() for e in self.edges if not e.open or _is_closed(e, closed)]
        msg = f"'{goal}' is not reachable from '{start}'; reachable: {', '.join(sorted(reach))}"
        if shut:
            msg += f"; closed edges: {', '.join(shut)}"
        return msg


def _flip(key: str) -> str:
    a, _, b = key.partition("|")
    return f"{b}|{a}"


def _is_closed(edge: TopoEdge, closed: frozenset[str]) -> bool:
    return bool(closed) and (edge.key() in closed or _flip(edge.key()) in closed or (edge.name and edge.name in closed))


def _require(entry: Mapping[str, Any], key: str, where: str) -> Any:
    if key not in entry:
        raise InvalidInput(f"{where}: missing key '{key}'")
    return entry[key]


def map_from_dict(data: Mapping[str, Any], source: str = "<dict>") -> TopologicalMap:
    """Build a TopologicalMap from a plain description (a parsed YAML file).

    The description has ``nodes`` (name, kind, floor, x, y), ``edges`` (from,
    to, type, cost, optional name/via/width/open) and optional ``facts``
    (subject, relation, object, optional pose [x, y, yaw]). Errors name the
    source and the entry, e.g. ``building.yaml: edges[3]: missing key 'to'``.
    """
    if not isinstance(data, Mapping):
        raise InvalidInput(f"{source}: expected a mapping with 'nodes' and 'edges'")
    topo = TopologicalMap()
    sections = (("nodes", _node_from_dict, topo.add_node),
                ("edges", _edge_from_dict, topo.add_edge),
                ("facts", _fact_from_dict, topo.facts.append))
    for key, parse, add in sections:
        entries = data.get(key, [] if key == "facts" else None)
        if entries is None:
            raise InvalidInput(f"{source}: missing key '{key}'")
        if not isinstance(entries, list):
            raise InvalidInput(f"{source}: '{key}' must be a list")
        for i, entry in enumerate(entries):
            where = f"{source}: {key}[{i}]"
            try:
                if not isinstance(entry, Mapping):
                    raise InvalidInput("expected a mapping")
                add(parse(entry, where))
            except InvalidInput as exc:
                text = str(exc)
                raise InvalidInput(text if text.startswith(where) else f"{where}: {text}") from exc
            except (TypeError, ValueError, IndexError) as exc:
                raise InvalidInput(f"{where}: malformed value: {exc}") from exc
    return topo


def _node_from_dict(n: Mapping[str, Any], where: str) -> TopoNode:
    return TopoNode(str(_require(n, "name", where)), str(_require(n, "kind", where)),
                    int(n.get("floor", 0)), float(n.get("x", 0.0)), float(n.get("y", 0.0)))


def _edge_from_dict(e: Mapping[str, Any], where: str) -> TopoEdge:
    via = e.get("via", (0.0, 0.0))
    return TopoEdge(str(_require(e, "from", where)), str(_require(e, "to", where)),
                    str(_require(e, "type", where)), float(_require(e, "cost", where)),
                    str(e.get("name", "")), (float(via[0]), float(via[1])),
                    float(e.get("width", 0.0)), bool(e.get("open", True)))


def _fact_from_dict(f: Mapping[str, Any], where: str) -> Fact:
    pose = f.get("pose")
    return Fact(str(_require(f, "subject", where)), str(_require(f, "relation", where)),
                str(_require(f, "object", where)),
                None if pose is None else (float(pose[0]), float(pose[1]), float(pose[2])))


# ---------------------------------------------------------------- from a building description
def _shape_centroid(entry: Mapping[str, Any], where: str) -> tuple[float, float]:
    """Centroid [m] of a ``polygon``, ``rect`` or ``box`` entry of a building description."""
    if "rect" in entry:
        x0, y0, x1, y1 = (float(v) for v in entry["rect"])
        return 0.5 * (x0 + x1), 0.5 * (y0 + y1)
    if "box" in entry:
        cx, cy = (float(v) for v in entry["box"]["center"])
        return cx, cy
    if "polygon" in entry:
        pts = [(float(p[0]), float(p[1])) for p in entry["polygon"]]
        a = cx = cy = 0.0
        for (x0, y0), (x1, y1) in zip(pts, pts[1:] + pts[:1]):
            cross = x0 * y1 - x1 * y0
            a += cross
            cx += (x0 + x1) * cross
            cy += (y0 + y1) * cross
        if abs(a) < 1e-12:
            raise InvalidInput(f"{where}: polygon has zero area")
        return cx / (3.0 * a), cy / (3.0 * a)
    raise InvalidInput(f"{where}: needs one of 'polygon', 'rect' or 'box'")


def topology_from_building(data: Mapping[str, Any], source: str = "<dict>", speed: float = 0.5,
                           passage_width: float = 1.5) -> TopologicalMap:
    """Build the topological map from a semantic building description (lecture 2.3).

    The description is the world format of the simulator (its semantic part):
    ``regions`` (name, type room/corridor/elevator, floor, shape), ``doors``
    (name, the two regions, position, width), ``elevators`` (name, the cabin
    region of each floor, delay) and ``objects`` (name, region, pose). Every
    region becomes a node at its centroid, except elevator cabins: an
    elevator with all its cabins is one node named after the elevator (the
    lecture's "Fahrstuhl2", through which Room23 -> Corridor22 -> Elevator2 ->
    Corridor1 -> Room12 runs). Doors become edges of type ``door``, or
    ``passage`` when both sides are corridors or the opening is at least
    ``passage_width`` wide, or ``elevator`` when one side is a cabin; the cost
    is the travel time between the centroids through the door at ``speed``
    [m/s], plus half the elevator's delay for each cabin door. Objects become
    "in" facts and every door a "connected_to" fact.

    Raises:
        InvalidInput: A missing section or key, or a door to an unknown region (named).
    """
    if not (isinstance(data, Mapping) and isinstance(data.get("regions"), list)):
        raise InvalidInput(f"{source}: expected a building description with a list 'regions'")
    if not (math.isfinite(speed) and speed > 0.0):
        raise InvalidInput(f"speed must be > 0 m/s, got {speed}")
    cabins: dict[str, tuple[str, float]] = {}
    for i, e in enumerate(data.get("elevators", []) or []):
        where = f"{source}: elevators[{i}]"
        for r in _require(e, "regions", where):
            cabins[str(r)] = (str(_require(e, "name", where)), float(e.get("delay", 0.0)))
    topo = TopologicalMap()
    centre: dict[str, tuple[float, float]] = {}
    kinds: dict[str, str] = {}
    for i, r in enumerate(data["regions"]):
        where = f"{source}: regions[{i}]"
        name, kind = str(_require(r, "name", where)), str(_require(r, "type", where))
        centre[name] = _shape_centroid(r, where)
        kinds[name] = kind
        node_name = cabins[name][0] if name in cabins else name
        if node_name not in topo.nodes:
            try:
                topo.add_node(TopoNode(node_name, "elevator" if name in cabins else kind,
                                       int(r.get("floor", 0)), *centre[name]))
            except InvalidInput as exc:
                raise InvalidInput(f"{where}: {exc}") from exc

    def node_of(region: str) -> str:
        return cabins[region][0] if region in cabins else region
    for i, d in enumerate(data.get("doors", []) or []):
        where = f"{source}: doors[{i}]"
        a, b = (str(v) for v in _require(d, "regions", where))
        for r in (a, b):
            if r not in centre:
                raise UnknownName("region", r, list(centre))
        px, py = (float(v) for v in _require(d, "position", where))
        width = float(d.get("width", 0.0))
        dist = math.dist(centre[a], (px, py)) + math.dist((px, py), centre[b])
        cost = dist / speed + sum(0.5 * cabins[r][1] for r in (a, b) if r in cabins)
        if a in cabins or b in cabins:
            kind = "elevator"
        elif (kinds[a] == kinds[b] == "corridor") or width >= passage_width:
            kind = "passage"
        else:
            kind = "door"
        name = str(d.get("name", ""))
        try:
            topo.add_edge(TopoEdge(node_of(a), node_of(b), kind, cost, name, (px, py), width))
        except InvalidInput as exc:
            raise InvalidInput(f"{where}: {exc}") from exc
        topo.facts.append(Fact(node_of(a), "connected_to", node_of(b)))
    for i, o in enumerate(data.get("objects", []) or []):
        where = f"{source}: objects[{i}]"
        region = str(_require(o, "region", where))
        if region not in centre:
            raise UnknownName("region", region, list(centre))
        pose = o.get("pose")
        topo.facts.append(Fact(str(_require(o, "name", where)), "in", node_of(region),
                               None if pose is None else tuple(float(v) for v in pose)))
    return topo


def map_to_dict(topo: TopologicalMap) -> dict[str, Any]:
    """Return the plain description (as read by :func:`map_from_dict`) of a map."""
    return {
        "nodes": [{"name": n.name, "kind": n.kind, "floor": n.floor, "x": round(n.x, 4), "y": round(n.y, 4)}
                  for n in topo.nodes.values()],
        "edges": [{"from": e.a, "to": e.b, "type": e.type, "cost": round(e.cost, 3), "name": e.name,
                   "via": [round(e.via[0], 4), round(e.via[1], 4)], "width": e.width, "open": e.open}
                  for e in topo.edges],
        "facts": [{"subject": f.subject, "relation": f.relation, "object": f.object,
                   **({} if f.pose is None else {"pose": [round(v, 4) for v in f.pose]})} for f in topo.facts],
    }


def _main() -> int:
    """``python -m rki_mobile.core.topology WORLD.yaml``: print the topological map of a building as YAML."""
    import sys

    import yaml
    if len(sys.argv) != 2:
        print(_main.__doc__, file=sys.stderr)
        return 2
    path = sys.argv[1]
    with open(path, encoding="utf-8") as f:
        topo = topology_from_building(yaml.safe_load(f), path)
    print("# Topological map of the lecture building (lecture 2.3), generated from the simulator's")
    print("# world file by: python -m rki_mobile.core.topology "
          "src/rki_sim_bridge/rki_sim_bridge/worlds/lecture_building.yaml")
    print("# (a workspace test checks that it is up to date). Format: see rki_mobile/README.md.")
    print(yaml.safe_dump(map_to_dict(topo), sort_keys=False, default_flow_style=None, width=120), end="")
    return 0


if __name__ == "__main__":
    raise SystemExit(_main())
