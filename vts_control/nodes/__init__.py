"""ROS 2 nodes: thin wrappers that declare parameters, convert messages and call the core."""
