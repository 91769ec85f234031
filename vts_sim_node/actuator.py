"""
The simulated actuator without ROS: plant, encoders, command schedules and watchdogs.

One :meth:`SimulatedActuator.advance` is one control period: each axis' current setpoint
comes from the command in force at each physics sub-step (:mod:`vts_sim_node.latency`),
zeroed by that axis' watchdog; then the encoders are sampled. The node decides when to call
it (lock-step or real time) and what to publish.
"""

from vts_sim_node.commands import Watchdog
from vts_sim_node.latency import CommandSchedule
from vts_sim_node.plant import Plant, PlantState
from vts_sim_node.sensors import Encoders

AXES = ('drive', 'bearing')


def merge_runs(first, second):
    """Merge two run lists ``[(count, value), ...]`` into ``[(count, (a, b)), ...]``."""
    out, i, j = [], 0, 0
    left, right = (first[0][0] if first else 0), (second[0][0] if second else 0)
    while i < len(first) and j < len(second):
        count = min(left, right)
        out.append((count, (first[i][1], second[j][1])))
        left, right = left - count, right - count
        if left == 0:
            i += 1
            left = first[i][0] if i < len(first) else 0
        if right == 0:
            j += 1
            right = second[j][0] if j < len(second) else 0
    return out


class SimulatedActuator:
    """Link, drive and counter bearing with their drives and encoders, one period per call."""

    def __init__(self, plant_config, encoder_config, period, watchdog_timeout,
                 initial_link_angle=0.0, initial_bearing_position=0.2):
        """Build the plant at rest at the initial angle and bearing position."""
        self.period = period
        self.substeps = max(1, int(round(period / plant_config.physics_step)))
        self.plant = Plant(plant_config, PlantState(initial_link_angle, initial_link_angle,
                                                    initial_bearing_position))
        self.encoders = Encoders(encoder_config, period)
        self.schedules = {axis: CommandSchedule() for axis in AXES}
        self.watchdogs = {axis: Watchdog(watchdog_timeout) for axis in AXES}
        self.to_current = {'drive': self.plant.current_for_torque,
                           'bearing': self.plant.current_for_force}
        self.step = 0
        self.brake = False
        self.saturated_steps = self.end_stop_steps = 0
        s = self.plant.state
        self.measurement = self.encoders.measure(s.q_l, s.q_a, s.q_s)

    @property
    def time(self):
        """Sim time of the current step (s)."""
        return self.step * self.period

    def command(self, axis, value, effect_time, received_time):
        """Schedule ``value`` on ``axis`` from ``effect_time``; feed its watchdog (s)."""
        self.schedules[axis].push(effect_time, value)
        self.watchdogs[axis].feed(received_time)

    def newest(self, axis):
        """Return the newest command value of ``axis``."""
        return self.schedules[axis].newest()

    def advance(self):
        """Integrate one control period with the commands in force; sample the encoders."""
        now, plant = self.time, self.plant
        fresh = [self.watchdogs[axis].check(now) for axis in AXES]
        substep = plant.config.physics_step
        runs = merge_runs(*(self.schedules[axis].runs(now, self.substeps, substep)
                            for axis in AXES))
        plant.state.brake = self.brake
        for count, (torque, force) in runs:
            plant.step(self.to_current['drive'](torque) if fresh[0] else 0.0,
                       self.to_current['bearing'](force) if fresh[1] else 0.0, count)
        self.step += 1
        s = plant.state
        # the encoders are sampled every period (the driver's velocity is a per-period
        # difference), also for states that are not published
        self.measurement = self.encoders.measure(s.q_l, s.q_a, s.q_s)
        self.saturated_steps += s.saturated
        self.end_stop_steps += s.end_stop != 0

    @property
    def tripped(self):
        """Return the axes whose watchdog has tripped."""
        return [axis for axis in AXES if self.watchdogs[axis].tripped]
