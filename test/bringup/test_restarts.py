"""
SIGKILL + restart of each node in processes mode (lock-step): the graph comes back whole.

``vts up --processes --lockstep --restart`` restarts a killed node, gives it back its
run-time parameters (the stiffness controller's ``enabled``), starts a restarted simulator's
clock again and hands a restarted link controller the trajectory it had accepted
(``resume_file``, there at its first state). Judged from the ground truth seen by this
test: no torque above the steady peak + 20 % (the issue's bound) over the 6 s after each
kill, which hold a restarted controller's whole way back (the link is still on its
trajectory, and the new controller rejoins it: over 20 kills of the real graph at most
1.16x, docs/safety.md#restarts).
"""

import contextlib
import json
import os
import re
import signal
import threading

import numpy as np
from rclpy.qos import DurabilityPolicy, QoSProfile
from ros_harness import next_domain_id, RosHarness, stamp_ms
from sensor_msgs.msg import JointState
from std_msgs.msg import String
from std_srvs.srv import SetBool
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint
from vts_children import clean_shared_memory, UDP_PROFILE, vts_child, vts_env

from vts_control.nodes.messages import duration_from_s


class Up:
    """``vts up`` in processes and lock-step, its output read on a thread."""

    def __init__(self, domain):
        """Start it (a process this test owns) on ``domain``."""
        self.process = vts_child('up', '--processes', '--lockstep', '--restart', '1',
                                 env=vts_env(domain, udp_only=True))
        self.lines, self.pids = [], {}
        self.reader = threading.Thread(target=self._read, daemon=True)
        self.reader.start()

    def _read(self):
        for line in self.process.stdout:
            self.lines.append(line)
            match = re.search(r'started (/vts/\w+) \(pid (\d+)\)', line)
            if match:
                self.pids[match.group(1)] = int(match.group(2))

    def said(self, text, after=0):
        """Tell whether a line containing ``text`` came after line ``after``."""
        return any(text in line for line in self.lines[after:])

    def stop(self):
        """SIGINT it, wait, return its status and output."""
        self.process.send_signal(signal.SIGINT)
        self.process.wait(timeout=60.0)
        self.reader.join(timeout=10.0)
        return self.process.returncode, ''.join(self.lines)


class Truth:
    """The ground truth this test sees, by sim time."""

    def __init__(self, harness):
        """Probe ``ground_truth`` (deep queue: the kills make bursts)."""
        self.probe = harness.probe(JointState, '/vts/ground_truth', QoSProfile(depth=1000))

    def now(self):
        """Return the sim time (s) of the newest truth (0 before the first)."""
        messages = self.probe.messages
        return stamp_ms(messages[-1]) / 1e3 if messages else 0.0

    def within(self, start, end):
        """Return the truths stamped in [start, end) s."""
        return [m for m in self.probe.messages if start <= stamp_ms(m) / 1e3 < end]

    def between(self, field, index, start, end):
        """Return one entry (``field``, ``index``) of each truth stamped in [start, end) s."""
        return np.array([getattr(m, field)[index] for m in self.within(start, end)])


def send_until_accepted(harness, publisher, message, status):
    """
    Publish ``message`` until the link controller's ``~/status`` says it was accepted.

    The publisher may see the subscription before the subscriber has matched it, and a
    message published then is lost (volatile); a second copy within 2 s is harmless.
    """
    for _ in range(5):
        count = len(status.messages)
        publisher.publish(message)
        if harness.wait_until(lambda: any(m.data.startswith('accepted')
                                          for m in status.messages[count:]), timeout=2.0):
            return True
    return False


@contextlib.contextmanager
def restarting_graph():
    """Yield (harness, up): our ``vts up --restart`` and a test harness on one domain."""
    harness = RosHarness(next_domain_id())
    os.environ['FASTRTPS_DEFAULT_PROFILES_FILE'] = UDP_PROFILE
    up = Up(harness.domain_id)
    try:
        yield harness, up
    finally:
        code, output = up.stop()
        harness.close()
        os.environ.pop('FASTRTPS_DEFAULT_PROFILES_FILE', None)
        clean_shared_memory()
    assert code == 0, output


