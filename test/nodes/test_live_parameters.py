"""
Live parameters (issue 14): set through the parameter services, as ``ros2 param set`` does.

Every live parameter of the link controller, the stiffness controller and the tone estimator:
a value outside its range is refused with the name, the value and the range and the old value
stays; a valid one is accepted, read back and applied (post-set) to what the node runs. Every
other parameter is read-only and says so. One parameter per live group then shows in a
lock-step A/B run that it changes the behaviour: the graph is held at 1.0 s, the parameter set,
and the node's output from there on differs from a run without the change, while everything
before is identical (lock-step repeats bit for bit).
"""

import math

import pytest
from rcl_interfaces.msg import ParameterType
from rclpy.parameter import Parameter
from rclpy.parameter_client import AsyncParameterClient
from ros_harness import RosHarness
from sensor_msgs.msg import JointState
from std_msgs.msg import Header

from vts_control.nodes.link_controller import LinkControllerNode
from vts_control.nodes.stiffness_controller import StiffnessControllerNode
from vts_control.nodes.tone_estimator import ToneEstimatorNode

NODES = {'link_controller': LinkControllerNode, 'stiffness_controller': StiffnessControllerNode,
         'tone_estimator': ToneEstimatorNode}


class Remote:
    """One node alone, reached through its parameter services from the probe node."""

    def __init__(self, harness, name):
        """Start node ``name`` under /vts and connect a parameter client to it."""
        self.harness = harness
        self.node = harness.add(NODES[name])
        self.client = AsyncParameterClient(harness.probe_node, f'/vts/{name}')
        assert self.client.wait_for_services(timeout_sec=10.0)

    def describe(self):
        """Return {name: descriptor} of every parameter."""
        names = self.harness.result(self.client.list_parameters()).result.names
        found = self.harness.result(self.client.describe_parameters(names)).descriptors
        return dict(zip(names, found))

    def get(self, name):
        """Return the value the node reports for ``name``."""
        value = self.harness.result(self.client.get_parameters([name])).values[0]
        return Parameter.from_parameter_msg(type('P', (), {'name': name, 'value': value})).value

    def assign(self, name, value):
        """Set one parameter; return (successful, reason)."""
        result = self.harness.result(self.client.set_parameters(
            [Parameter(name, value=value)])).results[0]
        return result.successful, result.reason

    def applied(self, name):
        """Return the value the node's live group applied for ``name``."""
        groups = self.node.live.groups
        if name in groups:
            return groups[name][1]
        prefix, field = name.split('.', 1)
        return getattr(groups[prefix][1], field)


@pytest.fixture(scope='module', params=sorted(NODES))
def remote(request):
    with RosHarness() as harness:
        yield Remote(harness, request.param)


def candidates(current, descriptor):
    """Return valid values to try other than ``current`` (a group check may refuse some)."""
    low = descriptor.floating_point_range[0].from_value
    high = descriptor.floating_point_range[0].to_value
    tries = [current * 1.1, current * 0.9, 0.5 * (current + high), 0.5 * (current + low)]
    return [v for v in tries if low <= v <= high and v != current]


def test_every_live_parameter_refuses_a_bad_value_and_applies_a_good_one(remote):
    live = {name: d for name, d in remote.describe().items()
            if not d.read_only and name != 'use_sim_time'}
    assert live, 'no live parameter'
    for name, descriptor in live.items():
        old = remote.get(name)
        if descriptor.type == ParameterType.PARAMETER_DOUBLE:
            assert descriptor.floating_point_range, f'{name} has no range'
            high = descriptor.floating_point_range[0].to_value
            bad = high + max(1.0, abs(high))
            ok, reason = remote.assign(name, bad)
            assert not ok and name in reason and repr(bad) in reason and repr(high) in reason
            assert remote.get(name) == old
            accepted = [v for v in candidates(old, descriptor) if remote.assign(name, v)[0]]
            assert accepted, f'{name}: no valid value accepted'
            new = accepted[-1]
        elif descriptor.type == ParameterType.PARAMETER_BOOL:
            new = not old
            assert remote.assign(name, new)[0]
        else:                                   # the control law's mode
            ok, reason = remote.assign(name, 'bogus')
            assert not ok and "'bogus'" in reason and 'must be one of' in reason
            assert remote.get(name) == old
            new = 'classic' if old == 'observer' else 'observer'
            assert remote.assign(name, new)[0], name
        assert remote.get(name) == new, name
        assert remote.applied(name) == new, f'{name} was accepted but not applied'
        assert remote.assign(name, old)[0] and remote.applied(name) == old, name


