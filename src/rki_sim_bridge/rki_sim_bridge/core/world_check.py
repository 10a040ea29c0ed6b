"""Geometric consistency checks of a loaded world.

The loader (:func:`rki_sim_bridge.core.world.load_world`) validates structure
and references; this module checks that the geometry agrees with the
topology: doors sit on walls with a gap of exactly the door width, regions do
not overlap, walls do not cut through regions, every region is reachable
through doors and elevators, landmarks and objects are where they claim to be.

Run as a script to check world files (shipped names or paths)::

    python -m rki_sim_bridge.core lecture_building path/to/other.yaml
"""

from __future__ import annotations

import math
import sys
from collections import deque
from typing import Sequence

import numpy as np

from .geometry import (interior_point, point_in_polygon, point_segment_distances,
                       polygon_centroid, polygon_edges)
from .world import Region, World, load_world

__all__ = ["check_world", "main"]

_TOL = 0.02  # [m] geometric tolerance of the checks


def _strict_cross(a: np.ndarray, b: np.ndarray, eps: float = 1e-9) -> bool:
    """Proper crossing of segments a, b (each [x0, y0, x1, y1]); touching does not count."""
    def orient(p, q, r):
        return (q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0])
    p0, p1, q0, q1 = a[:2], a[2:], b[:2], b[2:]
    d1, d2 = orient(q0, q1, p0), orient(q0, q1, p1)
    d3, d4 = orient(p0, p1, q0), orient(p0, p1, q1)
    return d1 * d2 < -eps and d3 * d4 < -eps


def _strictly_inside(x: float, y: float, poly: np.ndarray, tol: float = _TOL) -> bool:
    if not point_in_polygon(x, y, poly):
        return False
    return float(point_segment_distances(x, y, polygon_edges(poly)).min()) > tol


def _boundary_enters(pa: np.ndarray, pb: np.ndarray) -> bool:
    """True if some piece of polygon a's boundary lies strictly inside polygon b.

    Each edge of a is split at its intersections with the edges of b, so every piece is
    entirely inside, outside or on the boundary of b; the midpoint of each piece decides.
    """
    eb = polygon_edges(pb)
    for s in polygon_edges(pa):
        p0, d = s[:2], s[2:] - s[:2]
        ts = [0.0, 1.0]
        for q in eb:
            q0, e = q[:2], q[2:] - q[:2]
            den = d[0] * e[1] - d[1] * e[0]
            w = q0 - p0
            if abs(den) > 1e-12:
                t = (w[0] * e[1] - w[1] * e[0]) / den
                u = (w[0] * d[1] - w[1] * d[0]) / den
                if 0.0 < t < 1.0 and -1e-9 <= u <= 1.0 + 1e-9:
                    ts.append(t)
            else:  # parallel: collinear overlap ends split the edge too
                dd = float(d @ d)
                for r in (q0, q[2:]):
                    t = float((r - p0) @ d) / dd
                    if 0.0 < t < 1.0:
                        ts.append(t)
        ts.sort()
        for t0, t1 in zip(ts[:-1], ts[1:]):
            if t1 - t0 > 1e-9:
                m = p0 + 0.5 * (t0 + t1) * d
                if _strictly_inside(float(m[0]), float(m[1]), pb):
                    return True
    return False


def _regions_overlap(a: Region, b: Region) -> bool:
    """Whether two region polygons share interior area (touching boundaries do not count)."""
    pa, pb = np.asarray(a.polygon, float), np.asarray(b.polygon, float)
    if _boundary_enters(pa, pb) or _boundary_enters(pb, pa):
        return True
    ia, ib = interior_point(pa), interior_point(pb)
    return _strictly_inside(*ia, pb) or _strictly_inside(*ib, pa)


