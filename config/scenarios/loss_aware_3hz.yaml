# 10 deg at 3.0 Hz, above the band where antiresonance pays: held at eq. (2)'s stiffness,
# then the adaptation is switched on at 8 s. With config/loss_aware.yaml (mode: loss_aware)
# the bearing moves to the loss-aware stiffness (194.8 N*m/rad) and the report's before /
# after is the electrical energy of eq. (2) against the loss-aware mode's.
name: loss_aware_3hz
description: 10 deg at 3.0 Hz at K_s 309.8 (eq. (2)); adaptation on at 8 s, 20 s.
initial:
  stiffness: 309.8
duration: 20.0
events:
  - at: 0.05
    multisine: {components: [{amplitude_deg: 10, frequency: 3.0}], ramp: 1.0}
  - at: 8.0
    adaptation: true
