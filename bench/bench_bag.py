"""
Benchmark of ``vts energy`` against rosbags' own read + deserialize of the same bag.

Writes a synthetic bag of the graph's 1 kHz topics (``/vts/joint_states``,
``/vts/motor_state``, ``/vts/ground_truth``: a 1.6 Hz motion) for ``--minutes`` (10), then
times (1) rosbags AnyReader reading and deserializing every message, (2) the energy
analysis (:func:`vts_control.bag.reader.read_joint_topics` + ``analyse``) of the same bag,
in the same run. Target: analysis <= 1.5 x the pure read.
"""

import argparse
import math
import os
from pathlib import Path
import sys
import tempfile
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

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


def main():
    """Write the bag, time both readers, print the comparison."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--minutes', type=float, default=10.0)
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


if __name__ == '__main__':
    main()
