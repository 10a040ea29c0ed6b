# One inverse-kinematics solution (lecture 3.2, "Rückwärtstransformation").
# Joint positions [rad or m], in the robot's joint order.
float64[] positions
# Branch label for analytic solutions, e.g. "shoulder_left/elbow_up/wrist_noflip"; "numeric" otherwise.
string label
# Residual of forward kinematics against the target: position [m], orientation [rad].
float64 position_error
float64 orientation_error
# True if every joint is within its limits.
bool within_limits
