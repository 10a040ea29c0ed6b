# A ring of ultrasonic range sensors sampled together (lecture 2.2, "Ultraschall").
# Each entry is a complete sensor_msgs/Range with its own frame_id (one frame
# per transducer) and field_of_view; header.stamp is the sampling time.
std_msgs/Header header
sensor_msgs/Range[] ranges
# Mounting angle of each transducer about z of base_link [rad], same order as ranges.
float64[] mount_angles
