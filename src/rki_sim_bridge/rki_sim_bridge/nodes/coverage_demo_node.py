"""coverage_demo_node: start the coverage of a room, follow it, measure what was swept (``./run.sh coverage``).

A demo supervisor, not part of the robot: it asks coverage_node's
``plan_coverage`` for the region (retrying while the stack comes up), prints
the progress every ``progress_period`` simulated seconds, counts bumper
contacts, and when ``coverage_progress`` reports the run done or failed (or
``timeout`` passed) it measures from the simulator's ``ground_truth`` the
share of the room's free area (the room minus every obstacle, mapped or not,
on a 5 cm raster) that the robot's footprint (radius ``robot_radius``)
swept, prints a table, writes it to ``summary_file`` (JSON) and exits: 0 when
the run finished without a collision, 1 otherwise.
"""
from __future__ import annotations

import math
import time

import numpy as np
from nav_msgs.msg import Odometry
from rclpy.node import Node
from rclpy.qos import qos_profile_sensor_data
from rki_msgs.msg import BumperState, CoverageProgress
from rki_msgs.srv import PlanCoverage

from rki_mobile.core.coverage.metrics import swept_raster
from rki_mobile.core.planning.polygon_map import PolygonMap
from rki_mobile.ros_params import Param, declare_all
from rki_mobile.spin import run_node
from rki_sim_bridge.nodes.demo_report import summary_table, write_summary
from rki_sim_bridge.core.world import load_world

PARAMS = [
    Param("world", "coverage_world", "World the simulator runs (for the free area of the region).",
          read_only=True),
    Param("region", "Office", "Region to cover.", read_only=True),
    Param("method", "henrich_graf", "Coverage method: henrich_graf or boustrophedon.", read_only=True),
    Param("robot_radius", 0.25, "Footprint radius for the swept area [m].", 0.01, 5.0, read_only=True),
    Param("timeout", 1500.0, "Give up after this much simulated time from the start [s].", 1.0, 1e5,
          read_only=True),
    Param("progress_period", 20.0, "Print progress every this many simulated seconds [s].", 0.1, 3600.0,
          read_only=True),
    Param("summary_file", "", "Write the summary as JSON here; '' writes none.", read_only=True),
    Param("linger", 1.0, "Wall time to stay after the end so that a recorder stores the last messages [s].",
          0.0, 60.0, read_only=True),
]
RASTER = 0.05


def stamp_s(msg) -> float:
    return msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9


