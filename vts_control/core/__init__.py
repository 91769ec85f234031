"""
The numerical core: the paper's equations as plain numpy/scipy functions.

Nothing under this package imports rclpy, ROS message types or matplotlib
(``test/core/test_core_purity.py`` enforces it). Equation numbers refer to the paper in
``docs/`` / the design card: (1) dynamics, (2) antiresonance, (3)-(4) friction,
(5)-(7) inverse dynamics and mechanical energy, (8)-(10) motor and electrical energy,
(11) the torsion-rod map.
"""
