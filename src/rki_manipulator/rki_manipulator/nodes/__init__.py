"""The ROS 2 nodes of rki_manipulator; one module per node, each with a ``main``."""
