"""ROS-free core of rki_mobile: the lecture's algorithms in plain Python and numpy.

Nothing in this package imports rclpy or a message package; the nodes in
``rki_mobile.nodes`` convert messages to these types and back.
"""
