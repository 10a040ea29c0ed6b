# The topological world model: nodes, typed edges and semantic facts
# (lecture 2.3). Published transient-local; header.frame_id is the map frame.
std_msgs/Header header
TopoNode[] nodes
TopoEdge[] edges
SemanticFact[] facts
