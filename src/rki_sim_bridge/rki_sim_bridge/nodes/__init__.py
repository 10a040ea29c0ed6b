"""The ROS 2 nodes of rki_sim_bridge; one module per node, each with a ``main``."""
