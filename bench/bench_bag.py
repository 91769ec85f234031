"""
Benchmark of ``vts energy`` against rosbags' own read + deserialize of the same bag.

Writes a synthetic bag of the graph's 1 kHz topics (``/vts/joint_states``,
``/vts/motor_state``, ``/vts/ground_truth``: a 1.6 Hz motion) for ``--minutes`` (10), then
times (1) rosbags AnyReader reading and deserializing every message, (2) the energy
analysis (:func:`vts_control.bag.reader.read_joint_topics` + ``analyse``) of the same bag,
in the same run. Target: analysis <= 1.5 x the pure read.

Then the recorder's CPU share at 1 kHz: the node set runs in real time, one process per
node, and ``vts record`` records every /vts/* topic and /diagnostics beside it; the CPU
time of each process over the same window is printed (``--record-seconds``, 10).
"""

import argparse
import math
import os
from pathlib import Path
import re
import signal
import subprocess
import sys
import tempfile
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from vts_control.nodes.transport import ensure_localhost_discovery  # noqa: E402, I100
ensure_localhost_discovery()
from domains import bench_domain  # noqa: E402, I100 (after the sys.path line)
os.environ.setdefault('ROS_DOMAIN_ID', str(bench_domain(8, 4)))

from rosbags.highlevel import AnyReader  # noqa: E402
from rosbags.typesys import get_typestore, Stores  # noqa: E402
from vts_control.analysis.bag_energy import analyse  # noqa: E402
from vts_control.bag.reader import read_joint_topics  # noqa: E402
from vts_control.bag.writer import BagWriter  # noqa: E402

TOPICS = {
    '/vts/joint_states': ['link', 'drive', 'bearing'],
    '/vts/motor_state': ['drive', 'bearing'],
    '/vts/ground_truth': ['link', 'drive', 'bearing', 'drive_motor', 'bearing_motor',
                          'drive_power'],
}


def write_bag(path, minutes):
    """Write the synthetic bag; return the number of messages."""
    store = get_typestore(Stores.ROS2_JAZZY)
    names = ('sensor_msgs/msg/JointState', 'std_msgs/msg/Header', 'builtin_interfaces/msg/Time')
    JointState, Header, Time = (store.types[n] for n in names)
    writer = BagWriter(path)
    for topic in TOPICS:
        writer.add_topic(topic, 'sensor_msgs/msg/JointState')
    count = int(minutes * 60 * 1000)
    for k in range(count):
        t = k * 1e-3
        q = 0.0873 * math.sin(2 * math.pi * 1.6 * t)
        header = Header(stamp=Time(sec=int(t), nanosec=int(round((t % 1) * 1e9))), frame_id='')
        for topic, names in TOPICS.items():
            n = len(names)
            values = np.full(n, q)
            msg = JointState(header=header, name=names, position=values, velocity=values * 2,
                             effort=values * 3)
            writer.write(topic, int(t * 1e9), store.serialize_cdr(msg, msg.__msgtype__))
    writer.close()
    return count * len(TOPICS)


def recorder_cpu(directory, seconds):
    """Real-time graph + ``vts record``: (CPU share per process, messages/s recorded)."""
    from graph_speed import _cpu_seconds, _pids, _vts_up
    from realtime_runs import env, ROOT, vts
    up = _vts_up()
    recorder = None
    try:
        pids = _pids(up)
        recorder = subprocess.Popen(
            vts('record', str(Path(directory) / 'recorded'), '--report-every', '1000'),
            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, cwd=ROOT,
            env=env(os.environ['ROS_DOMAIN_ID']))
        pids['vts_recorder'] = recorder.pid
        time.sleep(3.0)                      # discovery and the first subscriptions
        cpu0 = {name: _cpu_seconds(pid) for name, pid in pids.items()}
        started = time.time()
        time.sleep(seconds)
        cpu = {name: (_cpu_seconds(pid) - cpu0[name]) / seconds for name, pid in pids.items()}
        recorder.send_signal(signal.SIGINT)
        output = recorder.communicate(timeout=60)[0]
    finally:
        if recorder is not None and recorder.poll() is None:
            recorder.kill()
        up.send_signal(signal.SIGINT)
        up.communicate(timeout=30)
    # the recorder logs its total every 1000 messages: the rate inside the CPU window
    totals = [(float(t), int(n)) for t, n in re.findall(
        r'\[(\d+\.\d+)\] \[(?:\w+\.)?vts_recorder\]: recorded (\d+) messages', output)]
    window = [(t, n) for t, n in totals if started <= t <= started + seconds]
    rate = ((window[-1][1] - window[0][1]) / (window[-1][0] - window[0][0])
            if len(window) > 1 else 0.0)
    topics = len(re.findall(r': \d+(?:,|$)', output.split('closed ')[-1]))
    return cpu, rate, topics


def main():
    """Write the bag, time both readers, print the comparison."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--minutes', type=float, default=10.0)
    parser.add_argument('--record-seconds', type=float, default=10.0)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as directory:
        bag = Path(directory) / 'bench'
        start = time.perf_counter()
        messages = write_bag(bag, args.minutes)
        print(f'wrote {messages} messages ({args.minutes:g} min at 1 kHz, 3 topics) in '
              f'{time.perf_counter() - start:.1f} s')
        start = time.perf_counter()
        with AnyReader([bag], default_typestore=get_typestore(Stores.ROS2_JAZZY)) as reader:
            for connection, _, raw in reader.messages():
                reader.deserialize(raw, connection.msgtype)
        pure = time.perf_counter() - start
        start = time.perf_counter()
        report = analyse(read_joint_topics(bag), period=0.625)
        energy = time.perf_counter() - start
    print(f'rosbags read + deserialize : {pure:6.1f} s  {messages / pure:9.0f} msg/s')
    print(f'vts energy analysis        : {energy:6.1f} s  {messages / energy:9.0f} msg/s '
          f'({len(report.oscillations)} oscillations)')
    ratio = energy / pure
    print(f'ratio {ratio:.2f} x (target <= 1.5 x: {"met" if ratio <= 1.5 else "MISSED"})')
    with tempfile.TemporaryDirectory() as directory:
        cpu, rate, topics = recorder_cpu(directory, args.record_seconds)
    print(f'recorder at 1 kHz, real time: {rate:.0f} msg/s on {topics} topics, CPU '
          f'{100 * cpu["vts_recorder"]:.0f} % of one core; beside it: '
          + ', '.join(f'{n} {100 * c:.0f} %' for n, c in cpu.items() if n != 'vts_recorder'))


if __name__ == '__main__':
    main()
