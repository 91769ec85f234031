"""
The stiffness controller's inputs besides the states: tone estimates and the preview.

A mixin of :class:`~vts_control.nodes.stiffness_controller.StiffnessControllerNode` (as
:mod:`.link_health` is of the link controller): each message is checked at the edge (a bad
one is refused on ``~/status`` with its value and limit, and the last good target holds)
and handed to the node's :class:`~vts_control.core.stiffness_schedule.StiffnessScheduler`.
"""

from vts_control.core.errors import PreviewError
from vts_control.core.tone_message import check_tone, ToneRejected
from vts_control.nodes import topics
from vts_control.nodes.messages import NANOSECONDS
from vts_control.nodes.plan_intake import plan_from_point_bytes, plan_from_tones


class StiffnessInputs:
    """``on_tone``, ``on_plan_tones``, ``on_plan_points``: what moves the target."""

    def on_tone(self, msg):
        """Give a checked tone estimate to the scheduler; answer the states that waited."""
        stamp = (msg.header.stamp.sec * NANOSECONDS + msg.header.stamp.nanosec) / NANOSECONDS
        try:
            estimate = check_tone(msg.name, msg.position, stamp)
        except ToneRejected as error:
            self.guard.reject(topics.DOMINANT_TONE, f'{error}; keeping the last target')
            return
        if self.enabled and not self.fault:
            self.scheduler.on_estimate(estimate, stamp)
            self.say_decision()
        self.gate.estimate(stamp)

    def on_plan_tones(self, msg):
        """Schedule the move ahead of a multisine, from its exact tones."""
        self.preview(topics.LINK_PLAN_TONES, plan_from_tones, msg)

    def on_plan_points(self, data):
        """Schedule the move ahead of a sampled trajectory, from its planned points (bytes)."""
        self.preview(topics.LINK_PLAN, plan_from_point_bytes, data)

    def preview(self, topic, build_plan, msg):
        """Check a preview and give it to the scheduler; a refused one changes nothing."""
        if not (self.enabled and self.use_preview) or self.fault or self.last_stamp is None:
            return
        try:
            self.scheduler.on_preview(build_plan(msg), self.last_stamp / NANOSECONDS)
        except (PreviewError, ValueError) as error:
            self.guard.reject(topic, f'{error}; the stiffness holds its last good target')
            return
        self.say_decision()

    def say_decision(self):
        """Say the scheduler's last decision on ``~/status`` if it is news."""
        if text := self.scheduler.news():
            self.guard.say(f'stiffness: {text}')
