"""
``vts_sim_node``: the simulated VTS hardware on ROS 2 topics.

Subscribes ``/vts/drive/command`` and ``/vts/bearing/command`` (sensor_msgs/JointState, one
joint, effort = drive torque in N*m at the gear output / slider force in N; converted to
current setpoints with eq. (8)). Publishes at the control rate ``/vts/joint_states``
(measured), ``/vts/motor_state`` (measured electrics), ``/vts/ground_truth`` (true state and
power), ``/clock`` in lock-step, ``/diagnostics`` and ``~/status`` (rejected commands).

Lock-step: publish the state of step k, wait until every required command stamped with step
k's time has arrived (bounded by ``lockstep.wait_timeout`` of wall time, then a counted
timeout), advance. Purely message-driven; no sim-time timer. ``lockstep.pause_at`` (sim s)
holds the clock at that step until the parameter moves on: a scenario driver applies its
events there, at an exact step, so a run repeats bit for bit.
"""

from dataclasses import replace
import math
import time

from diagnostic_msgs.msg import DiagnosticArray
from rcl_interfaces.msg import ParameterDescriptor, SetParametersResult
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.qos import QoSProfile
from rosgraph_msgs.msg import Clock as ClockMsg
from std_msgs.msg import Header, String
from std_srvs.srv import Trigger
from vts_control.nodes.cdr import encode_clock
from vts_control.nodes.messages import (
    diagnostic_status, JointStatePublisher, NANOSECONDS, stamp_from_ns,
    subscribe_joint_states)
from vts_control.nodes.runner import run_node
from vts_sim_node.commands import CommandError, parse_command, Watchdog
from vts_sim_node.plant import Plant, PlantState
from vts_sim_node.sensors import Encoders
from vts_sim_node.settings import AXES, declare_settings

STATE_QOS = QoSProfile(depth=10)


