# Progress of a coverage run (lecture 2.4, Henrich & Graf).

uint8 STATE_IDLE = 0
uint8 STATE_RUNNING = 1
uint8 STATE_DONE = 2
uint8 STATE_FAILED = 3

std_msgs/Header header
# Name of the region being covered.
string region
# One of STATE_*.
uint8 state
# Cells of the footprint-sized grid [1]: reachable free, covered so far,
# found not drivable, and unreachable free cells.
uint32 cells_reachable
uint32 cells_covered
uint32 cells_blocked
uint32 cells_unreachable
# cells_covered / cells_reachable [1].
float64 fraction
# Escapes via the potential method so far, and turns [1].
uint32 escapes
uint32 turns
# Length of the coverage path so far [m].
float64 path_length
