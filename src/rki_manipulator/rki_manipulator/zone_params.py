"""The cell's sectors and the job's stations as ROS parameters (lecture 3.1, reactions 3 and 4).

safety_node (``distant_work``) and axis_control_node (``safe_job``) must agree on
them, so both declare this one table and build their ``ZoneLayout`` with
:func:`zone_layout`.
"""
from __future__ import annotations

import math

from rki_manipulator.core.errors import RkiError
from rki_manipulator.core.safety_zones import Sector, Station, ZoneLayout
from rki_manipulator.ros_params import Param

ZONE_PARAMS = [
    Param("sector_sensors", [""], "Sector mats of the working area (sensor names; each is its own sector). [''] "
          "for none.", read_only=True),
    Param("sector_spans_deg", [0.0], "Azimuth span about the base of each sector sensor: lo, hi per sensor [deg], "
          "0 < hi - lo <= 180.", read_only=True),
    Param("station_names", ["A", "B"], "The job's stations; the first is the home station.", read_only=True),
    Param("station_offsets_deg", [0.0, 150.0], "Joint-1 offset of the job at each station [deg].", read_only=True),
    Param("offset_range_deg", [0.0, 171.5], "Joint-1 offsets of normal operation [lo, hi] (stations, transfers, "
          "retreats) [deg].", read_only=True),
    Param("arm_half_width_deg", 0.0, "Azimuth half-width of the arm about joint 1 [deg].", 0.0, 89.0,
          read_only=True),
    Param("sector_radius", 1.6, "Inner radius of the sector mats [m]; nearer the base a mat without a sector.",
          0.1, 20.0, read_only=True),
    Param("clearance", 1.193, "Floor distance the arm keeps from a located person's sectors [m]: protective "
          "distance + link thickness + foot radius; < sector_radius.", 0.01, 20.0, read_only=True),
]


def zone_layout(p: dict, needed_by: str) -> ZoneLayout:
    """ZoneLayout of the ZONE_PARAMS values in ``p``; ValueError naming the entry on a mistake.

    Args:
        p: Parameter values (at least those of ZONE_PARAMS).
        needed_by: The option that needs the layout, for the messages (e.g. ``safe_job``).
    """
    sensors = [n for n in p["sector_sensors"] if n]
    spans = list(p["sector_spans_deg"])
    if not sensors:
        raise ValueError(f"{needed_by} needs sector_sensors (the sector mats of the working area)")
    if len(set(sensors)) != len(sensors):
        raise ValueError(f"sector_sensors must be unique, got {sensors}")
    if len(spans) != 2 * len(sensors) or not all(math.isfinite(v) for v in spans):
        raise ValueError(f"sector_spans_deg needs finite lo, hi per sector sensor: {2 * len(sensors)} values for "
                         f"{sensors}, got {spans}")
    names, offsets = list(p["station_names"]), list(p["station_offsets_deg"])
    if not names or len(names) != len(offsets) or not all(names):
        raise ValueError(f"station_names and station_offsets_deg need equal, non-zero lengths and non-empty names, "
                         f"got {names}, {offsets}")
    rng = list(p["offset_range_deg"])
    if len(rng) != 2 or not all(math.isfinite(v) for v in rng) or rng[0] > rng[1]:
        raise ValueError(f"offset_range_deg needs [lo, hi] with finite lo <= hi [deg], got {rng}")
    rad = math.radians
    try:
        sectors = tuple(Sector(n, rad(spans[2 * i]), rad(spans[2 * i + 1])) for i, n in enumerate(sensors))
        stations = tuple(Station(n, rad(o)) for n, o in zip(names, offsets))
        return ZoneLayout(sectors, stations, p["sector_radius"], p["clearance"], (rad(rng[0]), rad(rng[1])),
                          rad(p["arm_half_width_deg"]))
    except RkiError as exc:
        raise ValueError(f"{needed_by}: {exc}") from exc
