# Two actuators in one graph (namespaces /a and /b), stepped by one lock-step clock:
# 5 deg at 1.6 Hz on /a and 5 deg at 2.0 Hz on /b, both starting detuned; adaptation on at
# 6 s tunes each to the antiresonance of its own motion (70.8 and 124.3 N*m/rad).
name: two_actuators
description: 1.6 Hz on /a, 2.0 Hz on /b; each tunes itself to its own antiresonance.
duration: 14.0
actuators:
  /a:
    initial: {stiffness: 56.3}
    events:
      - at: 0.05
        multisine: {components: [{amplitude_deg: 5, frequency: 1.6}], ramp: 1.0}
      - at: 6.0
        adaptation: true
  /b:
    initial: {stiffness: 100.0}
    events:
      - at: 0.05
        multisine: {components: [{amplitude_deg: 5, frequency: 2.0}], ramp: 1.0}
      - at: 6.0
        adaptation: true
