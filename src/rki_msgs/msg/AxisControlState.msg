# State of the manipulator's axis control (lecture 3.4), for plots.
# All arrays have one entry per joint, in the order of joint_names.
std_msgs/Header header
# Control structure: "feedforward", "axis", "axis_feedforward", "decoupled" or "linear_state".
string structure
string[] joint_names
# Desired and actual joint positions [rad or m], velocities [rad/s or m/s]
# and desired accelerations [rad/s^2 or m/s^2].
float64[] position_desired
float64[] position
float64[] velocity_desired
float64[] velocity
float64[] acceleration_desired
# Tracking error position_desired - position [rad or m].
float64[] position_error
# Commanded joint torque/force [N m or N], and its feedforward part.
float64[] effort
float64[] effort_feedforward
# Cartesian deviation of the tool from its desired position [m].
float64 tool_deviation
# True while any commanded effort is saturated.
bool saturated
