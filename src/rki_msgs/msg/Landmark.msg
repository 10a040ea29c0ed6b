# One observation of an artificial landmark, in the sensor frame of the
# enclosing message (lecture 2.1, "Positionsbestimmung").
# Landmark identifier, as in the world file.
uint32 id
# Distance to the landmark [m] and its variance [m^2].
float64 range
float64 range_variance
# Bearing to the landmark, counter-clockwise from the sensor's x axis [rad], and its variance [rad^2].
float64 bearing
float64 bearing_variance
