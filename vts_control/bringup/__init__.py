"""Launch-free bring-up of the node set: composed in one process or one process per node."""
