# Contact state of a bumper belt divided into sectors.
# header.frame_id is base_link.
std_msgs/Header header
# True if any sector is in contact.
bool contact
# Contact per sector, same order as sector_angles.
bool[] sectors
# Centre angle of each sector about z of base_link [rad].
float64[] sector_angles