def test_every_other_parameter_is_read_only_and_says_so(remote):
    fixed = [name for name, d in remote.describe().items() if d.read_only]
    assert fixed
    for name in fixed:
        old = remote.get(name)
        value = (old + 1.0 if isinstance(old, float) else old)
        ok, reason = remote.assign(name, value)
        assert not ok and 'read-only' in reason and name in reason, (name, reason)


def test_unstable_link_gains_are_refused_and_the_old_gains_stay(ros):
    remote = Remote(ros, 'link_controller')
    assert remote.assign('gains.mode', 'classic')[0]
    old = remote.get('gains.drive_bandwidth')
    ok, reason = remote.assign('gains.drive_bandwidth', 30.0)    # classic: unstable at 30 Hz
    assert not ok and 'drive_bandwidth = 30.0' in reason and '|z| = ' in reason, reason
    assert remote.get('gains.drive_bandwidth') == old == remote.applied('gains.drive_bandwidth')


def test_a_tracker_gap_within_one_grid_step_is_refused_and_the_old_value_stays(ros):
    # the range alone admits 0.001 s; at 200 Hz every grid step would be a gap, and the
    # value failed only when applied (post-set), after it had been reported as set
    remote = Remote(ros, 'tone_estimator')
    old = remote.get('tracker.max_gap')
    ok, reason = remote.assign('tracker.max_gap', 0.004)
    assert not ok and 'max_gap = 0.004' in reason and '1 / rate = 0.005' in reason, reason
    assert remote.get('tracker.max_gap') == old == remote.applied('tracker.max_gap')


def real_time_states(ros):
    """
    Return ``publish(count, until)``: states stamped now, 1 ms apart, as a driver sends them.

    Real time (no /clock); it stops early once ``until()`` holds and returns whether it does.
    """
    publisher = ros.probe_node.create_publisher(JointState, '/vts/joint_states', 10)
    assert ros.wait_until(lambda: publisher.get_subscription_count() > 0)

    def publish_states(count, until=lambda: False):
        for _ in range(count):
            if until():
                return True
            t = ros.probe_node.get_clock().now().to_msg()
            publisher.publish(JointState(header=Header(stamp=t), name=['link', 'drive', 'bearing'],
                                         position=[0.0, 0.0, 0.2], velocity=[0.0] * 3,
                                         effort=[math.nan, 0.0, 0.0]))
            ros.spin_for(0.001)
        return until()
    return publish_states


def test_link_gains_in_real_time_are_checked_off_the_path_and_applied_at_a_state(ros):
    """Real time: the on-set callback checks ranges; the stability check runs on a helper."""
    from std_msgs.msg import String
    remote = Remote(ros, 'link_controller')
    status = ros.probe(String, '/vts/link_controller/status')
    publish_states = real_time_states(ros)
    publish_states(20)
    controller = remote.node.controller
    assert remote.assign('gains.mode', 'classic')[0]
    assert controller.gains.mode == 'observer'        # not before the check and a state
    assert publish_states(5000, lambda: controller.gains.mode == 'classic')
    old = remote.get('gains.drive_bandwidth')
    ok, _ = remote.assign('gains.drive_bandwidth', 30.0)       # classic: unstable at 30 Hz
    assert ok                   # accepted by the ranges; the check refuses it on ~/status
    assert publish_states(5000, lambda: any(       # the helper starts after an answer
        'drive_bandwidth = 30.0' in s.data and '|z| = ' in s.data and 'set back' in s.data
        for s in status.messages)), [s.data for s in status.messages]
    assert publish_states(5000, lambda: remote.get('gains.drive_bandwidth') == old)
    publish_states(20)
    assert controller.gains.drive_bandwidth == old == remote.applied('gains.drive_bandwidth')


def test_state_timeout_is_live_in_real_time(ros):
    """Real time (no /clock): states that stop are stale after the new state_timeout."""
    remote = Remote(ros, 'link_controller')
    assert remote.assign('state_timeout', 5.0)[0]
    publish_states = real_time_states(ros)
    publish_states(50)
    stale = remote.node.counts['stale']
    ros.spin_for(0.5)                        # a negative check: 0.5 s < 5 s, not stale
    assert remote.node.counts['stale'] == stale
    assert remote.assign('state_timeout', 0.05)[0]
    publish_states(50)
    assert ros.wait_until(lambda: remote.node.counts['stale'] > stale, timeout=5.0)
