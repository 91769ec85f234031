"""``link_plan`` bytes, written and read without rclpy, against rclpy's own (no ROS graph)."""

from builtin_interfaces.msg import Duration
from hypothesis import given, settings, strategies as st
import pytest
from rclpy.serialization import deserialize_message, serialize_message
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint
from vts_control.core.errors import PreviewError
from vts_control.core.reference import Hold
from vts_control.nodes.plan_cdr import MAX_POINTS, regular_points
from vts_control.nodes.plan_intake import plan_from_point_bytes, plan_from_points
from vts_control.nodes.plan_publisher import plan_bytes

FLOATS = st.floats(allow_nan=True, allow_infinity=True, width=64)


def trajectory(names, frame_id, points, stamp=(12, 5)):
    msg = JointTrajectory(joint_names=names, points=[
        JointTrajectoryPoint(positions=positions, velocities=velocities,
                             time_from_start=Duration(sec=sec, nanosec=nanosec))
        for positions, velocities, sec, nanosec in points])
    msg.header.frame_id = frame_id
    msg.header.stamp.sec, msg.header.stamp.nanosec = stamp
    return msg


ONE_OR_ANY = st.lists(FLOATS, min_size=1, max_size=1) | st.lists(FLOATS, max_size=2)
POINTS = st.lists(st.tuples(ONE_OR_ANY,
                            st.just([]) | st.lists(FLOATS, max_size=1),
                            st.integers(-2 ** 31, 2 ** 31 - 1), st.integers(0, 999_999_999)),
                  max_size=8)


def outcome(function, argument):
    """Return the plan (its repr: NaN == NaN), or the PreviewError's text, of ``function``."""
    try:
        return repr(function(argument))
    except PreviewError as error:
        return str(error)


@pytest.mark.parametrize('now', [3.25, 1797571788.377])      # lock-step and wall-clock stamps
def test_the_link_controllers_plan_is_read_from_bytes_as_rclpy_reads_it(now):
    data = plan_bytes(Hold(0.1), now, 3.0)
    msg = deserialize_message(data, JointTrajectory)
    assert list(msg.joint_names) == ['link'] and msg.header.frame_id == ''
    assert msg.header.stamp.sec * 10 ** 9 + msg.header.stamp.nanosec == round((now - 1) * 1e9)
    assert [(p.time_from_start.sec, p.time_from_start.nanosec) for p in msg.points] == [
        (k // 50, k % 50 * 20_000_000) for k in range(201)]
    assert all(list(p.positions) == [0.1] and not (len(p.velocities) or len(p.accelerations)
                                                   or len(p.effort)) for p in msg.points)
    assert regular_points(data) is not None       # the fast path, not the fallback
    assert plan_from_point_bytes(data) == plan_from_points(msg)


@settings(max_examples=300, deadline=None)
@given(st.just(['link']) | st.lists(st.sampled_from(['link', 'drive', '']), max_size=2),
       st.sampled_from(['', 'a', 'abcd', 'frame']), POINTS,
       st.tuples(st.integers(-2 ** 31, 2 ** 31 - 1), st.integers(0, 999_999_999)))
def test_any_trajectory_gives_the_same_plan_or_the_same_refusal(
        names, frame_id, points, stamp):
    # frame ids of other lengths move the points off the fast path's alignment
    msg = trajectory(names, frame_id, points, stamp)
    assert outcome(plan_from_point_bytes, serialize_message(msg)) == outcome(
        plan_from_points, msg)


@settings(max_examples=300, deadline=None)
@given(st.lists(st.tuples(st.lists(FLOATS, min_size=1, max_size=1), st.just([]),
                          st.integers(-2 ** 31, 2 ** 31 - 1), st.integers(0, 999_999_999)),
                min_size=2, max_size=20))
def test_the_fast_path_reads_any_values_as_rclpy_does(points):
    msg = trajectory(['link'], '', points)
    data = serialize_message(msg)
    assert regular_points(data) is not None
    assert outcome(plan_from_point_bytes, data) == outcome(plan_from_points, msg)


@settings(max_examples=300, deadline=None)
@given(st.binary(max_size=400))
def test_random_bytes_are_refused_by_name_or_read(data):
    try:
        plan_from_point_bytes(data)
    except PreviewError as error:
        assert str(error).startswith(('link_plan', 'joint_names', 'points'))


def test_too_many_points_are_refused_with_the_limit():
    msg = trajectory(['link'], '', [([0.0], [], i, 0) for i in range(MAX_POINTS + 1)])
    with pytest.raises(PreviewError, match=f'points = {MAX_POINTS + 1} .* need 2 to'):
        plan_from_point_bytes(serialize_message(msg))
