# A door between two regions of a building.
# Frame: the frame_id of the enclosing message's header (map).
string name
# Names of the two regions the door joins.
string region_a
string region_b
int32 floor
# Centre of the door opening [m].
geometry_msgs/Point position
# Clear width of the opening [m].
float64 width
# False if the door is closed (not passable).
bool open
