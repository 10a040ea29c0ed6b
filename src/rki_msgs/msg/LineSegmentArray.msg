# Line features extracted from one laser scan (lecture 2.3, "Line Tracking").
# header.stamp is the scan's stamp; header.frame_id the frame of the segments.
std_msgs/Header header
LineSegment[] segments
# Which extractor produced them: "line_tracking" or "split_and_merge".
string extractor
# Scan points used for fitting, and points skipped (NaN/inf/out of range) [1].
uint32 points_used
uint32 points_skipped
