"""Recorder round trip (rosbags and mcap readers) and ``vts energy`` on a recorded run."""

import json

from mcap.reader import make_reader
from rosbags.highlevel import AnyReader
from rosbags.typesys import get_typestore, Stores
from sensor_msgs.msg import JointState
from std_msgs.msg import String
from vts_children import vts_child, vts_env, vts_run

from vts_control.bag.errors import BagError
from vts_control.bag.reader import read_joint_topics
from vts_control.nodes.link_controller import LinkControllerNode
from vts_control.nodes.recorder import RecorderNode
from vts_control.nodes.stiffness_controller import StiffnessControllerNode
from vts_control.nodes.tone_estimator import ToneEstimatorNode
from vts_sim_node.node import VtsSimNode


def stamp(msg):
    return round(msg.header.stamp.sec * 1000 + msg.header.stamp.nanosec / 1e6)


def record_run(ros, bag, seconds=4.0, **faults):
    """Run the graph in lock-step with a recorder; return the publishers' message counts."""
    recorder = ros.add(RecorderNode, output=str(bag), use_sim_time=True)
    sim = ros.add(VtsSimNode, **{'initial.bearing_position': 15.0 / 56.3, 'autostart': False},
                  **{f'faults.{name}': value for name, value in faults.items()})
    ros.add(LinkControllerNode)
    ros.add(ToneEstimatorNode)
    ros.add(StiffnessControllerNode)
    truth = ros.probe(JointState, '/vts/ground_truth')
    states = ros.probe(JointState, '/vts/joint_states')
    command = ros.probe_node.create_publisher(String, '/vts/trajectory/multisine', 10)
    # the clock starts once the recorder has matched every publisher (as the demo does)
    ros.probe_node.create_timer(0.02, ros.check_waits)
    assert ros.wait_until(lambda: sim.graph_connected() and recorder.caught_up() and all(
        p.get_subscription_count() for p in (sim.joint_pub, sim.outputs.truth_pub)), timeout=20.0)
    sim.begin()
    assert truth.wait_count(5, timeout=20.0)
    command.publish(String(data='{"components": [{"amplitude_deg": 5, "frequency": 1.6}]}'))
    assert truth.wait_for(lambda m: stamp(m[-1]) >= seconds * 1000, timeout=120.0)
    ros.remove(recorder)         # closes the bag while the graph is still connected
    return {'/vts/joint_states': len(states.messages), '/vts/ground_truth': len(truth.messages)}


def test_recorded_bag_round_trips_through_rosbags_and_mcap(ros, tmp_path):
    bag = tmp_path / 'run'
    published = record_run(ros, bag)
    typestore = get_typestore(Stores.ROS2_JAZZY)
    with AnyReader([bag], default_typestore=typestore) as reader:
        counts = {c.topic: c.msgcount for c in reader.connections}
        for connection, _, raw in reader.messages():
            reader.deserialize(raw, connection.msgtype)      # every message deserializes
    assert {'/vts/joint_states', '/vts/motor_state', '/vts/ground_truth', '/vts/drive/command',
            '/vts/bearing/command', '/vts/link_reference', '/diagnostics'} <= set(counts)
    # nothing lost: every 1 kHz topic holds every step, without a gap, from step 0 (the
    # clock started once the recorder had matched every publisher)
    stamps = {}
    with AnyReader([bag], default_typestore=typestore) as reader:
        for connection, _, raw in reader.messages():
            msg = reader.deserialize(raw, connection.msgtype)
            if connection.topic in published or connection.topic.endswith('/command'):
                stamps.setdefault(connection.topic, []).append(stamp(msg))
    for topic, values in stamps.items():
        values = sorted(values)
        assert values == list(range(values[0], values[0] + len(values))), topic
        assert values[0] <= 1 and len(values) >= 3000, topic
    mcap_files = list(bag.glob('*.mcap'))
    with open(mcap_files[0], 'rb') as stream:
        reader = make_reader(stream)
        assert reader.get_header().profile == 'ros2'
        summary = reader.get_summary()
        assert {s.encoding for s in summary.schemas.values()} == {'ros2msg'}
        assert {c.message_encoding for c in summary.channels.values()} == {'cdr'}
    assert (bag / 'metadata.yaml').exists()


def test_vts_energy_on_a_recorded_bag_agrees_with_the_ground_truth(ros, tmp_path):
    bag = tmp_path / 'run'
    record_run(ros, bag, seconds=6.0)
    report = _energy(bag)
    oscillations = report['oscillations'][4:]
    assert len(oscillations) >= 4
    for o in oscillations:
        assert abs(o['mechanical'] / o['true_mechanical'] - 1.0) < 0.05
        assert abs(o['electrical'] / o['true_electrical'] - 1.0) < 0.05
    # the same messages as rosbag2_storage_mcap writes them (zstd chunks and plain)
    from rosbag2_style import rewrite_like_ros2_bag_record
    for compression in ('zstd', 'none'):
        like = rewrite_like_ros2_bag_record(bag, tmp_path / f'ros2_bag_{compression}',
                                            compression)
        assert _energy(like) == report, compression


