# A polygonal world map: walls, obstacles and named regions on all floors.
# Published transient-local. header.frame_id is the map frame.
std_msgs/Header header
MapPolygon[] polygons
# Doors between regions.
Door[] doors
