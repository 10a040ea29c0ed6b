"""The ROS 2 nodes of rki_mobile; one module per node, each with a ``main``."""
