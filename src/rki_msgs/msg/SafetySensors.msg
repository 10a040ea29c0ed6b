# States of a robot cell's binary safety sensors sampled together (lecture 3.1):
# light curtains (true = interrupted), pressure mats (true = pressed) and
# emergency-stop buttons (true = pressed). header.stamp is the sampling time;
# a safety controller treats a sensor whose newest sample is too old as active.
std_msgs/Header header
# Sensor names, as configured in the safety node.
string[] names
# State of each sensor, same order as names.
bool[] active
