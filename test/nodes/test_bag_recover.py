"""Crash test: kill -9 the recorder mid-run, ``vts bag recover``, then ``vts energy``."""

import json
import pathlib
import signal

from ros_harness import next_domain_id
from rosbags.highlevel import AnyReader
from rosbags.typesys import get_typestore, Stores
from vts_children import read_until, vts_child, vts_env, vts_run


def test_killed_recorder_bag_is_recovered_and_analysable(tmp_path):
    # Every process of this test talks UDP on loopback only (no shared memory for the
    # SIGKILLed one to leave behind); none of them is this test process.
    env = vts_env(next_domain_id(), udp_only=True)
    bag = tmp_path / 'run'
    up = vts_child('up', '--processes', '--lockstep', env=env)
    recorder, lines = None, []
    try:
        assert read_until(up.stdout, 'clock started', lines), ''.join(lines)
        recorder = vts_child('record', str(bag), '--sim-time', '--report-every', '20000', env=env)
        sender = vts_run('send', 'sine', '--amplitude-deg', '5', '--frequency', '1.6', env=env,
                         timeout=60)
        assert sender.returncode == 0, sender.stdout + sender.stderr
        # let it record a few MCAP chunks (an event: its log line), then kill -9 it
        assert read_until(recorder.stdout, 'recorded 40000 messages', lines), ''.join(lines)
        recorder.send_signal(signal.SIGKILL)
        recorder.wait(timeout=10)
    finally:
        if recorder is not None and recorder.poll() is None:
            recorder.kill()
        up.send_signal(signal.SIGINT)
        up.communicate(timeout=60)
    assert not (bag / 'metadata.yaml').exists()      # the writer never finished
    result = vts_run('bag', 'recover', str(bag), '--json', env=env)
    assert result.returncode == 0, result.stdout + result.stderr
    recovered = json.loads(result.stdout)
    assert recovered['counts']['/vts/joint_states'] > 1000
    out = recovered['output']
    with AnyReader([pathlib.Path(out)],
                   default_typestore=get_typestore(Stores.ROS2_JAZZY)) as reader:
        assert sum(c.msgcount for c in reader.connections) == sum(recovered['counts'].values())
    energy = vts_run('energy', out, '--period', '0.625', env=env)
    assert energy.returncode == 0, energy.stderr
    assert 'energy per oscillation' in energy.stdout
