# Progress and outcome of a navigation goal (lecture 2.1, "Zielvorgabemodul").

uint8 STATE_IDLE = 0
uint8 STATE_PLANNING = 1
uint8 STATE_DRIVING = 2
uint8 STATE_ELEVATOR = 3
uint8 STATE_BLOCKED = 4
uint8 STATE_REACHED = 5
uint8 STATE_FAILED = 6

std_msgs/Header header
uint8 state
# The goal as given (room name, object name or "pose").
string goal
# Topological route and the index of the node currently driven to.
string[] route
uint32 route_index
# Distance driven so far and remaining along the plan [m].
float64 distance_driven
float64 distance_remaining
# Reason for STATE_FAILED or STATE_BLOCKED; empty otherwise.
string message