def test_each_killed_node_is_restarted_and_the_graph_restored():
    with restarting_graph() as (harness, up):
        truth = Truth(harness)
        state = harness.probe(JointState, '/vts/stiffness/state')
        status = harness.probe(String, '/vts/link_controller/status')
        accepted = harness.probe(String, '/vts/link_controller/accepted', QoSProfile(
            depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL))
        command = harness.probe_node.create_publisher(String, '/vts/trajectory/multisine', 10)
        assert harness.wait_until(lambda: up.said('clock started')
                                  and len(truth.probe.messages) > 10
                                  and command.get_subscription_count() > 0, timeout=60.0)
        assert send_until_accepted(harness, command, String(
            data='{"components": [{"amplitude_deg": 5, "frequency": 1.6}]}'), status)
        enable = harness.probe_node.create_client(SetBool, '/vts/stiffness_controller/enable')
        assert enable.wait_for_service(timeout_sec=10.0)
        reply = enable.call_async(SetBool.Request(data=True))
        assert harness.wait_until(reply.done, timeout=10.0) and reply.result().success
        # the steady peak over 8 periods once the blend in is over (over 3 periods it ran
        # 4 % below the later steady peaks of the same run)
        assert harness.wait_until(lambda: truth.now() > 8.0, timeout=120.0)
        peak = float(np.max(np.abs(truth.between('effort', 1, 3.0, 8.0))))
        for name in ('/vts/link_controller', '/vts/stiffness_controller', '/vts/tone_estimator'):
            mark, killed_at = len(up.lines), truth.now()
            os.kill(up.pids[name], signal.SIGKILL)       # a child of the vts up we started
            assert harness.wait_until(lambda: up.said('graph whole again', mark), timeout=60.0)
            assert harness.wait_until(lambda: truth.now() > killed_at + 6.0, timeout=120.0)
            after = truth.within(killed_at, truth.now())
            worst = max(after, key=lambda m: abs(m.effort[1]))
            assert abs(worst.effort[1]) <= 1.2 * peak, (
                f'{name}: {abs(worst.effort[1]):.2f} N*m {stamp_ms(worst) / 1e3 - killed_at:.3f}'
                f' s after the kill (steady peak {peak:.2f}); vts up said: '
                f'{"".join(up.lines[mark:])[-2000:]}')
        assert up.said('handed the last accepted trajectory over')
        assert any('accepted' in m.data for m in status.messages[-3:])
        # the restarted controller took the same command back, with the same start (phase)
        assert harness.wait_until(lambda: len(accepted.messages) >= 2, timeout=10.0)
        assert json.loads(accepted.messages[-1].data) == json.loads(accepted.messages[0].data)
        # the restarted stiffness controller came back enabled (the parameter was remembered)
        assert state.messages[-1].position[6] == 1.0
        # a restarted simulator is a rebooted driver: its clock starts again from 0
        mark, steps = len(up.lines), len(truth.probe.messages)
        os.kill(up.pids['/vts/vts_sim_node'], signal.SIGKILL)
        assert harness.wait_until(lambda: up.said('graph whole again', mark), timeout=60.0), (
            ''.join(up.lines[mark:]))        # what vts up said since the kill
        assert up.said('clock started again', mark)
        assert harness.wait_until(lambda: len(truth.probe.messages) > steps + 1000,
                                  timeout=120.0)


def commanding(harness, up, kind, topic):
    """Return (truth, link controller ~/status, a ``kind`` publisher on ``topic``), running."""
    truth = Truth(harness)
    status = harness.probe(String, '/vts/link_controller/status')
    command = harness.probe_node.create_publisher(kind, topic, 10)
    assert harness.wait_until(lambda: up.said('clock started')
                              and len(truth.probe.messages) > 10
                              and command.get_subscription_count() > 0, timeout=60.0)
    return truth, status, command


def kill_link_controller(harness, up, truth):
    """SIGKILL our vts up's link controller; return (its output mark, sim time) once whole."""
    mark, killed_at = len(up.lines), truth.now()
    os.kill(up.pids['/vts/link_controller'], signal.SIGKILL)
    assert harness.wait_until(lambda: up.said('graph whole again', mark), timeout=60.0)
    return mark, killed_at


def test_a_restarted_link_controller_resumes_a_sampled_trajectory():
    with restarting_graph() as (harness, up):
        truth, status, command = commanding(harness, up, JointTrajectory, '/vts/trajectory')
        times = np.arange(0.0, 30.0, 0.01)
        message = JointTrajectory(joint_names=['link'], points=[JointTrajectoryPoint(
            positions=[float(np.radians(5.0) * np.sin(2 * np.pi * 1.6 * t))],
            time_from_start=duration_from_s(float(t))) for t in times])
        assert send_until_accepted(harness, command, message, status)
        assert harness.wait_until(lambda: truth.now() > 4.0, timeout=120.0)
        mark, killed_at = kill_link_controller(harness, up, truth)
        assert up.said('handed the last accepted sampled trajectory over', mark)
        assert harness.wait_until(lambda: truth.now() > killed_at + 5.0, timeout=120.0)
        # the sampled sine goes on: 5 deg peaks again, within the +-60 deg command limit
        swing = np.degrees(truth.between('position', 0, killed_at + 3.0, killed_at + 5.0))
        assert 4.5 <= np.max(np.abs(swing)) <= 5.5


def test_a_link_controller_restarted_after_a_fault_holds_instead_of_resuming():
    # vts up handed the new process the command that had faulted, and it ran it again
    from rclpy.parameter import Parameter
    from rclpy.parameter_client import AsyncParameterClient
    with restarting_graph() as (harness, up):
        truth, status, command = commanding(harness, up, String, '/vts/trajectory/multisine')
        sine = String(data='{"components": [{"amplitude_deg": 5, "frequency": 1.6}]}')
        assert send_until_accepted(harness, command, sine, status)
        assert harness.wait_until(lambda: truth.now() > 3.0, timeout=120.0)
        client = AsyncParameterClient(harness.probe_node, '/vts/link_controller')
        assert client.wait_for_services(timeout_sec=10.0)
        limit = Parameter('supervisor.max_link_angle', value=float(np.radians(2.0)))
        assert harness.result(client.set_parameters([limit])).results[0].successful
        assert harness.wait_until(lambda: any(m.data.startswith('FAULT at')
                                              for m in status.messages), timeout=60.0)
        faulted_at = truth.now()
        back = Parameter('supervisor.max_link_angle', value=float(np.radians(62.0)))
        assert harness.result(client.set_parameters([back])).results[0].successful  # no reset
        assert harness.wait_until(lambda: truth.now() > faulted_at + 2.0, timeout=60.0)
        mark, killed_at = kill_link_controller(harness, up, truth)
        assert up.said('fault: link angle', mark) and up.said('; it holds', mark)
        assert harness.wait_until(lambda: truth.now() > killed_at + 5.0, timeout=120.0)
        swing = np.degrees(truth.between('position', 0, killed_at + 3.0, killed_at + 5.0))
        assert np.ptp(swing) < 1.0, np.ptp(swing)           # at rest, not on the 5 deg sine