def test_vts_energy_counts_the_energy_of_lost_motor_states(ros, tmp_path):
    # 5 of every 100 states lost (and their motor states): the energy of each lost period
    # was in no message, and vts energy summed a fixed step per message
    bag = tmp_path / 'lossy'
    record_run(ros, bag, seconds=6.0, drop_burst=[5, 100])
    oscillations = _energy(bag)['oscillations'][4:]
    ratios = [o['electrical'] / o['true_electrical'] for o in oscillations]
    # measured: 0.989-1.000 (a burst at a window's edge counts in the next); before 0.944-0.957
    assert len(ratios) >= 4 and all(abs(r - 1.0) < 0.02 for r in ratios), ratios


def _energy(bag):
    result = vts_run('energy', str(bag), '--period', '0.625', '--json')
    assert result.returncode == 0, result.stderr
    return json.loads(result.stdout)


def test_bad_bags_give_one_line_errors(tmp_path):
    for path, needle in ((tmp_path / 'missing', 'no such bag'),
                         (tmp_path, 'empty')):
        try:
            read_joint_topics(path)
        except BagError as error:
            assert needle in str(error)
        else:
            raise AssertionError('no error')
    (tmp_path / 'x').mkdir()
    (tmp_path / 'x' / 'data.mcap').write_bytes(b'\x89MCAP0\r\n garbage')
    result = vts_run('energy', str(tmp_path / 'x'), timeout=60)
    assert result.returncode == 2
    assert len(result.stderr.strip().splitlines()) == 1 and 'vts bag recover' in result.stderr


def test_vts_play_feeds_a_recorded_reference_to_the_tone_estimator(ros, tmp_path):
    from ros_harness import RosHarness
    bag = tmp_path / 'run'
    record_run(ros, bag, seconds=6.0)
    ros.close()                              # only the estimator listens from here on
    with RosHarness() as listener:
        listener.add(ToneEstimatorNode, window=3.0)
        tones = listener.probe(JointState, '/vts/dominant_tone')
        player = vts_child('play', str(bag), '--topics', '/vts/link_reference', '--start',
                           '1.0', '--rate', '2', '--wait-for-subscribers', '10',
                           env=vts_env(listener.domain_id))
        assert tones.wait_for(lambda m: any(
            dict(zip(t.name, t.position))['valid'] > 0.5 for t in m), timeout=60.0)
        output, _ = player.communicate(timeout=60)
        assert player.returncode == 0, output
        assert 'published /vts/link_reference' in output
        valid = [dict(zip(t.name, t.position)) for t in tones.messages]
        valid = [v for v in valid if v['valid'] > 0.5]
        assert abs(valid[-1]['frequency'] - 1.6) < 0.02


def test_recorder_splits_by_duration_without_losing_a_step(ros, tmp_path):
    from vts_control.nodes.hold_controller import HoldController
    bag = tmp_path / 'split'
    recorder = ros.add(RecorderNode, output=str(bag), use_sim_time=True,
                       topics=['/vts/joint_states', '/vts/drive/command'],
                       max_bag_duration=1.0)
    sim = ros.add(VtsSimNode, autostart=False)
    ros.add(HoldController)
    states = ros.probe(JointState, '/vts/joint_states')
    # start the clock once the recorder has matched both publishers (as vts demo does)
    ros.probe_node.create_timer(0.02, ros.check_waits)
    assert ros.wait_until(lambda: sim.graph_connected() and recorder.caught_up(), timeout=20.0)
    sim.begin()
    assert states.wait_for(lambda m: m and stamp(m[-1]) >= 3500, timeout=120.0)
    ros.remove(recorder)
    files = sorted(p.name for p in bag.glob('*.mcap'))
    assert files[:4] == ['split_0.mcap', 'split_1.mcap', 'split_2.mcap', 'split_3.mcap']
    import yaml
    info = yaml.safe_load((bag / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    assert info['relative_file_paths'] == files
    with AnyReader([bag], default_typestore=get_typestore(Stores.ROS2_JAZZY)) as reader:
        steps = sorted(stamp(reader.deserialize(raw, c.msgtype))
                       for c, _, raw in reader.messages() if c.topic == '/vts/joint_states')
    assert steps == list(range(len(steps))) and len(steps) >= 3500       # from step 0


def test_recorder_refuses_a_negative_split_limit(ros, tmp_path):
    import pytest
    with pytest.raises(ValueError, match='max_bag_size = -1.0'):
        ros.add(RecorderNode, output=str(tmp_path / 'x'), max_bag_size=-1.0)
