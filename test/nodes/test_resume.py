"""The resume file a restarted link controller is given: round trips through real files."""

from builtin_interfaces.msg import Duration
import pytest
from rclpy.serialization import deserialize_message, serialize_message
from std_msgs.msg import String
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint
from vts_control.nodes import topics
from vts_control.nodes.resume import read_resume, ResumeError, write_resume


def sampled_echo():
    """Return a 1000-point trajectory echo, header stamp = its absolute start."""
    echo = JointTrajectory(joint_names=['link'], points=[JointTrajectoryPoint(
        positions=[0.01 * i], time_from_start=Duration(sec=i)) for i in range(1000)])
    echo.header.stamp.sec = 42
    return echo


@pytest.mark.parametrize('topic, echo', [
    (topics.MULTISINE, String(data='{"components": [{"amplitude_rad": 0.087, "frequency": '
                                   '1.6}], "start": 12.5}')),
    (topics.TRAJECTORY, sampled_echo())], ids=['multisine', 'sampled'])
def test_an_echo_round_trips(tmp_path, topic, echo):
    path = str(tmp_path / 'link_controller.cdr')
    write_resume(path, topic, echo)
    name, data = read_resume(path)
    assert name == topic
    assert deserialize_message(data, type(echo)) == echo


def test_an_echo_kept_as_bytes_round_trips_unchanged(tmp_path):
    # what vts up keeps of an echo (raw, so that no 10,000-point message lives as objects)
    path, data = str(tmp_path / 'link_controller.cdr'), serialize_message(sampled_echo())
    write_resume(path, topics.TRAJECTORY, data)
    assert read_resume(path) == (topics.TRAJECTORY, data)


def test_a_file_that_holds_no_command_is_refused_by_name(tmp_path):
    missing = str(tmp_path / 'none.cdr')
    with pytest.raises(ResumeError, match='cannot read .*none.cdr'):
        read_resume(missing)
    other = tmp_path / 'other.cdr'
    other.write_bytes(b'joint_states\n\x00\x01\x00\x00')
    with pytest.raises(ResumeError, match="names 'joint_states', not a command topic"):
        read_resume(str(other))
    with pytest.raises(ResumeError, match="topic 'joint_states' is not a command topic"):
        write_resume(str(other), 'joint_states', String())
