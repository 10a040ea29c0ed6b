# A node of the topological world model (lecture 2.3, "Topologische
# Weltmodellierung"): a room, corridor, elevator, door or taught-in place.

uint8 KIND_ROOM = 0
uint8 KIND_CORRIDOR = 1
uint8 KIND_ELEVATOR = 2
uint8 KIND_DOOR = 3
uint8 KIND_PLACE = 4

# Unique name, e.g. "Room23".
string name
# One of KIND_*.
uint8 kind
int32 floor
# A representative pose of the node in the map frame (e.g. the region's centre) [m, rad].
geometry_msgs/Pose pose
