"""
The simulated VTS hardware: plant integrator, drives, encoders, watchdog and its node.

The physics (:mod:`vts_sim_node.plant`, :mod:`vts_sim_node.sensors`) is plain Python and
numpy; only :mod:`vts_sim_node.node` imports rclpy.
"""
