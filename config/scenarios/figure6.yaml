# The paper's Figure 6 simulation: 5 deg at 1.6 Hz, detuned, adaptation at 13.6 s.
name: figure6
description: 5 deg at 1.6 Hz from K_s = 56.3 N*m/rad; adaptation switched on at 13.6 s.
initial:
  stiffness: 56.3
duration: 20.0
events:
  - at: 0.05
    multisine: {components: [{amplitude_deg: 5, frequency: 1.6}], ramp: 1.0}
  - at: 13.6
    adaptation: true
