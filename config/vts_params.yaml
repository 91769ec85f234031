# Parameters of the VTS actuator, SI units and radians throughout (REP 103).
# Layout: the standard ROS 2 parameter file, shared by every node (/**).
# The numerical core reads the `model` and `rod` sections of this same file.
/**:
  ros__parameters:
    model:                              # paper Table 1, converted to SI
      link_inertia: 0.94                # I_l [kg m^2]
      actuator_inertia: 1.15            # I_a [kg m^2], at the gear output
      link_mass: 6.81                   # m_l [kg]
      link_length: 0.362                # l_l [m]
      gravity: 9.81                     # g [m/s^2]
      link_coulomb_friction: 0.033      # tau_f,l [N m], eq. (3)
      drive_coulomb_friction: 2.4       # tau_coul [N m], eq. (4)
      drive_viscous_friction: -0.8      # sigma [N m s/rad], eq. (4) (negative: a curve fit,
                                        # not passive above ~10 rad/s)
      drive_stribeck_friction: 376.1    # tau_stri [N m], eq. (4)
      drive_stribeck_form_factor: -0.13 # delta [-], eq. (4)
      drive_stribeck_velocity: 36000.0  # V_S [rad/s], eq. (4)
      gear_ratio: 80.0                  # i_G [-]
      resistance: 0.4                   # R [ohm]
      inductance: 0.0008                # L [H] (0.8 mH)
      torque_constant: 0.055            # k_t [N m/A] (55 mN m/A)
      back_emf_constant: 0.0550074688105629  # k_b [V s/rad]: the paper's speed constant
                                        # 173.6 rpm/V = 60 / (2 pi 173.6) V s/rad
    rod:                                # torsion rod, eq. (11): K_s = G I_t / q_s
      torsional_rigidity: 15.0          # G I_t [N m^2]. ASSUMPTION: the paper gives no value;
                                        # a square POM rod with 15 N m^2 is assumed (docs/parameters.md)
      min_bearing_position: 0.04           # q_s at the stiff end stop [m] -> K_s = 375 N m/rad
      max_bearing_position: 0.40           # q_s at the soft end stop [m]  -> K_s = 37.5 N m/rad
