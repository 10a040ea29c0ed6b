"""mobile_demo_node: send the robot to a goal, report progress, end with a summary (the main demo).

A demo supervisor for the simulated building, not part of the robot: it asks
navigator_node's ``navigate_to`` for the goal (retrying while the stack comes
up), prints the progress every ``progress_period`` seconds of simulated time
(the route node the robot is in, the distance driven, the localization error
of the fused ``pose`` against the simulator's ``ground_truth``, the lines in
the line map), counts bumper contacts, and when the goal is reached or has
failed (or ``timeout`` passed) prints a table, writes it as JSON to
``summary_file`` and exits: 0 when the goal was reached without a collision,
1 otherwise. Its exit ends a launched set.
"""
from __future__ import annotations

import math
import time
from collections import deque

from geometry_msgs.msg import PoseWithCovarianceStamped
from nav_msgs.msg import Odometry
from rclpy.node import Node
from rclpy.qos import qos_profile_sensor_data
from rki_msgs.msg import AvoidanceState, BumperState, LineMap, NavigationStatus
from rki_msgs.srv import NavigateTo

from rki_mobile.nodes.topology_node import GRAPH_QOS
from rki_mobile.ros_params import Param, declare_all
from rki_mobile.spin import run_node
from rki_sim_bridge.nodes.demo_report import summary_table, write_summary

PARAMS = [
    Param("goal", "Room12", "Goal sent to navigate_to: a room, corridor or object name.", read_only=True),
    Param("timeout", 400.0, "Give up after this much simulated time from the goal [s].", 1.0, 1e5, read_only=True),
    Param("progress_period", 5.0, "Print progress every this many simulated seconds [s].", 0.1, 3600.0,
          read_only=True),
    Param("summary_file", "", "Write the summary as JSON here; '' writes none.", read_only=True),
    Param("linger", 1.0, "Wall time to stay after the end so that a recorder stores the last messages [s].",
          0.0, 60.0, read_only=True),
]
STATES = {NavigationStatus.STATE_IDLE: "idle", NavigationStatus.STATE_PLANNING: "planning",
          NavigationStatus.STATE_DRIVING: "driving", NavigationStatus.STATE_ELEVATOR: "elevator",
          NavigationStatus.STATE_BLOCKED: "blocked", NavigationStatus.STATE_REACHED: "reached",
          NavigationStatus.STATE_FAILED: "failed"}


def stamp_s(msg) -> float:
    return msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9


