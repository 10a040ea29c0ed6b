# Landmark fixes taken at one instant; header.frame_id is the sensor frame.
std_msgs/Header header
Landmark[] landmarks
