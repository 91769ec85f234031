"""
The state observer of the elastic joint: eq. (1) plus torque disturbances, in plain floats.

State (q_l, qdot_l, q_a, qdot_a, d_l, d_a): the joint of eq. (1) (gravity m_l g l_l sin q_l
kept nonlinear) with a link and a drive torque disturbance that absorb model error and the
friction (3), (4). It is driven by the commands *as the plant sees them*: each command takes
effect at its effect time and is held until the next (:meth:`push`, the model of
:class:`vts_sim_node.latency.CommandSchedule`), so a gap in the states is bridged by the
model with the command that really stayed in force. Each state is a correction of the
prediction with the steady-state Kalman gain of :mod:`vts_control.core.loop_design`.

Integration: velocity Verlet (exact for constant accelerations, error O((w dt)^3) with
w dt < 0.03 at 1 ms) on runs of one held command, split into pieces of at most
``max_step``. numpy is not used here: this runs every 1 ms step.
"""

import math


class JointObserver:
    """Estimate of (q_l, qdot_l, q_a, qdot_a, d_l, d_a) at :attr:`time`, plus the commands."""

    def __init__(self, model, max_step=1e-3):
        """Empty until :meth:`start`."""
        self.model, self.max_step = model, max_step
        self.state, self.time = None, None
        self.in_force, self.pending = 0.0, []      # command in force at self.time; (t, tau)

    @property
    def started(self):
        """Tell whether an estimate exists."""
        return self.state is not None

    def start(self, t, measured, torque_in_force, disturbances=(0.0, 0.0)):
        """(Re)initialise from a measurement: positions, driver velocities, ``disturbances``."""
        self.state = [measured.link, measured.link_velocity, measured.drive,
                      measured.drive_velocity, *disturbances]
        self.time, self.in_force = t, torque_in_force
        self.pending = [p for p in self.pending if p[0] > t]

    def clear(self):
        """Forget the estimate and the commands."""
        self.state, self.time, self.in_force, self.pending = None, None, 0.0, []

    def push(self, effect_time, torque):
        """Record a command taking effect at ``effect_time`` (newer supersede later ones)."""
        pending = self.pending
        while pending and pending[-1][0] >= effect_time:
            pending.pop()
        pending.append((effect_time, torque))

    def propagate(self, state, start, end, stiffness, in_force, pending):
        """Integrate ``state`` from ``start`` to ``end`` under the commands; return it."""
        m = self.model
        c, inv_l, inv_a = m.gravity_stiffness, 1.0 / m.link_inertia, 1.0 / m.actuator_inertia
        q_l, v_l, q_a, v_a, d_l, d_a = state
        t, index = start, 0
        while t < end - 1e-12:
            while index < len(pending) and pending[index][0] <= t + 1e-12:
                in_force = pending[index][1]
                index += 1
            stop = end if index >= len(pending) else min(end, pending[index][0])
            pieces = max(1, int(math.ceil((stop - t) / self.max_step - 1e-9)))
            dt = (stop - t) / pieces
            half = 0.5 * dt
            for _ in range(pieces):
                spring = stiffness * (q_a - q_l)
                v_l += half * inv_l * (spring - c * math.sin(q_l) + d_l)
                v_a += half * inv_a * (in_force - spring + d_a)
                q_l += dt * v_l
                q_a += dt * v_a
                spring = stiffness * (q_a - q_l)
                v_l += half * inv_l * (spring - c * math.sin(q_l) + d_l)
                v_a += half * inv_a * (in_force - spring + d_a)
            t = stop
        return [q_l, v_l, q_a, v_a, d_l, d_a], in_force, index

    def update(self, t, measured, stiffness, gain):
        """Predict to the stamp ``t`` and correct with the encoders (``gain``: 6 x 2 row-major)."""
        self.state, self.in_force, used = self.corrected(t, measured, stiffness, gain)
        del self.pending[:used]
        self.time = t

    def corrected(self, t, measured, stiffness, gain):
        """Return (state, command in force, commands used) of :meth:`update`, changing nothing."""
        state, in_force, used = self.propagate(self.state, self.time, t, stiffness,
                                               self.in_force, self.pending)
        r_l, r_a = measured.link - state[0], measured.drive - state[2]
        return ([x + gain[2 * i] * r_l + gain[2 * i + 1] * r_a for i, x in enumerate(state)],
                in_force, used)

    def predict(self, horizon, stiffness):
        """Return the state ``horizon`` s ahead, with the commands already sent."""
        if horizon <= 0.0:
            return list(self.state)
        return self.propagate(self.state, self.time, self.time + horizon, stiffness,
                              self.in_force, self.pending)[0]
