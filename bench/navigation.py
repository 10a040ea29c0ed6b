#!/usr/bin/env python3
"""Navigation benchmark: goal module + zone-blended avoidance in closed loop (lecture 2.1).

Seeded episodes in the simulator's ``lecture_building``: the
:class:`GoalManager` ("Zielvorgabemodul") routes over a topological map built
here from the world's regions, doors and elevator (lecture 2.3), plans each
floor with the visibility graph (lecture 2.4) on the mapped geometry grown by
R + 0.15 m, and the :class:`Navigator` drives the core :class:`MobileSim` with
R = λ(d) R_Hind + (1 - λ(d)) R_Bahn (lecture 2.1, four zones). Obstacles on the
way that the map does not know: the world's own unmapped obstacles (a box, a
trolley, a bin) and 1-2 random boxes per episode placed on the planned path
(passable: a path with radius R + 0.1 must still exist). Each episode's route is then
checked on the *true* map (map plus every unmapped obstacle) with radius R + 0.1 between
the doors it crosses; if the boxes block it after all, they are drawn again with another
seed (up to 5 times), else the episode is reported as "blocked by construction" and left
out of goal_rate (never silently dropped).

Closed loop, 50 Hz navigator step: all sensors at the core's default rates
(sonar and laser 10 Hz, bumper, encoders, gyro 50 Hz, landmarks 5 Hz) with the
``mobile_sim`` node's default drive noise. The pose is the **EKF estimate**
(odometry prediction, gyro and landmark updates, as bench/localization.py);
after an elevator ride the EKF is re-initialised at the arrival cabin (estimate
shifted by the cabin offset). Ground truth is used only for the figures.

Figures:

* goal_rate: episodes whose goal was reached, of those not blocked by construction
  (target >= 0.95).
* collisions: bumper contact events (rising edges of any sector; target 0).
* mean_path_deviation_m: mean true distance to the planned path over the
  ground-truth samples with λ = 0 (outside avoidance) while driving.
* reaction_ms: from the stamp of the first sensor scan that shows a point in
  the collision zone to the first navigator step that commands v = ω = 0,
  in simulated time (target <= one sensor period + 10 ms = 110 ms). Natural
  entries are rare, so each episode also injects one phantom point 0.03 m in
  front of the footprint into one laser scan while the robot drives (a person
  stepping in); both kinds are reported. While the navigator backs off out of the
  collision zone (mode RETREAT, after it has stopped) no new natural event starts.
* room23_to_room12_s: the lecture route Room23 -> Corridor22 -> Elevator2 ->
  (ride) -> Elevator1 -> Corridor1 -> Room12 in episode 0 (no random boxes).

Run from the repository root::

    .venv/bin/python bench/navigation.py [--episodes 20] [--seed 1]

Prints a table, writes bench/results/navigation.json and navigation.png.
"""
from __future__ import annotations

import argparse
import dataclasses
import json
import math
import platform
import statistics
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
for pkg in ("rki_mobile", "rki_sim_bridge"):
    try:
        __import__(pkg)
    except ImportError:
        sys.path.insert(0, str(ROOT / "src" / pkg))
sys.path.insert(0, str(Path(__file__).resolve().parent))

from _png import Canvas, save_png  # noqa: E402
from localization import DRIVE, noise_parameters  # noqa: E402
from rki_mobile.core.ekf import LocalizationEkf  # noqa: E402
from rki_mobile.core.errors import RkiError  # noqa: E402
from rki_mobile.core.geometry2d import Pose2D as MPose  # noqa: E402
from rki_mobile.core.navigation import (ElevatorCall, GoalConfig, GoalManager, GoalState, Mode,  # noqa: E402
                                        Navigator, NavigatorConfig, laser_readings, sonar_readings)
from rki_mobile.core.odometry import Odometry  # noqa: E402
from rki_mobile.core.planning import PLANNERS, PolygonMap  # noqa: E402
from rki_mobile.core.topology import TopoEdge, TopologicalMap, TopoNode  # noqa: E402
from rki_sim_bridge.core import (BumperSample, EncoderSample, GroundTruth, GyroSample,  # noqa: E402
                                 LandmarkSample, LaserScanSample, MobileSim, Obstacle, Pose2D, SimConfig,
                                 SonarSample, load_world)

