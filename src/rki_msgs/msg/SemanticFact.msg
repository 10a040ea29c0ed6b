# A fact of the semantic world model (lecture 2.3), as a triple:
# ("Room1", "connected_to", "Room2") or ("Paul's table", "in", "Room2").
string subject
string relation
string object
# Pose of the subject if it is a physical object, in the map frame [m, rad];
# has_pose tells whether it is set.
bool has_pose
geometry_msgs/Pose pose