class VtsSimNode(Node):
    """The simulated actuator; see the module docstring for its interface."""

    def __init__(self, **kwargs):
        """Declare parameters, build the plant and the ROS interfaces."""
        super().__init__('vts_sim_node', **kwargs)
        plant_config, encoder_config, self.settings = declare_settings(self)
        self.brake = self.declare_parameter('drive.brake', False).value
        self.period_ns = int(round(NANOSECONDS / self.settings.control_rate))
        self.period = self.period_ns / NANOSECONDS
        self.substeps = max(1, int(round(self.period / plant_config.physics_step)))
        q0 = self.settings.initial_link_angle
        self.plant = Plant(plant_config, PlantState(q0, q0, self.settings.initial_slider_position))
        self.plant.state.brake = self.brake
        self.encoders = Encoders(encoder_config, self.period)
        gain = plant_config.model.gear_ratio * plant_config.model.torque_constant
        self.limits = {'drive': (gain * plant_config.limits.drive_current_limit, 'N*m'),
                       'bearing': (self.plant.force_for_current(
                                   plant_config.limits.bearing_current_limit), 'N')}
        self.commands = dict.fromkeys(AXES, 0.0)
        self.watchdogs = {axis: Watchdog(self.settings.watchdog_timeout) for axis in AXES}
        self.counts = dict.fromkeys(('steps', 'rejected', 'clamped', 'lockstep_timeouts',
                                     'deadline_misses', 'saturated_steps', 'end_stop_steps'), 0)
        self.step = 0
        self.received = set()
        self.started = False
        self.start_requested = False
        self.steady = Clock(clock_type=ClockType.STEADY_TIME)
        self.wait_started = 0.0
        self.wall_start = time.monotonic()
        self.last_energy = (0.0, 0.0, 0.0, 0.0)
        self.last_published = 0
        self.measurement = None
        self.lockstep = self.settings.mode == 'lockstep'
        self.pause_step = None
        self.set_pause(self.declare_parameter(
            'lockstep.pause_at', -1.0, ParameterDescriptor(
                description='lock-step: hold the clock once the sim time reaches this value '
                            '[s]; negative: never')).value)
        self.diag_every = max(1, int(round(self.settings.diagnostics_period
                                           / self.period)))

        # the 1 kHz topics go out as CDR bytes (vts_control.nodes.cdr: rclpy's message
        # conversion would dominate the lock-step cost)
        self.joint_pub = JointStatePublisher(self, '/vts/joint_states',
                                             ['link', 'drive', 'bearing'], STATE_QOS)
        self.motor_pub = JointStatePublisher(self, '/vts/motor_state', ['drive', 'bearing'],
                                             STATE_QOS)
        self.truth_pub = JointStatePublisher(
            self, '/vts/ground_truth', ['link', 'drive', 'bearing', 'drive_motor',
                                        'bearing_motor', 'drive_power'], STATE_QOS)
        self.diag_pub = self.create_publisher(DiagnosticArray, '/diagnostics', 10)
        self.status_pub = self.create_publisher(String, '~/status', 10)
        self.clock_pub = (self.create_publisher(ClockMsg, '/clock', 10)
                          if self.lockstep else None)
        self.command_subs = {
            axis: subscribe_joint_states(
                self, f'/vts/{axis}/command',
                lambda msg, axis=axis: self.on_command(axis, msg), STATE_QOS)
            for axis in AXES}
        self.create_service(Trigger, '~/start', self.on_start)
        self.add_on_set_parameters_callback(self.on_parameters)
        self.gate_timer = self.create_timer(0.02, self.check_start, clock=self.steady)
        if self.lockstep:
            self.create_timer(max(self.settings.wait_timeout / 5.0, 1e-3), self.check_wait,
                              clock=self.steady)
        else:
            self.create_timer(self.period, self.on_realtime_tick, clock=self.steady)
        self.get_logger().info(
            f'{self.settings.mode} at {self.settings.control_rate:g} Hz, physics step '
            f'{plant_config.physics_step:g} s x {self.substeps}, K_s = '
            f'{self.plant.stiffness():.1f} N*m/rad')

    # --- start-up -----------------------------------------------------------------------
    def graph_connected(self):
        """Return True once the state has a subscriber and each required command a publisher."""
        return self.joint_pub.get_subscription_count() > 0 and all(
            self.command_subs[a].get_publisher_count() > 0
            for a in self.settings.required_commands)

    def check_start(self):
        """Start stepping when asked (autostart or ~/start) and its own endpoints are matched."""
        if not self.started and (self.settings.autostart or self.start_requested) and (
                self.graph_connected()):
            self.begin()

    def on_start(self, request, response):
        """
        Service ``~/start`` (used by ``vts up``): step as soon as the node's own endpoints match.

        The caller's view of the graph can be ahead of this node's matching; starting before
        the state publisher matches the controllers would lose step 0.
        """
        self.start_requested = True
        self.check_start()
        response.success = True
        response.message = (f'stepping from step {self.step}' if self.started else
                            'starting once the state and command topics are matched')
        return response

    def begin(self):
        """Start the clock: the first state is published now."""
        self.started = True
        self.gate_timer.cancel()
        self.wall_start = time.monotonic()
        self.publish_state()

    # --- commands -----------------------------------------------------------------------
    def on_command(self, axis, msg):
        """Validate a command (JointStateData); in lock-step, advance once all arrived."""
        limit, unit = self.limits[axis]
        try:
            value, clamped = parse_command(msg.name, msg.position, msg.velocity, msg.effort,
                                           axis, limit, unit)
        except CommandError as error:
            self.counts['rejected'] += 1
            self.report(f'rejected {axis} command: {error}; keeping {self.commands[axis]:g} '
                        f'{unit}')
        else:
            if clamped:
                self.counts['clamped'] += 1
                self.report(f'clamped {axis} command {msg.effort[0]:g} {unit} to the limit '
                            f'{value:g} {unit}')
            self.commands[axis] = value
            # freshness: in lock-step the time of the state the command answers (its stamp,
            # deterministic), in real time the time it arrived
            self.watchdogs[axis].feed(min(msg.stamp_ns / NANOSECONDS,
                                          self.step * self.period) if self.lockstep
                                      else self.step * self.period)
        if self.lockstep and self.started and msg.stamp_ns == self.step * self.period_ns:
            self.received.add(axis)
            if self.answered() and not self.paused:
                self.advance()

    def answered(self):
        """Tell whether every required command of the current step has arrived."""
        return self.received.issuperset(self.settings.required_commands)

    @property
    def paused(self):
        """Tell whether ``lockstep.pause_at`` holds the clock at the current step."""
        return self.pause_step is not None and self.step >= self.pause_step

    def set_pause(self, seconds):
        """Hold the clock at ``seconds`` of sim time (negative: run on); refuse non-finite."""
        problem = _pause_problem(seconds)
        if problem:
            raise ValueError(f'parameter {problem}')
        self.pause_step = (int(round(seconds / self.period)) if seconds >= 0.0 else None)

    def report(self, text):
        """Log a problem (throttled) and publish it on ``~/status``."""
        self.get_logger().warn(text, throttle_duration_sec=1.0)
        self.status_pub.publish(String(data=text))

    # --- stepping -----------------------------------------------------------------------
    def check_wait(self):
        """Lock-step: if the commands of this step did not come in time, advance anyway."""
        if self.started and not self.paused and (time.monotonic() - self.wait_started
                                                 > self.settings.wait_timeout):
            self.counts['lockstep_timeouts'] += 1
            self.advance()

    def on_realtime_tick(self):
        """Real time: run the steps that are due on the wall clock (zero-order hold)."""
        if not self.started:
            return
        due = int((time.monotonic() - self.wall_start) / self.period)
        behind = due - self.step
        if behind > 1:
            self.counts['deadline_misses'] += behind - 1
        for _ in range(min(max(behind, 0), 10)):
            self.advance(publish=False)
        if behind > 10:
            self.wall_start += (behind - 10) * self.period    # give up on the backlog
        if behind > 0:
            self.publish_state()

    def advance(self, publish=True):
        """Apply the held commands (zeroed by the watchdog) for one control period."""
        now = self.step * self.period
        currents = []
        for axis, to_current in (('drive', self.plant.current_for_torque),
                                 ('bearing', self.plant.current_for_force)):
            fresh = self.watchdogs[axis].check(now)
            currents.append(to_current(self.commands[axis]) if fresh else 0.0)
        self.plant.state.brake = self.brake
        self.plant.step(currents[0], currents[1], self.substeps)
        self.step += 1
        self.counts['steps'] += 1
        s = self.plant.state
        # sample the encoders every period, also for catch-up steps that are not published
        # (the driver's velocity is a per-period difference)
        self.measurement = self.encoders.measure(s.q_l, s.q_a, s.q_s)
        self.counts['saturated_steps'] += self.plant.state.saturated
        self.counts['end_stop_steps'] += self.plant.state.end_stop != 0
        if publish:
            self.publish_state()

    def publish_state(self):
        """Publish /clock, the measured state, the electrics and the ground truth."""
        s = self.plant.state
        stamp = (self.step * self.period_ns if self.lockstep
                 else self.get_clock().now().nanoseconds)
        if self.clock_pub is not None:
            self.clock_pub.publish(encode_clock(stamp))
        if self.measurement is None:
            self.measurement = self.encoders.measure(s.q_l, s.q_a, s.q_s)
        positions, velocities = self.measurement
        torque = self.plant.drive_torque()
        force = self.plant.force_for_current(s.i_s)
        self.joint_pub.publish(stamp, positions, velocities, (math.nan, torque, force))
        ledger = s.energy
        energy = (ledger.electrical_drive, ledger.electrical_bearing, ledger.mechanical_drive,
                  ledger.mechanical_drive_abs)
        elapsed = max(1, self.step - self.last_published) * self.period
        power = [(a - b) / elapsed for a, b in zip(energy, self.last_energy)]
        self.last_energy, self.last_published = energy, self.step
        if self.motor_pub.listened():         # the optional topics go only to listeners
            self.motor_pub.publish(stamp, (s.i_a, s.i_s), (s.u_a, s.u_s), power[:2])
        if self.truth_pub.listened():
            spring = self.plant.stiffness() * (s.q_a - s.q_l)
            self.truth_pub.publish(stamp, (s.q_l, s.q_a, s.q_s, s.i_a, s.i_s, power[2]),
                                   (s.v_l, s.v_a, s.v_s, s.u_a, s.u_s, power[3]),
                                   (spring, torque, force, power[0], power[1], 0.0))
        if self.step % self.diag_every == 0:
            self.publish_diagnostics(stamp_from_ns(stamp))
        self.received.clear()
        self.wait_started = time.monotonic()

    def publish_diagnostics(self, stamp):
        """Publish rates, misses, timeouts, watchdog and saturation on /diagnostics."""
        elapsed = max(time.monotonic() - self.wall_start, 1e-9)
        tripped = [a for a in AXES if self.watchdogs[a].tripped]
        level, message = 'OK', 'running'
        if tripped:
            level = 'ERROR'
            message = (f'watchdog: no {" or ".join(tripped)} command for more than '
                       f'{self.settings.watchdog_timeout:g} s, current set to zero')
        elif self.plant.state.saturated or self.plant.state.end_stop:
            level, message = 'WARN', 'saturated or at an end stop'
        values = {'mode': self.settings.mode, 'sim_time': f'{self.step * self.period:.3f}',
                  'paused': self.paused,
                  'steps_per_wall_second': f'{self.step / elapsed:.1f}',
                  'stiffness': f'{self.plant.stiffness():.3f}',
                  'end_stop': self.plant.state.end_stop,
                  'watchdog_trips': sum(w.trips for w in self.watchdogs.values()), **self.counts}
        self.diag_pub.publish(DiagnosticArray(header=_header(stamp), status=[diagnostic_status(
            'vts_sim_node: actuator', 'vts_sim', level, message, values)]))

    def on_parameters(self, parameters):
        """Apply run-time parameter changes (brake, watchdog, lock-step wait and pause)."""
        for parameter in parameters:
            reason = parameter.name == 'lockstep.pause_at' and _pause_problem(parameter.value)
            if reason:
                self.report(f'refused parameter {reason}')
                return SetParametersResult(successful=False, reason=reason)
        for parameter in parameters:
            if parameter.name == 'drive.brake':
                self.brake = bool(parameter.value)
            elif parameter.name == 'watchdog.timeout':
                for watchdog in self.watchdogs.values():
                    watchdog.timeout = parameter.value
            elif parameter.name == 'lockstep.wait_timeout':
                self.settings = replace(self.settings, wait_timeout=parameter.value)
            elif parameter.name == 'lockstep.pause_at':
                self.set_pause(parameter.value)
                self.wait_started = time.monotonic()
                if self.started and self.lockstep and not self.paused and self.answered():
                    self.advance()
        return SetParametersResult(successful=True)


def _pause_problem(seconds):
    """Return why ``lockstep.pause_at = seconds`` is refused, or '' if it is valid."""
    return ('' if math.isfinite(seconds) else
            f'lockstep.pause_at = {seconds!r}: must be finite (negative: never pause)')


def _header(stamp):
    return Header(stamp=stamp, frame_id='')


def main(args=None):
    """Run the simulator node (``ros2 run vts_control vts_sim_node``)."""
    run_node(VtsSimNode, args)


if __name__ == '__main__':
    main()
