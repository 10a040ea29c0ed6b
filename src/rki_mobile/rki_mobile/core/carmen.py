"""Parser of CARMEN log files (laser scans, odometry, corrected poses).

Records, one per line (fields separated by white space):

* ``FLASER n r_1 .. r_n x y theta odom_x odom_y odom_theta timestamp host logger_timestamp``:
  front laser, n ranges [m] right to left over ``flaser_fov`` (pi), the laser pose
  (x, y, theta) [m, rad] (in "corrected" logs corrected by scan matching) and the
  odometry pose.
* ``ROBOTLASER1 laser_type start_angle fov angular_res max_range accuracy remission_mode
  n r_1 .. r_n n_rem rem_1 .. rem_nrem laser_x laser_y laser_theta robot_x robot_y
  robot_theta tv rv forward_safety side_safety turn_axis timestamp host logger_timestamp``
* ``ODOM x y theta tv rv accel timestamp host logger_timestamp``
* ``PARAM name value [host timestamp]``

Comments (``#``) and empty lines are ignored; other record types (e.g. NEFF,
SYNC, TRUEPOS) are skipped and counted per type. Stamps: ``stamp`` is the
record's ``timestamp`` field (the time the data was taken on the robot),
``logger_stamp`` the logger's receive time. A malformed known record raises
:class:`CarmenFormatError` naming source and line number.

FLASER beam angles: beam i at -fov/2 + i * fov / n for an even n (180 readings:
1 degree apart, -90 .. +89 degrees) and -fov/2 + i * fov / (n - 1) for an odd n
(181 readings: -90 .. +90 degrees).
"""
from __future__ import annotations

import gzip
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Iterable

import numpy as np

from rki_mobile.core.errors import InvalidInput
from rki_mobile.core.geometry2d import Pose2D

__all__ = ["CarmenFormatError", "CarmenScan", "CarmenOdom", "CarmenLog", "parse_carmen", "load_carmen"]


class CarmenFormatError(InvalidInput):
    """A CARMEN record is malformed.

    Attributes:
        source: File (or "<lines>").
        line: 1-based line number.
        record: Record type (first field).
    """

    def __init__(self, source: str, line: int, record: str, problem: str) -> None:
        self.source = source
        self.line = line
        self.record = record
        super().__init__(f"{source}:{line}: {record}: {problem}")


@dataclass(frozen=True)
class CarmenScan:
    """One laser scan.

    Attributes:
        stamp: Record timestamp [s].
        logger_stamp: Logger timestamp [s].
        ranges: Ranges, shape (n,) [m]; readings >= ``no_return_range`` are +inf (REP 117).
        angle_min: Bearing of beam 0 [rad].
        angle_increment: Bearing step [rad].
        range_max: Maximum range [m] (inf if unknown).
        laser_pose: Laser pose in the map/log frame [m, rad] (corrected in corrected logs).
        odom_pose: Robot odometry pose [m, rad].
        record: "FLASER" or "ROBOTLASER1".
        line: 1-based line number in the source.
    """

    stamp: float
    logger_stamp: float
    ranges: np.ndarray
    angle_min: float
    angle_increment: float
    range_max: float
    laser_pose: Pose2D
    odom_pose: Pose2D
    record: str
    line: int


@dataclass(frozen=True)
class CarmenOdom:
    """One odometry record: pose [m, rad], tv [m/s], rv [rad/s], accel [m/s^2], stamps [s]."""

    stamp: float
    logger_stamp: float
    pose: Pose2D
    tv: float
    rv: float
    accel: float
    line: int


@dataclass
class CarmenLog:
    """A parsed log: scans and odometry in file order, parameters, skipped record types."""

    scans: list[CarmenScan] = field(default_factory=list)
    odom: list[CarmenOdom] = field(default_factory=list)
    params: dict[str, str] = field(default_factory=dict)
    skipped: dict[str, int] = field(default_factory=dict)


def _floats(tok: list[str], src: str, ln: int, rec: str, what: str) -> list[float]:
    try:
        return [float(t) for t in tok]
    except ValueError as e:
        raise CarmenFormatError(src, ln, rec, f"{what}: {e}") from None


def _pose(v: list[float], src: str, ln: int, rec: str, what: str) -> Pose2D:
    if not all(math.isfinite(x) for x in v):
        raise CarmenFormatError(src, ln, rec, f"{what} {v} is not finite")
    return Pose2D(v[0], v[1], v[2])


def _count(tok: str, src: str, ln: int, rec: str) -> int:
    try:
        n = int(tok)
    except ValueError:
        raise CarmenFormatError(src, ln, rec, f"number of readings '{tok}' is not an integer") from None
    if n < 0:
        raise CarmenFormatError(src, ln, rec, f"number of readings {n} is negative")
    return n


