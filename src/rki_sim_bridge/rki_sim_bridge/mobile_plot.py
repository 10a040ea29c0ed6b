"""The summary picture of a mobile run from its bag: map, line map, paths and trajectories per floor.

One panel per floor the robot was on, in the order it got there (a floor
change is read from ``/floor`` in receive order). Colours:

* walls dark grey, mapped obstacles light grey, obstacles that are not on the
  map (``KIND_UNMAPPED_OBSTACLE`` of ``/world_map``) red;
* the line map (the last ``/line_map`` of each floor) blue;
* the planned paths (``/goal_path``, else ``/coverage_path``, else ``/plan``) green;
* the ground-truth trajectory (``/ground_truth``) black, the fused pose
  (``/pose``) light blue;
* orange dots where the navigator's blend weight λ was above 0
  (``/avoidance_state``, placed at the ground-truth position of that moment).
"""
from __future__ import annotations

import numpy as np

from rki_sim_bridge.bags import Bag
from rki_sim_bridge.png import Canvas, hstack

KIND_WALL, KIND_OBSTACLE, KIND_REGION, KIND_UNMAPPED = 0, 1, 2, 3
TOPICS = ("/world_map", "/floor", "/line_map", "/goal_path", "/coverage_path", "/plan", "/ground_truth", "/pose",
          "/avoidance_state")
COLOR = {"wall": (90, 90, 90), "obstacle": (200, 200, 200), "unmapped": (220, 40, 40), "lines": (30, 80, 230),
         "path": (0, 160, 60), "truth": (0, 0, 0), "pose": (120, 190, 255), "avoid": (255, 150, 0),
         "region": (238, 238, 238)}


def read_run(bag: Bag) -> dict:
    """Everything the picture needs, per floor, in one pass over the bag."""
    present = [t for t in TOPICS if t in bag.topics]
    world = None
    floor = None
    floors: list[int] = []
    lines: dict[int, np.ndarray] = {}
    paths: dict[int, list[np.ndarray]] = {}
    truth: dict[int, list[tuple[float, float]]] = {}
    pose: dict[int, list[tuple[float, float]]] = {}
    avoid: dict[int, list[tuple[float, float]]] = {}
    plan_topic = next((t for t in ("/goal_path", "/coverage_path", "/plan") if t in present), "/plan")
    last_truth = None
    for raw in bag.messages(present):
        m = bag.decode(raw)
        if raw.topic == "/world_map" and world is None:
            world = m
        elif raw.topic == "/floor":
            floor = int(m.data)
            if floor not in floors:
                floors.append(floor)
        elif floor is None:
            continue
        elif raw.topic == "/line_map":
            lines[int(m.floor)] = np.array([[s.start.x, s.start.y, s.end.x, s.end.y] for s in m.lines]).reshape(-1, 4)
        elif raw.topic == plan_topic:
            pts = np.array([[p.pose.position.x, p.pose.position.y] for p in m.poses]).reshape(-1, 2)
            if len(pts) >= 2:
                paths.setdefault(floor, []).append(pts)
        elif raw.topic == "/ground_truth":
            last_truth = (m.pose.pose.position.x, m.pose.pose.position.y)
            truth.setdefault(floor, []).append(last_truth)
        elif raw.topic == "/pose":
            pose.setdefault(floor, []).append((m.pose.pose.position.x, m.pose.pose.position.y))
        elif raw.topic == "/avoidance_state" and m.weight > 0.0 and last_truth is not None:
            avoid.setdefault(floor, []).append(last_truth)
    return {"world": world, "floors": floors, "lines": lines, "paths": paths, "truth": truth, "pose": pose,
            "avoid": avoid}


def _jump_split(pts: np.ndarray, limit: float = 1.0) -> list[np.ndarray]:
    """Pieces of a trajectory without jumps (an elevator ride or a re-initialisation)."""
    if len(pts) < 2:
        return [pts]
    cut = np.flatnonzero(np.hypot(*np.diff(pts, axis=0).T) > limit) + 1
    return np.split(pts, cut)


def floor_panel(run: dict, floor: int, width: int) -> np.ndarray:
    """The picture of one floor."""
    world = run["world"]
    polys = [p for p in world.polygons if int(p.floor) == floor] if world is not None else []
    pts = [(v.x, v.y) for p in polys for v in p.vertices]
    pts += run["truth"].get(floor, [])
    arr = np.array(pts, dtype=float).reshape(-1, 2)
    lo, hi = arr.min(axis=0) - 0.5, arr.max(axis=0) + 0.5
    canvas = Canvas((float(lo[0]), float(lo[1]), float(hi[0]), float(hi[1])), width)
    for kind in (KIND_REGION, KIND_OBSTACLE, KIND_UNMAPPED, KIND_WALL):
        for p in polys:
            if int(p.kind) != kind:
                continue
            v = np.array([(q.x, q.y) for q in p.vertices], dtype=float)
            if kind == KIND_WALL:
                canvas.polyline(np.vstack((v, v[:1])) if p.closed else v, COLOR["wall"], 3)
            elif kind == KIND_REGION:
                canvas.polyline(np.vstack((v, v[:1])), COLOR["region"], 1)
            else:
                canvas.polygon(v, COLOR["obstacle" if kind == KIND_OBSTACLE else "unmapped"])
    for seg in run["lines"].get(floor, np.zeros((0, 4))):
        canvas.line(seg[:2], seg[2:], COLOR["lines"], 3)
    for path in run["paths"].get(floor, []):
        canvas.polyline(path, COLOR["path"], 1)
    for key in ("pose", "truth"):
        for piece in _jump_split(np.array(run[key].get(floor, []), dtype=float).reshape(-1, 2)):
            if len(piece) >= 2:
                canvas.polyline(piece, COLOR[key], 1 if key == "truth" else 3)
    for x, y in run["avoid"].get(floor, [])[::5]:
        canvas.polygon(np.array([[x - 0.06, y - 0.06], [x + 0.06, y - 0.06], [x + 0.06, y + 0.06],
                                 [x - 0.06, y + 0.06]]), COLOR["avoid"])
    return canvas.img


def mobile_summary_image(bag: Bag, width: int = 900) -> tuple[np.ndarray, dict] | None:
    """The summary picture (panels side by side) and what it shows; None without /world_map and /floor."""
    run = read_run(bag)
    if run["world"] is None or not run["floors"]:
        return None
    panels = [floor_panel(run, f, width) for f in run["floors"]]
    info = {"floors": run["floors"],
            "lines": {f: int(len(v)) for f, v in run["lines"].items()},
            "paths": {f: len(v) for f, v in run["paths"].items()},
            "truth_samples": {f: len(v) for f, v in run["truth"].items()},
            "avoidance_samples": sum(len(v) for v in run["avoid"].values())}
    img = hstack(panels, gap=12) if len(panels) > 1 else panels[0]
    return img, info


__all__ = ["mobile_summary_image", "read_run", "floor_panel"]
