"""
``vts_sim_node``: the simulated VTS hardware on ROS 2 topics (the stand-in for a driver).

Subscribes ``drive/command`` and ``bearing/command`` (sensor_msgs/JointState, one joint,
effort = drive torque in N*m at the gear output / bearing force in N; converted to current
setpoints with eq. (8)). Publishes at the control rate ``joint_states`` (measured),
``motor_state`` (measured electrics), ``ground_truth`` (true state and power), ``/clock`` in
lock-step (the clock master), ``/diagnostics`` and ``~/status`` (rejected commands). Topic
names are relative: the bring-up pushes the namespace (``/vts`` by default).

Clocks: :mod:`vts_sim_node.lockstep` (message-driven, with the command-latency model of
:mod:`vts_sim_node.latency`) or :mod:`vts_sim_node.realtime` (a driver's tick on its own
thread). Faults can be injected at run time (:mod:`vts_sim_node.faults`, ``faults.*``).
Commands are checked and scheduled by :mod:`vts_sim_node.command_input`.
"""

from dataclasses import replace
import math
import time

from diagnostic_msgs.msg import DiagnosticArray
from rcl_interfaces.msg import FloatingPointRange, ParameterDescriptor, SetParametersResult
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.qos import QoSProfile
from std_srvs.srv import Trigger
from vts_control.nodes import topics
from vts_control.nodes.fast_path import FastPath
from vts_control.nodes.guard import CallbackGuard
from vts_control.nodes.messages import (
    diagnostics_bytes, NANOSECONDS, subscribe_joint_states)
from vts_control.nodes.ros_params import declare
from vts_control.nodes.runner import run_node
from vts_sim_node.actuator import AXES, SimulatedActuator
from vts_sim_node.command_input import CommandInput
from vts_sim_node.diagnostics import sim_diagnostics
from vts_sim_node.faults import FaultInjector
from vts_sim_node.lockstep import LockstepClock
from vts_sim_node.outputs import SimOutputs
from vts_sim_node.realtime import RealtimeClock
from vts_sim_node.settings import declare_faults, declare_settings, fault_parameter_update

STATE_QOS = QoSProfile(depth=10)
#: the outputs' writers keep what the recorder reads with (:data:`topics.RECORDED_DEPTH`)
OUTPUT_QOS = QoSProfile(depth=topics.RECORDED_DEPTH)


