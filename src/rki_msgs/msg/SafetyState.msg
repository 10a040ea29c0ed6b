# Safety state of a robot cell (lecture 3.1): intrusion level and reaction.

uint8 LEVEL_NONE = 0
# Level 1: the outer surroundings of the cell.
uint8 LEVEL_SURROUNDINGS = 1
# Level 2: inside the cell.
uint8 LEVEL_CELL = 2
# Level 3: the working area or the robot's immediate vicinity.
uint8 LEVEL_WORKING_AREA = 3

uint8 REACTION_NONE = 0
uint8 REACTION_WARNING = 1
uint8 REACTION_REDUCED_SPEED = 2
uint8 REACTION_AVOID = 3
uint8 REACTION_WORK_DISTANT = 4
# Switching the robot off (NOT-AUS): fastest controlled stop, latched until acknowledged.
uint8 REACTION_STOP = 5
# Protective stop: controlled braking along the path to standstill, then hold (resumes by itself).
uint8 REACTION_PROTECTIVE_STOP = 6

std_msgs/Header header
uint8 level
uint8 reaction
# Names of the sensors that triggered the level (light curtains, pressure mats).
string[] sensors
# Speed override applied to trajectories [1], 1.0 = full speed.
float64 speed_override
# True while an emergency stop (NOT-AUS) is latched.
bool emergency_stop
# Human-readable reason, e.g. "mat_2 pressed while curtain_1 clear: treated as working area".
string reason
# Sectors of the working area (sector mats, lecture 3.1 reactions 3 and 4) in which a person is, held
# like the level; empty when no sector sensor reports anyone.
string[] occupied_sectors
# False while the person's position is not fully known (a detection without a sector, a silent sensor,
# a person who crossed a curtain but no mat locates): no work in distant areas then, only stop.
bool located
