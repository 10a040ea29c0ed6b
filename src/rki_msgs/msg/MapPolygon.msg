# One polygon or polyline of a polygonal map (walls, obstacles, regions).
# Frame: the frame_id of the enclosing PolygonMap (map).

uint8 KIND_WALL = 0
uint8 KIND_OBSTACLE = 1
uint8 KIND_REGION = 2
uint8 KIND_UNMAPPED_OBSTACLE = 3

# Name of the entity (a region's name such as "Room23"; may be empty for walls).
string name
# One of KIND_*.
uint8 kind
# For regions: "room", "corridor" or "elevator"; empty otherwise.
string region_type
# Floor the polygon lies on [1].
int32 floor
# True for walls of glass: invisible to a laser, seen by sonar (lecture 2.1).
bool glass
# True if the vertices form a closed polygon, false for an open polyline (a wall).
bool closed
# Vertices in order [m]; z is 0.
geometry_msgs/Point[] vertices