class CoverageDemoNode(Node):
    """Coverage request, progress and the swept-area figure."""

    def __init__(self, **kwargs) -> None:
        super().__init__("coverage_demo", **kwargs)
        p = self.params = declare_all(self, PARAMS)
        world = load_world(p["world"])
        try:
            reg = world.region(p["region"])
        except KeyError as exc:
            raise ValueError(str(exc)) from exc
        x0, y0, x1, y1 = reg.bbox
        solid = [o.polygon for o in (*world.obstacles, *world.unmapped_obstacles) if o.floor == reg.floor]
        self.truth = PolygonMap.create((x0, y0, x1, y1), [o for o in solid if self._inside(o, reg.bbox)])
        self.region_box = reg.bbox
        self.exit_code: int | None = None
        self.client = self.create_client(PlanCoverage, "plan_coverage")
        self.future = None
        self.started = None
        self.t_now = 0.0
        self.t_report = -math.inf
        self.progress: CoverageProgress | None = None
        self.plan = None
        self.trajectory: list[tuple[float, float]] = []
        self.contacts = 0
        self.touching = False
        self.result = None
        self.t_end_wall = None
        self.create_subscription(CoverageProgress, "coverage_progress", self._on_progress, 10)
        self.create_subscription(Odometry, "ground_truth", self._on_truth, qos_profile_sensor_data)
        self.create_subscription(BumperState, "bumper", self._on_bumper, qos_profile_sensor_data)
        self.create_timer(0.5, self._tick)

    @staticmethod
    def _inside(poly, box) -> bool:
        v = np.asarray(poly, dtype=float)
        return bool(v[:, 0].min() >= box[0] - 1e-9 and v[:, 0].max() <= box[2] + 1e-9
                    and v[:, 1].min() >= box[1] - 1e-9 and v[:, 1].max() <= box[3] + 1e-9)

    def _tick(self) -> None:
        if self.t_end_wall is not None:
            if time.monotonic() - self.t_end_wall >= self.params["linger"]:
                self.exit_code = 0 if self.result and self.result["done"] and not self.contacts else 1
            return
        if self.started is None:
            if self.future is None and self.client.service_is_ready():
                self.future = self.client.call_async(PlanCoverage.Request(
                    region=self.params["region"], method=self.params["method"], known_map=True))
            elif self.future is not None and self.future.done():
                res, self.future = self.future.result(), None
                if res is None:
                    return
                if res.error_code == PlanCoverage.Response.ERROR_NONE:
                    self.started, self.plan = self.t_now, res.progress
                    self.get_logger().info(f"coverage of {self.params['region']} planned: {len(res.path.poses)} "
                                           f"path cells for {res.progress.cells_reachable} reachable cells, "
                                           f"{res.progress.escapes} escapes")
                elif "yet" not in res.error_message:
                    self.get_logger().error(f"coverage refused: {res.error_message}")
                    self._finish(f"refused: {res.error_message}")
            return
        if self.t_now - self.started > self.params["timeout"]:
            self._finish(f"timeout after {self.params['timeout']:.0f} s")

    def _on_progress(self, msg: CoverageProgress) -> None:
        self.progress = msg
        if self.started is not None and self.result is None and msg.state in (CoverageProgress.STATE_DONE,
                                                                               CoverageProgress.STATE_FAILED):
            self._finish("" if msg.state == CoverageProgress.STATE_DONE else "coverage_node reported failure")

    def _on_truth(self, msg: Odometry) -> None:
        self.t_now = max(self.t_now, stamp_s(msg))
        if self.started is None or self.result is not None:
            return
        p = msg.pose.pose.position
        self.trajectory.append((p.x, p.y))
        if self.t_now - self.t_report >= self.params["progress_period"]:
            self.t_report = self.t_now
            pr = self.progress
            if pr is not None:
                self.get_logger().info(f"t = {self.t_now - self.started:6.1f} s  cells {pr.cells_covered}/"
                                       f"{pr.cells_reachable} ({pr.fraction:.1%})  driven {pr.path_length:.1f} m")

    def _on_bumper(self, msg: BumperState) -> None:
        if msg.contact and not self.touching and self.started is not None and self.result is None:
            self.contacts += 1
            self.get_logger().warning(f"bumper contact {self.contacts} at t = {stamp_s(msg):.1f} s")
        self.touching = bool(msg.contact)

    def swept_fraction(self) -> tuple[float, float]:
        """(swept share of the free area, free area [m^2]) from the ground-truth trajectory."""
        x0, y0, x1, y1 = self.region_box
        nx, ny = int(round((x1 - x0) / RASTER)), int(round((y1 - y0) / RASTER))
        origin = (x0 + RASTER / 2, y0 + RASTER / 2)
        gx, gy = np.meshgrid(origin[0] + np.arange(nx) * RASTER, origin[1] + np.arange(ny) * RASTER)
        free = ~self.truth.inside_obstacle(np.column_stack((gx.ravel(), gy.ravel()))).reshape(ny, nx)
        swept = swept_raster(origin, RASTER, (ny, nx), np.array(self.trajectory), self.params["robot_radius"])
        return float(np.count_nonzero(swept & free) / max(1, np.count_nonzero(free))), \
            float(np.count_nonzero(free) * RASTER ** 2)

    def _finish(self, failure: str) -> None:
        swept, area = self.swept_fraction() if self.trajectory else (0.0, 0.0)
        pr = self.progress
        elapsed = self.t_now - self.started if self.started is not None else 0.0
        self.result = {"region": self.params["region"], "method": self.params["method"], "done": not failure,
                       "failure": failure, "cells_reachable": pr.cells_reachable if pr else 0,
                       "cells_covered": pr.cells_covered if pr else 0,
                       "cell_fraction": pr.fraction if pr else 0.0, "escapes": pr.escapes if pr else 0,
                       "turns": pr.turns if pr else 0, "driven_m": pr.path_length if pr else 0.0,
                       "time_s": round(elapsed, 2), "swept_free_area_fraction": swept, "free_area_m2": area,
                       "collisions": self.contacts}
        rows = [("region", f"{self.params['region']} ({self.params['method']})"),
                ("outcome", "done" if not failure else f"FAILED: {failure}"),
                ("cells driven / reachable", f"{self.result['cells_covered']} / {self.result['cells_reachable']} "
                                             f"({self.result['cell_fraction']:.1%})"),
                ("swept share of the free area", f"{swept:.1%} of {area:.1f} m²"),
                ("distance", f"{self.result['driven_m']:.1f} m"), ("time (simulated)", f"{elapsed:.1f} s"),
                ("turns, escapes (plan)", f"{self.result['turns']}, {self.result['escapes']}"),
                ("collisions (bumper)", str(self.contacts))]
        self.get_logger().info("summary\n" + summary_table(rows))
        write_summary(self.params["summary_file"], self.result)
        self.t_end_wall = time.monotonic()


NODE_CLASS = CoverageDemoNode


def main(args: list[str] | None = None) -> int:
    """Entry point of ``coverage_demo_node``."""
    return run_node(CoverageDemoNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
