# Adaptation on from the start; the trajectory steps from 1.6 Hz to 2.0 Hz at 10 s.
name: frequency_step
description: 5 deg at 1.6 Hz, adaptation on at 6 s, step to 2.0 Hz at 10 s.
initial:
  stiffness: 56.3
duration: 18.0
events:
  - at: 0.05
    multisine: {components: [{amplitude_deg: 5, frequency: 1.6}], ramp: 1.0}
  - at: 6.0
    adaptation: true
  - at: 10.0
    multisine: {components: [{amplitude_deg: 5, frequency: 2.0}], ramp: 0.5}
