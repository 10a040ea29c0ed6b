# Environment of the rki workspace; sourced by run.sh and test.sh.
# Nothing else needs sourcing: the interfaces are installed into .venv itself.
RKI_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
export RKI_ROOT
export VIRTUAL_ENV="$RKI_ROOT/.venv"
# Node executables live in .venv/lib/<package> (the layout `ros2 run` expects).
export PATH="$VIRTUAL_ENV/bin:$VIRTUAL_ENV/lib/rki_mobile:$VIRTUAL_ENV/lib/rki_manipulator:$VIRTUAL_ENV/lib/rki_sim_bridge:$PATH"
export AMENT_PREFIX_PATH="$VIRTUAL_ENV${AMENT_PREFIX_PATH:+:$AMENT_PREFIX_PATH}"
# Keep DDS discovery on this machine unless the caller says otherwise.
export ROS_AUTOMATIC_DISCOVERY_RANGE="${ROS_AUTOMATIC_DISCOVERY_RANGE:-LOCALHOST}"
export PYTHONDONTWRITEBYTECODE=1
