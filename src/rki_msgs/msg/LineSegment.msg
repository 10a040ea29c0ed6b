# A straight line segment, as extracted from one scan or held in a line map
# (lecture 2.3, "Line Tracking" and "Line Matching").
# Frame: the frame_id of the enclosing message's header (map for line maps,
# the scan's frame or map for per-scan features, as that header says).

# Identifier, unique within one line map; 0 for per-scan features.
uint32 id
# Endpoints [m]; z is 0.
geometry_msgs/Point start
geometry_msgs/Point end
# Normal form a*x + b*y = c of the fitted line, with a^2 + b^2 = 1 [1, 1, m].
float64 a
float64 b
float64 c
# RMS perpendicular distance of the supporting points from the line [m].
float64 fit_error
# Number of scan points that support the segment [1].
uint32 num_points
# How often the segment was observed and fused into the map [1]; 1 for per-scan features.
uint32 observations