class MobileDemoNode(Node):
    """Goal sender and progress reporter of the main demo."""

    def __init__(self, **kwargs) -> None:
        super().__init__("mobile_demo", **kwargs)
        self.params = declare_all(self, PARAMS)
        self.exit_code: int | None = None
        self.client = self.create_client(NavigateTo, "navigate_to")
        self.future = None
        self.route: list[str] = []
        self.t_goal = None          # simulated time the goal was accepted
        self.t_now = 0.0
        self.t_report = -math.inf
        self.status: NavigationStatus | None = None
        self.truth = deque(maxlen=200)      # (t, x, y)
        self.truth_last = None
        self.distance = 0.0
        self.loc_error = math.nan
        self.loc_error_max = 0.0
        self.contacts = 0
        self.touching = False
        self.lines = {}                     # floor -> lines in the map
        self.avoid_samples = 0
        self.result = None
        self.t_end_wall = None
        self.create_subscription(NavigationStatus, "navigation_status", self._on_status, 20)
        self.create_subscription(Odometry, "ground_truth", self._on_truth, qos_profile_sensor_data)
        self.create_subscription(PoseWithCovarianceStamped, "pose", self._on_pose, 20)
        self.create_subscription(BumperState, "bumper", self._on_bumper, qos_profile_sensor_data)
        self.create_subscription(LineMap, "line_map", self._on_line_map, GRAPH_QOS)
        self.create_subscription(AvoidanceState, "avoidance_state", self._on_avoidance, 20)
        self.create_timer(0.5, self._tick)

    # ------------------------------------------------------------------ goal
    def _tick(self) -> None:
        if self.t_end_wall is not None:
            if time.monotonic() - self.t_end_wall >= self.params["linger"]:
                self.exit_code = 0 if self.result and self.result["reached"] and not self.contacts else 1
            return
        if self.t_goal is None:
            if self.future is None and self.client.service_is_ready():
                self.future = self.client.call_async(NavigateTo.Request(target=self.params["goal"]))
            elif self.future is not None and self.future.done():
                res, self.future = self.future.result(), None
                if res is None:
                    return
                if res.error_code == NavigateTo.Response.ERROR_NONE:
                    self.route, self.t_goal = list(res.route), self.t_now
                    self.get_logger().info(f"goal '{self.params['goal']}' accepted: route {' -> '.join(res.route)}")
                elif "yet" not in res.error_message:
                    self.get_logger().error(f"goal '{self.params['goal']}' refused: {res.error_message}")
                    self._finish(f"refused: {res.error_message}")
            return
        if self.t_now - self.t_goal > self.params["timeout"]:
            self._finish(f"timeout after {self.params['timeout']:.0f} s")

    def _on_status(self, msg: NavigationStatus) -> None:
        self.status = msg
        if self.t_goal is not None and self.result is None and msg.state in (NavigationStatus.STATE_REACHED,
                                                                               NavigationStatus.STATE_FAILED):
            self._finish("" if msg.state == NavigationStatus.STATE_REACHED else msg.message)

    # ------------------------------------------------------------------ measurements
    def _on_truth(self, msg: Odometry) -> None:
        t = stamp_s(msg)
        p = msg.pose.pose.position
        if self.truth_last is not None and self.t_goal is not None and self.result is None:
            step = math.hypot(p.x - self.truth_last[0], p.y - self.truth_last[1])
            if step < 1.0:      # an elevator ride moves the robot between cabins, not along the floor
                self.distance += step
        self.truth_last = (p.x, p.y)
        self.truth.append((t, p.x, p.y))
        self.t_now = max(self.t_now, t)
        if self.t_goal is not None and self.result is None and self.t_now - self.t_report >= \
                self.params["progress_period"]:
            self.t_report = self.t_now
            self._report()

    def _on_pose(self, msg: PoseWithCovarianceStamped) -> None:
        if not self.truth:
            return
        t = stamp_s(msg)
        best = min(self.truth, key=lambda s: abs(s[0] - t))
        if abs(best[0] - t) > 0.05:
            return
        p = msg.pose.pose.position
        self.loc_error = math.hypot(p.x - best[1], p.y - best[2])
        if self.t_goal is not None and self.result is None:
            self.loc_error_max = max(self.loc_error_max, self.loc_error)

    def _on_bumper(self, msg: BumperState) -> None:
        if msg.contact and not self.touching and self.t_goal is not None and self.result is None:
            self.contacts += 1
            self.get_logger().warning(f"bumper contact {self.contacts} at t = {stamp_s(msg):.1f} s")
        self.touching = bool(msg.contact)

    def _on_line_map(self, msg: LineMap) -> None:
        self.lines[int(msg.floor)] = len(msg.lines)

    def _on_avoidance(self, msg: AvoidanceState) -> None:
        if msg.weight > 0.0:
            self.avoid_samples += 1

    # ------------------------------------------------------------------ output
    def _report(self) -> None:
        st = self.status
        where = "-"
        if st is not None and st.route:
            k = min(int(st.route_index), len(st.route) - 1)
            where = f"{st.route[k]} ({k + 1}/{len(st.route)})"
        state = STATES.get(st.state, "?") if st is not None else "waiting"
        lines = sum(self.lines.values())
        self.get_logger().info(f"t = {self.t_now - self.t_goal:6.1f} s  {state:<8} at {where:<18} driven "
                               f"{self.distance:6.1f} m  localization error {self.loc_error:.3f} m  "
                               f"lines in the map {lines}")

    def _finish(self, failure: str) -> None:
        elapsed = self.t_now - self.t_goal if self.t_goal is not None else 0.0
        self.result = {
            "goal": self.params["goal"], "route": self.route, "reached": not failure, "failure": failure,
            "distance_m": round(self.distance, 3), "time_s": round(elapsed, 2),
            "final_localization_error_m": round(self.loc_error, 4) if math.isfinite(self.loc_error) else None,
            "max_localization_error_m": round(self.loc_error_max, 4), "collisions": self.contacts,
            "lines_in_map": dict(sorted(self.lines.items())), "avoidance_samples": self.avoid_samples,
        }
        rows = [("goal", self.params["goal"]), ("route", " -> ".join(self.route) or "-"),
                ("outcome", "reached" if not failure else f"FAILED: {failure}"),
                ("distance", f"{self.distance:.1f} m"), ("time (simulated)", f"{elapsed:.1f} s"),
                ("final localization error", f"{self.loc_error:.3f} m"),
                ("max localization error", f"{self.loc_error_max:.3f} m"),
                ("collisions (bumper)", str(self.contacts)),
                ("lines in the map", ", ".join(f"floor {f}: {n}" for f, n in sorted(self.lines.items())) or "0"),
                ("steps with avoidance (λ > 0)", str(self.avoid_samples))]
        self.get_logger().info("summary\n" + summary_table(rows))
        write_summary(self.params["summary_file"], self.result)
        self.t_end_wall = time.monotonic()


NODE_CLASS = MobileDemoNode


def main(args: list[str] | None = None) -> int:
    """Entry point of ``mobile_demo_node``."""
    return run_node(MobileDemoNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