class VtsSimNode(CommandInput, Node):
    """The simulated actuator; see the module docstring for its interface."""

    def __init__(self, **kwargs):
        """Declare parameters, build the actuator and the ROS interfaces."""
        super().__init__('vts_sim_node', **kwargs)
        plant_config, encoder_config, self.settings = declare_settings(self)
        self.period_ns = int(round(NANOSECONDS / self.settings.control_rate))
        self.period = self.period_ns / NANOSECONDS
        self.actuator = SimulatedActuator(
            plant_config, encoder_config, self.period, self.settings.watchdog_timeout,
            self.settings.initial_link_angle, self.settings.initial_bearing_position)
        self.actuator.brake = self.declare_parameter('drive.brake', False).value
        self.faults = FaultInjector(declare_faults(self), self.period)
        plant = self.actuator.plant
        gain = plant_config.model.gear_ratio * plant_config.model.torque_constant
        self.limits = {'drive': (gain * plant_config.limits.drive_current_limit, 'N*m'),
                       'bearing': (plant.force_for_current(
                                   plant_config.limits.bearing_current_limit), 'N')}
        self.counts = dict.fromkeys(('drive_commands', 'bearing_commands', 'rejected', 'clamped',
                                     'ignored', 'dropped_states'), 0)
        self.answered_stamps = dict.fromkeys(AXES, None)
        self.started = self.start_requested = False
        self.lockstep = self.settings.mode == 'lockstep'
        self.diag_every = max(1, int(round(self.settings.diagnostics_period / self.period)))
        self.guard = CallbackGuard(self)
        self.wall_started = self.last_diagnostics = time.monotonic()
        side_rate = declare(self, 'realtime.side_rate', 100.0, 'rate of motor_state and '
                            'ground_truth in real time (every state in lock-step) [Hz]',
                            floating_point_range=[FloatingPointRange(from_value=1.0,
                                                                     to_value=10000.0)])
        self.outputs = SimOutputs(self, OUTPUT_QOS, 1 if self.settings.mode == 'lockstep' else
                                  round(NANOSECONDS / side_rate))
        self.joint_pub = self.outputs.joint_pub
        self.diag_pub = self.create_publisher(DiagnosticArray, topics.DIAGNOSTICS, 10)
        self.command_subs = {
            axis: subscribe_joint_states(self, topics.AXIS_COMMANDS[axis],
                                         lambda msg, axis=axis: self.on_command(axis, msg),
                                         STATE_QOS)
            for axis in AXES}
        steady = Clock(clock_type=ClockType.STEADY_TIME)
        if self.lockstep:
            self.clock = LockstepClock(self, self.settings)
            self.clock.set_pause(_pause_step(self.declare_parameter(
                'lockstep.pause_at', -1.0, ParameterDescriptor(
                    description='lock-step: hold the clock once the sim time reaches this '
                                'value [s]; negative: never')).value, self.period))
        else:
            self.clock = RealtimeClock(self, self.period_ns, self.settings.priority,
                                       self.settings.cpu_latency)
            # read-only timers do not take the node's lock: a composed graph's tick delivers
            # the commands under it, and waited ~0.5 ms each second for these diagnostics
            self.create_timer(self.settings.diagnostics_period,
                              self.guard.wrap(self.publish_diagnostics, 'diagnostics',
                                              locked=False), clock=steady)
        self.create_service(Trigger, '~/start', self.guard.service(self.on_start, 'start'))
        self.add_on_set_parameters_callback(self.guard.parameters(self.on_parameters))
        self.gate_timer = self.create_timer(0.02, self.guard.wrap(self.check_start, 'start'),
                                            clock=steady)
        self.intruders = {}
        self.create_timer(0.5, self.guard.wrap(self.check_publishers, 'publisher check',
                                               locked=False), clock=steady)
        self.get_logger().info(
            f'{self.settings.mode} at {self.settings.control_rate:g} Hz, physics step '
            f'{plant_config.physics_step:g} s x {self.actuator.substeps}, K_s = '
            f'{plant.stiffness():.1f} N*m/rad'
            + (f', command delay {self.settings.command_delay * 1e3:g} ms'
               if self.lockstep else ''))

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
        """Service ``~/start`` (used by ``vts up``): step once the node's own endpoints match."""
        self.start_requested = True
        self.check_start()
        response.success = True
        response.message = (f'stepping from step {self.actuator.step}' if self.started else
                            'starting once the state and command topics are matched')
        return response

    def begin(self):
        """Start the clock: the first state is published now."""
        self.started = True
        self.gate_timer.cancel()
        self.wall_started = self.last_diagnostics = time.monotonic()
        if self.lockstep:
            self.publish_state()
        else:
            self.clock.start()

    def destroy_node(self):
        """Stop the real-time thread before the node goes."""
        if not self.lockstep:
            self.clock.stop()
        return super().destroy_node()

    @property
    def step(self):
        """Return the current step k (its state has been published)."""
        return self.actuator.step

    @property
    def paused(self):
        """Tell whether the lock-step clock is held by ``lockstep.pause_at``."""
        return self.lockstep and self.clock.paused

    def answered(self):
        """Tell whether the current lock-step step has every answer it waits for."""
        return self.clock.answered()

    # --- commands -----------------------------------------------------------------------
    def stamp_ns(self, step=None):
        """Return the stamp (ns) of ``step`` (default: the current step)."""
        step = self.actuator.step if step is None else step
        return step * self.period_ns if self.lockstep else self.clock.stamp_ns(step)

    # --- stepping -----------------------------------------------------------------------
    def step_once(self):
        """Advance one control period and publish its state (unless a fault loses it)."""
        self.actuator.advance()
        self.publish_state()

    def publish_state(self):
        """Publish this step's state (unless a fault loses it), electrics and ground truth."""
        step, stamp = self.actuator.step, self.stamp_ns()
        lost = step > 0 and self.faults.drops_state(step)
        self.counts['dropped_states'] += lost
        self.outputs.publish(self.actuator, stamp, lost, self.faults.poisons_state(step))
        if self.lockstep:
            self.clock.published(stamp, not lost)
            if step % self.diag_every == 0:
                self.publish_diagnostics()

    def publish_diagnostics(self):
        """Publish rates, misses, latency, watchdog and saturation on /diagnostics."""
        level, message, values = sim_diagnostics(self)
        FastPath.publish(self, self.diag_pub,
                         diagnostics_bytes(self, self.stamp_ns(), level, message, values))

    # --- parameters ---------------------------------------------------------------------
    def on_parameters(self, parameters):
        """Validate and apply run-time parameters (brake, watchdog, lock-step, faults)."""
        faults = fault_parameter_update(self, parameters)     # raises ValueError with why
        for parameter in parameters:
            if parameter.name == 'lockstep.pause_at':
                _pause_step(parameter.value, self.period)
        for parameter in parameters:
            name, value = parameter.name, parameter.value
            if name == 'drive.brake':
                self.actuator.brake = bool(value)
            elif name == 'watchdog.timeout':       # the watchdogs, the command-age rule
                for watchdog in self.actuator.watchdogs.values():
                    watchdog.timeout = value
                self.clock.settings = self.settings = replace(self.settings,
                                                              watchdog_timeout=value)
            elif name == 'lockstep.wait_timeout':
                self.clock.settings = self.settings = replace(self.settings, wait_timeout=value)
            elif name == 'lockstep.pause_at' and self.lockstep:
                self.clock.set_pause(_pause_step(value, self.period))
        if faults is not None:
            self.faults = FaultInjector(faults, self.period)
        return SetParametersResult(successful=True)


def _pause_step(seconds, period):
    """Return the step to hold at for ``lockstep.pause_at`` (None: never); refuse non-finite."""
    if not math.isfinite(seconds):
        raise ValueError(f'lockstep.pause_at = {seconds!r}: must be finite (negative: never '
                         f'pause)')
    return int(round(seconds / period)) if seconds >= 0.0 else None


def main(args=None):
    """Run the simulator node (``ros2 run vts_control vts_sim_node``)."""
    run_node(VtsSimNode, args)


if __name__ == '__main__':
    main()
