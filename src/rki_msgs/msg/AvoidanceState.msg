# The navigator's obstacle-avoidance state (lecture 2.1, "Hinderniserkennung
# und -vermeidung"): R = lambda(d) R_Hind + (1 - lambda(d)) R_Bahn.

uint8 ZONE_OUTER = 0
uint8 ZONE_RING = 1
uint8 ZONE_CORE = 2
uint8 ZONE_COLLISION = 3

std_msgs/Header header
# Zone of the nearest obstacle, one of ZONE_* (ZONE_OUTER also when none is seen).
uint8 zone
# Distance of the nearest obstacle from the robot's contour [m]; +inf if none.
float64 distance
# Bearing of the nearest obstacle in base_link [rad].
float64 bearing
# Which sensor saw it: "sonar", "laser" or "" if none.
string source
# Blending weight lambda(d) in [0, 1] [1].
float64 weight
# The avoidance command R_Hind, the path command R_Bahn and the blended output R.
geometry_msgs/Twist cmd_avoid
geometry_msgs/Twist cmd_path
geometry_msgs/Twist cmd_out
# True while the robot is stopped because the way is blocked.
bool blocked
