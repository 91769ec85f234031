"""vts_control: online stiffness control of a variable torsion stiffness actuator."""

__version__ = '0.1.0'
