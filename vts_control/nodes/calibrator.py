"""
``calibrator``: the Figure 4 experiment through the actuator's topics (sim or hardware).

It is the only controller while it runs: it answers every ``/vts/joint_states`` with a drive
and a bearing command. For each bearing position it moves the bearing there (PID), holds the
drive with a stiff PD (the "locked" drive), deflects the link by moving the drive's hold
point, releases it by stepping the hold point back, and records the free oscillation of the
link. The oscillation frequency gives K_s through eq. (2), corrected for the PD's series
compliance (K = K_eff k_p / (k_p - K_eff)); :mod:`vts_control.core.calibration` fits the map.
Every state is checked at the edge (:mod:`vts_control.core.measurement`) and times come from
its stamps. A measurement that fails (no oscillation, a map that is not monotonic) ends the
experiment: ``failure`` says why (also on ``~/status``), ``done`` is set, ``result`` stays
None, and the calibrator holds the drive and the bearing where they are.
"""

import math

import numpy as np
from rclpy.node import Node
from rclpy.qos import QoSProfile
from vts_control.core.calibration import Calibration, oscillation_frequency
from vts_control.core.errors import VtsError
from vts_control.core.natural_dynamics import antiresonance_stiffness
from vts_control.core.parameters import MODEL_SPEC, ModelParameters, ROD_SPEC, RodParameters
from vts_control.core.stiffness_control import BearingPid, PidGains
from vts_control.nodes import topics
from vts_control.nodes.guard import CallbackGuard
from vts_control.nodes.messages import (
    checked_joint_state, JointStatePublisher, NANOSECONDS, subscribe_joint_states)
from vts_control.nodes.ros_params import build, declare

QOS = QoSProfile(depth=10)
DRIVE_KP, DRIVE_KD = 50000.0, 300.0        # N*m/rad, N*m*s/rad: the "locked" drive
PHASES = (('move', 1.0), ('deflect', 1.0), ('release', 0.3), ('record', 3.0))


class CalibratorNode(Node):
    """Run the calibration; ``done`` is set and ``result`` filled when it is finished."""

    def __init__(self, **kwargs):
        """Declare the positions and the experiment; wire the topics."""
        super().__init__('calibrator', **kwargs)
        self.guard = CallbackGuard(self)
        self.model = build(ModelParameters, self, 'model', MODEL_SPEC)
        self.rod = build(RodParameters, self, 'rod', ROD_SPEC)
        count = int(declare(self, 'positions', 5, 'number of bearing positions'))
        if not 3 <= count <= 50:
            raise ValueError(f'parameter positions = {count}: allowed range is [3, 50]')
        margin = 0.1 * (self.rod.max_bearing_position - self.rod.min_bearing_position)
        self.lengths = list(np.linspace(self.rod.min_bearing_position + margin,
                                        self.rod.max_bearing_position - margin, count))
        self.deflection = math.radians(declare(self, 'deflection_deg', 5.0,
                                               'drive offset that deflects the link [deg]'))
        self.pid = BearingPid(PidGains(), 1e-3)
        self.index, self.phase, self.phase_start = 0, 0, None
        self.samples, self.frequencies = [], []
        self.done, self.result, self.failure = False, None, ''
        self.last_stamp = self.held = None
        self.drive_pub = JointStatePublisher(self, topics.DRIVE_COMMAND, ['drive'], QOS)
        self.bearing_pub = JointStatePublisher(self, topics.BEARING_COMMAND, ['bearing'], QOS)
        subscribe_joint_states(self, topics.JOINT_STATES, self.on_state, QOS)

    def say(self, text):
        """Log and publish progress."""
        self.guard.say(text)

    def on_state(self, msg):
        """Advance the experiment by one checked state and answer it with both commands."""
        measured = checked_joint_state(self, msg, self.rod, need_torque=False)
        if measured is None:
            return
        now = msg.stamp_ns / NANOSECONDS
        dt = None if self.last_stamp is None else now - self.last_stamp
        self.last_stamp = now
        if self.phase_start is None:
            self.phase_start = now
            self.pid.reset(measured.bearing)
        target = self.lengths[min(self.index, len(self.lengths) - 1)]
        name, duration = PHASES[self.phase]
        hold = self.deflection if name == 'deflect' else 0.0
        if not self.done and now - self.phase_start >= duration:
            self.next_phase(now)
        if name == 'record' and not self.done:
            self.samples.append((now, measured.link))
        if self.failure:             # hold both where they were when it failed
            if self.held is None:
                self.held = (measured.drive, measured.bearing)
            hold, target = self.held
        force, _ = self.pid.update(target, measured.bearing, dt)
        torque = DRIVE_KP * (hold - measured.drive) - DRIVE_KD * measured.drive_velocity
        self.drive_pub.publish(msg.stamp_ns, effort=(torque,))
        self.bearing_pub.publish(msg.stamp_ns, effort=(force,))

    def next_phase(self, now):
        """Finish the current phase; after recording, measure and go to the next position."""
        try:
            self._next_phase(now)
        except (ValueError, VtsError) as error:
            length = self.lengths[min(self.index, len(self.lengths) - 1)]
            self.failure = (f'calibration failed at q_s = {1e3 * length:.1f} mm: {error}; '
                            f'holding the drive and the bearing')
            self.done = True
            self.guard.report(self.failure)

    def _next_phase(self, now):
        if PHASES[self.phase][0] == 'record':
            frequency = oscillation_frequency([t for t, _ in self.samples],
                                              [q for _, q in self.samples])
            self.frequencies.append(frequency)
            self.say(f'q_s = {1e3 * self.lengths[self.index]:.1f} mm: free oscillation '
                     f'{frequency:.4f} Hz')
            self.samples = []
            self.index += 1
            if self.index == len(self.lengths):
                self.finish()
        self.phase = (self.phase + 1) % len(PHASES)
        self.phase_start = now

    def finish(self):
        """Turn the frequencies into the calibration table."""
        stiffness = []
        for frequency in self.frequencies:
            effective = float(antiresonance_stiffness(2.0 * math.pi * frequency, self.model))
            stiffness.append(effective * DRIVE_KP / (DRIVE_KP - effective))
        self.result = (Calibration(tuple(self.lengths), tuple(stiffness)), self.frequencies)
        self.done = True
        self.say(f'done: G I_t = {self.result[0].torsional_rigidity:.4f} N*m^2 from '
                 f'{len(stiffness)} positions')


def main(args=None):
    """Run the calibrator node alone (``vts calibrate`` also writes the table and PNG)."""
    from vts_control.nodes.runner import run_node
    run_node(CalibratorNode, args)


if __name__ == '__main__':
    main()
