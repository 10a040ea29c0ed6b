"""rki_carmen_import: turn a CARMEN log into a rosbag2/MCAP bag, so the nodes run on real scans.

    rki_carmen_import /work/shared/data/aces-corrected.log.gz --out bags/aces [--no-return 50]

Each laser record (FLASER, ROBOTLASER1) becomes a sensor_msgs/LaserScan on
``/scan`` (frame ``laser``; readings at or beyond ``--no-return`` become +inf,
REP 117) and its laser pose a nav_msgs/Odometry on ``/pose_log`` (frame
``map``: in a corrected log these are the corrected poses); each ODOM record a
nav_msgs/Odometry on ``/odom`` (frame ``odom``). Stamps are the records' own
timestamps, also used as the bag's receive times, so a replay keeps the log's
timing. The parser is ``rki_mobile.core.carmen`` (errors name the line).
"""
from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import numpy as np
from nav_msgs.msg import Odometry
from rclpy.serialization import serialize_message
from sensor_msgs.msg import LaserScan

from rki_mobile.core.carmen import CarmenLog, load_carmen
from rki_sim_bridge.bags import BagWriter
from rki_sim_bridge.conversions import stamp, yaw_quaternion


def _odometry(t: float, pose, frame: str, child: str, v: float = 0.0, w: float = 0.0) -> Odometry:
    msg = Odometry()
    msg.header.stamp, msg.header.frame_id, msg.child_frame_id = stamp(t), frame, child
    msg.pose.pose.position.x, msg.pose.pose.position.y = float(pose.x), float(pose.y)
    msg.pose.pose.orientation = yaw_quaternion(float(pose.theta))
    msg.twist.twist.linear.x, msg.twist.twist.angular.z = float(v), float(w)
    return msg


def write_bag(log: CarmenLog, out: Path, compression: str = "zstd") -> dict[str, int]:
    """Write the scans and poses of a parsed log into a new bag; return the message count per topic."""
    writer = BagWriter(out, compression=compression, custom_data={"source": "CARMEN log"})
    scan_id = writer.add_topic("/scan", "sensor_msgs/msg/LaserScan")
    pose_id = writer.add_topic("/pose_log", "nav_msgs/msg/Odometry")
    odom_id = writer.add_topic("/odom", "nav_msgs/msg/Odometry")
    events = [(s.stamp, 0, s) for s in log.scans] + [(o.stamp, 1, o) for o in log.odom]
    events.sort(key=lambda e: (e[0], e[1]))
    counts = {"/scan": 0, "/pose_log": 0, "/odom": 0}
    for t, kind, rec in events:
        t_ns = int(round(t * 1e9))
        if kind == 0:
            scan = LaserScan()
            scan.header.stamp, scan.header.frame_id = stamp(t), "laser"
            scan.angle_min = float(rec.angle_min)
            scan.angle_increment = float(rec.angle_increment)
            scan.angle_max = float(rec.angle_min + rec.angle_increment * (len(rec.ranges) - 1))
            scan.range_min = 0.0
            scan.range_max = float(rec.range_max) if math.isfinite(rec.range_max) else float(np.nanmax(
                np.where(np.isfinite(rec.ranges), rec.ranges, np.nan)))
            scan.ranges = np.asarray(rec.ranges, dtype=np.float32)
            writer.write(scan_id, t_ns, serialize_message(scan))
            writer.write(pose_id, t_ns, serialize_message(_odometry(t, rec.laser_pose, "map", "laser")))
            counts["/scan"] += 1
            counts["/pose_log"] += 1
        else:
            writer.write(odom_id, t_ns, serialize_message(_odometry(t, rec.pose, "odom", "base_link", rec.tv, rec.rv)))
            counts["/odom"] += 1
    writer.close()
    return counts


def main(argv: list[str] | None = None) -> int:
    """Entry point of ``rki_carmen_import``."""
    parser = argparse.ArgumentParser(prog="rki_carmen_import", description=__doc__.split("\n\n")[0])
    parser.add_argument("log", help="CARMEN log file (.log or .log.gz)")
    parser.add_argument("--out", required=True, help="bag directory to create (must not exist)")
    parser.add_argument("--no-return", type=float, default=50.0,
                        help="ranges at or beyond this mean no return [m] (written as +inf)")
    parser.add_argument("--compression", default="zstd", choices=["none", "zstd", "lz4"])
    args = parser.parse_args(argv)
    out = Path(args.out)
    if out.exists():
        print(f"rki_carmen_import: '{out}' exists; choose a new bag directory", file=sys.stderr)
        return 2
    try:
        log = load_carmen(args.log, no_return_range=args.no_return)
    except (OSError, ValueError) as exc:
        print(f"rki_carmen_import: {exc}", file=sys.stderr)
        return 1
    counts = write_bag(log, out, args.compression)
    print(f"wrote {out}: " + ", ".join(f"{k} {v}" for k, v in counts.items()))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
