# The default scenario of `vts demo`: the paper's Figure 9 run, then Figure 10.
# Times are sim time in s; angles carry their unit; frequencies in Hz.
name: figure9_10
description: >
  5 deg at 1.6 Hz from a detuned stiffness, stiffness adaptation switched on at 13.6 s
  (Figures 6/9), then the dual sine with a 0.8 Hz tone at half amplitude (Figure 10).
initial:
  stiffness: 56.3          # N*m/rad: the bearing starts at G*I_t / 56.3
duration: 30.0
events:
  - at: 0.05
    multisine: {components: [{amplitude_deg: 5, frequency: 1.6}], ramp: 1.0}
  - at: 13.6
    adaptation: true
  - at: 20.0
    multisine: {components: [{amplitude_deg: 5, frequency: 1.6},
                             {amplitude_deg: 2.5, frequency: 0.8}], ramp: 1.0}
