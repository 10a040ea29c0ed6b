"""Obstacle avoidance, path following and the goal module of lecture 2.1 (ROS-free core).

Lecture 2.1, "Hinderniserkennung und -vermeidung": four zones around the robot
(:mod:`.zones`), the path controller R_Bahn (:mod:`.path_follower`), the
avoidance strategy R_Hind (:mod:`.avoidance`), their blend
R = λ(d) R_Hind + (1 - λ(d)) R_Bahn with stop, retreat, stale-data and
blocked-way logic (:mod:`.navigator`), and the "Zielvorgabemodul" that turns a
named goal into routes, paths and elevator rides (:mod:`.goals`).
"""
from __future__ import annotations

from rki_mobile.core.navigation.avoidance import AvoidanceCommand, AvoidanceConfig, avoidance_command, free_distance
from rki_mobile.core.navigation.goals import (ElevatorCall, GoalConfig, GoalManager, GoalPose, GoalState,
                                              GoalStatus, Leg)
from rki_mobile.core.navigation.navigator import (DEFAULT_ANNOUNCEMENT, AvoidanceState, Mode, Navigator,
                                                  NavigatorConfig, PathRejected)
from rki_mobile.core.navigation.path_follower import PathFollower, PathFollowerConfig, validate_path
from rki_mobile.core.navigation.zones import (MapFilter, ObstacleReport, RangeReadings, Zone, ZoneConfig,
                                              laser_readings, nearest_obstacle, obstacle_share,
                                              readings_to_points, sonar_readings, zone_of)

__all__ = [
    "AvoidanceCommand", "AvoidanceConfig", "AvoidanceState", "DEFAULT_ANNOUNCEMENT", "ElevatorCall",
    "GoalConfig", "GoalManager", "GoalPose", "GoalState", "GoalStatus", "Leg", "MapFilter", "Mode",
    "Navigator", "NavigatorConfig", "ObstacleReport", "PathFollower", "PathFollowerConfig",
    "PathRejected", "RangeReadings", "Zone", "ZoneConfig", "avoidance_command", "free_distance",
    "laser_readings", "nearest_obstacle", "obstacle_share", "readings_to_points", "sonar_readings",
    "validate_path", "zone_of",
]