PERIOD = 0.02
TARGETS = {"goal_rate": 0.95, "collisions": 0, "reaction_ms": 110.0}
PHANTOM_GAP = 0.03


# ------------------------------------------------------------------------------ world -> models
def floor_map(world, floor: int) -> PolygonMap:
    """Mapped geometry of a floor (walls incl. glass, mapped obstacles) as a PolygonMap."""
    seg = np.asarray(world.geometry(floor).map_segments)
    lo = np.minimum(seg[:, :2], seg[:, 2:]).min(axis=0)
    hi = np.maximum(seg[:, :2], seg[:, 2:]).max(axis=0)
    walls = [s for wall in world.walls if wall.floor == floor for s in wall.segments()]
    obst = [o.polygon for o in world.obstacles if o.floor == floor and o.mapped]
    return PolygonMap.create((lo[0], lo[1], hi[0], hi[1]), obst, walls)


def topology_of(world) -> TopologicalMap:
    """Topological map of the world: one node per region, door and elevator edges (lecture 2.3)."""
    topo = TopologicalMap()
    for r in world.regions:
        cx, cy = r.centroid
        topo.add_node(TopoNode(r.name, r.kind, r.floor, float(cx), float(cy)))
    for d in world.doors:
        a, b = topo.nodes[d.regions[0]], topo.nodes[d.regions[1]]
        cost = (math.hypot(a.x - d.position[0], a.y - d.position[1])
                + math.hypot(b.x - d.position[0], b.y - d.position[1])) / 0.4
        topo.add_edge(TopoEdge(a.name, b.name, "door", cost, d.name, tuple(d.position), d.width))
    for e in world.elevators:
        for i, a in enumerate(e.regions):
            for b in e.regions[i + 1:]:
                topo.add_edge(TopoEdge(a, b, "elevator", e.delay + 10.0, e.name))
    for o in world.objects:
        from rki_mobile.core.topology import Fact
        topo.facts.append(Fact(o.name, "in", o.region, (o.pose.x, o.pose.y, o.pose.theta)))
    return topo


def box(cx: float, cy: float, size: float, yaw: float) -> tuple[tuple[float, float], ...]:
    """Square of side ``size`` [m] centred at (cx, cy), rotated by yaw [rad]."""
    h = size / 2
    c, s = math.cos(yaw), math.sin(yaw)
    return tuple((cx + c * x - s * y, cy + s * x + c * y) for x, y in ((-h, -h), (h, -h), (h, h), (-h, h)))


def place_boxes(rng: np.random.Generator, world, maps: dict[int, PolygonMap], legs: list[tuple[int, np.ndarray]],
                n: int, r: float) -> list[Obstacle]:
    """Up to n random boxes on the planned paths, away from doors/ends, still passable with R + 0.1."""
    out: list[Obstacle] = []
    doors = np.array([d.position for d in world.doors])
    for _ in range(200):
        if len(out) >= n:
            break
        floor, path = legs[int(rng.integers(len(legs)))]
        seg = np.hypot(*np.diff(path, axis=0).T)
        total = float(seg.sum())
        if total < 4.0:
            continue
        s = rng.uniform(1.5, total - 1.5)
        cum = np.concatenate(([0.0], np.cumsum(seg)))
        i = int(np.searchsorted(cum, s) - 1)
        t = (s - cum[i]) / seg[i]
        p = path[i] + t * (path[i + 1] - path[i])
        dirn = (path[i + 1] - path[i]) / seg[i]
        p = p + rng.uniform(-0.2, 0.2) * np.array([-dirn[1], dirn[0]])
        if np.min(np.hypot(*(doors - p).T)) < 1.3 or min(np.hypot(*(path[0] - p)), np.hypot(*(path[-1] - p))) < 1.5:
            continue
        reg = world.region_at(floor, float(p[0]), float(p[1]))
        if reg is None or reg.kind == "elevator":
            continue
        size = float(rng.uniform(0.3, 0.5))
        poly = box(float(p[0]), float(p[1]), size, float(rng.uniform(0, math.pi)))
        base = maps[floor]
        if np.min(base.clearance(np.array(poly))) < 0.1:
            continue
        others = [o.polygon for o in world.unmapped_obstacles if o.floor == floor] + \
            [o.polygon for o in out if o.floor == floor]
        test = PolygonMap.create(base.bounds, list(base.obstacles) + others + [poly], base.walls)
        try:
            PLANNERS["visibility"](test, path[0], path[-1], r + 0.1)
        except RkiError:
            continue
        out.append(Obstacle(f"random_box_{len(out)}", floor, poly, mapped=False, entry="bench"))
    return out


