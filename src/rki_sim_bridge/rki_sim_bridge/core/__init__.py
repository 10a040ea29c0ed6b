"""ROS-free core of the mobile-robot simulator (Lecture 2.1-2.3).

Pure Python + numpy + PyYAML: world model and loader, differential drive,
collision, sensor models and the :class:`MobileSim` facade. Time is float sim
seconds; nothing here reads the wall clock or imports rclpy / message packages.
"""

from .collision import bearing_to_sector, time_of_impact
from .drive import CommandResult, DiffDriveConfig, arc_step, sanitize_command
from .errors import InvalidConfig, InvalidInput, SimError, WorldFormatError
from .geometry import Pose2D, wrap_angle
from .sensors import (BumperConfig, EncoderConfig, GyroConfig, LandmarkConfig, LaserConfig,
                      SonarConfig, cast_rays, cone_nearest)
from .sim import (SENSOR_NAMES, BumperSample, ElevatorResult, EncoderSample, GroundTruth,
                  GyroSample, LandmarkSample, LaserScanSample, MobileSim, Sample, SimConfig,
                  SonarSample)
from .world import (Door, Elevator, Floor, FloorGeometry, Landmark, Obstacle, Region,
                    SemanticObject, Wall, World, available_worlds, load_world, world_from_dict,
                    world_path)
from .world_check import check_world

__all__ = [
    "BumperConfig", "BumperSample", "CommandResult", "DiffDriveConfig", "Door", "Elevator",
    "ElevatorResult", "EncoderConfig", "EncoderSample", "Floor", "FloorGeometry", "GroundTruth",
    "GyroConfig", "GyroSample", "InvalidConfig", "InvalidInput", "Landmark", "LandmarkConfig",
    "LandmarkSample", "LaserConfig", "LaserScanSample", "MobileSim", "Obstacle", "Pose2D",
    "Region", "SENSOR_NAMES", "Sample", "SemanticObject", "SimConfig", "SimError",
    "SonarConfig", "SonarSample", "Wall", "World", "WorldFormatError", "arc_step",
    "available_worlds", "bearing_to_sector", "cast_rays", "check_world", "cone_nearest",
    "load_world", "sanitize_command", "time_of_impact", "world_from_dict", "world_path",
    "wrap_angle",
]
