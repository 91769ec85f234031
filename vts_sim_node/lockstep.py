"""
The lock-step clock of the simulator node: purely message-driven stepping.

The clock master publishes ``/clock`` and its state of step k, waits until every required
command stamped with step k's time has arrived and every follower has reported that its own
commands of step k are in (``<follower>/lockstep/ready``), then advances. A follower (another
simulated actuator, ``lockstep.clock_master: false``) steps when ``/clock`` moves on, so one
``/clock`` steps every actuator together. Each wait is bounded by ``lockstep.wait_timeout``
of wall time, then counted (and logged) as a timeout and the clock runs on.
``lockstep.pause_at`` holds the master at an exact step until the parameter moves on. No
sim-time timer is used.
"""

import time

from rclpy.clock import Clock, ClockType
from rclpy.qos import QoSProfile
from rosgraph_msgs.msg import Clock as ClockMsg
from vts_control.nodes import topics
from vts_control.nodes.cdr import encode_clock

CLOCK_QOS = QoSProfile(depth=100)


def _decode_clock_ns(data):
    """Return the time (ns) of a serialized rosgraph_msgs/Clock (little or big endian)."""
    order = 'little' if data[1] == 1 else 'big'
    return (int.from_bytes(data[4:8], order, signed=True) * 1_000_000_000
            + int.from_bytes(data[8:12], order))


class LockstepClock:
    """Decides when the node advances; the node calls back on commands and parameters."""

    def __init__(self, node, settings):
        """Create the /clock publisher (master) or subscription (follower) and the timer."""
        self.node, self.wait_timer = node, None
        self.settings = settings                 # creates the wait check's timer
        self.master = settings.clock_master
        self.received, self.ready = set(), set()
        self.expected = set(settings.required_commands)
        self.reported = False
        self.pause_step = None
        self.timeouts = 0
        self.wait_started = time.monotonic()
        if self.master:
            self.clock_pub = node.create_publisher(ClockMsg, topics.CLOCK, CLOCK_QOS)
            self.ready_subs = [node.guard.subscribe(
                ClockMsg, topics.resolve(ns, topics.LOCKSTEP_READY),
                lambda data, ns=ns: self.on_ready(ns, data), CLOCK_QOS)
                for ns in settings.followers]
        else:
            self.ready_pub = node.create_publisher(ClockMsg, topics.LOCKSTEP_READY, CLOCK_QOS)
            self.clock_sub = node.guard.subscribe(ClockMsg, topics.CLOCK, self.on_clock,
                                                  CLOCK_QOS)

    @property
    def settings(self):
        """Return what the simulator runs with; a new ``wait_timeout`` retimes the check."""
        return self._settings

    @settings.setter
    def settings(self, settings):
        self._settings = settings
        period = max(settings.wait_timeout / 5.0, 1e-3)
        if self.wait_timer is not None:
            if self.wait_timer.timer_period_ns == int(period * 1e9):
                return
            self.node.destroy_timer(self.wait_timer)
        self.wait_timer = self.node.create_timer(
            period, self.node.guard.wrap(self.check_wait, 'lock-step wait check'),
            clock=Clock(clock_type=ClockType.STEADY_TIME))

    @property
    def paused(self):
        """Tell whether ``lockstep.pause_at`` holds the clock at the current step."""
        return self.pause_step is not None and self.node.actuator.step >= self.pause_step

    def answered(self):
        """Tell whether the commands (and followers) of the current step are in."""
        return self.received >= self.expected and self.ready >= set(self.settings.followers)

    def published(self, stamp_ns, state_published):
        """Wait for the answers to the step just sent out; a lost state needs none."""
        self.received.clear()
        self.ready.clear()
        self.reported = False
        self.expected = set(self.settings.required_commands) if state_published else set()
        self.wait_started = time.monotonic()
        if self.master:
            self.clock_pub.publish(encode_clock(stamp_ns))

    def on_command(self, axis, stamp_ns):
        """Take a valid command of the current step; advance if it completes the step."""
        if stamp_ns == self.node.stamp_ns():
            self.received.add(axis)
            self.run()

    def on_ready(self, namespace, data):
        """Take a follower's report that its commands of a step are in."""
        if _decode_clock_ns(data) == self.node.stamp_ns():
            self.ready.add(namespace)
            self.run()

    def on_clock(self, data):
        """Follower: the master moved on; catch up to its step."""
        target = _decode_clock_ns(data) // self.node.period_ns
        while self.node.started and self.node.actuator.step < target:
            self.node.step_once()
        self.run()

    def run(self):
        """Advance while the current step is answered (a lost state needs no answer)."""
        node = self.node
        while node.started and self.answered():
            if not self.master:
                if not self.reported:
                    self.reported = True
                    self.ready_pub.publish(encode_clock(node.stamp_ns()))
                return
            if self.paused:
                return
            node.step_once()

    def check_wait(self):
        """If the commands of this step did not come within the wait timeout, go on anyway."""
        if not self.node.started or self.paused or self.answered():
            return
        now = time.monotonic()
        if now - self.wait_started > self.settings.wait_timeout:
            self.timeouts += 1
            missing = sorted((self.expected - self.received)
                             | (set(self.settings.followers) - self.ready))
            self.node.get_logger().warning(
                f'lock-step: step {self.node.actuator.step} waited '
                f'{now - self.wait_started:.3f} s for {", ".join(missing)} (lockstep.wait_timeout '
                f'= {self.settings.wait_timeout} s); running on with the commands in force')
            self.received |= self.expected
            self.ready |= set(self.settings.followers)
            self.run()

    def set_pause(self, step):
        """Hold the master at ``step`` (None: run on); resume at once if already answered."""
        self.pause_step = step
        self.wait_started = time.monotonic()
        self.run()