def _door_issues(world: World, index: int, robot_radius: float | None) -> list[str]:
    door = world.doors[index]
    tag = f"doors[{index}] ({door.name})"
    issues: list[str] = []
    px, py = door.position
    ra, rb = world.region(door.regions[0]), world.region(door.regions[1])
    edges_a = polygon_edges(np.asarray(ra.polygon, float))
    for reg in (ra, rb):
        d = float(point_segment_distances(px, py, polygon_edges(np.asarray(reg.polygon, float)))
                  .min())
        if d > _TOL:
            issues.append(f"{tag}: position ({px}, {py}) is {d:.3f} m off the boundary of "
                          f"region {reg.name!r}")
    if issues:
        return issues
    # Direction of the wall line: the edge of region A the door sits on.
    k = int(np.argmin(point_segment_distances(px, py, edges_a)))
    e = edges_a[k]
    t = np.array([e[2] - e[0], e[3] - e[1]])
    t /= np.linalg.norm(t)
    n = np.array([-t[1], t[0]])
    p = np.array([px, py])
    walls = [w for w in world.walls if w.floor == door.floor]
    intervals: list[tuple[float, float, str]] = []
    for w in walls:
        for s in w.segments():
            a, b = s[:2] - p, s[2:] - p
            if abs(a @ n) <= _TOL and abs(b @ n) <= _TOL:
                lo, hi = sorted((float(a @ t), float(b @ t)))
                intervals.append((lo, hi, w.entry))
    for lo, hi, entry in intervals:
        if lo < -_TOL and hi > _TOL:
            issues.append(f"{tag}: opening is blocked by wall {entry}")
            return issues
    left = max((hi for lo, hi, _ in intervals if hi <= _TOL), default=-math.inf)
    right = min((lo for lo, hi, _ in intervals if lo >= -_TOL), default=math.inf)
    if not math.isfinite(left) or not math.isfinite(right):
        issues.append(f"{tag}: no wall on {'both sides' if left == right else 'one side'} of "
                      f"the opening along its wall line")
        return issues
    gap = right - left
    if abs(gap - door.width) > _TOL or abs(0.5 * (left + right)) > _TOL:
        issues.append(f"{tag}: wall gap is {gap:.3f} m wide centred {0.5 * (left + right):+.3f} m "
                      f"from the door position, expected width {door.width} m centred at 0")
    # Nothing else (walls at an angle, obstacles) may cross the opening.
    shrink = max(0.5 * door.width - 0.01, 0.0)
    opening = np.concatenate([p - shrink * t, p + shrink * t])
    others = [(w.entry, w.segments()) for w in walls] + \
        [(o.entry, o.segments()) for o in world.obstacles + world.unmapped_obstacles
         if o.floor == door.floor]
    for entry, segs in others:
        for s in segs:
            if _strict_cross(opening, s):
                issues.append(f"{tag}: opening is crossed by {entry}")
                break
    if robot_radius is not None and door.width < 2.0 * robot_radius + 0.1:
        issues.append(f"{tag}: width {door.width} m leaves less than 5 cm per side for a robot "
                      f"of radius {robot_radius} m")
    return issues


