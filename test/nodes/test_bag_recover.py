"""Crash test: kill -9 the recorder mid-run, ``vts bag recover``, then ``vts energy``."""

import json
import os
import signal
import subprocess
import sys

from ros_harness import next_domain_id, vts_child
from rosbags.highlevel import AnyReader
from rosbags.typesys import get_typestore, Stores

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def _wait_line(process, needle):
    for line in process.stdout:
        if needle in line:
            return line
    raise AssertionError(f'{needle!r} never printed')


def test_killed_recorder_bag_is_recovered_and_analysable(tmp_path):
    # Every process of this test talks UDP on loopback only (no shared memory for the
    # SIGKILLed one to leave behind); none of them is this test process.
    env = {**os.environ, 'ROS_DOMAIN_ID': str(next_domain_id()), 'PYTHONPATH': ROOT,
           'FASTRTPS_DEFAULT_PROFILES_FILE': os.path.join(ROOT, 'test',
                                                          'udp_loopback_profile.xml')}
    bag = tmp_path / 'run'
    up = vts_child('up', '--processes', '--lockstep', env=env)
    recorder = None
    try:
        _wait_line(up, 'clock started')
        recorder = vts_child('record', str(bag), '--sim-time', '--report-every', '20000', env=env)
        sender = subprocess.run([sys.executable, '-m', 'vts_control.cli.main', 'send', 'sine',
                                 '--amplitude-deg', '5', '--frequency', '1.6'], env=env,
                                capture_output=True, text=True, timeout=60)
        assert sender.returncode == 0, sender.stdout + sender.stderr
        # let it record a few MCAP chunks (an event: its log line), then kill -9 it
        _wait_line(recorder, 'recorded 40000 messages')
        recorder.send_signal(signal.SIGKILL)
        recorder.wait(timeout=10)
    finally:
        if recorder is not None and recorder.poll() is None:
            recorder.kill()
        up.send_signal(signal.SIGINT)
        up.communicate(timeout=60)
    assert not (bag / 'metadata.yaml').exists()      # the writer never finished
    result = subprocess.run([sys.executable, '-m', 'vts_control.cli.main', 'bag', 'recover',
                             str(bag), '--json'], env=env, capture_output=True, text=True,
                            timeout=120)
    assert result.returncode == 0, result.stdout + result.stderr
    recovered = json.loads(result.stdout)
    assert recovered['counts']['/vts/joint_states'] > 1000
    out = recovered['output']
    with AnyReader([__import__('pathlib').Path(out)],
                   default_typestore=get_typestore(Stores.ROS2_JAZZY)) as reader:
        assert sum(c.msgcount for c in reader.connections) == sum(recovered['counts'].values())
    energy = subprocess.run([sys.executable, '-m', 'vts_control.cli.main', 'energy', out,
                             '--period', '0.625'], env=env, capture_output=True, text=True,
                            timeout=120)
    assert energy.returncode == 0, energy.stderr
    assert 'energy per oscillation' in energy.stdout
