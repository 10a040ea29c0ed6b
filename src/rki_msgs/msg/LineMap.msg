# The geometric world model W = {m_1 .. m_n}: fused line segments
# (lecture 2.3, "Line Matching"). Published transient-local.
# header.frame_id is the map frame; header.stamp the last scan integrated.
std_msgs/Header header
# Floor the map belongs to [1].
int32 floor
LineSegment[] lines
# Number of scans integrated so far [1].
uint32 scans_integrated
