"""Tests of the CARMEN importer: a small log becomes a bag both readers understand."""
from __future__ import annotations

import math

import pytest

from rki_mobile.core.carmen import parse_carmen
from rki_sim_bridge.bags import Bag
from rki_sim_bridge.carmen_import import main, write_bag

R = " ".join(["1.5"] * 179 + ["50"])
LOG = [
    "PARAM robot_use_laser on nohost 0",
    "ODOM 0.1 0.2 0.3 0.5 0.1 0 20.5 pippo 20.6",
    f"FLASER 180 {R} 0.89706 -0.180771 -0.454003 0.8 -0.1 -0.4 21.0199 pippo 21.1199",
    "ODOM 0.2 0.2 0.3 0.5 0.1 0 21.5 pippo 21.6",
]


def test_scans_and_poses_land_on_their_topics_with_the_log_stamps(tmp_path):
    """One FLASER gives a LaserScan (50 m as +inf) and its pose; two ODOMs give two Odometry, in stamp order."""
    bag_dir = tmp_path / "bag"
    counts = write_bag(parse_carmen(LOG, "log.txt", no_return_range=50.0), bag_dir)
    assert counts == {"/scan": 1, "/pose_log": 1, "/odom": 2}
    bag = Bag(bag_dir)
    msgs = list(bag.messages())
    assert [m.topic for m in msgs] == ["/odom", "/scan", "/pose_log", "/odom"]
    assert [m.t_ns for m in msgs] == sorted(m.t_ns for m in msgs)
    scan = bag.decode(msgs[1])
    assert len(scan.ranges) == 180 and scan.ranges[0] == pytest.approx(1.5) and math.isinf(scan.ranges[-1])
    assert scan.header.stamp.sec == 21 and scan.angle_increment == pytest.approx(math.radians(1.0))
    pose = bag.decode(msgs[2])
    assert pose.pose.pose.position.x == pytest.approx(0.89706) and pose.header.frame_id == "map"


def test_cli_refuses_an_existing_output_and_a_broken_log(tmp_path, capsys):
    """An existing bag directory exits 2; a malformed line exits 1 naming the line."""
    (tmp_path / "exists").mkdir()
    log = tmp_path / "log.txt"
    log.write_text("\n".join(LOG[:2] + ["FLASER 180 1.0 2.0"]) + "\n")
    assert main([str(log), "--out", str(tmp_path / "exists")]) == 2
    assert main([str(log), "--out", str(tmp_path / "new")]) == 1
    assert ":3: FLASER" in capsys.readouterr().err