def true_map(world, maps: dict[int, PolygonMap], floor: int, extra: list[Obstacle]) -> PolygonMap:
    """The floor as it really is: the map plus every unmapped obstacle (the world's and the random boxes)."""
    base = maps[floor]
    unmapped = [o.polygon for o in world.unmapped_obstacles if o.floor == floor] + \
        [o.polygon for o in extra if o.floor == floor]
    return PolygonMap.create(base.bounds, list(base.obstacles) + unmapped, base.walls)


def route_blocked(world, maps: dict[int, PolygonMap], legs: list[tuple[int, np.ndarray]], extra: list[Obstacle],
                  radius: float) -> str:
    """Why the route is blocked by construction ("" if it is passable).

    Checked on the true map (mapped geometry plus all unmapped obstacles) with the given
    radius, piecewise between the doors the route crosses (the goal module's waypoints;
    a piece may detour through other rooms, as a replan may).
    """
    for floor, path in legs:
        tm = true_map(world, maps, floor, extra)
        doors = np.array([d.position for d in world.doors if world.region(d.regions[0]).floor == floor])
        cut = [0]
        for i in range(1, len(path) - 1):
            if len(doors) and np.min(np.hypot(*(doors - path[i]).T)) < 1e-6:
                cut.append(i)
        cut.append(len(path) - 1)
        for a, b in zip(cut[:-1], cut[1:]):
            try:
                PLANNERS["visibility"](tm, path[a], path[b], radius)
            except RkiError as exc:
                return (f"floor {floor}: no way with radius {radius:.2f} m from ({path[a][0]:.2f}, "
                        f"{path[a][1]:.2f}) to ({path[b][0]:.2f}, {path[b][1]:.2f}): {exc}")
    return ""


