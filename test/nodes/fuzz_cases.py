"""
What the fuzz tests send (hypothesis strategies), and what a refusal on ``~/status`` says.

Well-formed messages with hostile values, and raw bytes: random, or a valid message with
bytes flipped (:func:`raw`). Shared by the lock-step fuzz of every input topic
(``test_fuzz_inputs.py``) and the real-time fuzz of the link controller's intake process.
"""

from hypothesis import HealthCheck, settings, strategies as st
from rclpy.serialization import serialize_message
from sensor_msgs.msg import JointState
from std_msgs.msg import String
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

EXAMPLES = 1000
FLOATS = st.floats(allow_nan=True, allow_infinity=True) | st.sampled_from(
    [0.0, 0.2, -1e308, 1e308, 5e-324])
NAMES = st.lists(st.sampled_from(['link', 'drive', 'bearing', '', 'elbow', 'drive ']) |
                 st.text(max_size=6), max_size=5)
STAMPS = st.tuples(st.integers(-2 ** 31, 2 ** 31 - 1), st.integers(0, 999_999_999))


def joint_state(names, position, velocity, effort, stamp):
    msg = JointState(name=names, position=position, velocity=velocity, effort=effort)
    msg.header.stamp.sec, msg.header.stamp.nanosec = stamp
    return msg


JOINT_STATES = st.builds(joint_state, NAMES, st.lists(FLOATS, max_size=4),
                         st.lists(FLOATS, max_size=4), st.lists(FLOATS, max_size=4), STAMPS)
TONES = st.builds(joint_state, st.lists(st.sampled_from(
    ['frequency', 'amplitude', 'phase', 'power_share', 'confidence', 'valid', 'x']),
    max_size=7), st.lists(FLOATS, max_size=7), st.just([]), st.just([]), STAMPS)
DOCUMENTS = st.builds(String, data=st.text(max_size=200) | st.sampled_from([
    '[' * 5000, '{"components": [{"amplitude_deg": 1e400, "frequency": 1}]}',
    '{"components": [{"amplitude_deg": ' + '9' * 400 + ', "frequency": 1.6}]}',
    'components: [{amplitude_deg: .nan, frequency: 1.6}]', '{"stop": "yes"}',
    '{"components": [{"amplitude_deg": 5, "frequency": 1.6}], "start": -1}']))


def trajectory(names, times, positions):
    msg = JointTrajectory(joint_names=names)
    for t, p in zip(times, positions):
        point = JointTrajectoryPoint(positions=p)
        point.time_from_start.sec = t % 100
        msg.points.append(point)
    return msg


TRAJECTORIES = st.builds(trajectory, NAMES, st.lists(st.integers(0, 10 ** 6), max_size=6),
                         st.lists(st.lists(FLOATS, max_size=2), max_size=6))


def plan(names, times, positions, stamp):
    msg = trajectory(names, times, positions)
    msg.header.stamp.sec, msg.header.stamp.nanosec = stamp
    return msg


#: the link controller's preview, ``link_plan``: its points, and a multisine's exact tones
PLANS = st.builds(plan, st.just(['link']) | NAMES,
                  st.lists(st.integers(0, 10 ** 6), max_size=8) | st.just(list(range(8))),
                  st.lists(st.lists(FLOATS, min_size=1, max_size=2), max_size=8), STAMPS)
PLAN_TONES = st.builds(joint_state, st.lists(st.sampled_from(
    ['tone_0', 'tone_1', 'ramp', 'duration', 'x']), max_size=5) | st.just(
    ['tone_0', 'ramp', 'duration']), st.lists(FLOATS, max_size=5), st.lists(FLOATS, max_size=5),
    st.lists(FLOATS, max_size=5), STAMPS)


def raw(messages):
    """Raw bytes: random, or a valid serialized message with a few bytes flipped."""
    def flip(message, data):
        blob = bytearray(serialize_message(message))
        for position, value in data:
            if blob:
                blob[position % len(blob)] = value
        return bytes(blob)
    return st.binary(max_size=300) | st.builds(flip, messages, st.lists(
        st.tuples(st.integers(0, 10 ** 6), st.integers(0, 255)), min_size=1, max_size=6))


FUZZ = settings(max_examples=EXAMPLES, deadline=None, suppress_health_check=[
    HealthCheck.function_scoped_fixture, HealthCheck.too_slow, HealthCheck.data_too_large])


def refused_or_fine(lines):
    """Tell whether every status line is a refusal or a normal report."""
    return all(line.startswith(('rejected', 'clamped', 'more than one publisher',
                                'one publisher on', 'accepted', 'FAULT', 'tone ', 'adapting',
                                'estimate', 'stiffness: '))
               for line in lines)