def check_world(world: World, robot_radius: float | None = None) -> list[str]:
    """Check that the geometry of a world agrees with its topology.

    Args:
        world: A loaded world.
        robot_radius: If given, also check that doors are passable and the start pose
            is collision-free for a circular robot of this radius [m].

    Returns:
        One sentence per problem found (empty list if the world is consistent). Each
        names the entry, e.g. ``"doors[4] (door_Room23_Corridor22): ..."``.
    """
    issues: list[str] = []
    regions = world.regions
    # Regions on one floor must not overlap.
    for i in range(len(regions)):
        for j in range(i + 1, len(regions)):
            a, b = regions[i], regions[j]
            if a.floor == b.floor and _regions_overlap(a, b):
                issues.append(f"regions[{i}] ({a.name}) overlaps regions[{j}] ({b.name})")
    # Walls must not cut through the interior of a region.
    for w in world.walls:
        for s in w.segments():
            for q in (s[:2], s[2:], 0.5 * (s[:2] + s[2:])):
                for r in world.regions_on(w.floor):
                    if _strictly_inside(float(q[0]), float(q[1]), np.asarray(r.polygon, float)):
                        issues.append(f"{w.entry}: passes through the interior of region "
                                      f"{r.name!r} at ({q[0]:.2f}, {q[1]:.2f})")
                        break
                else:
                    continue
                break
    for i in range(len(world.doors)):
        issues += _door_issues(world, i, robot_radius)
    # Every region reachable from the start region through doors and elevators.
    adj: dict[str, set[str]] = {r.name: set() for r in regions}
    for d in world.doors:
        adj[d.regions[0]].add(d.regions[1])
        adj[d.regions[1]].add(d.regions[0])
    for el in world.elevators:
        for a in el.regions:
            adj[a].update(set(el.regions) - {a})
    start = world.region_at(world.start_floor, world.start_pose.x, world.start_pose.y)
    if start is None:
        issues.append(f"start: pose ({world.start_pose.x}, {world.start_pose.y}) lies in no "
                      f"region of floor {world.start_floor}")
        start = regions[0]
    seen = {start.name}
    queue = deque([start.name])
    while queue:
        for nb in adj[queue.popleft()]:
            if nb not in seen:
                seen.add(nb)
                queue.append(nb)
    for i, r in enumerate(regions):
        if r.name not in seen:
            issues.append(f"regions[{i}] ({r.name}): not reachable from {start.name!r} through "
                          "doors and elevators")
    # Landmarks inside a region or on a wall of their floor.
    for i, lm in enumerate(world.landmarks):
        on_wall = any(float(point_segment_distances(lm.x, lm.y, w.segments()).min()) <= _TOL
                      for w in world.walls if w.floor == lm.floor)
        if not on_wall and world.region_at(lm.floor, lm.x, lm.y) is None:
            issues.append(f"landmarks[{i}] (id {lm.id}): ({lm.x}, {lm.y}) is neither on a wall "
                          f"nor inside a region of floor {lm.floor}")
    for i, ob in enumerate(world.objects):
        if not world.region(ob.region).contains(ob.pose.x, ob.pose.y):
            issues.append(f"objects[{i}] ({ob.name}): pose ({ob.pose.x}, {ob.pose.y}) is not "
                          f"inside its region {ob.region!r}")
    # Elevator cabins must be congruent by translation (the ride keeps the relative pose).
    for i, el in enumerate(world.elevators):
        polys = [np.asarray(world.region(n).polygon, float) for n in el.regions]
        ref = polys[0] - np.array(polygon_centroid(polys[0]))
        for name, poly in zip(el.regions[1:], polys[1:]):
            rel = poly - np.array(polygon_centroid(poly))
            matched = len(rel) == len(ref) and any(
                float(np.abs(np.roll(rel, s, axis=0) - ref).max()) <= _TOL
                for s in range(len(rel)))
            if not matched:
                issues.append(f"elevators[{i}] ({el.name}): region {name!r} is not a translated "
                              f"copy of {el.regions[0]!r}; the ride keeps the pose relative to "
                              "the cabin centroid")
    if robot_radius is not None:
        geo = world.geometry(world.start_floor)
        if len(geo.segments):
            clear = float(point_segment_distances(world.start_pose.x, world.start_pose.y,
                                                  geo.segments).min())
            if clear < robot_radius:
                issues.append(f"start: clearance {clear:.3f} m is less than the robot radius "
                              f"{robot_radius} m")
    return issues


def main(argv: Sequence[str] | None = None) -> int:
    """Check world files given by path or shipped name; print issues.

    Args:
        argv: World paths or names (default: ``sys.argv[1:]``).

    Returns:
        Process exit code: 0 if all worlds are consistent, 1 otherwise.
    """
    args = list(sys.argv[1:] if argv is None else argv)
    bad = 0
    for arg in args:
        world = load_world(arg)
        issues = check_world(world, robot_radius=0.25)
        print(f"{world.source}: {'OK' if not issues else f'{len(issues)} issue(s)'}")
        for msg in issues:
            print(f"  {msg}")
        bad += bool(issues)
    return 1 if bad else 0
