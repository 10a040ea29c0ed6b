# A connection between two topological nodes (lecture 2.3).

uint8 TYPE_DOOR = 0
uint8 TYPE_PASSAGE = 1
uint8 TYPE_ELEVATOR = 2

# Names of the nodes it joins; edges are traversable both ways.
string from_node
string to_node
# One of TYPE_*.
uint8 type
# Name of the door or passage, if any.
string name
# Traversal cost [s] (expected travel time, including an elevator's waiting time).
float64 cost
# Where the connection is crossed, in the map frame (door centre) [m].
geometry_msgs/Point via
# Clear width of the connection [m]; 0 if not applicable (elevator).
float64 width
# False if the edge is closed (e.g. a locked door).
bool open