def _need(tok: list[str], n: int, src: str, ln: int, rec: str, layout: str) -> None:
    if len(tok) != n:
        raise CarmenFormatError(src, ln, rec, f"expected {n} fields ({layout}), got {len(tok)}")


def parse_carmen(lines: Iterable[str], source: str = "<lines>", flaser_fov: float = math.pi,
                 no_return_range: float | None = None) -> CarmenLog:
    """Parse CARMEN log lines.

    Args:
        lines: The log's lines.
        source: Name used in error messages.
        flaser_fov: Field of view of FLASER scans [rad].
        no_return_range: Readings >= this are "no return" and become +inf (None: keep).

    Returns:
        The parsed log.

    Raises:
        CarmenFormatError: A FLASER/ROBOTLASER1/ODOM/PARAM record is malformed.
    """
    log = CarmenLog()
    for ln, raw in enumerate(lines, start=1):
        tok = raw.split()
        if not tok or tok[0].startswith("#"):
            continue
        rec = tok[0]
        if rec == "FLASER":
            if len(tok) < 2:
                raise CarmenFormatError(source, ln, rec, "missing the number of readings")
            n = _count(tok[1], source, ln, rec)
            _need(tok, n + 11, source, ln, rec, "FLASER n r_1..r_n x y theta odom_x odom_y "
                  "odom_theta timestamp host logger_timestamp")
            v = _floats(tok[2:n + 8], source, ln, rec, "range or pose")
            st = _floats([tok[n + 8], tok[n + 10]], source, ln, rec, "timestamp")
            inc = flaser_fov / (n - 1) if n % 2 == 1 and n > 1 else flaser_fov / max(n, 1)
            log.scans.append(CarmenScan(
                st[0], st[1], _ranges(v[:n], no_return_range), -flaser_fov / 2.0, inc, math.inf,
                _pose(v[n:n + 3], source, ln, rec, "laser pose"),
                _pose(v[n + 3:n + 6], source, ln, rec, "odometry pose"), rec, ln))
        elif rec == "ROBOTLASER1":
            if len(tok) < 9:
                raise CarmenFormatError(source, ln, rec, f"expected at least 9 fields, got {len(tok)}")
            head = _floats(tok[2:8], source, ln, rec, "laser configuration")
            n = _count(tok[8], source, ln, rec)
            if len(tok) < 10 + n:
                raise CarmenFormatError(source, ln, rec, f"{n} readings announced, line ends early")
            k = _count(tok[9 + n], source, ln, rec)
            _need(tok, 10 + n + k + 14, source, ln, rec, "... n ranges n_rem remissions laser pose "
                  "robot pose tv rv forward_safety side_safety turn_axis timestamp host logger_timestamp")
            r = _floats(tok[9:9 + n], source, ln, rec, "range")
            tail = _floats(tok[10 + n + k:10 + n + k + 11], source, ln, rec, "pose or velocity")
            st = _floats([tok[-3], tok[-1]], source, ln, rec, "timestamp")
            start, _fov, res, max_range = head[0], head[1], head[2], head[3]
            if not (math.isfinite(start) and math.isfinite(res) and res != 0.0):
                raise CarmenFormatError(source, ln, rec, f"start_angle {start} / angular_res {res} invalid")
            log.scans.append(CarmenScan(
                st[0], st[1], _ranges(r, no_return_range if no_return_range else max_range),
                start, res, max_range, _pose(tail[0:3], source, ln, rec, "laser pose"),
                _pose(tail[3:6], source, ln, rec, "robot pose"), rec, ln))
        elif rec == "ODOM":
            _need(tok, 10, source, ln, rec, "ODOM x y theta tv rv accel timestamp host logger_timestamp")
            v = _floats(tok[1:7] + [tok[7], tok[9]], source, ln, rec, "value")
            log.odom.append(CarmenOdom(v[6], v[7], _pose(v[0:3], source, ln, rec, "pose"),
                                       v[3], v[4], v[5], ln))
        elif rec == "PARAM":
            if len(tok) < 3:
                raise CarmenFormatError(source, ln, rec, "expected PARAM name value [host timestamp]")
            log.params[tok[1]] = tok[2]
        else:
            log.skipped[rec] = log.skipped.get(rec, 0) + 1
    return log


def _ranges(values: list[float], no_return: float | None) -> np.ndarray:
    r = np.asarray(values, dtype=float)
    if no_return is not None and math.isfinite(no_return) and no_return > 0:
        r = np.where(r >= no_return, np.inf, r)
    r.setflags(write=False)
    return r


def load_carmen(path: str | Path, **kwargs) -> CarmenLog:
    """Read a CARMEN log file (plain or .gz); keyword arguments as :func:`parse_carmen`."""
    path = Path(path)
    opener = gzip.open if path.suffix == ".gz" else open
    with opener(path, "rt", encoding="ascii", errors="replace") as f:
        return parse_carmen(f, str(path), **kwargs)