# ------------------------------------------------------------------------------ one episode
def episode(k: int, seed: int, base_world, maps, topo, start_region: str, goal: str, boxes: int,
            record: bool = False) -> dict:
    """Drive one goal in closed loop; return its figures."""
    rng = np.random.default_rng(seed * 1000 + k)
    reg = base_world.region(start_region)
    sx, sy = reg.centroid
    nav_cfg = NavigatorConfig()
    R = nav_cfg.zones.robot_radius
    gcfg = GoalConfig(robot_radius=R)
    nav = Navigator(nav_cfg)
    dry = GoalManager(topo, maps, nav, lambda f: ElevatorCall(False, "dry run"),
                      lambda f, x, y: (lambda r: r.name if r else None)(base_world.region_at(f, x, y)), gcfg)
    start_xy = dry.free_point(maps[reg.floor], np.array([sx, sy]), dry.plan_radius + 0.05, 1.5)
    legs = dry.plan_preview(goal, reg.floor, float(start_xy[0]), float(start_xy[1]))
    extra = place_boxes(rng, base_world, maps, legs, boxes, R)
    # an episode whose way the random boxes really block is not the navigator's fault: check the
    # true map with R + 0.1 (the avoidance needs R + its side margin of 0.08) and draw the boxes
    # again with another seed; after 5 attempts the episode counts as "blocked by construction"
    route_check = "passable"
    why = route_blocked(base_world, maps, legs, extra, R + 0.1)
    attempt = 0
    while why and attempt < 5:
        attempt += 1
        extra = place_boxes(np.random.default_rng([seed, k, attempt]), base_world, maps, legs, boxes, R)
        why_new = route_blocked(base_world, maps, legs, extra, R + 0.1)
        route_check = f"regenerated {attempt}x ({why})" if not why_new else route_check
        why = why_new
    if why:
        route_check = f"blocked by construction: {why}"
    world = dataclasses.replace(base_world, unmapped_obstacles=base_world.unmapped_obstacles + tuple(extra),
                                _cache={})
    th0 = float(rng.uniform(-math.pi, math.pi))
    start = Pose2D(float(start_xy[0]), float(start_xy[1]), th0)
    sim_cfg = SimConfig(seed=seed * 1000 + k, drive=DRIVE)
    sim = MobileSim(world, sim_cfg, start, reg.floor)
    odo_cfg, ekf_cfg, bias_std = noise_parameters(sim_cfg)
    lm_map = {f: {lm.id: (lm.x, lm.y) for lm in world.landmarks if lm.floor == f} for f in world.floor_numbers}
    odo = Odometry(odo_cfg, MPose(start.x, start.y, start.theta))
    p0 = np.diag([0.03 ** 2, 0.03 ** 2, math.radians(1.0) ** 2])
    ekf = LocalizationEkf(ekf_cfg, lm_map, MPose(start.x, start.y, start.theta), p0, 0.0, reg.floor, 0.0, bias_std)

    def call(floor: int) -> ElevatorCall:
        res = sim.request_elevator(floor)
        return ElevatorCall(res.accepted, res.reason, res.arrival_time)

    gm = GoalManager(topo, maps, nav, call,
                     lambda f, x, y: (lambda r: r.name if r else None)(world.region_at(f, x, y)), gcfg)
    # let the sensors start
    for s in sim.step(0.2):
        pass
    nav.update_pose(sim.time, ekf.pose)
    deviation: list[float] = []
    lam_pts: list[tuple[int, float, float]] = []
    driven: list[tuple[int, float, float]] = []
    reactions_nat: list[float] = []
    reactions_inj: list[float] = []
    pending: float | None = None
    pending_kind = ""
    contacts = 0
    touching_prev = False
    was_riding = False
    phantom_t = float(rng.uniform(6.0, 20.0))
    phantom_done = False
    min_true_gap = math.inf
    status = gm.set_goal(goal, sim.time, sim.floor)
    length = sum(float(np.sum(np.hypot(*np.diff(p, axis=0).T))) for _, p in legs)
    t_limit = sim.time + 60.0 + 4.0 * length / 0.5 + 40.0 * (len(legs) - 1)
    last = status
    t0 = sim.time
    lam_now = 0.0
    backing_off = False
    geo_segments = {f: world.geometry(f).segments for f in world.floor_numbers}
    while gm.state not in (GoalState.REACHED, GoalState.FAILED) and sim.time < t_limit:
        for s in sim.step(PERIOD):
            if isinstance(s, EncoderSample):
                ekf.predict_odometry(odo.update(s.stamp, s.angle_left, s.angle_right))
            elif isinstance(s, GyroSample):
                ekf.update_gyro(s.stamp, s.yaw_rate)
            elif isinstance(s, LandmarkSample):
                if s.floor == ekf.floor:
                    ekf.update_landmarks(s.stamp, s.floor, s.ids, s.ranges, s.bearings)
            elif isinstance(s, SonarSample):
                rd = sonar_readings(s.stamp, s.bearings, s.ranges, s.ring_radius, s.cone_angle,
                                    s.range_min, s.range_max)
                nav.update_readings(rd)
                gap = float(np.nanmin(np.where(np.isneginf(s.ranges), s.range_min, s.ranges)))
                if gap < nav_cfg.zones.d_collision and pending is None and abs(last.v) + abs(last.omega) > 0 \
                        and not backing_off:
                    pending, pending_kind = s.stamp, "natural"
            elif isinstance(s, LaserScanSample):
                ranges = s.ranges.copy()
                if (not phantom_done and s.stamp >= phantom_t and gm.state == GoalState.DRIVING
                        and last.v > 0.2 and pending is None):
                    ranges[len(ranges) // 2] = R + PHANTOM_GAP
                    phantom_done = True
                    pending, pending_kind = s.stamp, "injected"
                nav.update_readings(laser_readings(s.stamp, s.angle_min, s.angle_increment, ranges,
                                                   s.range_min, s.range_max))
                fin = ranges[np.isfinite(ranges)]
                if len(fin) and fin.min() - R < nav_cfg.zones.d_collision and pending is None \
                        and abs(last.v) + abs(last.omega) > 0 and not backing_off:
                    pending, pending_kind = s.stamp, "natural"
            elif isinstance(s, BumperSample):
                nav.update_bumper(s.stamp, s.contacts)
                touch = bool(np.any(s.contacts))
                if touch and not touching_prev:
                    contacts += 1
                touching_prev = touch
            elif isinstance(s, GroundTruth):
                if s.in_elevator_ride:
                    was_riding = True
                    continue
                if was_riding:
                    # arrival: re-initialise the EKF at the cabin (estimate shifted by the cabin offset)
                    was_riding = False
                    est = ekf.pose
                    src = base_world.region(gm.legs[gm.leg].nodes[-1]).centroid
                    dst = base_world.region(s.region).centroid if s.region else src
                    new = MPose(est.x + dst[0] - src[0], est.y + dst[1] - src[1], est.theta)
                    ekf.reset(new, np.diag([0.03 ** 2, 0.03 ** 2, math.radians(1.0) ** 2]), s.stamp, s.floor)
                    odo.reset(new)
                driven.append((s.floor, s.pose.x, s.pose.y))
                segs = geo_segments[s.floor]
                from rki_mobile.core.planning.polygon_map import point_segment_distance
                tg = float(point_segment_distance(np.array([[s.pose.x, s.pose.y]]), segs)[0]) - R
                min_true_gap = min(min_true_gap, tg)
                if gm.state == GoalState.DRIVING and nav.has_path:
                    if lam_now == 0.0:
                        path = nav.path
                        a, b = path[:-1], path[1:]
                        q = np.array([s.pose.x, s.pose.y])
                        dd = b - a
                        ll = np.maximum((dd ** 2).sum(1), 1e-12)
                        tt = np.clip(((q - a) * dd).sum(1) / ll, 0, 1)
                        deviation.append(float(np.min(np.hypot(*(a + tt[:, None] * dd - q).T))))
                    else:
                        lam_pts.append((s.floor, s.pose.x, s.pose.y))
        nav.update_pose(sim.time, ekf.pose)
        last = gm.step(sim.time, sim.floor, sim.in_elevator_ride)
        lam_now = last.nav.lam if last.nav is not None else 0.0
        # the robot already stopped for this obstacle and now leaves the collision zone slowly
        backing_off = last.nav is not None and last.nav.mode == Mode.RETREAT
        if pending is not None and last.v == 0.0 and last.omega == 0.0:
            (reactions_inj if pending_kind == "injected" else reactions_nat).append(1000.0 * (sim.time - pending))
            pending = None
        sim.set_cmd(last.v, last.omega)
    reached = gm.state == GoalState.REACHED
    out = {
        "episode": k, "start": start_region, "goal": goal, "route": list(gm.route), "reached": reached,
        "route_check": route_check, "blocked_by_construction": route_check.startswith("blocked"),
        "outcome": gm.state.value, "reason": gm.reason or ("time limit" if not reached and
                                                           gm.state != GoalState.FAILED else ""),
        "time_s": sim.time - t0, "planned_length_m": length, "random_boxes": len(extra),
        "bumper_contacts": contacts, "min_true_gap_m": min_true_gap,
        "deviation_samples": len(deviation), "mean_deviation_m": statistics.fmean(deviation) if deviation else 0.0,
        "deviation_sum": float(sum(deviation)), "lambda_samples": len(lam_pts),
        "reactions_injected_ms": reactions_inj, "reactions_natural_ms": reactions_nat,
        "announcements": sum(1 for _, e in gm.events if e.startswith("announcement")),
        "replans": sum(1 for _, e in gm.events if e.startswith("replan")),
        "events": [f"{t:.2f}: {e}" for t, e in gm.events],
    }
    if record:
        out["_draw"] = {"planned": gm.planned, "driven": driven, "lam": lam_pts, "world": world,
                        "legs": legs, "boxes": extra}
    return out


# ------------------------------------------------------------------------------ picture
def draw(rec: dict, maps: dict[int, PolygonMap], dest: Path) -> None:
    """Both floors side by side: map, unmapped obstacles, planned path, driven path, λ > 0."""
    from _png import hstack
    world = rec["world"]
    imgs = []
    for floor in (2, 1):
        m = maps[floor]
        cv = Canvas(m.bounds, width=720)
        for o in m.obstacles:
            cv.polygon(o, (120, 120, 120))
        for o in world.unmapped_obstacles:
            if o.floor == floor:
                cv.polygon(np.array(o.polygon), (230, 150, 40))
        for wall in world.walls:
            if wall.floor == floor:
                for sgt in wall.segments():
                    cv.line(sgt[:2], sgt[2:], (60, 140, 230) if wall.glass else (0, 0, 0), 2)
        for f, p in rec["planned"]:
            if f == floor:
                cv.polyline(p, (30, 90, 220), 2)
        pts = np.array([(x, y) for f, x, y in rec["driven"] if f == floor])
        if len(pts) > 1:
            cv.polyline(pts, (20, 160, 20), 1)
        lam = np.array([(x, y) for f, x, y in rec["lam"] if f == floor])
        for q in lam:
            cv.line(q, q + 0.02, (220, 30, 30), 3)
        imgs.append(cv.img)
    save_png(dest, hstack(imgs))


# ------------------------------------------------------------------------------ main
def main() -> int:
    """Run the episodes, print the table, write JSON and PNG."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--episodes", type=int, default=20)
    ap.add_argument("--seed", type=int, default=1)
    args = ap.parse_args()
    wall0 = time.perf_counter()
    world = load_world("lecture_building")
    maps = {f: floor_map(world, f) for f in world.floor_numbers}
    topo = topology_of(world)
    rng = np.random.default_rng(args.seed)
    rooms = {f: [r.name for r in world.regions_on(f) if r.kind == "room"] for f in world.floor_numbers}
    plan_eps = [("Room23", "Room12", 0)]
    while len(plan_eps) < args.episodes:
        f0 = int(rng.choice(world.floor_numbers))
        cross = rng.random() < 0.25
        f1 = [f for f in world.floor_numbers if f != f0][0] if cross else f0
        a = str(rng.choice(rooms[f0]))
        b = str(rng.choice([r for r in rooms[f1] if r != a]))
        plan_eps.append((a, b, int(rng.integers(1, 3))))
    results = []
    rec = None
    for k, (a, b, nbox) in enumerate(plan_eps):
        r = episode(k, args.seed, world, maps, topo, a, b, nbox, record=(k == 0))
        if k == 0:
            rec = r.pop("_draw")
        results.append(r)
        print(f"  ep {k:2d} {a:>10s} -> {b:<10s} boxes {nbox}: {r['outcome']:8s} {r['time_s']:6.1f} s "
              f"bumps {r['bumper_contacts']} min gap {r['min_true_gap_m']:.3f} m "
              f"dev {r['mean_deviation_m']:.3f} m replans {r['replans']} {r['reason']}", flush=True)
    n = len(results)
    # episodes the random boxes block for real count separately (none so far: they are drawn again)
    fair = [r for r in results if not r["blocked_by_construction"]]
    n_blocked = n - len(fair)
    n_regen = sum(1 for r in results if r["route_check"].startswith("regenerated"))
    goal_rate = sum(r["reached"] for r in fair) / max(len(fair), 1)
    collisions = sum(r["bumper_contacts"] for r in results)
    dev_n = sum(r["deviation_samples"] for r in results)
    mean_dev = sum(r["deviation_sum"] for r in results) / max(dev_n, 1)
    inj = [x for r in results for x in r["reactions_injected_ms"]]
    nat = [x for r in results for x in r["reactions_natural_ms"]]
    allr = inj + nat
    reaction = max(allr) if allr else math.nan
    r0 = results[0]
    room_s = r0["time_s"] if r0["reached"] else math.nan
    checks = {"goal_rate": goal_rate >= TARGETS["goal_rate"], "collisions": collisions <= TARGETS["collisions"],
              "reaction_ms": bool(allr) and reaction <= TARGETS["reaction_ms"]}
    rows = [("episodes", f"{n}", "", ""),
            ("  blocked by construction / redrawn", f"{n_blocked} / {n_regen}", "", ""),
            ("goal_rate", f"{goal_rate:.3f}", f">= {TARGETS['goal_rate']}", checks["goal_rate"]),
            ("collisions (bumper contacts)", f"{collisions}", f"<= {TARGETS['collisions']}", checks["collisions"]),
            ("mean_path_deviation_m (λ = 0)", f"{mean_dev:.3f}", "", ""),
            ("reaction_ms max (inj+nat)", f"{reaction:.1f}", f"<= {TARGETS['reaction_ms']:.0f}",
             checks["reaction_ms"]),
            ("  reaction events inj / nat", f"{len(inj)} / {len(nat)}", "", ""),
            ("room23_to_room12_s", f"{room_s:.1f}", "", ""),
            ("min true gap over all [m]", f"{min(r['min_true_gap_m'] for r in results):.3f}", "", "")]
    print(f"\n{'quantity':34s} {'value':>10s}  {'target':10s} verdict")
    for q, v, t, ok in rows:
        verdict = "" if ok == "" else ("PASS" if ok else "FAIL")
        print(f"{q:34s} {v:>10s}  {t:10s} {verdict}")
    wall = time.perf_counter() - wall0
    out = {
        "benchmark": "navigation", "world": "lecture_building", "episodes": n, "goal_rate": goal_rate,
        "episodes_blocked_by_construction": n_blocked, "episodes_redrawn": n_regen,
        "collisions": collisions, "mean_path_deviation_m": mean_dev,
        "reaction_ms": reaction, "reaction_ms_mean": statistics.fmean(allr) if allr else math.nan,
        "reaction_events_injected": len(inj), "reaction_events_natural": len(nat),
        "room23_to_room12_s": room_s, "room23_to_room12_route": r0["route"],
        "min_true_gap_m": min(r["min_true_gap_m"] for r in results),
        "targets": TARGETS, "meets_targets": checks, "all_targets_met": all(checks.values()),
        "per_episode": results,
        "meta": {
            "seed": args.seed, "period_s": PERIOD, "pose": "EKF (odometry + gyro + landmarks); ground truth "
            "only for the figures", "drive": "mobile_sim default noise (bench/localization.py DRIVE)",
            "sensors": "core default configs: sonar/laser 10 Hz, bumper/encoders/gyro 50 Hz, landmarks 5 Hz",
            "v_max_m_s": NavigatorConfig().v_max, "planner": "visibility graph, radius R + 0.15 m",
            "obstacles": "world unmapped obstacles + 1-2 random boxes (0.3-0.5 m) per episode on the planned "
                         "path (episode 0: none added beyond the world's)",
            "route_check": "each episode's route is checked on the true map (map + all unmapped obstacles) "
                           "with radius R + 0.1 m between the doors it crosses; a blocked one gets new boxes "
                           "(up to 5 draws), else it counts as blocked by construction and is left out of "
                           "goal_rate",
            "reaction": "sim time from the stamp of the scan with a point in the collision zone to the first "
                        "step commanding v = w = 0; injected = one phantom laser point 0.03 m ahead per episode",
            "zones": dataclasses.asdict(NavigatorConfig().zones),
            "wall_s": wall, "python": platform.python_version(), "numpy": np.__version__,
        },
    }
    dest = ROOT / "bench" / "results" / "navigation.json"
    dest.parent.mkdir(parents=True, exist_ok=True)
    dest.write_text(json.dumps(out, indent=2, default=float) + "\n", encoding="utf-8")
    if rec is not None:
        draw(rec, maps, ROOT / "bench" / "results" / "navigation.png")
    print(f"wrote {dest.relative_to(ROOT)} and bench/results/navigation.png ({wall:.0f} s)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
