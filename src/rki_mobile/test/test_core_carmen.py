"""Core tests of the CARMEN log parser (no ROS)."""
from __future__ import annotations

import math

import numpy as np
import pytest

from rki_mobile.core.carmen import CarmenFormatError, parse_carmen

R = " ".join(["1.5"] * 179 + ["50"])
GOOD = [
    "# message formats defined: PARAM SYNC ODOM FLASER",
    "PARAM robot_use_laser on nohost 0",
    "ODOM 0.1 0.2 0.3 0.5 0.1 0 0.110201 pippo 0.120201",
    f"FLASER 180 {R} 0.89706 -0.180771 -0.454003 0.8 -0.1 -0.4 21.0199 pippo 21.1199",
    "NEFF 30",
    "",
]


def test_parses_flaser_odom_and_param_with_stamps_and_poses():
    """FLASER gives 180 ranges at 1-degree steps from -90 degrees, the corrected pose and both stamps."""
    log = parse_carmen(GOOD, no_return_range=50.0)
    assert len(log.scans) == 1 and len(log.odom) == 1
    s = log.scans[0]
    assert s.ranges.shape == (180,) and math.isinf(s.ranges[-1]) and s.ranges[0] == 1.5
    assert s.angle_min == pytest.approx(-math.pi / 2) and s.angle_increment == pytest.approx(math.pi / 180)
    assert (s.laser_pose.x, s.laser_pose.y, s.laser_pose.theta) == (0.89706, -0.180771, -0.454003)
    assert (s.stamp, s.logger_stamp, s.line) == (21.0199, 21.1199, 4)
    o = log.odom[0]
    assert (o.pose.x, o.tv, o.stamp, o.logger_stamp) == (0.1, 0.5, 0.110201, 0.120201)
    assert log.params == {"robot_use_laser": "on"} and log.skipped == {"NEFF": 1}


def test_malformed_record_error_names_the_line_number():
    """A FLASER with a missing field on line 3 raises CarmenFormatError naming line 3."""
    bad = GOOD[:2] + [f"FLASER 180 {R} 0.8 -0.1 -0.4 0.8 -0.1 21.0 pippo 21.0"]
    with pytest.raises(CarmenFormatError, match=r"log\.txt:3: FLASER: expected 191 fields") as e:
        parse_carmen(bad, source="log.txt")
    assert e.value.line == 3


def test_non_numeric_odom_names_its_line():
    """A non-numeric ODOM value raises an error naming the line and the record."""
    with pytest.raises(CarmenFormatError, match=r":2: ODOM") as e:
        parse_carmen(["PARAM a b", "ODOM 0 x 0 0 0 0 1.0 h 1.0"])
    assert e.value.record == "ODOM"


def test_parses_robotlaser1_with_its_own_angles():
    """ROBOTLASER1 takes start angle and resolution from the record, and the laser pose."""
    n = 5
    line = ("ROBOTLASER1 0 -1.5 3.0 0.75 8.0 0.01 0 " + f"{n} " + " ".join(["2.0"] * n) + " 0 "
            "1 2 0.5 0.9 2 0.5 0 0 0 0 0 12.5 host 12.6")
    s = parse_carmen([line]).scans[0]
    assert (s.angle_min, s.angle_increment, s.range_max) == (-1.5, 0.75, 8.0)
    assert (s.laser_pose.x, s.laser_pose.y, s.odom_pose.x, s.stamp) == (1.0, 2.0, 0.9, 12.5)
    assert np.all(s.ranges == 2.0)
