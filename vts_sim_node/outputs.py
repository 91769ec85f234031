"""
What the simulated driver sends each period: the measured state, its electrics, the truth.

``joint_states`` (measured: encoders, driver velocities, torque and force from the motor
currents) and ``motor_state`` (measured electrics) cross the "cable" and are lost with it
when a fault drops a state; ``ground_truth`` is the simulator's own channel, for validation,
and is always sent. The optional topics go out only while someone listens, every ``every``
periods (every period in lock-step; 100 Hz in real time, where each message costs the
1 kHz loop tens of microseconds). Power is the energy ledger's difference over the periods
since that topic's previous period, so the energy they carry stays exact at any rate and
across a lost state (the next motor state carries its energy too).
"""

import math

from vts_control.nodes import topics
from vts_control.nodes.messages import JointStatePublisher

TRUTH_NAMES = ['link', 'drive', 'bearing', 'drive_motor', 'bearing_motor', 'drive_power']


class SimOutputs:
    """The three JointState topics of the simulator (CDR bytes, :mod:`vts_control.nodes.cdr`)."""

    def __init__(self, node, qos, period_ns=0):
        """Create the publishers on ``node``; the optional topics every ``period_ns``."""
        self.period_ns, self.last_bin = max(1, int(period_ns)), None
        self.joint_pub = JointStatePublisher(node, topics.JOINT_STATES,
                                             ['link', 'drive', 'bearing'], qos)
        self.motor_pub = JointStatePublisher(node, topics.MOTOR_STATE, ['drive', 'bearing'], qos)
        self.truth_pub = JointStatePublisher(node, topics.GROUND_TRUTH, TRUTH_NAMES, qos)
        # per topic: the ledger (electrical drive, bearing, mechanical, |mechanical|,
        # |electrical drive|) and
        # the step at its last message
        self.sent = {name: ((0.0,) * 5, 0) for name in ('motor', 'truth')}

    def publish(self, actuator, stamp, lost=False, poisoned=False):
        """Send the state of ``actuator``'s current step (``lost``: only the truth goes)."""
        s, plant = actuator.plant.state, actuator.plant
        torque, force = plant.drive_torque(), plant.force_for_current(s.i_s)
        if not lost:
            positions, velocities = actuator.measurement
            if poisoned:                       # a broken encoder read
                positions = (math.nan,) + tuple(positions[1:])
            self.joint_pub.publish(stamp, positions, velocities, (math.nan, torque, force))
        bin_ = stamp // self.period_ns        # the first state of each period of stamps
        if bin_ == self.last_bin:
            return
        self.last_bin = bin_
        # a lost motor state's energy goes with the next one; one nobody listens to is not
        # missed by anybody (a listener's first message covers its own period)
        if not lost:
            power = self._power('motor', actuator)
            if self.motor_pub.listened(stamp):
                self.motor_pub.publish(stamp, (s.i_a, s.i_s), (s.u_a, s.u_s), power[:2])
        power = self._power('truth', actuator)
        if self.truth_pub.listened(stamp):
            spring = plant.stiffness() * (s.q_a - s.q_l)
            self.truth_pub.publish(stamp, (s.q_l, s.q_a, s.q_s, s.i_a, s.i_s, power[2]),
                                   (s.v_l, s.v_a, s.v_s, s.u_a, s.u_s, power[3]),
                                   (spring, torque, force, power[0], power[1], power[4]))

    def _power(self, topic, actuator):
        """Return the mean powers (W) since ``topic``'s last message; note this one."""
        ledger = actuator.plant.state.energy
        energy = (ledger.electrical_drive, ledger.electrical_bearing, ledger.mechanical_drive,
                  ledger.mechanical_drive_abs, ledger.electrical_drive_abs)
        last, step = self.sent[topic]
        elapsed = max(1, actuator.step - step) * actuator.period
        self.sent[topic] = (energy, actuator.step)
        return [(a - b) / elapsed for a, b in zip(energy, last)]
